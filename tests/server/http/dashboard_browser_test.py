"""The dashboard in a real browser (headless Chromium through Selenium)
against the real hevsize-server during the default study: the progress
moves, every chart draws data (counted in the DOM), infeasible points are
marked, a click on a point shows that design, and the page survives a
server restart in the middle of the study: its event stream resumes and the
page never sees a sequence number twice or skips one.

Skipped (exit 77, CTest SKIP_RETURN_CODE) with a message when chromium,
chromedriver or python3-selenium (or the Python client's packages) are
absent; deploy/install_deps.sh installs them.

HEVSIZE_DASHBOARD_SCREENSHOTS=DIR also writes DIR/dashboard-running.png and
DIR/dashboard-finished.png (the screenshots of docs/how-to/dashboard.md).
"""

import os
import shutil
import sys
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "client", "python", "tests"))
import server_fixture  # noqa: E402

server_fixture.skip_unless_packages()
try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
except ImportError:
    print("SKIP: %s cannot import selenium (Debian python3-selenium); run deploy/install_deps.sh" % sys.executable)
    sys.exit(server_fixture.SKIP_RETURN_CODE)
CHROMIUM = shutil.which("chromium")
CHROMEDRIVER = shutil.which("chromedriver")
if not CHROMIUM or not CHROMEDRIVER:
    print("SKIP: chromium or chromedriver not on PATH (Debian chromium, chromium-driver); run deploy/install_deps.sh")
    sys.exit(server_fixture.SKIP_RETURN_CODE)

import hevsize  # noqa: E402
from hevsize.v1 import sizing_service_pb2 as pb  # noqa: E402

# The default study (deploy/default_study.json): all 8 variables free on the
# built-in cycle, about 260 designs; with one worker long enough (tens of
# seconds) to restart the server in the middle.
SPEC = {"name": "default", "cycles": [{"name": "builtin", "weight": 1}]}
# Generous: the machine may be busy (every wait polls, none sleeps blindly).
WAIT_S = 300

# DOM data elements of each chart (figures/figures.h output contract).
CHARTS = {
    "history": "circle.pt",
    "iterations": "path.line, circle.pt",
    "scatter": "circle.pt",
    "parallel": "polyline.pc",
    "effects": "rect.bar",
    "contour": "path.contour, rect.cell",
    "contour-doh": "path.contour, rect.cell",
    "design": "path.line",
    "engine-map": "circle.pt",
}


class DashboardBrowserTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = server_fixture.Server(workers=1, dashboard=True)
        cls.client = hevsize.Client(cls.server.target, timeout=60)
        options = webdriver.ChromeOptions()
        options.binary_location = CHROMIUM
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                    "--window-size=1400,1000", "--hide-scrollbars"):
            options.add_argument(arg)
        cls.driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=options)
        cls.driver.set_script_timeout(30)
        cls.shots = os.environ.get("HEVSIZE_DASHBOARD_SCREENSHOTS", "")

    @classmethod
    def tearDownClass(cls):
        cls.driver.quit()
        cls.client.close()
        cls.server.stop()

    def live(self, key):
        return self.driver.execute_script("return window.hevsizeDashboard && window.hevsizeDashboard[%r];" % key)

    def wait_for(self, what, predicate, timeout_s=WAIT_S):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            value = predicate()
            if value:
                return value
            time.sleep(0.1)
        self.fail("timed out after %d s waiting for %s; page errors: %s; server log:\n%s"
                  % (timeout_s, what, self.live("errors"), self.server.log()[-3000:]))

    def count(self, chart, selector):
        css = ", ".join('figure[data-figure="%s"] %s' % (chart, s.strip()) for s in selector.split(","))
        return self.driver.execute_script("return document.querySelectorAll(%r).length;" % css)

    def screenshot(self, name, height):
        if not self.shots:
            return
        os.makedirs(self.shots, exist_ok=True)
        self.driver.set_window_size(1400, height)
        time.sleep(0.5)
        self.driver.save_screenshot(os.path.join(self.shots, name))
        self.driver.set_window_size(1400, 1000)

    def test_a_live_study_its_charts_and_a_server_restart(self):
        study = self.client.submit(SPEC)
        self.driver.get(self.server.http_url + "/#study=" + study.id)

        # The progress moves: StudyProgress.done rises on the page, as shown.
        first = self.wait_for("the first progress", lambda: self.live("progressDone"))
        self.wait_for("the progress to move", lambda: self.live("progressDone") > first)
        shown = int(self.driver.find_element("id", "progress-text").get_attribute("data-done"))
        self.assertGreater(shown, 0)
        # The live charts are redrawn as events arrive (at most once a second).
        self.wait_for("the live history to draw", lambda: self.count("history", "circle.pt") > 0)
        self.wait_for("the live history to grow", lambda: self.count("history", "circle.pt") >= 20)
        self.screenshot("dashboard-running.png", 1400)

        # Restart the server in the middle of the study (SIGTERM: the study
        # stays RUNNING and is replayed from the cache at the next start).
        before = self.live("lastSequence")
        state = self.client.get(study.id).state
        self.assertEqual(state, pb.STUDY_STATE_RUNNING,
                         "the study ended before the restart: make it longer")
        self.server.restart()
        self.wait_for("the stream to resume", lambda: self.live("reconnects") >= 1 and self.live("lastSequence") > before)

        self.wait_for("the study to finish on the page", lambda: self.live("finished"))
        finished = self.client.get(study.id)
        self.assertEqual(finished.state, pb.STUDY_STATE_SUCCEEDED)
        sequences = self.live("sequences")
        start = self.live("startSequence")  # the study's last sequence when the page opened it
        n = finished.progress.last_sequence
        self.assertLess(start, n - 10)
        self.assertEqual(sequences, list(range(start + 1, n + 1)), "every later event once, in order, across the restart")
        self.assertEqual(self.live("duplicates"), 0)
        self.assertEqual(self.live("gaps"), 0)
        self.assertEqual(self.driver.find_element("id", "connection").text, "finished")

        # Every chart has drawn data once the study is finished.
        for chart, selector in CHARTS.items():
            got = self.wait_for("chart %s to draw" % chart, lambda: self.count(chart, selector), timeout_s=120)
            self.assertGreater(got, 0, chart)
            points = self.driver.execute_script(
                'return document.querySelector(\'figure[data-figure="%s"] svg\').getAttribute("data-points");' % chart)
            self.assertGreater(int(points), 0, chart)
        # Infeasible designs are marked: the default study's DOE has some.
        self.assertGreater(self.count("scatter", "circle.pt.infeasible"), 0)
        self.assertGreater(self.count("parallel", "polyline.pc.infeasible"), 0)
        self.assertGreater(self.count("history", "circle.pt.infeasible"), 0)
        rows = self.driver.execute_script("return document.querySelectorAll('#table3 tr.row').length;")
        self.assertGreater(rows, 8, "Table 3: the 8 variables and the fuel and constraint rows")

        # A click on a scatter point shows that design's trajectory (the
        # figure's title names the design).
        design_title = ('var t = document.querySelector(\'figure[data-figure="design"] svg title\');'
                        'return t ? t.textContent : "";')
        self.driver.execute_script(
            'document.querySelector(\'figure[data-figure="scatter"] circle.pt[data-index="3"]\')'
            '.dispatchEvent(new MouseEvent("click", {bubbles: true}));')
        self.wait_for("the clicked design to draw", lambda: "point 3" in self.driver.execute_script(design_title))
        self.assertEqual(self.driver.find_element("id", "design-point-label").text, "clicked point 3")
        self.driver.execute_script('document.querySelector(\'input[name="design"][value="optimum"]\').click();')
        self.wait_for("the optimum to draw", lambda: "optimum" in self.driver.execute_script(design_title))
        self.screenshot("dashboard-finished.png", 3300)


if __name__ == "__main__":
    unittest.main()
