"""End-to-end: the ride and travel views' 3D scenes in a real headless Chromium (software WebGL).

Each view's run is played and paused at several instants; at each, the scene's handles as sent to the
browser (read under the scene's lock: tests/support/scene_checks.py, shared with the server-side
tests/test_app_scene_geometry.py) must show one vehicle, every spring's and damper's ends on its bodies, the
magnet the drawn gap under a rail that is drawn along the whole vehicle, and no pier over the beam; and the
screenshot, with the camera the browser reports back, must show the rail's dark face where the rail's
points project, beyond both ends of the vehicle.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from maglev import geometry as geo
from tests.browser.test_scene_browser import _CANVAS_JS, project
from tests.browser.test_travel_browser import start_travel
from tests.support import browser as B
from tests.support import scene_checks as checks

pytestmark = [pytest.mark.browser, pytest.mark.slow]

INSTANTS = (0.1, 0.45, 0.8)
RAIL_FACE_Y = -(geo.RAIL_Y + geo.RAIL_HALF_WIDTH)  # the rail's outer face on the camera's side
BESIDE = (-5.0, -4.0, 4.0, 5.0)  # m from the vehicle's centre: rail seen beyond the car body and frames


def _session(dashboard):
    return dashboard.sessions[max(dashboard.sessions)]


def _rail_pixels(page, session, s: dict) -> list[float]:
    """For points on the rail's outer face beside the vehicle: the share of dark (rail-coloured) pixels in a
    9 x 9 px window around each point's projection."""
    from PIL import Image

    cam = session.client.camera
    canvas = page.evaluate(_CANVAS_JS)
    png = page.screenshot()
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    shares = []
    for dx in BESIDE:
        x = s["a"] + dx
        under = checks.rail_underside(s["rails"], x)
        z = (under if under is not None else geo.RAIL_UNDER) + geo.RAIL_DEPTH / 2
        (px, py), = project(np.array([[x, RAIL_FACE_Y, z]]), cam.position, cam.look_at, cam.fov,
                            canvas["w"], canvas["h"])
        cx, cy = int(round(canvas["x"] + px)), int(round(canvas["y"] + py))
        hit = page.evaluate("([x, y]) => { const e = document.elementFromPoint(x, y); return e ? e.tagName : ''; }",
                            [cx, cy])
        assert hit == "CANVAS", f"the rail's point {dx:+g} m from the vehicle is under {hit or 'the window edge'}"
        win = img[max(cy - 4, 0):cy + 5, max(cx - 4, 0):cx + 5].reshape(-1, 3)
        shares.append(float((win.max(axis=1) < 120).mean()) if win.size else 0.0)
    return shares


def _check_view(page, session, track) -> None:
    page.get_by_role("button", name="side").click()
    for frac in INSTANTS:
        session.animator.seek(float(track.t[0]) + frac * track.duration)
        page.wait_for_timeout(2500)
        s = checks.sample(session.scene)
        checks.check_attached(s)
        checks.check_rail_under_the_vehicle(s)
        checks.check_piers_under_the_beam(s)
        shares = _rail_pixels(page, session, s)
        assert min(shares) > 0.15, f"the rail is not on screen beside the vehicle at {frac:.0%} ({shares})"


def test_the_ride_scene_draws_the_rail_and_keeps_every_spring_attached(page, dashboard):
    session = _session(dashboard)
    page.get_by_role("button", name="Ride quality").click()
    assert B.wait_until(lambda: session.animator.active == "ride" and session.animator.track("ride") is not None,
                        timeout=60), "the ride view's run"
    page.get_by_role("button", name="Play").click()
    page.wait_for_timeout(2000)
    s = checks.sample(session.scene)  # while playing
    checks.check_attached(s)
    checks.check_rail_under_the_vehicle(s)
    page.get_by_role("button", name="Pause").click()
    _check_view(page, session, session.animator.track("ride"))


def test_the_travel_scene_draws_the_rail_and_keeps_its_piers_under_the_beam(page, dashboard):
    session = _session(dashboard)
    _check_view(page, session, start_travel(page, session))
