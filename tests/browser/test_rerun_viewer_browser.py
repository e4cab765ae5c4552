"""End-to-end: the served rerun web viewer opened before the runs, and a browser that connects later.

The viewer is opened while no session has a run (the dashboard's first start, its kernels compiling); a
session then logs a run and the viewer must draw it (the served stream delivers to a viewer that connected
first). Another browser then connects and has no run yet: the viewer must keep drawing the run, not switch to
that browser's empty recording (rerun's viewer shows the newest recording it knows; a session recording sent
before its first run was such an empty newest one, "no timeline t", for as long as that browser's first
computation took).
"""

from __future__ import annotations

import pytest

from app.rerun_session import SessionLog
from maglev.models.lift import LiftParams
from maglev.recording.live import serve_viewer
from maglev.studies import lift
from tests.browser.test_rerun_browser import VIEWER_ARGS, _pixels_near
from tests.support import browser as B

pytestmark = [pytest.mark.browser, pytest.mark.slow]

#: the run's own colours in the viewer: the magnet's red (its series and its 3D body) and the frames' blue
RUN_COLOURS = ((200, 60, 50), (62, 102, 166))
DRAWN = 60  # pixels of those colours that say the run is drawn (an empty recording draws none)


def _drawn(page) -> int:
    png = page.screenshot(timeout=120_000)  # a software-rendered frame can take long
    return sum(_pixels_near(png, rgb, 25) for rgb in RUN_COLOURS)


def test_the_viewer_shows_the_runs_whoever_connects_first(playwright_driver):
    viewer = serve_viewer(grpc_port=0, web_port=0, memory_limit="64MiB")
    p = LiftParams()
    sol = lift.periodic_solution(p, 1.0, harmonics=3)
    sim = lift.time_simulation(p, sol.f, periods=10)
    logs = []
    browser = playwright_driver.chromium.launch(executable_path=B.chromium_path(), args=VIEWER_ARGS)
    try:
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.goto(viewer.web_url)
        page.locator("canvas").first.wait_for(timeout=60_000)
        page.wait_for_timeout(8_000)
        first = SessionLog(viewer, 0)  # a browser connects, and its first run comes after the viewer opened
        logs.append(first)
        first.log("lift-check", sol, sim)
        first.wait()
        page.wait_for_timeout(15_000)
        assert B.wait_until(lambda: _drawn(page) > DRAWN, timeout=120, interval=5.0), "the run is not drawn"
        logs.append(SessionLog(viewer, 1))  # another browser, no run yet
        page.wait_for_timeout(10_000)
        assert _drawn(page) > DRAWN, "the viewer switched to a recording without data"
    finally:
        browser.close()
        for log in logs:
            log.close()
        viewer.close()
