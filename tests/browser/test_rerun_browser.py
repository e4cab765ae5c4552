"""End-to-end: the dashboard with ``--rerun`` (free ports), its served rerun web viewer and the session export."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import warnings

import pytest

from maglev.recording import read_recording
from tests.support import browser as B

pytestmark = pytest.mark.browser

AMP = "First-harmonic amplitude"
#: rerun's web viewer draws with WebGL: software rendering in headless Chromium
VIEWER_ARGS = ["--headless", "--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
               "--ignore-gpu-blocklist", "--no-first-run"]
NOTEBOOK = "Lab notebook (rerun)"


@pytest.fixture(scope="module")
def live():
    from app.dashboard import Dashboard
    from maglev.recording.live import serve_viewer

    viewer = serve_viewer(grpc_port=0, web_port=0, memory_limit="128MiB")
    dash = Dashboard(port=0, autoplay=False, rerun=viewer)
    try:
        yield dash, viewer
    finally:
        dash.stop()
        viewer.close()


def _session_of(dash, page):
    """The dashboard's session of the newest browser tab."""
    assert B.wait_until(lambda: len(dash.sessions) > 0)
    return max(dash.sessions.items())[1]


def _traced_kp(session) -> float | None:
    res = session.lift.curve.result
    return None if res is None else float(res.request.params.kp)


def _export(page, tmp_path, name):
    with page.expect_download(timeout=60_000) as d:
        page.get_by_role("button", name="Export session (.rrd)").click()
    path = tmp_path / name
    d.value.save_as(path)
    return path


def _store_ids(path) -> list[str]:
    from rerun.chunk import RrdReader

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return [s.recording_id for s in RrdReader(str(path)).recordings()]


def _kp_of_runs(ents) -> dict[int, float]:
    out = {}
    for path, e in ents.items():
        parts = path.split("/")
        if len(parts) == 5 and parts[1] == "runs" and parts[3:] == ["info", "parameters_json"]:
            doc = json.loads(str(e.static["TextDocument:text"][0]))
            if "kp" in doc["parameters"]:
                out[int(parts[2])] = float(doc["parameters"]["kp"]["value"])
    return out


def _pixels_near(png: bytes, rgb: tuple[int, int, int], tol: int = 30) -> int:
    import io

    import numpy as np
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    return int((np.abs(img - np.array(rgb)).max(axis=2) <= tol).sum())


def test_two_slider_changes_are_logged_served_and_exported(chromium, playwright_driver, live, tmp_path):
    dash, viewer = live
    page = B.open_dashboard(chromium, f"http://127.0.0.1:{dash.port}")
    try:
        before = B.wait_for_plot(page, AMP, min_points=10)
        session = _session_of(dash, page)
        kps = []
        for _ in range(2):
            kps.append(B.press_slider(page, "kp [A/m]", "ArrowRight", 4))
            before = B.wait_for_plot(page, AMP, min_points=10, differs_from=before["checksum"], timeout=60)
            # the chart may first show an intermediate step: let the last one be traced before the next change
            assert B.wait_until(lambda: _traced_kp(session) == kps[-1], timeout=60)
        page.get_by_text(NOTEBOOK, exact=True).click()
        link = page.get_by_role("link", name="Open the rerun viewer")
        assert link.get_attribute("href") == viewer.web_url
        assert B.wait_until(lambda: len(_kp_of_runs(read_recording(session.session_log.export()))) >= 3, timeout=60)
        path = _export(page, tmp_path, "session.rrd")
        verify = subprocess.run([shutil.which("rerun", path=os.path.dirname(sys.executable)) or "rerun", "rrd",
                                 "verify", str(path)], capture_output=True, text=True, timeout=120)
        assert verify.returncode == 0, verify.stdout + verify.stderr  # the export has rerun's footer
        ents = read_recording(path)
        kp = _kp_of_runs(ents)
        assert {kps[0], kps[1]} <= set(kp.values())  # the two slider positions are runs of the session
        assert len(kp) >= 3  # the first curve and the two changes
        assert _store_ids(path) == [session.session_log.recording_id]
        assert "/session/runs" in ents
        assert session.session_log.failures == 0
    finally:
        page.close()

    # the served web viewer renders the live session
    browser = playwright_driver.chromium.launch(executable_path=B.chromium_path(), args=VIEWER_ARGS)
    try:
        vpage = browser.new_page(viewport={"width": 1280, "height": 800})
        vpage.goto(viewer.web_url)
        vpage.locator("canvas").first.wait_for(timeout=60_000)
        vpage.wait_for_timeout(15_000)  # the first software-rendered frame takes a while (longer on a busy machine)
        shots = []

        def drawn() -> bool:
            shots.append(vpage.screenshot(timeout=120_000))
            return _pixels_near(shots[-1], (200, 60, 50)) > 200

        # the session's data is drawn, not only the viewer's own interface: the magnet / air-gap red of the series
        assert B.wait_until(drawn, timeout=120, interval=5.0)
        assert B.screenshot_not_blank(shots[-1]) > 0.05
    finally:
        browser.close()


def test_two_browsers_give_two_recordings(chromium, live, tmp_path):
    dash, _viewer = live
    url = f"http://127.0.0.1:{dash.port}"
    p1 = B.open_dashboard(chromium, url)
    s1 = _session_of(dash, p1)
    p2 = B.open_dashboard(chromium, url)
    try:
        s2 = _session_of(dash, p2)
        assert s1 is not s2 and s1.session_log.recording_id != s2.session_log.recording_id
        ids = []
        for page, name in ((p1, "one.rrd"), (p2, "two.rrd")):
            page.get_by_text(NOTEBOOK, exact=True).click()
            ids += _store_ids(_export(page, tmp_path, name))
        assert ids == [s1.session_log.recording_id, s2.session_log.recording_id]
    finally:
        p1.close()
        p2.close()
