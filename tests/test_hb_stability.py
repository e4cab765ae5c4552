"""Floquet multipliers of lift orbits against a monodromy matrix from time integration; unstable orbits leave."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.hb.stability import expm_batched
from maglev.models.lift import LiftParams, lift_system
from maglev.studies.lift import periodic_solution, time_simulation
from maglev.timeint import monodromy


def _monodromy_multipliers(q):
    sysm, _ = lift_system(q.params, q.force)
    Phi = monodromy(sysm, q.omega, lambda t: np.concatenate([q.displacement(t)[:, 0], q.velocity(t)[:, 0]]))
    mu = np.linalg.eigvals(Phi)
    return mu[np.argsort(-np.abs(mu))]


@pytest.fixture
def fold_curve(fold_curve_25kN):
    """kp = 5000 under the paper's 25 kN: the curve folds near 0.9 Hz; the points after the fold are unstable."""
    return fold_curve_25kN


def test_multipliers_agree_with_monodromy_on_stable_points():
    for q in (periodic_solution(LiftParams(), 3.0), periodic_solution(LiftParams(), 0.5, force="exact"),
              periodic_solution(LiftParams(kp=700, kd=70, C_L=-1.6), 1.1, force="exact")):
        assert q.stable
        ref = _monodromy_multipliers(q)
        np.testing.assert_allclose(np.abs(q.multipliers[:2]), np.abs(ref[:2]), rtol=5e-4)
        assert np.max(np.abs(ref)) < 1


def test_multipliers_agree_with_monodromy_at_the_fold(fold_curve):
    c = fold_curve
    assert c.folds and c.folds[0].value == pytest.approx(0.90, abs=0.02)
    i = c.folds[0].index
    before, after = c.points[i - 3], c.points[i]
    assert before.stable and after.stable is False
    for q in (before, after):
        ref = _monodromy_multipliers(q)
        # Floquet exponents (log of the multipliers over the period) to 0.5 %
        np.testing.assert_allclose(np.log(np.abs(q.multipliers[0])), np.log(np.abs(ref[0])), rtol=5e-3)
        assert q.stable == bool(np.abs(ref[0]) < 1)


def test_unstable_points_leave_their_branch_and_stable_points_stay(fold_curve):
    c = fold_curve
    i = c.folds[0].index
    # (just before the fold the H = 5 orbit reaches current reversal and is not reliable: take i - 6)
    for q in (c.points[i - 6], c.points[i + 2]):
        sim = time_simulation(q.params, q.f, periods=20, force="taylor3", initial=q)
        moved = (np.abs(sim.steady["amplitude"][2, 0] / q.amplitude[2, 0] - 1) if sim.steady is not None
                 else np.inf)
        if q.stable:
            assert moved < 1e-3  # stays (up to the H = 5 truncation of the orbit)
        else:
            assert np.abs(q.multipliers[0]) > 10
            assert moved > 0.05


def test_batched_expm_matches_scipy():
    from scipy.linalg import expm

    rng = np.random.default_rng(3)
    X = rng.normal(size=(20, 6, 6)) * np.logspace(-3, 1.5, 20)[:, None, None]
    ref = np.array([expm(x) for x in X])
    np.testing.assert_allclose(expm_batched(X), ref, rtol=1e-9, atol=1e-12 * np.max(np.abs(ref)))


def test_hill_method_agrees_with_floquet_on_the_duffing_curve():
    from maglev.hb.residual import HBResidual
    from maglev.hb.stability import floquet_stability, hill_stability
    from maglev.models.duffing import DuffingParams, duffing_system
    from maglev.studies.duffing import frequency_response

    p = DuffingParams()
    res = HBResidual(duffing_system(p), 7)
    c = frequency_response(p, harmonics=7, stability=False)
    decisions = []
    for q in c.points:
        a = res.pack([q.a0], q.cos[None], q.sin[None])
        h, f = hill_stability(res, a, q.omega), floquet_stability(res, a, q.omega)
        assert h.stable == f.stable
        decisions.append(f.stable)
        if f.stable and f.max_abs_multiplier < 0.85:  # away from the folds the exponents themselves agree
            assert abs(np.max(h.exponents.real) - np.max(f.exponents.real)) < 1e-6
    assert decisions.count(False) > 5 and decisions.count(True) > 30


def test_batched_expm_other_sizes_and_non_finite_input():
    from scipy.linalg import expm

    rng = np.random.default_rng(5)
    for n in (1, 2, 3, 5, 7):  # the identity terms sit on the flattened diagonal (stride n + 1)
        X = rng.normal(size=(3, n, n)) * np.array([0.1, 2.0, 40.0])[:, None, None]
        ref = np.array([expm(x) for x in X])
        np.testing.assert_allclose(expm_batched(X), ref, rtol=1e-9, atol=1e-12 * np.max(np.abs(ref)))
    X = rng.normal(size=(4, 6, 6))
    X[2, 1, 3] = np.nan
    assert np.all(np.isnan(expm_batched(X)))
