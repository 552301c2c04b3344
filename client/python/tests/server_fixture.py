"""Test support: the skip check for missing Python packages, and the real
hevsize-server on a free loopback port with a fresh database.

The tests run through CTest (client/python/CMakeLists.txt), which sets
PYTHONPATH to the package and the generated stubs and HEVSIZE_SERVER_BIN to
build/server/hevsize-server.
"""

import importlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SKIP_RETURN_CODE = 77  # CTest SKIP_RETURN_CODE of client_python_* tests
_PACKAGES = (("grpc", "python3-grpcio"), ("google.protobuf", "python3-protobuf"),
             ("pandas", "python3-pandas"), ("matplotlib", "python3-matplotlib"))


def skip_unless_packages():
    """Exits 77 with a message naming the Debian packages when one is missing."""
    missing = []
    for module, package in _PACKAGES:
        try:
            importlib.import_module(module)
        except ImportError:
            missing.append("%s (%s)" % (module, package))
    if missing:
        print("SKIP: %s cannot import %s; run deploy/install_deps.sh" % (sys.executable, ", ".join(missing)))
        sys.exit(SKIP_RETURN_CODE)


class Server:
    """hevsize-server --listen 127.0.0.1:0 --port-file F --db TMP/db.sqlite.

    restart() stops it (SIGTERM) and starts it again on the same port and
    database; stop() stops it and removes the directory. dashboard=True also
    serves the dashboard (--http-listen 127.0.0.1:0, then the same port at
    every restart) at http_url. extra_args: more flags of hevsize-server
    (e.g. ["--tokens", FILE]).
    """

    def __init__(self, workers=2, dashboard=False, extra_args=()):
        self.binary = os.environ.get("HEVSIZE_SERVER_BIN", "")
        if not os.access(self.binary, os.X_OK):
            raise RuntimeError("HEVSIZE_SERVER_BIN = %r is not an executable (build the target hevsize-server)"
                               % self.binary)
        self.workers = workers
        self.dashboard = dashboard
        self.extra_args = list(extra_args)
        self.http_port = 0
        self.http_url = ""
        self.dir = tempfile.mkdtemp(prefix="hevsize-py-")
        self.log_path = os.path.join(self.dir, "server.log")
        self._log = open(self.log_path, "ab")
        self.process = None
        self.target = "127.0.0.1:" + self._start("127.0.0.1:0")

    def _start(self, listen):
        port_file = os.path.join(self.dir, "port")
        http_port_file = os.path.join(self.dir, "http_port")
        for f in (port_file, http_port_file):
            if os.path.exists(f):
                os.remove(f)
        args = [self.binary, "--listen", listen, "--port-file", port_file, "--db", os.path.join(self.dir, "db.sqlite"),
                "--workers", str(self.workers), "--log-level", "warning"] + self.extra_args
        if self.dashboard:
            args += ["--http-listen", "127.0.0.1:%d" % self.http_port, "--http-port-file", http_port_file]
        self.process = subprocess.Popen(args, stdout=self._log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and self.process.poll() is None:
            if os.path.exists(port_file) and (not self.dashboard or os.path.exists(http_port_file)):
                with open(port_file) as f:
                    port = f.read().strip()
                if self.dashboard:
                    with open(http_port_file) as f:
                        http_port = f.read().strip()
                    if not http_port:
                        time.sleep(0.05)
                        continue
                    self.http_port = int(http_port)
                    self.http_url = "http://127.0.0.1:%d" % self.http_port
                if port:
                    return port
            time.sleep(0.05)
        self.stop()
        raise RuntimeError("hevsize-server did not write its port; log:\n" + self.log())

    def log(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def _terminate(self):
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()

    def restart(self):
        self._terminate()
        self._start(self.target)

    def stop(self):
        self._terminate()
        if not self._log.closed:
            self._log.close()
        shutil.rmtree(self.dir, ignore_errors=True)
