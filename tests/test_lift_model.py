"""Lift model: parameters and provenance, derived values, force models, stability of the paper's gains, modes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.errors import ParameterError, UnstableEquilibriumError
from maglev.models.lift import LiftParams, equilibrium_eigenvalues, magnet_force, require_stable_equilibrium
from maglev.studies.lift import linear_modes


def test_every_parameter_has_unit_origin_and_source():
    info = LiftParams.info()
    for name in "m_c m_f m_e k_s c_s k_f c_f delta0 pole_area turns mu0 g kp kd C_L rho A_v v lift_share A0".split():
        assert name in info and info[name].unit and info[name].source
    for name in ("m_e", "pole_area", "turns", "delta0"):
        assert info[name].origin == "assumed"
    assert info["lift_convention"].choices == ("physical", "paper")
    assert LiftParams().lift_convention == "physical"


def test_derived_values_by_hand():
    p = LiftParams(C_L=1.6)
    d = p.derived()
    F_L0 = 0.5 * 1.6 * 1.2 * 11.86 * (600 / 3.6) ** 2 / 8
    W = (4875 + 1430 + 600) * 9.81
    assert d.F_L0 == pytest.approx(F_L0, rel=1e-12)
    assert d.F0 == pytest.approx(W - F_L0, rel=1e-12)
    assert LiftParams(C_L=1.6, lift_convention="paper").derived().F0 == pytest.approx(W + F_L0, rel=1e-12)
    # the paper's I0 formula with the physical load
    I0 = 2 * p.delta0 / p.turns * math.sqrt((W - F_L0) / (p.mu0 * p.pole_area))
    assert d.I0 == pytest.approx(I0, rel=1e-12)
    assert d.kp_min == pytest.approx(I0 / p.delta0)
    # the magnet force at equilibrium carries the load
    mf = magnet_force(p, "exact")
    assert mf.total(0.0, 0.0) == pytest.approx(W - F_L0, rel=1e-12)
    # I0/delta0 of the assumed coil: below kp = 700 at the heaviest load, 3 I0/delta0 between 1000 and 2000 at C_L = 0
    assert LiftParams(C_L=-1.6).derived().kp_min < 700
    assert 1000 < 3 * LiftParams().derived().kp_min < 2000


@pytest.mark.parametrize("kp,kd", [(1000, 10), (2000, 40), (7000, 70)])
def test_taylor3_is_the_third_order_expansion_of_the_exact_force(kp, kd):
    p = LiftParams(kp=kp, kd=kd)
    exact = magnet_force(p, "exact")
    taylor = magnet_force(p, "taylor3")
    rng = np.random.default_rng(kp)
    ds, dv = rng.normal(size=2)
    errs = []
    for eps in (1e-4, 5e-5):
        s, v = eps * ds, eps * dv * 10
        errs.append(abs(taylor.delta(s, v) - exact.delta(s, v)))
    # the remainder is fourth order: halving the step divides it by ~16
    assert 12 < errs[0] / errs[1] < 20
    lin = magnet_force(p, "linear")
    assert lin.delta(1e-4, 0.0) == pytest.approx(p.derived().mu[0] * 1e-4)


def test_remainder_derivatives_match_finite_differences():
    p = LiftParams(kp=1500, kd=30)
    for kind in ("taylor3", "exact"):
        mf = magnet_force(p, kind)
        s = np.array([1e-3, -2e-3])
        v = np.array([5e-3, -1e-2])
        g, gs, gv = mf.remainder(s, v)
        h = 1e-8
        np.testing.assert_allclose(gs, (mf.remainder(s + h, v)[0] - mf.remainder(s - h, v)[0]) / (2 * h), rtol=1e-5)
        np.testing.assert_allclose(gv, (mf.remainder(s, v + h)[0] - mf.remainder(s, v - h)[0]) / (2 * h), rtol=1e-5)
        np.testing.assert_allclose(g + p.derived().mu[0] * s + p.derived().mu[1] * v, mf.delta(s, v), rtol=1e-12)


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_all_paper_gains_give_a_stable_equilibrium(convention):
    for kp in (700, 1000, 2000, 5000, 7000):
        for kd in (10, 25, 40, 55, 70):
            for C_L in (-1.6, -0.8, 0.0, 0.8, 1.6):
                p = LiftParams(kp=kp, kd=kd, C_L=C_L, lift_convention=convention)
                assert np.max(equilibrium_eigenvalues(p).real) < 0, (kp, kd, C_L)


def test_first_mode_is_the_car_body_bounce():
    m = linear_modes(LiftParams())
    assert m.stable and m.success
    p = LiftParams()
    f_cb = math.sqrt(p.k_s / p.m_c) / (2 * math.pi)
    assert f_cb == pytest.approx(1.0321, abs=1e-4)  # SPEC: about 1.03 Hz
    assert m.frequencies_hz[0] == pytest.approx(f_cb, rel=0.01)
    assert m.damping_ratios[0] == pytest.approx(p.c_s / (2 * math.sqrt(p.k_s * p.m_c)), rel=0.02)
    # eigenvalues are those of the state matrix, checked by the characteristic residual det(l^2 M + l C + K) = 0
    from maglev.models.lift import linear_matrices

    M, C, K = linear_matrices(p)
    for lam in m.eigenvalues:
        Z = lam * lam * M + lam * C + K
        assert abs(np.linalg.det(Z)) < 1e-8 * np.linalg.norm(Z, 2) ** 3


def test_bad_parameters_are_refused_with_a_reason():
    with pytest.raises(ParameterError, match="m_c"):
        LiftParams(m_c=-1)
    with pytest.raises(ParameterError, match="delta0"):
        LiftParams(delta0=0)
    with pytest.raises(ParameterError, match="exceeds the weight"):
        LiftParams(C_L=5.0)
    with pytest.raises(UnstableEquilibriumError, match="kp"):
        require_stable_equilibrium(LiftParams(kp=400))
    assert not linear_modes(LiftParams(kp=400)).stable
