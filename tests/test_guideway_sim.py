"""Nonlinear closed loop of Study B: against the linear model, closed forms, solve_ivp and the paper."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev.errors import ParameterError, UnstableEquilibriumError
from maglev.models.guideway import PRESETS, GuidewayParams
from maglev.results import dumps
from maglev.status import Status
from maglev.studies import guideway as gw

P = GuidewayParams()
# a heavily damped beam settles in a few seconds: used where a steady state is checked
DAMPED = P.replace(eta=0.5)


def test_defaults_work_and_are_strict_json():
    s = gw.simulate(GuidewayParams(), PRESETS["K"])
    assert s.success and s.stable and not s.events
    assert s.scenario == "liftoff" and s.current_source == "ideal"
    assert s.t[0] == 0.0 and s.t[-1] == pytest.approx(3.0)
    assert s.gap[0] == pytest.approx(gw.DEFAULT_INITIAL_GAP)
    assert s.z_g[0] == 0.0  # beam unloaded at the start
    for a in (s.gap, s.z_e, s.z_g, s.current, s.force):
        assert a.shape == s.t.shape and np.all(np.isfinite(a))
    d = json.loads(dumps(s))
    for key in ("t", "gap", "z_e", "z_g", "current", "indices", "ripple", "stable", "events", "message"):
        assert key in d
    assert set(d["indices"]) >= {"alpha", "beta", "gamma"} and set(d["ripple"]) >= {"magnet", "gap"}
    assert s.status == Status.COMPLETE and d["status"] == "complete"


def test_arrays_are_consistent():
    s = gw.simulate(P, "K2")
    np.testing.assert_allclose(s.gap, s.z_e - s.z_g, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.force, P.C * s.current**2 / s.gap**2, rtol=1e-12)
    assert s.current.min() >= 0.0
    # indices are the integrals of the paper's eq. (34)-(36), here by the rectangle rule as a cross-check
    dt = np.diff(s.t)
    a_rect = np.sum(np.abs(s.gap - P.z0)[:-1] * dt)
    assert s.indices["alpha"] == pytest.approx(a_rect, rel=2e-2)
    if s.settling_time is not None:
        after = s.t >= s.settling_time
        assert np.all(np.abs(s.gap[after] - P.z0) <= s.settle_band + 1e-15)


def test_nonlinear_agrees_with_linear_for_a_small_reference_step():
    r = 1e-5  # 0.1 % of the gap: the nonlinear terms are O(r / z0)
    s = gw.simulate(P, "K", scenario="step", reference_step=r, t_end=2.0)
    x = gw.linear_response(P, "K", s.t, r=r)
    g0 = P.derived().static_deflection
    dev_gap = s.gap - P.z0
    lin_gap = x[2] - x[0]
    assert np.max(np.abs(dev_gap - lin_gap)) < 1e-2 * r
    np.testing.assert_allclose(s.z_e - P.z0 - g0, x[2], atol=2e-2 * r)
    np.testing.assert_allclose(s.z_g - g0, x[0], atol=2e-2 * r)


def test_nonlinear_steady_state_of_a_reference_step_is_exact():
    # closed form: the new current i0 (z0 + r)/z0 gives exactly the weight at gap z0 + r
    r = 2e-3
    s = gw.simulate(DAMPED, "K", scenario="step", reference_step=r, t_end=12.0, dt_out=1e-2)
    assert s.gap[-1] == pytest.approx(P.z0 + r, abs=1e-8)
    assert s.current[-1] == pytest.approx(DAMPED.derived().i0 * (P.z0 + r) / P.z0, rel=1e-6)


def test_static_beam_deflection_is_phi2_F0_over_omega1_squared():
    s = gw.simulate(DAMPED, "K", t_end=12.0, dt_out=1e-2)
    d = DAMPED.derived()
    assert s.z_g[-1] == pytest.approx(DAMPED.phi_a**2 * d.F0 / DAMPED.omega1**2, rel=1e-5)
    assert s.force[-1] == pytest.approx((DAMPED.m_e + DAMPED.m_b / 4) * DAMPED.g, rel=1e-5)
    assert s.gap[-1] == pytest.approx(P.z0, abs=1e-8)
    # with the paper's light damping the beam oscillates about the same deflection
    s2 = gw.simulate(P, "K", t_end=12.0, dt_out=1e-3)
    period = 2 * np.pi / P.omega1
    last = s2.t >= s2.t[-1] - 4 * period
    assert np.mean(s2.z_g[last]) == pytest.approx(d.static_deflection, rel=2e-2)


def test_trade_off_from_K1_to_K3():
    runs = {k: gw.simulate(P, k) for k in ("K1", "K2", "K3")}
    mag = [runs[k].ripple["magnet"] for k in ("K1", "K2", "K3")]
    gap = [runs[k].ripple["gap"] for k in ("K1", "K2", "K3")]
    assert mag[0] > mag[1] > mag[2]
    assert gap[0] < gap[1] < gap[2]
    # the paper's figures: magnet ripple 0.8 / 0.4 / 0.1 mm, gap ripple ~1 mm for K3
    for got, paper in zip(mag, (0.8e-3, 0.4e-3, 0.1e-3), strict=True):
        assert abs(got - paper) < 0.1e-3
    assert abs(gap[2] - 1.0e-3) < 0.1e-3


@pytest.mark.parametrize("name", ["K", "K3"])
def test_pole_zero_cancellation_reduces_the_gap_ripple(name):
    base = gw.simulate(P, name)
    d = gw.cancel_zeros(P, name)
    canc = gw.simulate(P, d.K)
    assert canc.ripple["gap"] < 0.05 * base.ripple["gap"]
    assert canc.ripple["gap"] < 1e-6
    assert canc.indices["alpha"] < base.indices["alpha"]


def test_unstable_gain_raises_before_integrating():
    with pytest.raises(UnstableEquilibriumError, match="does not stabilise"):
        gw.simulate(P, [1.0, 1.0, 1.0, 1.0])


@pytest.mark.parametrize(
    "kwargs, text",
    [
        (dict(initial_gap=0.0), "initial_gap"),
        (dict(initial_gap=-0.01), "initial_gap"),
        (dict(initial_gap=0.5), "initial gap"),
        (dict(t_end=0.0), "t_end"),
        (dict(scenario="crash"), "scenario"),
        (dict(current="battery"), "current"),
        (dict(scenario="step", reference_step=-0.02), "gap z0 \\+ r <= 0"),
        (dict(ripple_start=5.0), "ripple_start"),
        (dict(i_max=-1.0), "i_max"),
    ],
)
def test_bad_simulation_input(kwargs, text):
    with pytest.raises(ParameterError, match=text):
        gw.simulate(P, "K", **kwargs)


def test_gap_closing_is_an_event_not_nan():
    # an upward pull of 20 kN (more than twice the weight) drags the magnet onto the rail
    s = gw.simulate(P, "K", scenario="disturbance", disturbance=-20000.0)
    assert not s.success and not s.stable
    assert s.events[0]["kind"] == "gap_closed"
    assert s.t[-1] == pytest.approx(s.events[0]["t"])
    assert s.gap[-1] == pytest.approx(1e-3, abs=1e-9)
    assert np.all(np.isfinite(s.gap)) and np.all(np.isfinite(s.current))
    assert s.status == Status.GAP_CLOSED
    assert json.loads(dumps(s))["status"] == "gap_closed"
    # an event before the ripple window leaves the ripple undefined (None), not 0 or NaN
    early = gw.simulate(P, "K", scenario="disturbance", disturbance=-20000.0, disturbance_start=0.1)
    assert early.t[-1] < early.ripple_start and early.ripple["gap"] is None
    assert json.loads(dumps(early))["ripple"]["magnet"] is None


def test_current_limit_and_lost_levitation():
    s = gw.simulate(P, "K", initial_gap=0.04, i_max=30.0)
    assert s.current.max() <= 30.0 + 1e-12
    assert s.events and s.events[0]["kind"] == "levitation_lost"
    assert s.status == Status.STOPPED and not s.success
    # closed form: lifting off from gap z needs i > z sqrt(F0 / C) (40.8 A at 16 mm)
    i_lift = gw.DEFAULT_INITIAL_GAP * np.sqrt(P.derived().F0 / P.C)
    low = gw.simulate(P, "K", i_max=0.98 * i_lift)
    assert low.events and low.events[0]["kind"] == "levitation_lost"
    s2 = gw.simulate(P, "K", i_max=1.1 * i_lift)
    assert s2.success and s2.current.max() == pytest.approx(1.1 * i_lift)


def test_coil_with_a_fast_current_loop_approaches_the_ideal_source():
    ideal = gw.simulate(P, "K1")
    fast = gw.simulate(P.replace(omega_c=5000.0), "K1", current="coil")
    for k in ("alpha", "beta", "gamma"):
        assert fast.indices[k] == pytest.approx(ideal.indices[k], rel=2e-2)
    assert fast.voltage is not None and np.all(np.isfinite(fast.voltage))
    slow = gw.simulate(P, "K1", current="coil")
    assert slow.success


@pytest.mark.parametrize("coil_model", ["paper", "complete"])
@pytest.mark.parametrize("current", ["ideal", "coil"])
def test_linearisation_matches_the_nonlinear_rhs(current, coil_model):
    """The closed-loop matrix of closed_loop() is the Jacobian of the nonlinear rhs at equilibrium."""
    params = P.replace(coil_model=coil_model)
    K = PRESETS["K2"]
    s = gw.scenario_setup(params, K, "step", None, current, None, None, 0.0, 0.0, None, 0.5, None)
    rhs = s.rhs()
    y0 = s.y0.copy()
    n = y0.size
    J = np.zeros((n, n))
    for j in range(n):
        h = 1e-7 * max(1.0, abs(y0[j]))
        e = np.zeros(n)
        e[j] = h
        J[:, j] = (np.array(rhs(0.0, y0 + e)) - np.array(rhs(0.0, y0 - e))) / (2 * h)
    assert np.max(np.abs(rhs(0.0, y0))) < 1e-9  # the loaded equilibrium is an equilibrium
    poles = np.linalg.eigvals(J)
    cl = gw.closed_loop(params, K, current=current)
    key = lambda z: np.lexsort((z.imag, z.real))  # noqa: E731
    np.testing.assert_allclose(poles[key(poles)], cl.poles[key(cl.poles)], rtol=1e-5, atol=1e-5)


def test_complete_coil_model_differs_from_the_papers_form():
    a = gw.simulate(P, "K", current="coil")
    b = gw.simulate(P.replace(coil_model="complete"), "K", current="coil")
    assert a.coil_model == "paper" and b.coil_model == "complete"
    assert 0 < abs(a.indices["alpha"] - b.indices["alpha"]) < 0.2 * a.indices["alpha"]


def test_disturbance_scenario():
    s = gw.simulate(P, "K", scenario="disturbance", disturbance=-858.0, disturbance_duration=0.2)
    assert s.success
    before = s.t < 0.5
    assert np.max(np.abs(s.gap[before] - P.z0)) < 1e-12  # starts in equilibrium
    assert s.ripple["gap"] > 1e-5  # the gust moves the gap


def test_table_is_the_one_export():
    s = gw.simulate(P, "K", t_end=0.5)
    tab = s.table()
    assert tab.header == ["t [s]", "gap [m]", "z_e [m]", "z_g [m]", "current [A]", "force [N]"]
    np.testing.assert_array_equal(tab.column("gap"), s.gap)
    rows = tab.csv().splitlines()
    assert len(rows) == s.t.size + 1
    coil = gw.simulate(P, "K", t_end=0.5, current="coil")
    assert coil.table().header[-1] == "voltage [V]"
    np.testing.assert_array_equal(coil.table().column("voltage"), coil.voltage)


def test_analyse_and_simulate_refuses_an_unstable_gain():
    bad = gw.analyse_and_simulate(P, [1.0, 1.0, 1.0, 1.0])
    assert bad.status == Status.UNSTABLE and not bad.success and bad.sim is None
    assert bad.loop.status == Status.UNSTABLE
    d = json.loads(dumps(bad))
    assert d["status"] == "unstable" and d["sim"] is None and d["parameters"]["z0"] == P.z0
    # the same refusal as simulate(), which raises
    with pytest.raises(UnstableEquilibriumError):
        gw.simulate(P, [1.0, 1.0, 1.0, 1.0])
    good = gw.analyse_and_simulate(P, "K1", t_end=0.5, current="coil")
    assert good.status == Status.COMPLETE and good.success and good.loop.current == "coil"
    np.testing.assert_array_equal(good.sim.gap, gw.simulate(P, "K1", t_end=0.5, current="coil").gap)
    assert good.open_poles.size == 5  # the coil loop is closed on the 5th-order model
    assert gw.analyse_and_simulate(P, "K", t_end=0.5).open_poles.size == 4
    closed = gw.analyse_and_simulate(P, "K", scenario="disturbance", disturbance=-20000.0)
    assert closed.status == Status.GAP_CLOSED and not closed.success


def test_indices_match_a_direct_quadrature():
    """RunIndices against the definitions evaluated here on the run's own samples."""
    s = gw.simulate(P, "K2", scenario="step", t_end=1.0)
    g0 = P.derived().static_deflection
    ref = P.z0 + np.where(s.t >= 0.0, 1e-3, 0.0)
    dt = np.diff(s.t)
    trap = lambda y: float(np.sum(0.5 * dt * (y[1:] + y[:-1])))  # noqa: E731
    assert s.indices["alpha"] == pytest.approx(trap(np.abs(s.gap - ref)), rel=1e-12)
    assert s.indices["beta"] == pytest.approx(trap(np.abs(s.z_e - ref - g0)), rel=1e-12)
    assert s.indices["gamma"] == pytest.approx(trap(np.abs(s.z_g - g0)), rel=1e-12)
    inside = np.abs(s.gap - ref) <= s.settle_band
    assert s.reach_time == s.t[np.argmax(inside)]
    assert np.all(inside[s.t >= s.settling_time])
