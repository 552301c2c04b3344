"""Headless Chromium loads the dashboard's study page and reports its time to
fully drawn (window.hevsizeDashboard.firstDrawnMs: every chart, Table 3 and
the design answered, from the navigation's start) and the server time of
each request the page made (Server-Timing, through the Performance API).

    python3 tests/bench/dashboard_browser_benchmark.py http://127.0.0.1:PORT STUDY_ID [LOADS]

Run by build/tests/dashboard_benchmark --browser THIS_FILE (docs/benchmarks/dashboard.md).
"""

import shutil
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service


def main():
    url, study, loads = sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 3
    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,1000"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(executable_path=shutil.which("chromedriver")), options=options)
    try:
        for load in range(loads):
            driver.get("about:blank")
            driver.get(url + "/#study=" + study)
            deadline = time.monotonic() + 120
            drawn = 0
            while time.monotonic() < deadline:
                drawn = driver.execute_script("return window.hevsizeDashboard && window.hevsizeDashboard.firstDrawnMs;")
                if drawn:
                    break
                time.sleep(0.02)
            errors = driver.execute_script("return window.hevsizeDashboard.errors;")
            entries = driver.execute_script(
                "return performance.getEntriesByType('resource').concat(performance.getEntriesByType('navigation'))"
                ".map(e => [e.name, e.duration, (e.serverTiming || []).map(t => t.duration).reduce((a, b) => a + b, 0)]);")
            print("load %d: fully drawn %.0f ms after navigation start (%s)" % (load + 1, drawn or -1,
                                                                              "errors: %s" % errors if errors else "no error"))
            if load == 0 or load == loads - 1:
                for name, duration, server in sorted(entries, key=lambda e: -e[1]):
                    print("  %7.1f ms in the browser, %7.1f ms on the server  %s" % (duration, server, name.split("/", 3)[-1]))
    finally:
        driver.quit()


if __name__ == "__main__":
    main()
