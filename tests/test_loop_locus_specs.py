"""Root locus, step specifications and robustness of maglev.loop against independent references."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from maglev import control as ctl
from maglev import loop as la
from maglev.errors import DesignError, ParameterError
from maglev.models.coupled import CoupledParams
from maglev.models.coupled import state_matrix as coupled_state_matrix
from maglev.models.guideway import GuidewayParams, matrices4
from maglev.models.lift import LiftParams, equilibrium_eigenvalues, state_matrix
from maglev.studies import guideway
from maglev.studies.coupled import loop as coupled_loop
from maglev.studies.guideway import loop as guideway_loop
from maglev.studies.lift import loop as lift_loop


def same_poles(a, b, tol=1e-6):
    a, b = np.sort_complex(np.asarray(a)), np.sort_complex(np.asarray(b))
    return np.max(np.abs(a - b)) <= tol * max(1.0, np.max(np.abs(b)))


@pytest.mark.parametrize("name", sorted(guideway.PAPER_LQR_WEIGHTS))
def test_lqr_family_matches_the_riccati_solution(name):
    A, B, _ = matrices4(GuidewayParams())
    Q, R = guideway.PAPER_LQR_WEIGHTS[name]
    family = ctl.lqr_family(A, B, Q, R)
    for rho in (1e-3, 1.0, 1e3):
        K, _ = ctl.lqr_gain(A, B, Q, rho * R)
        np.testing.assert_allclose(family(rho), K, rtol=1e-8)


def test_lqr_locus_passes_through_the_design_poles():
    p = GuidewayParams()
    lq = guideway_loop.locus(p, "K2", "rho", points=200)
    Q, R = guideway.PAPER_LQR_WEIGHTS["K2"]
    d = guideway.lqr_design(p, Q, R)
    assert same_poles(lq.design_poles, d.poles)
    assert lq.values[0] == pytest.approx(1e-3) and lq.values[-1] == pytest.approx(1e3)
    assert lq.stable.all()  # every LQR design is stable


def test_loci_at_their_design_point_equal_the_closed_loop_poles():
    p = GuidewayParams()
    for over in ("gain", "f1", "f3"):
        lq = guideway_loop.locus(p, "K1", over, points=100)
        assert same_poles(lq.at(lq.design_value), guideway.closed_loop(p, "K1").poles)
    lp = LiftParams(kp=3000.0, kd=50.0)
    for over in ("kp", "kd", "gain"):
        lq = lift_loop.locus(lp, over, points=80)
        assert same_poles(lq.at(lq.design_value), np.linalg.eigvals(state_matrix(lp)))
    cp = CoupledParams().with_gains([1500.0, 30.0, -2500.0, -45.0])
    lq = coupled_loop.locus(cp, "f3", points=80)
    assert same_poles(lq.at(lq.design_value), np.linalg.eigvals(coupled_state_matrix(cp)))


def test_branches_are_continuous_and_stability_change_matches_the_closed_form():
    """kp's locus of Study A: stability starts at kp = I0/delta0; each branch moves in small steps."""
    p = LiftParams()
    lq = lift_loop.locus(p, "kp", points=400)
    assert len(lq.changes) == 1
    a, b = lq.changes[0]
    assert a < p.derived().kp_min < b
    steps = np.abs(np.diff(lq.poles, axis=0)).max(axis=0)
    spread = np.abs(lq.poles).max()
    assert steps.max() < 0.1 * spread


def linear_step(Acl, b, H, t):
    sol = solve_ivp(lambda _, x: Acl @ x + b, (0, t[-1]), np.zeros(b.size), t_eval=t, method="LSODA",
                    rtol=1e-10, atol=1e-14)
    return H @ sol.y


def rise_and_settle(t, y, final):
    lo = t[np.argmax(y >= 0.1 * final)]
    hi = t[np.argmax(y >= 0.9 * final)]
    outside = np.flatnonzero(np.abs(y - final) > 0.02 * abs(final))
    return hi - lo, t[outside[-1] + 1] if outside.size else 0.0


@pytest.mark.parametrize("K", ["K", "K3"])
def test_step_specifications_against_the_simulated_linear_step(K):
    p = GuidewayParams()
    rep = guideway_loop.step_info(p, K, t_final=2.0)
    lp = guideway_loop.loop_of(p, K)
    N, M = guideway.precompensation(p)
    pre = M + float(guideway.resolve_gain(K) @ N)
    t = rep.t
    y = linear_step(lp.closed(), lp.B[:, 0] * pre, lp.H, t)
    rise, settle = rise_and_settle(t, y, 1.0)
    dt = t[1] - t[0]
    assert rep.row("reference.rise_time").value == pytest.approx(rise, abs=2 * dt)
    assert rep.row("reference.settling_time").value == pytest.approx(settle, abs=2 * dt)
    assert rep.row("reference.overshoot").value == pytest.approx(max(0.0, (y.max() - 1.0) * 100), abs=1e-3)
    late = np.linspace(0.0, 60.0, 601)  # the final value, after the slow beam mode has died out
    y_end = linear_step(lp.closed(), lp.B[:, 0] * pre, lp.H, late)[-1]
    assert rep.row("reference.steady_state_error").value == pytest.approx(abs(1 - y_end) * 100, abs=1e-4)
    bd = np.zeros(4)
    bd[3] = rep.disturbance / p.m_e
    yd = linear_step(lp.closed(), bd, lp.H, t)
    assert rep.row("disturbance.peak").value == pytest.approx(np.abs(yd).max(), rel=1e-3)
    yd_end = linear_step(lp.closed(), bd, lp.H, late)[-1]
    assert rep.row("disturbance.steady_state_error").value == pytest.approx(abs(yd_end), rel=1e-3)
    for r in rep.rows:
        assert r.passed == (r.value <= r.limit)


def test_specification_rows_pass_and_fail_by_the_user_limits():
    p = GuidewayParams()
    tight = guideway_loop.DEFAULT_SPEC.with_limits({"reference.rise_time": 1e-3, "disturbance.peak": None})
    rep = guideway_loop.step_info(p, "K", tight)
    assert not rep.passed and not rep.row("reference.rise_time").passed
    with pytest.raises(KeyError):
        rep.row("disturbance.peak")


@pytest.mark.parametrize("bad, text", [({}, "empty"), ({"reference.speed": (1.0, "")}, "unknown"),
                                       ({"reference.rise_time": (-1.0, "")}, ">= 0")])
def test_bad_specifications(bad, text):
    with pytest.raises(ParameterError, match=text):
        la.Spec(bad)


def test_removing_every_row_is_an_empty_specification():
    with pytest.raises(ParameterError, match="empty"):
        guideway_loop.DEFAULT_SPEC.with_limits({k: None for k in guideway_loop.DEFAULT_SPEC.rows})


def test_robustness_reports_the_unstable_corner():
    """kp = 700 holds the nominal car; a car body heavy enough that I0/delta0 passes 700 A/m is unstable."""
    p = LiftParams(kp=700.0, kd=40.0)
    r = lift_loop.robustness(p, {"m_c": (4000.0, 13000.0), "m_e": (550.0, 650.0)}, samples=40, seed=1)
    assert r.status.value == "unstable"
    for corner in r.unstable_corners:
        assert np.max(equilibrium_eigenvalues(p.replace(**corner)).real) > 0
    heavy = [c for c in r.corners if c[0] == 13000.0]
    assert len(r.unstable_corners) == len(heavy)
    stable = np.array([np.max(equilibrium_eigenvalues(p.replace(m_c=a, m_e=b)).real) < 0 for a, b in r.samples])
    assert r.share_stable == pytest.approx(stable.mean())


def test_robustness_worst_margin_is_the_smallest_over_corners_and_samples():
    p = GuidewayParams()
    r = guideway_loop.robustness(p, "K", {"m_e": (540.0, 660.0), "z0": (0.009, 0.011)}, samples=20)
    assert r.status.value == "complete" and r.share_stable == 1.0
    w = r.worst["disk_margin"]
    at = w["at"]
    a = guideway_loop.margins(p.replace(**at), "K")
    assert a.disk_margin == pytest.approx(w["value"], rel=1e-3)
    assert w["value"] <= guideway_loop.margins(p, "K").disk_margin


@pytest.mark.parametrize("box, text", [
    ({"m_e": (700.0, 500.0)}, "low 700 > high 500"),
    ({"m_e": (-10.0, 600.0)}, "non-physical"),
    ({"kp": (1.0, 2.0)}, "unknown uncertain parameter"),
    ({}, "empty"),
    ({"m_e": ("a", 1.0)}, "two numbers"),
])
def test_bad_uncertainty_boxes(box, text):
    with pytest.raises(ParameterError, match=text):
        guideway_loop.robustness(GuidewayParams(), "K", box, samples=2)


def test_bad_locus_and_design_inputs():
    p = GuidewayParams()
    with pytest.raises(ParameterError, match="runs over"):
        guideway_loop.locus(p, "K", "f9")
    with pytest.raises(ParameterError, match="weights"):
        guideway_loop.locus(p, "1,2,3,4", "rho")
    with pytest.raises(ParameterError, match="4 entries"):
        guideway_loop.margins(p, [1.0, 2.0])
    with pytest.raises(DesignError, match="positive"):
        guideway_loop.locus(p, "K", "rho", Q=np.eye(4), R=0.0)
    with pytest.raises(DesignError, match="semidefinite"):
        guideway_loop.locus(p, "K", "rho", Q=np.diag([-1.0, 1, 1, 1]), R=1.0)
