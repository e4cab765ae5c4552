"""The ride and travel scenes as the server sends them (no browser): the rail drawn under the vehicle, every
spring's and damper's ends on its bodies, no pier drawn over the beam, in every camera preset.

The ride view's panel and Study C's travel run feed a real :class:`app.animation.Animator` and
:class:`app.scene.VehicleScene` on a viser server, exactly as the dashboard wires them; the animator is
stepped to several instants of the run and each frame's handles are checked (tests/support/scene_checks.py,
shared with the browser twin in tests/browser/test_scene_geometry_browser.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from app.animation import Animator
from app.panels.coupled import travel_track
from app.panels.ride import RidePanel
from app.scene import CAMERA_PRESETS, VehicleScene, camera_view
from maglev import geometry as geo
from maglev.models.coupled import CoupledParams
from maglev.studies import coupled as coupled_study
from tests.support import scene_checks as checks
from tests.support.browser import wait_until

INSTANTS = (0.02, 0.3, 0.55, 0.8, 0.97)  # fractions of the run


class _Client:
    """Enough of a viser client for the animator: the server's own GUI and scene."""

    def __init__(self, server):
        self.gui, self.scene, self.atomic = server.gui, server.scene, server.atomic


@pytest.fixture
def animated(server, request):
    scene = VehicleScene(server.scene, root=f"/{request.node.name}")
    anim = Animator(_Client(server), scene, autoplay=False)
    yield scene, anim
    anim.close()
    scene.frame.remove()


def frame_at(anim, t: float) -> None:
    """Show track time ``t`` and wait until the animation thread has drawn it."""
    before = anim.frames
    anim.seek(t)
    assert wait_until(lambda: anim.frames > before, timeout=10), "the animator drew no frame"


def check_every_preset(s: dict) -> None:
    """Every camera preset looks at the vehicle, and the rail is drawn where it looks."""
    cover = checks.rail_cover(s["rails"])
    for preset in CAMERA_PRESETS:
        _, look = camera_view(preset, s["a"])
        assert abs(look[0] - s["a"]) < geo.CAR_HALF[0], preset
        assert any(lo + 10 <= look[0] <= hi - 10 for lo, hi in cover), f"{preset}: no rail where the camera looks"


def check_instants(anim, scene, track) -> list[float]:
    """Every check at each of :data:`INSTANTS`; returns the vehicle's distance travelled at each."""
    xs = []
    for frac in INSTANTS:
        frame_at(anim, frac * track.duration)
        s = checks.sample(scene)
        checks.check_attached(s)
        checks.check_rail_under_the_vehicle(s)
        checks.check_piers_under_the_beam(s)
        check_every_preset(s)
        xs.append(s["x"])
    return xs


def test_the_ride_scene_runs_over_a_drawn_rail_with_every_spring_attached(server, animated):
    scene, anim = animated
    panel = RidePanel(server.gui, server.gui.add_folder("ride plots"), on_track=lambda tr: anim.set_track("ride", tr))
    try:
        anim.set_active("ride")
        panel.ensure_live()
        assert panel.live_worker.wait_idle(60)
        track = anim.track("ride")
        assert track is not None and track.x[-1] > 10 * geo.SPAN  # hundreds of metres: many spans go by
        xs = check_instants(anim, scene, track)
        # the vehicle travelled the run (the guideway moved under it), and the rails carry the rough profile
        assert xs[0] < geo.SPAN and xs[-1] > 0.9 * track.x[-1]
        s = checks.sample(scene)
        series = panel.live_result.series
        dx = np.linspace(-10.0, 10.0, 41)  # around the vehicle
        drawn = [checks.rail_underside(s["rails"], float(x)) for x in s["a"] + dx]
        rough = geo.RAIL_UNDER - anim.factors().beam * np.interp(s["x"] + dx, series.x - series.x[0], series.rail)
        assert np.allclose(drawn, rough, atol=0.02), "the rails are not drawn with the sample's roughness"
        assert np.ptp(drawn) > 0.02, "the rough rail is drawn flat"
        assert "rail roughness x20" in scene.labels["beam"].text and scene.labels["beam"].visible
    finally:
        panel.close()
        panel.folder.remove()


def test_the_travel_scene_keeps_its_piers_under_the_beam(animated):
    scene, anim = animated
    run = coupled_study.travel(CoupledParams(), 300.0)
    anim.set_track("coupled", travel_track(run))
    anim.set_active("coupled")
    xs = check_instants(anim, scene, anim.track("coupled"))
    assert xs[-1] > xs[0] + 5 * geo.SPAN  # the vehicle travelled, the guideway moved under it


def test_the_car_bodys_room_is_the_meshes():
    """The policy's room for the car body is the drawn one: from the frame arms' tops to the skirts' edge."""
    assert checks.car_mesh_bottom() == pytest.approx(-(geo.CAR_HALF[2] + geo.CAR_SKIRT), abs=1e-6)
    skirt = geo.CAR_Z0 + checks.car_mesh_bottom()
    assert skirt - geo.ARM_TOP == pytest.approx(geo.CAR_ROOM) and geo.ROOM["car"] < geo.CAR_ROOM
