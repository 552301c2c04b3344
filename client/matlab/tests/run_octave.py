"""Runs Octave code of the toolbox against real hevsize-servers on 127.0.0.1.

  run_octave.py SCRIPT.m     runs the test script (client/matlab/tests/test_*.m)
  run_octave.py --doc PAGE   runs the ```matlab blocks of a docs page, in order,
                             as one script (so that the page cannot drift)

It starts two servers with fresh databases (server_fixture of the Python
client's tests): a plain one, whose target is $HEVSIZE_SERVER (the CLI's and
so the toolbox's default), and one with --tokens (a submitter token), whose
target is $HEVSIZE_TEST_TOKEN_SERVER and token $HEVSIZE_TEST_TOKEN. The
toolbox finds the client in $HEVSIZE_CLI. The script runs with
`octave-cli --norc --no-gui` in a fresh directory (also
$HEVSIZE_TEST_OUT) and must print "PASS" as its last line (--doc: exit 0
and every "*.png" the page names written, starting with the PNG magic).
Exits 77 (CTest: skipped) with a message when octave-cli is missing.
"""

import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLBOX = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(os.path.dirname(TOOLBOX), "python", "tests"))
import server_fixture  # noqa: E402

SKIP_RETURN_CODE = 77
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
TOKEN = "octave-test-token-0123456789"


def matlab_blocks(page):
    """The ```matlab fenced blocks of a markdown page, in order."""
    with open(page) as f:
        text = f.read()
    blocks = re.findall(r"^```matlab\n(.*?)^```", text, re.M | re.S)
    if not blocks:
        raise SystemExit("FAIL: %s has no ```matlab block" % page)
    return blocks


def main(argv):
    octave = os.environ.get("HEVSIZE_OCTAVE") or shutil.which("octave-cli")
    if not octave:
        print("SKIP: octave-cli not found (Debian package octave; deploy/install_deps.sh installs it)")
        return SKIP_RETURN_CODE
    doc = argv[1:2] == ["--doc"]
    source = argv[2] if doc else argv[1]
    work = tempfile.mkdtemp(prefix="hevsize-octave-")
    tokens = os.path.join(work, "tokens.txt")
    with open(tokens, "w") as f:
        f.write("alice submitter %s\n" % hashlib.sha256(TOKEN.encode()).hexdigest())
    plain = server_fixture.Server()
    secured = None
    try:
        secured = server_fixture.Server(extra_args=["--tokens", tokens])
        if doc:
            script = os.path.join(work, "walkthrough.m")
            with open(script, "w") as f:
                f.write("\n".join(matlab_blocks(source)))
        else:
            script = source
        env = dict(os.environ, HEVSIZE_SERVER=plain.target, HEVSIZE_TEST_TOKEN_SERVER=secured.target,
                   HEVSIZE_TEST_TOKEN=TOKEN, HEVSIZE_TEST_OUT=work)
        env.pop("HEVSIZE_TOKEN", None)
        if not os.access(env.get("HEVSIZE_CLI", ""), os.X_OK):
            raise SystemExit("FAIL: HEVSIZE_CLI = %r is not an executable (build the target hevsize)"
                             % env.get("HEVSIZE_CLI"))
        # gnuplot is the toolkit octave-cli has; without a display it draws to files.
        code = ("warning('off', 'Octave:gnuplot-graphics'); addpath('%s', '%s'); source('%s');"
                % (TOOLBOX.replace("'", "''"), HERE.replace("'", "''"), script.replace("'", "''")))
        r = subprocess.run([octave, "--norc", "--no-gui", "--no-history", "--eval", code], cwd=work, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
        print(r.stdout)
        if r.returncode != 0:
            print("FAIL: octave-cli exited %d" % r.returncode)
            return 1
        if doc:
            pngs = sorted(set(re.findall(r"'([\w.-]+\.png)'", "\n".join(matlab_blocks(source)))))
            for name in pngs:
                with open(os.path.join(work, name), "rb") as f:
                    if f.read(8) != PNG_MAGIC:
                        print("FAIL: %s is not a PNG" % name)
                        return 1
            print("PASS: the page ran; %s written" % ", ".join(pngs))
            return 0
        lines = [line for line in r.stdout.splitlines() if line.strip()]
        if "PASS" not in lines[-3:]:
            print("FAIL: the script did not print PASS")
            return 1
        return 0
    finally:
        plain.stop()
        if secured is not None:
            secured.stop()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
