#!/usr/bin/env python3
"""How fast an `ncp view` page opens and plays in headless Chromium (docs/viewer.md).

Usage: bench/viewer_fps.py PAGE.html [LOADS]

Loads the page LOADS times (default 3); each time waits for data-ready, plays for 3 s and
prints window.ncpView.stats(): when the page was ready after the navigation started, the
frames per second while playing, and the mean time to draw one step. Needs Debian's chromium
and chromium-driver (scripts/install-deps.sh). A benchmark, not a test: the numbers depend on
the machine's load.
"""
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "tests" / "browser"))
import webdriver  # noqa: E402


def main():
    page = pathlib.Path(sys.argv[1]).resolve().as_uri()
    loads = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    tools = webdriver.chromium_tools()
    if tools is None:
        sys.exit("chromium and chromium-driver are not installed (scripts/install-deps.sh)")
    browser = webdriver.Browser(*tools)
    try:
        for _ in range(loads):
            browser.open(page)
            deadline = time.time() + 30
            while not browser.run("return document.body.dataset.ready === '1';"):
                if time.time() > deadline:
                    sys.exit("the page did not become ready in 30 s")
                time.sleep(0.05)
            browser.run("window.ncpView.seek(0); window.ncpView.play();")
            time.sleep(3)
            s = browser.run("return window.ncpView.stats();")
            print("ready after %.0f ms, %.1f frames/s, %.2f ms per drawn step" %
                  (s["loadMs"], s["fps"] or 0, s["meanRenderMs"]))
    finally:
        browser.close()


if __name__ == "__main__":
    main()
