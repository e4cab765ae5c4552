"""Zeros of a test function along a continued curve, between two of its points.

Knows nothing about maglev. A caller that has traced ``R(y, lam) = 0`` with :func:`continue_curve` and
watches a scalar ``test(y, lam)`` on its points (a determinant, a multiplier's distance from the unit
circle, a normal-form coefficient) finds where it changes sign between two neighbouring points; here the
zero is located on the curve itself: regula falsi (Illinois) on the chord between the two points, each
trial corrected back onto the curve by the pseudo-arclength corrector (the chord's direction as the
constraint), so that the located point solves ``R = 0`` to the corrector's tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .curve import _corrector
from .newton import Fun, Scaling, Settings

Test = Callable[[np.ndarray, float], float]


@dataclass
class Located:
    """A point of the curve where ``test`` vanishes: the unknowns (caller's units), the parameter, the test's
    value there, the share ``sigma`` of the chord between the two points, and whether the search converged."""

    y: np.ndarray
    lam: float
    value: float
    sigma: float
    converged: bool


def locate_zero(fun: Fun, y0: np.ndarray, lam0: float, y1: np.ndarray, lam1: float, test: Test, *,
                scaling: Scaling | None = None, settings: Settings | None = None, values: tuple | None = None,
                tol: float = 1e-10, max_iter: int = 30) -> Located:
    """The zero of ``test`` on the curve between ``(y0, lam0)`` and ``(y1, lam1)`` (caller's units; ``test``
    of opposite signs there, or given as ``values``). Returns the best point found (``converged`` False if the
    corrector failed or the iterations ran out before ``|sigma_b - sigma_a| <= tol``)."""
    sc = scaling or Scaling()
    s = settings or Settings()
    sfun = sc.wrap(fun)
    u0 = np.concatenate([sc.scaled(y0), [lam0]])
    u1 = np.concatenate([sc.scaled(y1), [lam1]])
    d = u1 - u0
    t = d / math.sqrt(float(d @ d))
    f0, f1 = values if values is not None else (test(y0, lam0), test(y1, lam1))
    a, fa, b, fb = 0.0, float(f0), 1.0, float(f1)
    best = Located(np.asarray(y0, float), lam0, fa, 0.0, False) if abs(fa) <= abs(fb) else \
        Located(np.asarray(y1, float), lam1, fb, 1.0, False)
    side = 0
    for _ in range(max_iter):
        sig = a - fa * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        res = _corrector(sfun, u0 + sig * d, t, s)
        if res is None:
            return best
        u = res[0]
        y, lam = sc.physical(u[:-1]), float(u[-1])
        fc = float(test(y, lam))
        if abs(fc) <= abs(best.value) or not best.converged:
            best = Located(y, lam, fc, sig, False)
        if fc == 0.0 or abs(b - a) <= tol:
            best.converged = True
            return best
        if (fc > 0) == (fa > 0):
            a, fa = sig, fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = sig, fc
            if side == 1:
                fa *= 0.5
            side = 1
        if abs(b - a) <= tol:
            best.converged = True
            return best
    return best


def sign_changes(values) -> list[int]:
    """Indices ``i`` with ``values[i]`` and ``values[i + 1]`` finite and of opposite signs (or ``values[i + 1]``
    exactly zero)."""
    v = np.asarray(values, dtype=float)
    out = []
    for i in range(v.size - 1):
        if math.isfinite(v[i]) and math.isfinite(v[i + 1]) and v[i] != 0 and (v[i] > 0) != (v[i + 1] > 0):
            out.append(i)
    return out


__all__ = ["Located", "locate_zero", "sign_changes", "Test"]
