"""The package as users install it: into a fresh virtual environment
(--system-site-packages: grpcio, protobuf, pandas and matplotlib from
Debian), from client/python with pip, offline (--no-index
--no-build-isolation: setuptools and wheel from Debian too).

  venv_check.py tests        `pip wheel client/python`, the wheel installed,
                             then every tests/test_*.py run by the venv's
                             python from a scratch directory (the installed
                             package, not the sources), and its version
  venv_check.py doc PAGE     `pip install client/python`, then the ```python
                             blocks of the docs page, in order, as one
                             script against a server at $HEVSIZE_SERVER

Environment (CTest sets it, client/python/CMakeLists.txt):
HEVSIZE_PYTHON_GENERATED (the CMake-generated stubs and _version.py),
HEVSIZE_SERVER_BIN, HEVSIZE_CLI (for `hevsize --version`),
HEVSIZE_PROJECT_VERSION (project(VERSION)). Exits 77 (skipped) when the venv
or pip module is missing.
"""

import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE_DIR = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import server_fixture  # noqa: E402


def run(args, **kw):
    print("+ " + " ".join(args), flush=True)
    r = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit("FAIL: exit %d: %s" % (r.returncode, " ".join(args)))
    return r.stdout


def make_venv(work):
    for module in ("venv", "pip", "setuptools", "wheel"):
        if subprocess.run([sys.executable, "-c", "import " + module], capture_output=True).returncode != 0:
            print("SKIP: %s cannot import %s (Debian python3-venv, python3-pip, python3-setuptools, "
                  "python3-wheel; run deploy/install_deps.sh)" % (sys.executable, module))
            sys.exit(server_fixture.SKIP_RETURN_CODE)
    venv = os.path.join(work, "venv")
    run([sys.executable, "-m", "venv", "--system-site-packages", venv])
    return os.path.join(venv, "bin", "python")


def check_installed(python, work):
    """The venv imports the installed package (not the sources), its stubs, and the one version."""
    out = run([python, "-c", "import hevsize, hevsize.v1.sizing_service_pb2 as pb; "
               "print(hevsize.__version__); print(hevsize.__file__); print(pb.__file__)"], cwd=work)
    version, init, stubs = out.split()
    venv = os.path.dirname(os.path.dirname(python))
    for path in (init, stubs):
        if not path.startswith(venv + os.sep):
            raise SystemExit("FAIL: %s is not in the venv %s" % (path, venv))
    project = os.environ["HEVSIZE_PROJECT_VERSION"]
    cli = run([os.environ["HEVSIZE_CLI"], "--version"]).strip()
    # One version: project(VERSION), `hevsize --version` (engine/common/version.h) and the package.
    if version != project or cli != "hevsize " + project:
        raise SystemExit("FAIL: versions disagree: package %s, project(VERSION) %s, `hevsize --version` %r"
                         % (version, project, cli))
    print("package hevsize %s installed in %s" % (version, venv))


def tests(work):
    python = make_venv(work)
    wheels = os.path.join(work, "wheels")
    run([python, "-m", "pip", "wheel", "--no-build-isolation", "--no-index", "--no-deps", "-w", wheels, PACKAGE_DIR])
    wheel = glob.glob(os.path.join(wheels, "hevsize-*.whl"))
    if len(wheel) != 1:
        raise SystemExit("FAIL: expected one wheel in %s, got %s" % (wheels, os.listdir(wheels)))
    # The wheel's name carries the version (hevsize-X.Y.Z-py3-none-any.whl).
    expected = "hevsize-%s-py3-none-any.whl" % os.environ["HEVSIZE_PROJECT_VERSION"]
    if os.path.basename(wheel[0]) != expected:
        raise SystemExit("FAIL: the wheel is %s, expected %s" % (os.path.basename(wheel[0]), expected))
    run([python, "-m", "pip", "install", "--no-build-isolation", "--no-index", wheel[0]])
    check_installed(python, work)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    scratch = os.path.join(work, "scratch")
    os.mkdir(scratch)
    for test in sorted(glob.glob(os.path.join(HERE, "test_*.py"))):
        r = subprocess.run([python, test, "-v"], cwd=scratch, env=env)
        if r.returncode != 0:
            raise SystemExit("FAIL: %s in the venv: exit %d" % (os.path.basename(test), r.returncode))
    print("PASS")


def python_blocks(page):
    with open(page) as f:
        blocks = re.findall(r"^```python\n(.*?)^```", f.read(), re.M | re.S)
    if not blocks:
        raise SystemExit("FAIL: %s has no ```python block" % page)
    return blocks


def doc(work, page):
    python = make_venv(work)
    run([python, "-m", "pip", "install", "--no-build-isolation", "--no-index", PACKAGE_DIR])
    check_installed(python, work)
    script = os.path.join(work, "walkthrough.py")
    code = "\n".join(python_blocks(page))
    with open(script, "w") as f:
        f.write(code)
    server = server_fixture.Server()
    try:
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        env.update(HEVSIZE_SERVER=server.target, MPLBACKEND="Agg")
        r = subprocess.run([python, script], cwd=work, env=env)
        if r.returncode != 0:
            raise SystemExit("FAIL: the page's code exited %d" % r.returncode)
    finally:
        server.stop()
    for name in sorted(set(re.findall(r"\"([\w.-]+\.png)\"", code))):
        with open(os.path.join(work, name), "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                raise SystemExit("FAIL: %s is not a PNG" % name)
        print("wrote %s" % name)
    print("PASS")


def main(argv):
    work = tempfile.mkdtemp(prefix="hevsize-venv-")
    try:
        if argv[1:2] == ["tests"]:
            tests(work)
        elif argv[1:2] == ["doc"] and len(argv) == 3:
            doc(work, argv[2])
        else:
            raise SystemExit("usage: venv_check.py tests | doc PAGE.md")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
