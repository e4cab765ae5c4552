"""The periodic-orbit layer shared by Study A and Study C: one driver, one set of checks, two methods.

- Study C on a rigid guideway is Study A point for point (the same points, folds, status and message);
- shooting traces the unstable branch between two folds, and a time integration from it leaves it;
- the paper's own case (the bounded magnet at 25 kN) ends complete, its contact orbits by shooting;
- a solution's residual is in N; the stability caches belong to an object the caller owns.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev import periodic
from maglev.hb.stability import StabilityCache, hill_stability
from maglev.models.coupled import CoupledParams
from maglev.models.duffing import DuffingParams
from maglev.models.lift import LiftParams
from maglev.status import Status
from maglev.studies import coupled, lift
from maglev.studies.duffing import DuffingModel
from maglev.studies.duffing import frequency_response as duffing_curve
from maglev.timeint import simulate


def _same_curves(a, c) -> None:
    assert len(a.points) == len(c.points)
    assert a.status == c.status and a.message == c.message
    assert [(f.index, f.direction) for f in a.folds] == [(f.index, f.direction) for f in c.folds]
    np.testing.assert_allclose([f.value for f in c.folds], [f.value for f in a.folds], rtol=1e-9)
    np.testing.assert_allclose(c.values, a.values, rtol=1e-9)
    scale = np.abs(a.amplitude1).max(axis=0)
    assert np.all(np.abs(c.amplitude1 - a.amplitude1) <= 1e-9 * scale)
    assert np.all(np.abs(c.a0 - a.a0) <= 1e-9 * np.abs(a.a0).max(axis=0))
    assert list(a.stable) == list(c.stable) and list(a.methods) == list(c.methods)


@pytest.mark.parametrize("changes,fmin,fmax", [({"kp": 5000.0, "kd": 40.0}, 0.5, 3.0), ({}, 0.2, 30.0)])
def test_study_c_on_a_rigid_guideway_is_study_a_point_for_point(changes, fmin, fmax):
    a = lift.frequency_response(LiftParams(**changes), fmin, fmax)
    c = coupled.frequency_response(CoupledParams(guideway="rigid", **changes), fmin, fmax)
    assert c.dofs == ("z_c", "z_f", "z_e") and a.dofs == ("z_c", "z_f", "s")
    _same_curves(a, c)


def test_study_c_on_a_rigid_guideway_is_study_a_at_25_kN_where_the_curve_folds():
    kw = {"kp": 5000.0, "kd": 40.0, "A0": 25000.0}
    a = lift.frequency_response(LiftParams(**kw), 0.5, 3.0)
    c = coupled.frequency_response(CoupledParams(guideway="rigid", **kw), 0.5, 3.0)
    assert len(a.folds) == 2 and a.status is Status.GAP  # the orbits leave the gap between the folds
    _same_curves(a, c)


@pytest.mark.slow  # measured: 19.8 s of CPU with the H check and the method agreement off (39.5 s with)
def test_shooting_traces_the_unstable_branch_between_two_folds():
    p = DuffingParams()  # hardening, two folds between 0.5 and 3 rad/s
    c = periodic.frequency_response(DuffingModel(p), 0.5 / (2 * math.pi), 3.0 / (2 * math.pi), method="shooting",
                                    h_check=False, agreement=False)  # the folds are checked against HB below
    assert c.status is Status.COMPLETE and len(c.folds) == 2
    assert set(c.methods) == {"shooting"}
    # the folds where a converged harmonic balance puts them
    ref = duffing_curve(p, 0.5, 3.0, harmonics=9, stability=False)
    np.testing.assert_allclose(sorted(2 * math.pi * f.value for f in c.folds), sorted(f.value for f in ref.folds),
                               rtol=1e-5)
    first, second = sorted(f.index for f in c.folds)
    middle = c.points[first:second - 1]
    assert len(middle) >= 5 and all(p.stable is False and p.instability == "fold" for p in middle)
    assert all(p.stable for p in c.points[:first - 1] + c.points[second:])
    # a time integration started a little off a middle orbit leaves it (for an upper or a lower orbit)
    mid = middle[len(middle) // 2]
    sysm = DuffingModel(p).system
    T = mid.period
    sim = simulate(sysm, mid.omega, 60 * T, np.asarray(mid.state0) * 1.001, rtol=1e-10, dense_output=True)
    assert sim.success
    t = 60 * T - T + T * np.arange(256) / 256
    x = sim.sol(t)[0]
    A_end = 0.5 * (x.max() - x.min())
    A_mid = mid.amplitude[0, 0]
    assert abs(A_end - A_mid) > 0.1 * A_mid


def test_a_harmonic_balance_solution_states_its_residual_in_newton():
    p = LiftParams(A0=5000.0)
    sol = lift.periodic_solution(p, 1.0)
    hb = periodic.HarmonicBalance(lift.LiftModel(p, "taylor3"), 5)
    R = hb.evaluate(hb.unknowns(sol), sol.omega, jacobian=False)
    assert sol.residual == pytest.approx(float(np.max(np.abs(R))), rel=1e-12, abs=1e-300)
    assert sol.residual_unit == "N" and 0 < sol.residual < 1e-6 * p.A0
    shot = lift.periodic_solution(p, 1.0, method="shooting")
    assert shot.residual_unit == "m" and shot.residual < 1e-9


def test_hills_method_does_not_depend_on_the_order_of_calls():
    model = lift.LiftModel(LiftParams(A0=5000.0), "taylor3")
    hb = periodic.HarmonicBalance(model, 5)
    sols = [lift.periodic_solution(model.params, f) for f in (0.7, 2.0)]
    fresh = [hill_stability(hb.res, hb.unknowns(s), s.omega, cache=StabilityCache(hb.res)).exponents for s in sols]
    cache = StabilityCache(hb.res)
    for order in (sols, sols[::-1]):
        got = {s.f: hill_stability(hb.res, hb.unknowns(s), s.omega, cache=cache).exponents for s in order}
        for s, ref in zip(sols, fresh, strict=True):
            np.testing.assert_array_equal(np.sort_complex(got[s.f]), np.sort_complex(ref))


@pytest.mark.slow
@pytest.mark.parametrize("changes", [{}, {"kp": 1000.0, "kd": 10.0}])
def test_the_papers_case_with_the_physical_magnet_ends_complete(changes):
    p = LiftParams(A0=25000.0, **changes)
    c = lift.frequency_response(p, 0.2, 30.0, force="bounded")
    assert c.status is Status.COMPLETE and c.success, c.message
    assert all(q.converged for q in c.points)
    m = c.methods
    assert {"hb", "shooting"} <= set(m)  # harmonic balance where it converges, shooting where orbits switch
    for q in c.points:
        if q.method == "hb":
            assert not q.validity.switches
    shooting = [q for q in c.points if q.method == "shooting"]
    assert max(q.validity.fractions["rail_contact"] for q in shooting) > 0.02
    assert max(q.validity.fractions["current_zero"] for q in shooting) > 0.1
    d = c.to_dict()
    assert {pt["method"] for pt in d["points"]} == {"hb", "shooting"}
    assert d["method_agreement"] is not None and d["status"] == "complete"


@pytest.mark.slow
def test_study_c_with_the_physical_magnet_at_25_kN_ends_complete():
    c = coupled.frequency_response(CoupledParams(A0=25000.0), 0.2, 30.0, force="bounded")
    assert c.status is Status.COMPLETE, c.message
    assert "shooting" in set(c.methods)


def test_auto_hands_back_to_harmonic_balance_after_the_contact_orbits():
    c = lift.frequency_response(LiftParams(A0=25000.0, kp=1000.0, kd=10.0), 0.6, 1.6, force="bounded")
    m = list(c.methods)
    assert m[0] == "hb" and "shooting" in m
    last_shooting = max(i for i, x in enumerate(m) if x == "shooting")
    assert "hb" in m[last_shooting:] or c.branch[-1] == 1  # back to harmonic balance above the resonance


def test_a_stroke_beyond_the_suspensions_travel_is_a_note_not_a_status():
    """The paper's 25 kN deflects the secondary spring by A0 / k_s = 122 mm even quasi-statically: beyond the
    assumed 100 mm travel (stroke_max), flagged per point and on the curve; the status is the computation's."""
    c25 = lift.frequency_response(LiftParams(A0=25000.0), 0.2, 0.5, force="bounded")
    c5 = lift.frequency_response(LiftParams(), 0.2, 0.5, force="bounded")
    p = c25.points[0]
    t = np.linspace(0.0, p.period, 2048, endpoint=False)
    x = p.displacement(t)
    stroke = float(np.max(np.abs(x[0] - x[1])))  # z_c - z_f from the orbit's own series
    assert p.validity.peak_stroke == pytest.approx(stroke, rel=2e-3)
    assert stroke > 25000.0 / LiftParams().k_s * 0.95 and p.validity.stroke_exceeded
    assert c25.status is Status.COMPLETE and c25.notes and "stroke_max" in c25.notes[0]
    assert not c5.notes and not any(q.validity.stroke_exceeded for q in c5.points)
    assert c25.to_dict()["points"][0]["peak_stroke"] == pytest.approx(stroke, rel=2e-3)
