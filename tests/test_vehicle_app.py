"""The "Whole car" view: what it computes is the library's, what it draws follows the x20 policy, and a car
that cannot be built is said in words (a real viser server, no browser)."""

from __future__ import annotations

import numpy as np
import pytest

from app.panels import vehicle_view as view
from app.panels.vehicle import VehiclePanel
from maglev import geometry as geo
from maglev.models.irregularity import irregularity
from maglev.models.vehicle import VehicleParams
from maglev.studies.vehicle import spectral_ride


@pytest.fixture
def panel(server):
    p = VehiclePanel(server.gui, server.gui.add_folder("Whole car plots"), scene=lambda: server.scene)
    p.request()
    assert p.worker.wait_idle(120)
    yield p
    p.close()
    p.folder.remove()


def test_the_view_shows_the_librarys_ride_at_three_points(panel):
    r = panel.result
    ref = spectral_ride(VehicleParams(guideway="rigid"), irregularity("german-low"), 300.0)
    for k in ("front", "centre", "rear"):
        assert r.ride.positions[k].acc_wk_rms == pytest.approx(ref.positions[k].acc_wk_rms, rel=1e-12)
        assert k in panel.table.content
    assert panel.psd_plot.version >= 1 and panel.tf_plot.version >= 1
    assert "error" not in panel.status.content


def test_the_3d_car_and_the_bending_guideway_follow_the_x20_policy(panel):
    run = panel.result.travel
    k = view.snapshot_index(run)
    mid = int(run.midspan.shape[0] // 2)
    pts = view.beam_points(run, k, (0, 3))
    i = int(np.argmin(np.abs(pts[:, 0] - (mid + 0.5) * run.span)))
    assert pts[i, 2] == pytest.approx(geo.BEAM_TOP - geo.SCALE * run.midspan[mid, k], rel=1e-9)
    names = set(panel._nodes)
    assert {"body", "module_1", "module_4", "magnet_4.2_r"} <= names and len(names) == 2 + 1 + 4 + 16 + 2
    panel.set_active(False)
    assert not any(n.visible for n in panel._nodes.values())


def test_a_car_that_cannot_be_built_is_said_in_words(panel):
    done = panel.worker.completed
    panel.set_values(modules=6, module_spacing=12.0)
    assert "outside the car body" in panel.status.content and panel.worker.completed == done


def test_the_view_shows_the_nonlinear_lift_curve_and_says_where_a_magnet_clips(panel):
    from maglev.studies.vehicle.periodic import frequency_response

    r = panel.result
    ref = frequency_response(VehicleParams(guideway="rigid"), 0.3, 5.0, force="bounded", method="hb",
                             h_check=False, agreement=False, stability=False)
    assert len(r.lift.points) == len(ref.points)
    np.testing.assert_allclose(r.lift.gap_amplitude1, ref.gap_amplitude1, rtol=1e-12)
    assert panel.lift_plot.version >= 1 and "no magnet clips" in panel.status.content
    panel.set_values(lift=30.0)
    assert panel.worker.wait_idle(120)
    words = panel.status.content
    assert "coil current is at zero" in words and "strikes the rail" in words and "Hz" in words
    assert "#c27513" in words  # a warning, not a plain success: harmonic balance through a clipped current
