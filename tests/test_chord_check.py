"""The chord method of the method-agreement check, and the harmonic-balance monodromy it starts from.

The check solves a harmonic-balance orbit again by shooting. With the orbit's own monodromy (the Magnus
product of :mod:`maglev.hb.stability`) as a fixed Jacobian, the chord method needs the period map alone
at each iterate, not its variational equations. These tests hold it to the same zero as Newton, hold the
monodromy to the one shooting integrates, and make sure a poor Jacobian is refused rather than trusted.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.continuation import Scaling, Settings, chord_at, solve_at
from maglev.models.lift import LiftParams
from maglev.periodic import HarmonicBalance, Shooting
from maglev.periodic.checks import chart_difference, check_points, method_agreement, resolve
from maglev.periodic.solve import solve_point
from maglev.studies import lift
from maglev.studies.lift import LiftModel


def _cubic(y, lam):
    """``R = y + 0.3 y^3 - lam`` per component, with its Jacobian (for :func:`solve_at`)."""
    R = y + 0.3 * y**3 - lam
    return R, np.diag(1.0 + 0.9 * y**2), -np.ones_like(y)


def test_chord_reaches_newtons_zero_with_an_approximate_jacobian():
    y0 = np.array([0.8, 0.9, 1.1])
    ref = solve_at(_cubic, y0, 1.2, settings=Settings(rtol=1e-12))
    J_near = _cubic(y0, 1.2)[1]  # the Jacobian at the guess, not at the zero
    r = chord_at(lambda y, lam: _cubic(y, lam)[0], y0, 1.2, J_near, settings=Settings(rtol=1e-10))
    assert ref.converged and r.converged
    assert np.allclose(r.y, ref.y, rtol=0, atol=1e-9)
    assert r.iterations > ref.iterations  # linear convergence: more (cheaper) iterations


def test_chord_refuses_a_jacobian_that_does_not_contract():
    y0 = np.array([0.5, 1.0, 1.5])
    bad = -0.2 * np.eye(3)  # the wrong sign: each step moves away from the zero
    r = chord_at(lambda y, lam: _cubic(y, lam)[0], y0, 1.2, bad, scaling=Scaling(1.0, 1.0))
    assert not r.converged
    assert r.iterations <= 2


def _smooth_point(f: float = 1.0):
    p = LiftParams()
    model = LiftModel(p, "exact")
    hb = HarmonicBalance(model, 5)
    ps = solve_point(hb, 2 * math.pi * f)
    assert ps.converged
    return hb, hb.solution(ps.u, 2 * math.pi * f, stability=True)


def test_hb_monodromy_is_the_shooting_monodromy_on_a_smooth_orbit():
    hb, sol = _smooth_point(1.0)
    M = hb.monodromy(sol)
    sh = Shooting(sol.model)
    u = sh.unknowns(sol)
    _, J, _ = sh.evaluate(u, sol.omega)  # the variational equations of the period map, from t = 0
    M_shoot = sh._monodromy(J, sol.omega)
    assert M is not None
    # the Magnus product of 64 steps against the integrated variational equations: ~5e-5 apart
    assert np.allclose(M, M_shoot, rtol=0, atol=2e-4 * np.abs(M_shoot).max())
    mu = np.sort(np.abs(np.linalg.eigvals(M)))[::-1]
    big = np.abs(sol.multipliers) > 1e-6  # (the others are round-off, ~1e-17)
    assert big.sum() >= 2
    assert np.allclose(mu[big], np.abs(sol.multipliers)[big], rtol=1e-8)


def test_the_check_by_chord_finds_the_orbit_newton_finds():
    hb, sol = _smooth_point(1.0)
    by_chord = resolve(sol, "shooting")
    sh = Shooting(sol.model)
    sh.anchor(sol)
    r = solve_at(sh.evaluate, sh.unknowns(sol), sol.omega, scaling=sh.scaling(), settings=sh.settings())
    by_newton = sh.solution(r.y, sol.omega, stability=False)
    assert by_chord.converged and r.converged
    scale = np.abs(by_newton.cos[:, 0]).max()
    assert np.allclose(by_chord.a0, by_newton.a0, rtol=0, atol=1e-8 * scale)
    assert np.allclose(by_chord.cos[:, :3], by_newton.cos[:, :3], rtol=0, atol=1e-8 * scale)
    assert np.allclose(by_chord.sin[:, :3], by_newton.sin[:, :3], rtol=0, atol=1e-8 * scale)


@pytest.mark.parametrize("kw", [{}, {"kp": 5000.0, "kd": 40.0, "A0": 25000.0}])
def test_method_agreement_of_a_curve_is_the_full_shooting_solve(kw):
    """The curve's check (peak and folds) by chord, row by row against shooting's whole solve of the same
    point (Newton, then the integration towards the orbit, then the homotopy in A0). At kp 5000, 25 kN the
    peak's harmonic-balance orbit (taylor3, H = 5) is 19 % off the true one, which the chord finds and
    reports; Newton from the harmonic-balance orbit did not converge there."""
    curve = lift.frequency_response(LiftParams(**kw), 0.2, 30.0, h_check=False, agreement=False)
    ma = method_agreement(curve)
    assert ma is not None and ma.points
    for row, (i, _) in zip(ma.points, check_points(curve), strict=True):
        p = curve.points[i]
        if not row["applies"]:
            continue  # (the chord and Newton both failed: the HB orbit's own period leaves the gap)
        sh = Shooting(p.model)
        sh.anchor(p)
        ps = solve_point(sh, p.omega, sh.unknowns(p))
        assert ps.converged
        ref = chart_difference(p, sh.solution(ps.u, p.omega, stability=False))
        assert row["difference"] == pytest.approx(ref, rel=1e-6, abs=1e-8)
    if kw:
        assert ma.max_difference > 0.1 and not ma.agrees
    else:
        assert ma.agrees and ma.max_difference < 1e-8
