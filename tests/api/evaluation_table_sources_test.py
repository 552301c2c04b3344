"""The one evaluations table and the one trajectory table (api/evaluation_table.h)
as every source writes them: the headers of `hevsize-engine study --out`
evaluations.csv, `hevsize export --csv`, the dashboard's table (GET
/api/v1/studies/ID/evaluations.csv, served by hevsize-server) and the Python
client's to_pandas() must be identical; so must the trajectory CSVs of
`hevsize-engine evaluate --trajectory` and `hevsize evaluate --trajectory`.

Run by CTest (tests/CMakeLists.txt) with PYTHONPATH over the Python client and
its stubs and HEVSIZE_{SERVER,CLIENT,ENGINE}_BIN set; exits 77 (skipped) when
a Python package is missing."""

import json
import os
import subprocess
import sys
import tempfile
import unittest
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "client", "python", "tests"))
import server_fixture  # noqa: E402

server_fixture.skip_unless_packages()

import hevsize  # noqa: E402
from hevsize.client import EVALUATION_COLUMNS, TRAJECTORY_COLUMNS  # noqa: E402

# A tiny study: the baseline and 2 DOE points, no optimizer, SOC step 0.01.
SPEC = {"name": "tables", "cycles": [{"name": "builtin"}], "doeSize": 2, "optimizer": "OPTIMIZER_NONE",
        "dp": {"socStep": 0.01}}


def header(path_or_text, is_text=False):
    text = path_or_text if is_text else open(path_or_text).read()
    return text.split("\n", 1)[0].split(",")


class TablesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cli = os.environ["HEVSIZE_CLIENT_BIN"]
        cls.engine = os.environ["HEVSIZE_ENGINE_BIN"]
        cls.dir = tempfile.mkdtemp(prefix="hevsize-tables-")
        cls.server = server_fixture.Server(dashboard=True)
        cls.client = hevsize.Client(cls.server.target, timeout=60)
        cls.study = cls.client.wait(cls.client.submit(SPEC).id)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()

    def run_cli(self, *args):
        return subprocess.run([self.cli, "--server", self.server.target] + list(args), check=True,
                              capture_output=True, text=True, timeout=120).stdout

    def test_the_four_evaluation_tables_have_identical_headers(self):
        python = list(self.client.evaluations(self.study.id).to_pandas().columns)
        cli = header(self.run_cli("export", self.study.id, "--csv"), is_text=True)
        with urllib.request.urlopen(self.server.http_url + "/api/v1/studies/%s/evaluations.csv" % self.study.id,
                                    timeout=60) as r:
            dashboard = header(r.read().decode(), is_text=True)
        spec = os.path.join(self.dir, "spec.json")
        with open(spec, "w") as f:
            json.dump(SPEC, f)
        out = os.path.join(self.dir, "study")
        subprocess.run([self.engine, "study", "--spec", spec, "--out", out, "--quiet"], check=True,
                       capture_output=True, timeout=300)
        engine = header(os.path.join(out, "evaluations.csv"))
        self.assertEqual(len(python), 42)  # 34 + the 8 battery-wear columns (hevsize-2027)
        self.assertEqual(cli, python)
        self.assertEqual(dashboard, python)
        self.assertEqual(engine, python)
        self.assertEqual(python, list(EVALUATION_COLUMNS))

    def test_both_trajectory_csvs_have_identical_headers(self):
        served = os.path.join(self.dir, "served.csv")
        offline = os.path.join(self.dir, "offline.csv")
        self.run_cli("evaluate", "--soc-step", "0.01", "--trajectory", served)
        subprocess.run([self.engine, "evaluate", "--soc-step", "0.01", "--trajectory", offline], check=True,
                       capture_output=True, timeout=300)
        self.assertEqual(header(served), header(offline))
        self.assertEqual(header(served), list(TRAJECTORY_COLUMNS))
        # The same stages, the same figures (the server solves the same DP).
        served_rows = open(served).read().splitlines()
        self.assertEqual(len(served_rows), len(open(offline).read().splitlines()))
        self.assertGreater(len(served_rows), 100)


if __name__ == "__main__":
    unittest.main()
