"""The forced Duffing oscillator ``m x'' + c x' + k x + k3 x^3 = F cos(w t)``.

A textbook check of the harmonic-balance and continuation engine (jump
phenomenon, two folds for a hardening spring) and a teaching example. The
single-harmonic (H = 1) balance has a closed form, given here for tests and
plots: with ``z = A^2`` and ``d = k - m w^2``::

    (9/16 k3^2) z^3 + (3/2 k3 d) z^2 + (d^2 + c^2 w^2) z - F^2 = 0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..parameters import ParameterSet, param
from .system import ForcedSystem


@dataclass(frozen=True)
class DuffingParams(ParameterSet):
    m: float = param(1.0, "kg", "assumed", "teaching example (unit mass)", minimum=0.0, exclusive_minimum=True)
    c: float = param(0.05, "N s/m", "assumed", "light damping, so the jump is pronounced", minimum=0.0)
    k: float = param(
        1.0, "N/m", "assumed", "unit linear stiffness (w_n = 1 rad/s)", minimum=0.0, exclusive_minimum=True
    )
    k3: float = param(1.0, "N/m^3", "assumed", "hardening cubic stiffness (< 0 softens)")
    F: float = param(0.1, "N", "assumed", "forcing amplitude giving two folds in 0.5..3 rad/s", minimum=0.0)


def duffing_system(p: DuffingParams) -> ForcedSystem:
    k3 = p.k3

    def g(x, v):
        return k3 * x**3, 3.0 * k3 * x * x, None  # no velocity dependence

    return ForcedSystem(
        M=np.array([[p.m]]), C=np.array([[p.c]]), K=np.array([[p.k]]),
        f_cos=np.array([p.F]), f_sin=np.zeros(1), nl_dof=0,
        g=g if k3 != 0 else None, degree=3, dof_names=("x",),
    )


def single_harmonic_amplitudes(p: DuffingParams, omega: float) -> np.ndarray:
    """All amplitudes ``A >= 0`` of the one-harmonic balance at ``omega`` [rad/s] (1 or 3 values)."""
    d = p.k - p.m * omega**2
    coeffs = [9.0 / 16.0 * p.k3**2, 1.5 * p.k3 * d, d * d + (p.c * omega) ** 2, -p.F**2]
    if p.k3 == 0:
        return np.array([p.F / np.hypot(d, p.c * omega)])
    z = np.roots(coeffs)
    z = z[np.abs(z.imag) < 1e-9 * max(1.0, np.max(np.abs(z)))].real
    z = np.sort(z[z > 0])
    return np.sqrt(z)


def single_harmonic_frequencies(p: DuffingParams, A: float) -> np.ndarray:
    """Frequencies ``omega > 0`` at which the one-harmonic amplitude equals ``A`` (0 to 2 values)."""
    KA = p.k + 0.75 * p.k3 * A * A
    # m^2 u^2 + (c^2 - 2 m KA) u + KA^2 - F^2/A^2 = 0 with u = omega^2
    u = np.roots([p.m**2, p.c**2 - 2 * p.m * KA, KA**2 - (p.F / A) ** 2])
    u = u[np.abs(u.imag) < 1e-12].real
    return np.sort(np.sqrt(u[u > 0]))
