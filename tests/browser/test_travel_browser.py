"""End-to-end: Study C's travel run in the 3D view keeps every body attached (real Chromium).

C - Coupled -> Travel (300 km/h, 10 spans, the panel's defaults) -> camera "follow" -> Play. While the run
plays, the scene's handles (what the server sends the browser) are read under the scene's lock, frame after
frame, and every body must sit where the geometry puts it relative to the others, within a millimetre
(tests/support/scene_checks.py):

- the magnets, frames and car body share one x (the vehicle stands still; the guideway moves under it);
- every spring and damper starts on the body below it and ends on the body above it;
- the magnet hangs the drawn gap under the drawn rail (within ``GAP_TOL``: the rail is drawn through mesh
  sections 0.52 m apart);
- the trails stream out behind the car body and the magnet, never through them.

Then the run is paused at three instants and the screenshot must show the car body's white and the frames'
blue inside the boxes the camera projects them to.
"""

from __future__ import annotations

import io
import time

import numpy as np
import pytest

from maglev import geometry as geo
from tests.browser.test_scene_browser import _CANVAS_JS, project
from tests.support import browser as B
from tests.support import scene_checks as checks

pytestmark = pytest.mark.browser


def _session(dashboard):
    return dashboard.sessions[max(dashboard.sessions)]


def _check_attached(s: dict) -> None:
    checks.check_attached(s)
    checks.check_rail_under_the_vehicle(s)


def _boxes_on_screen(page, session):
    """Projected pixel boxes of the car body and the frames (world boxes from the bodies as drawn)."""
    cam = session.client.camera
    canvas = page.evaluate(_CANVAS_JS)
    out = {}
    signs = np.array([(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    for name in ("car", "frame_right"):
        b = session.scene.boxes[name]
        corners = np.asarray(b.center) + signs * np.asarray(b.half_size)
        px = project(corners, cam.position, cam.look_at, cam.fov, canvas["w"], canvas["h"])
        name = name.split("_")[0]
        out[name] = (px.min(axis=0) + [canvas["x"], canvas["y"]], px.max(axis=0) + [canvas["x"], canvas["y"]])
    return out


def _pixels(page, box):
    from PIL import Image

    (x0, y0), (x1, y1) = box
    png = page.screenshot(clip={"x": float(x0), "y": float(y0), "width": float(x1 - x0), "height": float(y1 - y0)})
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).reshape(-1, 3).astype(int)


def start_travel(page, session):
    """C - Coupled -> Travel (the panel's defaults): the travel run's track, once the 3D view has it."""
    page.get_by_role("button", name="C - Coupled").click()
    page.get_by_role("button", name="Travel", exact=True).click()
    assert B.wait_until(lambda: session.coupled.travel is not None, timeout=120), "the travel run finished"
    assert B.wait_until(lambda: session.animator.track("coupled") is not None
                        and session.animator.track().spans is not None, timeout=30)
    return session.animator.track("coupled")


def test_travel_run_keeps_every_body_attached(page, dashboard):
    session = _session(dashboard)
    track = start_travel(page, session)
    n_spans = int(session.coupled.n_spans.value)
    assert session.coupled.speed.value == 300.0 and n_spans == 10
    page.get_by_role("button", name="follow").click()
    page.get_by_role("button", name="Play").click()
    xs, checked = [], 0
    deadline = time.monotonic() + 3 * track.duration + 30  # software WebGL slows the page, not the clock
    while time.monotonic() < deadline:
        s = checks.sample(session.scene)
        if s["x"] is not None:
            _check_attached(s)
            xs.append(s["x"])
            checked += 1
            if len(xs) > 20 and xs[-1] < xs[-2]:  # looped: the whole run was seen
                break
        time.sleep(0.01)
    xs = np.array(xs)
    length = n_spans * geo.SPAN
    assert checked > 40, "frames checked along the run"
    assert xs.min() < 0.1 * length and xs.max() > 0.9 * length, "the whole run played"
    page.get_by_role("button", name="Pause").click()
    for frac in (0.15, 0.5, 0.85):  # three instants, seen in the browser
        session.animator.seek(float(track.t[0]) + frac * track.duration)
        page.wait_for_timeout(2500)
        _check_attached(checks.sample(session.scene))
        boxes = _boxes_on_screen(page, session)
        car, frame = _pixels(page, boxes["car"]), _pixels(page, boxes["frame"])
        white = car.min(axis=1) > 150
        blue = (frame[:, 2] > frame[:, 0] + 50) & (frame[:, 2] > 120)
        assert white.mean() > 0.3, f"the car body is not where it is drawn at {frac:.0%} of the run"
        assert blue.mean() > 0.2, f"the frame is not where it is drawn at {frac:.0%} of the run"
