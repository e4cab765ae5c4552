"""The vector form of the nonlinear force (``B g(W q, W q')``) against the scalar one it generalises.

Study A's lift model is written once with its scalar gap force on DOF 2 and
once in the vector form with ``W = B^T = e_2`` (and once more with a dummy
second input the force ignores): harmonic-balance residual, Jacobians,
Floquet multipliers, Hill's method and the time-integration right-hand side
must agree to round-off, and the Jacobians must match finite differences.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.hb.residual import HBResidual
from maglev.hb.stability import averaged_exponents, floquet_stability, hill_matrix
from maglev.models.lift import LiftParams, lift_system
from maglev.models.system import ForcedSystem
from maglev.timeint import _rhs_factory


def _vector_twin(sysm: ForcedSystem, dummy: bool) -> ForcedSystem:
    """The same system with the gap force in the vector form (optionally reading a second, unused input)."""
    g = sysm.g
    W = np.zeros((2 if dummy else 1, 3))
    W[0, 2] = 1.0
    if dummy:
        W[1, 0] = 1.0

    def gv(x, v):
        F, Fx, Fv = g(x[0], v[0])
        dx = np.zeros((1,) + x.shape)
        dv = np.zeros((1,) + x.shape)
        dx[0, 0], dv[0, 0] = Fx, Fv
        return F[None], dx, dv

    B = np.array([[0.0], [0.0], [1.0]])
    return ForcedSystem(M=sysm.M, C=sysm.C, K=sysm.K, f_cos=sysm.f_cos, f_sin=sysm.f_sin, g=gv,
                        degree=sysm.degree, inputs=W, directions=B)


@pytest.fixture(scope="module")
def systems():
    sysm, _ = lift_system(LiftParams(C_L=-1.0, A0=25000.0), "taylor3")
    return sysm, _vector_twin(sysm, False), _vector_twin(sysm, True)


def _orbit(res: HBResidual, omega: float) -> np.ndarray:
    rng = np.random.default_rng(1)
    a = res.linear_solution(omega)
    return a + 1e-4 * rng.standard_normal(a.size)


def test_residual_and_jacobians_agree(systems):
    scalar, vec, vec2 = systems
    omega = 2 * math.pi * 1.1
    r0 = HBResidual(scalar, 5)
    a = _orbit(r0, omega)
    R0, J0, W0 = r0.evaluate(a, omega)
    for s in (vec, vec2):
        r = HBResidual(s, 5)
        R, J, Jw = r.evaluate(a, omega)
        scale = np.abs(R0).max()
        assert np.allclose(R, R0, rtol=0, atol=1e-11 * scale)
        assert np.allclose(J, J0, rtol=0, atol=1e-11 * np.abs(J0).max())
        assert np.allclose(Jw, W0, rtol=0, atol=1e-11 * np.abs(W0).max())
        assert np.allclose(r.evaluate(a, omega, jacobian=False), R0, rtol=0, atol=1e-11 * scale)


def test_vector_jacobian_against_finite_differences(systems):
    _, _, vec2 = systems
    omega = 2 * math.pi * 1.3
    r = HBResidual(vec2, 3)
    a = _orbit(r, omega)
    _, J, Jw = r.evaluate(a, omega)
    h = 1e-7
    cols = [3, 2 * r.m + 1, 2 * r.m + 5]
    for c in cols:
        da = np.zeros_like(a)
        da[c] = h
        fd = (r.evaluate(a + da, omega, False) - r.evaluate(a - da, omega, False)) / (2 * h)
        assert np.allclose(J[:, c], fd, rtol=1e-5, atol=1e-6 * np.abs(J[:, c]).max())
    fdw = (r.evaluate(a, omega + 1e-5, False) - r.evaluate(a, omega - 1e-5, False)) / 2e-5
    assert np.allclose(Jw, fdw, rtol=1e-5, atol=1e-6 * np.abs(Jw).max())


def test_floquet_hill_and_rhs_agree(systems):
    scalar, vec, vec2 = systems
    omega = 2 * math.pi * 1.1
    r0 = HBResidual(scalar, 5)
    a = _orbit(r0, omega)
    m0 = floquet_stability(r0, a, omega, steps=64).multipliers
    h0 = hill_matrix(r0, a, omega)
    e0 = averaged_exponents(r0, a, omega)
    rhs0, jac0 = _rhs_factory(scalar, omega)
    y = np.r_[a[::11][:3] * 0 + np.array([1e-3, 2e-4, 3e-4]), np.array([1e-2, -2e-3, 5e-3])]
    for s in (vec, vec2):
        r = HBResidual(s, 5)
        m = floquet_stability(r, a, omega, steps=64).multipliers
        assert np.allclose(np.sort_complex(m), np.sort_complex(m0), rtol=1e-9, atol=1e-12)
        assert np.allclose(hill_matrix(r, a, omega), h0, rtol=1e-12, atol=1e-9)
        assert np.allclose(np.sort_complex(averaged_exponents(r, a, omega)), np.sort_complex(e0), rtol=1e-10)
        rhs, jac = _rhs_factory(s, omega)
        assert np.allclose(rhs(0.3, y), rhs0(0.3, y), rtol=1e-12, atol=1e-12)
        assert np.allclose(jac(0.3, y), jac0(0.3, y), rtol=1e-12, atol=1e-9)
