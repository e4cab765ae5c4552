"""The dashboard's "Stability boundaries" view of Study A (no browser): the plane's curves and special points
are the library's, the current setting is a dot that follows the sliders, and a button puts the sliders on
the special point."""

from __future__ import annotations

import numpy as np
import pytest

from app.panels.lift import LiftPanel
from maglev.boundaries import stability_boundary
from maglev.models.lift import LiftParams
from maglev.studies.lift import LiftModel


@pytest.fixture(scope="module")
def panel(server):
    p = LiftPanel(server.gui, server.gui.add_folder("plots A"))
    p.controls.set_values(kp=5000.0, kd=40.0, A0=25000.0)
    assert p.curve.worker.wait_idle(60)
    yield p
    p.close()
    p.folder.remove()


def _series(widget) -> dict:
    """Each series' own points (uPlot's aligned data hold NaN where a series has none)."""
    h = widget.handle
    x = np.asarray(h.data[0], dtype=float)
    out = {}
    for s, d in zip(h.series[1:], h.data[1:], strict=True):
        y = np.asarray(d, dtype=float)
        ok = np.isfinite(y)
        xs, ys = out.get(s["label"], (np.zeros(0), np.zeros(0)))
        out[s["label"]] = (np.concatenate([xs, x[ok]]), np.concatenate([ys, y[ok]]))
    return out


def test_the_plane_shows_the_librarys_fold_curve_and_its_junction(panel):
    b = panel.boundaries
    b.kind.value, b.p1.value, b.p2.value = "fold", "f", "A0"
    b.range1.value, b.range2.value = (0.5, 2.0), (15000.0, 30000.0)
    b.request()
    assert b.worker.wait_idle(120)
    assert b.boundary is not None and b.boundary.status.value == "complete"
    want = stability_boundary(LiftModel(LiftParams(kp=5000.0, kd=40.0, A0=25000.0)), "fold", "A0", 15e3, 30e3,
                              range1=(0.5, 2.0))
    series = _series(b.plot)
    x, y = series["fold (saddle-node of cycles)"]
    assert y.min() == pytest.approx(float(want.curves[0].p2.min()), rel=1e-9)  # the library's curve
    assert x.min() == pytest.approx(float(want.curves[0].p1.min()), rel=1e-9)
    sx, sy = series["special points"]
    assert np.nanmin(sy) == pytest.approx(21254.9, abs=1.0)  # the branch junction
    dx, dy = series["current setting"]
    assert np.nanmax(dy) == pytest.approx(25000.0)  # the A0 slider
    assert np.nanmax(dx) == pytest.approx(float(panel.selection.f_pick.value))  # the picked frequency


def test_the_dot_follows_the_sliders_and_the_button_goes_to_the_special_point(panel):
    b = panel.boundaries
    assert b.boundary is not None
    panel.controls.A0.value = 28000.0
    assert np.nanmax(_series(b.plot)["current setting"][1]) == pytest.approx(28000.0)
    b.go_to_special()
    assert float(panel.controls.A0.value) == pytest.approx(21254.9, abs=1.0)
    assert float(panel.selection.f_pick.value) == pytest.approx(1.0066, abs=1e-3)
    dx, dy = _series(b.plot)["current setting"]
    assert np.nanmax(dy) == pytest.approx(float(panel.controls.A0.value))


def test_study_c_has_the_same_view(server):
    from app.panels.coupled import CoupledPanel

    p = CoupledPanel(server.gui, server.gui.add_folder("plots C"))
    try:
        p.set_values(kp=5000.0, kd=40.0, A0=25000.0)
        b = p.boundaries
        b.kind.value, b.p1.value, b.p2.value = "equilibrium", "kp", "kd"
        b.range1.value, b.range2.value = (700.0, 7000.0), (10.0, 100.0)
        b.request()
        assert b.worker.wait_idle(120)
        assert b.boundary is not None and b.boundary.study == "coupled"
        # kp from 700: the PD loop is stable for every kp > I0/delta0 = 519 A/m, so no boundary in this box
        assert b.boundary.curves == [] and b.boundary.message.startswith("no equilibrium")
        b.range1.value = (300.0, 7000.0)
        b.request()
        assert b.worker.wait_idle(120)
        (c,) = b.boundary.curves
        assert np.allclose(c.p1, LiftParams().derived().kp_min, rtol=1e-9)  # the same line as Study A's
        dx, dy = _series(b.plot)["current setting"]
        assert dx[0] == pytest.approx(5000.0) and dy[0] == pytest.approx(40.0)  # the kp, kd sliders
    finally:
        p.close()
        p.folder.remove()
