"""hevsize.plots: each helper writes a non-empty figure from the real server's
replies (a small fuel-cost Pareto study, which also fits the response
surface, and the baseline's trajectory), and names what is missing when a
reply lacks the data."""

import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import server_fixture  # noqa: E402

server_fixture.skip_unless_packages()

import pandas as pd  # noqa: E402

import hevsize  # noqa: E402
from hevsize.v1 import sizing_service_pb2 as pb  # noqa: E402

# Two free variables (motor power x engine size, the paper's Fig. 6), 8 DOE
# points (the full quadratic in 2 variables has 6 terms), 3 optimizer steps,
# then a 3-point fuel-cost sweep of 2 SLSQP steps each: about 2 s.
FIXED = ("mot_tor", "mot_spd", "sscale", "bat_num", "bat_ah", "i0")
PARETO_SPEC = {"name": "py-plots", "kind": "STUDY_KIND_PARETO", "cycles": [{"name": "builtin"}],
               "variables": [{"name": n, "fixed": True} for n in FIXED],
               "doeSize": 8, "maxIterations": 3, "maxEvaluations": 30, "dp": {"socStep": 0.01},
               "pareto": {"points": 3, "maxIterationsPerPoint": 2}}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class PlotsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = server_fixture.Server()
        cls.client = hevsize.Client(cls.server.target, timeout=60)
        cls.study = cls.client.wait(cls.client.submit(PARETO_SPEC).id)
        cls.baseline = cls.client.evaluate({}, dp={"socStep": 0.01}, include_trajectory=True)
        cls.out = tempfile.mkdtemp(prefix="hevsize-plots-")

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()
        shutil.rmtree(cls.out, ignore_errors=True)

    def assertDrawnPng(self, path, name):
        """A PNG of at least 300 x 200 pixels with more than 2 % non-white ones."""
        import matplotlib.image

        self.assertEqual(path, os.path.join(self.out, name))
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)
        image = matplotlib.image.imread(path)
        self.assertGreaterEqual(image.shape[0], 200)
        self.assertGreaterEqual(image.shape[1], 300)
        ink = (image[:, :, :3].min(axis=2) < 0.95).mean()
        self.assertGreater(ink, 0.02, "%s is nearly blank (%.3f of the pixels drawn)" % (name, ink))

    def test_the_study_carries_what_the_figures_need(self):
        self.assertEqual(self.study.state, pb.STUDY_STATE_SUCCEEDED)
        self.assertEqual(len(self.study.result.response_surface.pareto), 5)  # 6 terms less the intercept
        self.assertGreaterEqual(len(self.study.result.pareto.front), 1)
        self.assertGreater(len(self.baseline.trajectory), 100)

    def test_plot_drive_cycle(self):
        self.assertDrawnPng(hevsize.plot_drive_cycle(self.baseline, os.path.join(self.out, "fig4.png")), "fig4.png")

    def test_plot_effects_pareto(self):
        path = hevsize.plot_effects_pareto(self.study, os.path.join(self.out, "fig5.png"))
        self.assertDrawnPng(path, "fig5.png")
        self.assertDrawnPng(hevsize.plot_effects_pareto(self.study.result, os.path.join(self.out, "fig5b.png")),
                            "fig5b.png")

    def test_plot_fuel_map_from_the_dataframe_the_listing_and_the_study(self):
        df = self.client.evaluations(self.study.id).to_pandas()
        self.assertDrawnPng(hevsize.plot_fuel_map(df, os.path.join(self.out, "fig6.png")), "fig6.png")
        listing = self.client.evaluations(self.study.id)
        self.assertDrawnPng(hevsize.plot_fuel_map(listing, os.path.join(self.out, "fig6b.png"), x="vdscale",
                                                  y="motorp"), "fig6b.png")
        self.assertDrawnPng(hevsize.plot_fuel_map(self.study, os.path.join(self.out, "fig6c.png")), "fig6c.png")

    def test_plot_operating_points(self):
        self.assertDrawnPng(hevsize.plot_operating_points(self.baseline, os.path.join(self.out, "fig8.png")),
                            "fig8.png")

    def test_plot_gear_shifts(self):
        self.assertDrawnPng(hevsize.plot_gear_shifts(self.baseline, os.path.join(self.out, "fig10.png")),
                            "fig10.png")

    def test_plot_cost_front(self):
        self.assertDrawnPng(hevsize.plot_cost_front(self.study, os.path.join(self.out, "front.png")), "front.png")

    def test_plot_cost_front_shades_the_gaps(self):
        r = pb.StudyResult()
        for cost, fuel in ((26688.73, 21.0), (30000.0, 20.5)):
            r.pareto.front.add(feasible=True, retail_cost_usd=cost, l_per_100km=fuel)
        r.pareto.gaps.add(from_usd=26688.73, to_usd=30000.0, stalled=2,
                          reason="2 epsilon runs stalled (eps 28500 ... 29000 $)")
        path = hevsize.plot_cost_front(r, os.path.join(self.out, "front-gap.svg"))
        with open(path) as f:
            self.assertIn("not explored (stalled / infeasible runs)", f.read())

    def test_the_extension_chooses_the_format(self):
        path = hevsize.plot_drive_cycle(self.baseline, os.path.join(self.out, "fig4.svg"))
        with open(path) as f:
            self.assertIn("<svg", f.read(2000))

    def test_a_reply_without_the_data_is_named(self):
        no_trajectory = pb.DesignEvaluation(status=pb.EVALUATION_STATUS_OPTIMAL)
        for helper in (hevsize.plot_drive_cycle, hevsize.plot_operating_points, hevsize.plot_gear_shifts):
            with self.assertRaisesRegex(ValueError, "include_trajectory=True"):
                helper(no_trajectory, os.path.join(self.out, "x.png"))
        with self.assertRaisesRegex(ValueError, "no result"):
            hevsize.plot_effects_pareto(pb.Study(id="s1"), os.path.join(self.out, "x.png"))
        with self.assertRaisesRegex(ValueError, "too few points"):
            hevsize.plot_effects_pareto(pb.StudyResult(response_surface_message="too few points"),
                                        os.path.join(self.out, "x.png"))
        with self.assertRaisesRegex(ValueError, "not a STUDY_KIND_PARETO study"):
            hevsize.plot_cost_front(pb.StudyResult(), os.path.join(self.out, "x.png"))
        with self.assertRaisesRegex(ValueError, "no column 'doh'"):
            hevsize.plot_fuel_map(pd.DataFrame({"motorp": [1.0], "l_per_100km": [17.0]}),
                                  os.path.join(self.out, "x.png"), y="doh")
        with self.assertRaises(TypeError):
            hevsize.plot_drive_cycle(self.study, os.path.join(self.out, "x.png"))
        self.assertFalse(os.path.exists(os.path.join(self.out, "x.png")))

    def test_plot_fuel_map_without_an_area_still_draws_the_points(self):
        # Three collinear feasible designs (no triangle to contour) and one infeasible.
        df = pd.DataFrame({"motorp": [0.8, 1.0, 1.2, 1.4], "vdscale": [1.0, 1.0, 1.0, 1.0],
                           "l_per_100km": [17.9, 17.5, 17.7, float("nan")]})
        self.assertDrawnPng(hevsize.plot_fuel_map(df, os.path.join(self.out, "line.png")), "line.png")


if __name__ == "__main__":
    unittest.main()
