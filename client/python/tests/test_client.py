"""hevsize.client against the real hevsize-server: a study submitted and
watched to the end, resumed watches, the evaluations as a DataFrame (one row
per evaluation, the documented columns), EvaluateDesign, and the errors."""

import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import server_fixture  # noqa: E402

server_fixture.skip_unless_packages()

import hevsize  # noqa: E402
from hevsize.client import EVALUATION_COLUMNS, TRAJECTORY_COLUMNS  # noqa: E402
from hevsize.v1 import design_pb2, sizing_service_pb2 as pb  # noqa: E402

# The brief's small study: all 8 variables free, 4 DOE points, SOC step 0.01
# (about 1 s). It evaluates the baseline and the 4 DOE points: 5 designs.
SPEC = {"name": "py", "cycles": [{"name": "builtin"}], "doeSize": 4, "maxEvaluations": 8, "dp": {"socStep": 0.01}}
DESIGNS = 1 + 4


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = server_fixture.Server()
        cls.client = hevsize.Client(cls.server.target, timeout=60)
        cls.submitted = cls.client.submit(SPEC, request_id="py-client-test")
        cls.events = list(cls.client.watch(cls.submitted.id))
        cls.study = cls.client.get(cls.submitted.id)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()

    def test_submit_returns_the_study_with_its_spec_and_is_idempotent_by_request_id(self):
        self.assertTrue(self.submitted.id)
        self.assertEqual(self.submitted.request_id, "py-client-test")
        self.assertEqual(self.submitted.spec.doe_size, 4)
        self.assertEqual(self.submitted.spec.dp.soc_step, 0.01)
        again = self.client.submit(SPEC, request_id="py-client-test")
        self.assertEqual(again.id, self.submitted.id)
        # The same request id with another spec names the first study.
        with self.assertRaises(hevsize.RpcError) as cm:
            self.client.submit(pb.StudySpec(name="other"), request_id="py-client-test")
        self.assertEqual(cm.exception.code.name, "ALREADY_EXISTS")
        self.assertEqual(cm.exception.details, "request_id 'py-client-test' was used for study '%s' with a "
                         "different spec; use a new request id" % self.submitted.id)

    def test_watch_yields_every_event_once_and_ends_with_the_finished_one(self):
        sequences = [e.sequence for e in self.events]
        self.assertEqual(sequences, list(range(1, len(sequences) + 1)))  # 1, 2, ... no gaps, no repeats
        last = self.events[-1]
        self.assertEqual(last.type, pb.StudyEvent.TYPE_FINISHED)
        self.assertEqual(last.state, pb.STUDY_STATE_SUCCEEDED)
        self.assertEqual(self.study.state, pb.STUDY_STATE_SUCCEEDED)
        self.assertEqual(self.study.progress.last_sequence, last.sequence)
        evaluations = [e for e in self.events if e.type == pb.StudyEvent.TYPE_EVALUATION]
        self.assertEqual(len(evaluations), DESIGNS)
        self.assertEqual(self.study.progress.done, DESIGNS)

    def test_watch_resumes_after_a_sequence(self):
        k = len(self.events) - 3
        tail = list(self.client.watch(self.submitted.id, after_sequence=k))
        self.assertEqual([e.sequence for e in tail], [k + 1, k + 2, k + 3])
        self.assertEqual(tail[-1].type, pb.StudyEvent.TYPE_FINISHED)
        # After the last event of a finished study: nothing, at once.
        self.assertEqual(list(self.client.watch(self.submitted.id, after_sequence=len(self.events))), [])

    def test_wait_returns_the_finished_study_with_its_result(self):
        study = self.client.wait(self.submitted.id)
        self.assertTrue(study.HasField("result"))
        self.assertEqual(study.result.counts.evaluated, DESIGNS)

    def test_dataframe_has_one_row_per_evaluation_and_the_documented_columns(self):
        df = self.client.evaluations(self.submitted.id).to_pandas()
        self.assertEqual(len(df), DESIGNS)
        self.assertTrue(df["key"].is_unique)
        self.assertEqual(list(df.columns), list(EVALUATION_COLUMNS))
        # A study's rows carry their mass and cost (the study's model and
        # prices) and their points' phase: the baseline's first.
        self.assertFalse(df["vehicle_mass_kg"].isna().any())
        self.assertFalse(df["retail_usd"].isna().any())
        self.assertEqual(df.iloc[0]["phase"], "STUDY_PHASE_BASELINE")
        # Evaluation order: the baseline first, with the study's baseline figures.
        first = df.iloc[0]
        for name, value in hevsize.BASELINE_DESIGN.items():
            self.assertEqual(first[name], value, name)
        self.assertEqual(first["status"], "EVALUATION_STATUS_OPTIMAL")
        self.assertEqual(first["l_per_100km"], self.study.baseline.l_per_100km)
        self.assertEqual(first["fuel_g"], self.study.baseline.fuel_g)
        # The DOE designs are the study's points (the result lists them in order).
        keys_by_design = {tuple(getattr(p.design, v) for v in hevsize.DESIGN_VARIABLES) for p in
                          self.study.result.evaluations}
        for _, row in df.iterrows():
            self.assertIn(tuple(row[v] for v in hevsize.DESIGN_VARIABLES), keys_by_design)
        # Infeasible rows: no fuel figures (NaN), a reason.
        optimal = df["status"] == "EVALUATION_STATUS_OPTIMAL"
        self.assertTrue(df.loc[optimal, "l_per_100km"].gt(0).all())
        self.assertTrue(df.loc[~optimal, "l_per_100km"].isna().all())
        self.assertTrue((df.loc[df["status"] == "EVALUATION_STATUS_PERFORMANCE_INFEASIBLE", "violations"] != "").all())
        self.assertEqual(df["cache_hit"].dtype, bool)
        # feasible_only keeps the OPTIMAL rows; order_by_fuel sorts them ascending.
        feasible = self.client.evaluations(self.submitted.id, feasible_only=True, order_by_fuel=True).to_pandas()
        self.assertEqual(len(feasible), int(optimal.sum()))
        self.assertEqual(list(feasible["l_per_100km"]), sorted(df.loc[optimal, "l_per_100km"]))

    def test_evaluations_page_through_every_stored_row(self):
        listing = self.client.evaluations(self.submitted.id, page_size=2)  # 3 pages of 2, 2, 1
        self.assertEqual([e.key for e in listing], list(self.client.evaluations(self.submitted.id).to_pandas()["key"]))
        everything = {e.key for e in self.client.evaluations()}
        self.assertTrue({e.key for e in listing} <= everything)

    def test_evaluate_fills_the_design_from_the_baseline_and_answers_from_the_cache(self):
        e = self.client.evaluate({}, dp={"socStep": 0.01}, include_trajectory=True)
        # The study evaluated the baseline with the same grid: EvaluateDesign
        # answers from that row (it never computes a stored design again).
        self.assertTrue(e.cache_hit)
        self.assertEqual(e.l_per_100km, self.study.baseline.l_per_100km)
        self.assertEqual(e.design.i0, 4.769)
        self.assertGreater(len(e.trajectory), 100)
        stages = hevsize.trajectory_to_pandas(e)
        self.assertEqual(list(stages.columns), list(TRAJECTORY_COLUMNS))
        self.assertEqual(list(stages["stage"][:3]), [0, 1, 2])
        self.assertGreater(e.vehicle_mass_kg, 16000 - 1000)
        self.assertGreater(e.cost.retail_usd, 0)
        self.assertEqual([c.cycle for c in e.cycles], ["builtin"])
        same = self.client.evaluate(hevsize.BASELINE_DESIGN, cycles="builtin", dp=pb.DpSettings(soc_step=0.01),
                                    model="hevsize-2027")
        self.assertEqual(same.key, e.key)
        self.assertTrue(same.cache_hit)

    def test_get_summary_leaves_out_the_point_lists(self):
        summary = self.client.get(self.submitted.id, view="summary")
        self.assertEqual(len(summary.result.evaluations), 0)
        self.assertEqual(len(self.study.result.evaluations), DESIGNS)
        self.assertEqual(summary.result.optimum, self.study.result.optimum)
        with self.assertRaises(ValueError):
            self.client.get(self.submitted.id, view="brief")

    def test_lookup_finds_the_studys_rows_and_prices_every_design(self):
        # The study evaluated the baseline (builtin, SOC step 0.01); i0 = 4.0
        # was not evaluated. Hand-computed: i0 changes no part's mass, so both
        # weigh the baseline's 16 000 kg under hevsize-2026.
        found = self.client.lookup([{}, {"i0": 4.0}], cycles="builtin", dp={"socStep": 0.01})
        self.assertEqual(found.found, [True, False])
        df = found.to_pandas()
        self.assertEqual(list(df.columns), list(EVALUATION_COLUMNS) + ["found"])
        self.assertEqual(list(df["found"]), [True, False])
        self.assertEqual(df.iloc[0]["l_per_100km"], self.study.baseline.l_per_100km)
        self.assertEqual(list(df["vehicle_mass_kg"]), [16000.0, 16000.0])
        self.assertGreater(df.iloc[0]["tco_usd"], df.iloc[0]["retail_usd"])
        self.assertTrue(math.isnan(df.iloc[1]["tco_usd"]))
        self.assertGreater(df.iloc[1]["retail_usd"], 0)
        # Dearer batteries: the battery cost doubles, nothing else moves.
        dear = self.client.lookup([{}], cycles="builtin", dp={"socStep": 0.01}, cost={"batteryUsdPerKwh": 880})
        self.assertAlmostEqual(dear.evaluations[0].cost.battery_usd, 2 * df.iloc[0]["battery_usd"], delta=1e-6)
        self.assertEqual(dear.evaluations[0].cost.motor_usd, df.iloc[0]["motor_usd"])
        with self.assertRaises(hevsize.RpcError) as bad:
            self.client.lookup([{}], cost={"batteryUsdPerKwh": -1})
        self.assertIn("battery_usd_per_kwh", bad.exception.details)

    def test_errors_name_the_field(self):
        with self.assertRaisesRegex(ValueError, "doeSizee"):
            self.client.submit({"doeSizee": 3})
        with self.assertRaises(hevsize.RpcError) as cm:
            self.client.submit({"doeSize": 1})
        self.assertEqual(cm.exception.code.name, "INVALID_ARGUMENT")
        self.assertIn("spec.doe_size = 1 must be 0", str(cm.exception))
        with self.assertRaises(hevsize.RpcError) as cm:
            self.client.get("no-such-study")
        self.assertEqual(cm.exception.code.name, "NOT_FOUND")
        with self.assertRaises(hevsize.RpcError) as cm:
            next(iter(self.client.watch("no-such-study")))
        self.assertEqual(cm.exception.code.name, "NOT_FOUND")
        with self.assertRaisesRegex(ValueError, "design"):
            self.client.evaluate({"motorpp": 1})
        with self.assertRaisesRegex(ValueError, "timeout"):
            hevsize.Client(self.server.target, timeout=0)
        with self.assertRaisesRegex(ValueError, "bat_ah"):  # proto3 JSON has no bare NaN
            self.client.evaluate({"bat_ah": math.nan})
        nan_design = design_pb2.DesignVariables(**hevsize.BASELINE_DESIGN)
        nan_design.bat_ah = math.nan
        with self.assertRaisesRegex(hevsize.RpcError, r"INVALID_ARGUMENT: design\.bat_ah = nan"):
            self.client.evaluate(nan_design)

    def test_put_cycle_refuses_an_idle_cycle_and_a_kmh_file_naming_the_rule(self):
        # 601 samples at 0 m/s: 0 m. A ramp of 1 "m/s" per second to 60 (km/h
        # written as m/s): the first speed above 150 km/h = 41.67 m/s is 42, line 44.
        idle = "time_s,speed_mps\n" + "".join("%d,0\n" % t for t in range(601))
        kmh = "time_s,speed_mps\n" + "".join("%d,%d\n" % (t, t) for t in range(61))
        with self.assertRaises(hevsize.RpcError) as cm:
            self.client.put_cycle("idle", idle)
        self.assertEqual(cm.exception.code.name, "INVALID_ARGUMENT")
        self.assertIn("idle: distance 0 m over 600 s (601 samples, 100 % idle) is below the 100 m minimum",
                      cm.exception.details)
        with self.assertRaises(hevsize.RpcError) as cm:
            self.client.put_cycle("kmh", kmh)
        self.assertEqual(cm.exception.code.name, "INVALID_ARGUMENT")
        self.assertIn("kmh:44: speed 42 m/s (151.2 km/h) is above 150 km/h", cm.exception.details)
        self.assertIn("is the file in km/h? divide the speed column by 3.6", cm.exception.details)
        names = [c.name for c in self.client.cycles()]
        self.assertNotIn("idle", names)
        self.assertNotIn("kmh", names)

    def test_put_cycle_returns_the_warnings(self):
        # 960 s at rest, then 40 s at 5 m/s: 96 % idle, a 5 m/s^2 step, 197.5 m.
        parked = "time_s,speed_mps\n" + "".join("%d,%d\n" % (t, 0 if t < 960 else 5) for t in range(1000))
        cycle = self.client.put_cycle("py_parked", parked)
        self.assertEqual(cycle.samples, 1000)
        self.assertEqual(len(cycle.warnings), 2)
        self.assertIn("idle share 96 % is above 95 %", cycle.warnings[0])
        listed = {c.name: c for c in self.client.cycles()}
        self.assertEqual(list(listed["py_parked"].warnings), list(cycle.warnings))
        self.assertEqual(list(listed["builtin"].warnings), [])

    def test_studies_lists_the_study(self):
        self.assertIn(self.submitted.id, [s.id for s in self.client.studies()])
        self.assertIn(self.submitted.id, [s.id for s in self.client.studies("STUDY_STATE_SUCCEEDED")])
        self.assertNotIn(self.submitted.id, [s.id for s in self.client.studies("STUDY_STATE_RUNNING")])

    def test_info_reports_the_default_profile(self):
        self.assertEqual(self.client.info().model_profile, "hevsize-2027")


class WatchAcrossARestartTest(unittest.TestCase):
    """The server stops (SIGTERM) during a study and starts again on the same
    port and database: the watch reconnects with its last sequence and sees
    every event once, to the end (the restarted server replays the study)."""

    def test_watch_survives_a_server_restart(self):
        server = server_fixture.Server()
        try:
            client = hevsize.Client(server.target, timeout=60)
            # All 8 variables free, 40 DOE points: a few seconds of DP runs.
            spec = {"name": "py-restart", "doeSize": 40, "maxEvaluations": 60, "dp": {"socStep": 0.01}}
            study = client.submit(spec)
            sequences, restarted = [], False
            for event in client.watch(study.id, give_up_s=30):
                sequences.append(event.sequence)
                if not restarted and event.type == pb.StudyEvent.TYPE_EVALUATION and event.progress.done >= 5:
                    server.restart()
                    restarted = True
            self.assertTrue(restarted, "the study finished before 5 evaluations")
            self.assertEqual(sequences, list(range(1, len(sequences) + 1)))
            final = client.get(study.id)
            self.assertEqual(final.state, pb.STUDY_STATE_SUCCEEDED)
            self.assertEqual(final.progress.last_sequence, sequences[-1])
            client.close()
        finally:
            server.stop()


if __name__ == "__main__":
    unittest.main()
