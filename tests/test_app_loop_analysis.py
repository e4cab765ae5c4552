"""The "Loop analysis" folders: they follow the gain sliders, the LQR designer and the controller, and the root
locus slider moves the marked poles without a new computation (no browser: handle values run the callbacks)."""

from __future__ import annotations

import html

import numpy as np
import pytest

from app.panels.coupled import CoupledPanel
from app.panels.guideway import GuidewayPanel
from app.panels.lift import LiftPanel
from maglev.models.coupled import state_matrix as coupled_state_matrix
from maglev.models.guideway import GuidewayParams
from maglev.studies.guideway import loop as gl
from maglev.studies.lift import loop as ll


def wait(view):
    assert view.worker.wait_idle(60)
    return view.views


@pytest.fixture
def guideway(server):
    panel = GuidewayPanel(server.gui, server.gui.add_folder("plots B"))
    wait(panel.loop)
    yield panel
    panel.close()
    panel.folder.remove()


def test_guideway_loop_analysis_follows_the_sliders(guideway):
    v = wait(guideway.loop)
    ref = gl.margins(GuidewayParams(), guideway.K)
    assert v.analysis.phase_margin_deg == pytest.approx(ref.phase_margin_deg, rel=1e-9)
    assert "phase margin" in html.unescape(guideway.loop.table.content)
    assert "pass" in guideway.loop.steps.content  # the step specification table
    guideway.apply_preset("K3")
    v = wait(guideway.loop)
    ref3 = gl.margins(GuidewayParams(), guideway.K)
    assert v.analysis.gain_margin["lower"] == pytest.approx(ref3.gain_margin["lower"], rel=1e-9)
    assert v.analysis.gain_margin["lower"] < ref.gain_margin["lower"]
    for w in (guideway.loop.bode_mag, guideway.loop.bode_phase, guideway.loop.nyquist, guideway.loop.locus_plot):
        assert w.version > 0


def test_guideway_lqr_designer_moves_the_analysis_and_keeps_the_guarantee(guideway):
    guideway.q_diag.value = (0.0, 1e3, 1e7)
    guideway.q4.value = 1e3
    guideway.r.value = 1.0
    guideway.design_lqr()
    a = wait(guideway.loop).analysis
    assert a.phase_margin_deg >= 60.0 - 0.05  # the sliders round the designed gains to 0.1
    guideway.loop.over.value = "rho"
    lq = wait(guideway.loop).locus
    assert lq.parameter.startswith("rho") and lq.stable.all()


def test_locus_slider_moves_the_poles_without_recomputing(guideway):
    view = guideway.loop
    lq = wait(view).locus
    done = view.worker.completed
    before = view.locus_plot.version
    view.point.value = 0
    view.point.value = int(lq.values.size - 1)
    assert view.worker.completed == done  # no new analysis
    assert view.locus_plot.version >= before + 2
    marked = view.locus_plot.last.layers[-1]
    np.testing.assert_allclose(np.sort(marked.x), np.sort(lq.poles[-1].real))
    assert f"{lq.values[-1]:.5g}" in view.point_info.content


def test_lift_and_coupled_folders(server):
    lift = LiftPanel(server.gui, server.gui.add_folder("plots A"))
    coupled = CoupledPanel(server.gui, server.gui.add_folder("plots C"))
    try:
        v = wait(lift.loop)
        p = lift.controls.params()
        assert v.analysis.gain_margin["lower"] == pytest.approx(p.derived().kp_min / p.kp, rel=1e-9)
        assert v.locus.parameter == "kp"
        lift.controls.kd.value = 20.0
        assert wait(lift.loop).analysis.phase_margin_deg == pytest.approx(
            ll.margins(lift.controls.params()).phase_margin_deg, rel=1e-9)
        wait(coupled.loop)
        coupled.controller.value = "state_feedback"
        v = wait(coupled.loop)
        assert "f1" in coupled.loop.over.options
        ref = np.linalg.eigvals(coupled_state_matrix(coupled.params()))
        np.testing.assert_allclose(np.sort_complex(v.analysis.closed_loop_poles), np.sort_complex(ref), rtol=1e-9)
    finally:
        lift.close()
        coupled.close()
        lift.folder.remove()
        coupled.folder.remove()
