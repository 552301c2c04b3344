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
    """hevsize-server --listen 127.0.0.1:0 --port-file F --db TMP/db.sqlite; stop() sends SIGTERM."""

    def __init__(self, workers=2):
        binary = os.environ.get("HEVSIZE_SERVER_BIN", "")
        if not os.access(binary, os.X_OK):
            raise RuntimeError("HEVSIZE_SERVER_BIN = %r is not an executable (build the target hevsize-server)"
                               % binary)
        self.dir = tempfile.mkdtemp(prefix="hevsize-py-")
        port_file = os.path.join(self.dir, "port")
        self.log_path = os.path.join(self.dir, "server.log")
        self._log = open(self.log_path, "wb")
        self.process = subprocess.Popen(
            [binary, "--listen", "127.0.0.1:0", "--port-file", port_file, "--db", os.path.join(self.dir, "db.sqlite"),
             "--workers", str(workers), "--log-level", "warning"],
            stdout=self._log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 20
        port = ""
        while time.monotonic() < deadline:
            if os.path.exists(port_file):
                with open(port_file) as f:
                    port = f.read().strip()
                if port:
                    break
            if self.process.poll() is not None:
                break
            time.sleep(0.05)
        if not port:
            self.stop()
            raise RuntimeError("hevsize-server did not write its port; log:\n" + self.log())
        self.target = "127.0.0.1:" + port

    def log(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._log.close()
        shutil.rmtree(self.dir, ignore_errors=True)
