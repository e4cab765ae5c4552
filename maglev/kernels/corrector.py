"""The continuation's Newton corrector for a harmonic-balance residual of a gap force law, in one compiled call.

:func:`maglev.continuation.curve._corrector` is the reference: Newton on the residual plus the
pseudo-arclength condition ``t . (u - u_pred) = 0``, in the continuation's scaled unknowns
``u = (y / su, lam)``. This is the same iteration with the residual of :func:`maglev.kernels.aft.gap_residual`
called inside it, so that a corrector costs one call instead of a dozen numpy calls per iteration (about
3.5 iterations a point on Study A's curve). Two maps of the continuation parameter to the frequency:
``LOG`` (``omega = ref exp(lam)``, :class:`maglev.periodic.families.FrequencyFamily`, no frequency outside
``|lam| < 30``) and ``LINEAR`` (``omega = ref lam``, the Duffing curve). Only the plain corrector (no
backtracking, no contraction test: a smooth force); the others stay in Python.
``tests/test_hb_kernels.py`` pins the two correctors to each other.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .aft import gap_residual

LOG, LINEAR = 0, 1


@njit(cache=True)
def _maxabs(x):
    m = 0.0
    for v in x:
        if v != v or v == math.inf or v == -math.inf:
            return math.nan
        a = abs(v)
        if a > m:
            m = a
    return m


@njit(cache=True)
def _scaled(u, n, su, inv_sr, lam_map, ref, L3, F, nd, E, ED, P, kind, prm, b, cq, cv):
    """``(ok, R, J, Jl)`` of the scaled problem at ``u = (y_scaled, lam)`` (``ok`` False: no frequency)."""
    lam = u[n]
    if lam_map == LOG:
        if not -30.0 < lam < 30.0:
            return False, np.empty(0), np.empty((0, 0)), np.empty(0)
        omega = ref * math.exp(lam)
        dw = omega
    else:
        omega = ref * lam
        dw = ref
    a = u[:n] * su
    R, J, Jw = gap_residual(a, omega, L3, F, nd, E, ED, P, kind, prm, b, cq, cv, True)
    for r in range(n):
        R[r] *= inv_sr[r]
        Jw[r] *= dw * inv_sr[r]
        for c in range(n):
            J[r, c] *= su[c] * inv_sr[r]
    return True, R, J, Jw


@njit(cache=True)
def gap_corrector(u_pred, t, su, inv_sr, lam_map, ref, rtol, xtol, max_iter, L3, F, nd, E, ED, P, kind, prm, b,
                  cq, cv):
    """``(ok, u, iterations, rn, J, Jl, tangent)``: the corrected point (scaled), the scaled residual's max-norm
    there, the scaled Jacobians at it and the unit tangent there oriented by ``t`` (empty if singular); ``ok``
    False where the Python corrector returns ``None``."""
    n = u_pred.size - 1
    u = u_pred.copy()
    A = np.empty((n + 1, n + 1))
    rhs = np.empty(n + 1)
    empty = (np.empty((0, 0)), np.empty(0))
    for it in range(max_iter):
        ok, R, J, Jl = _scaled(u, n, su, inv_sr, lam_map, ref, L3, F, nd, E, ED, P, kind, prm, b, cq, cv)
        rn = _maxabs(R) if ok else math.nan
        if not (rn == rn):
            return False, u, it, rn, empty[0], empty[1], empty[1]
        if rn <= rtol and it > 0:
            return True, u, it, rn, J, Jl, _tangent(J, Jl, t)
        d = 0.0
        for i in range(n + 1):
            d += t[i] * (u[i] - u_pred[i])
        for r in range(n):
            for c in range(n):
                A[r, c] = J[r, c]
            A[r, n] = Jl[r]
            rhs[r] = -R[r]
        for c in range(n + 1):
            A[n, c] = t[c]
        rhs[n] = -d
        try:
            du = np.linalg.solve(A, rhs)
        except Exception:  # a singular system
            return False, u, it, rn, empty[0], empty[1], empty[1]
        u = u + du
        if _maxabs(du) <= xtol * (1.0 + _maxabs(u)):
            ok, R, J, Jl = _scaled(u, n, su, inv_sr, lam_map, ref, L3, F, nd, E, ED, P, kind, prm, b, cq, cv)
            rn = _maxabs(R) if ok else math.nan
            if rn <= 1e3 * rtol:
                return True, u, it + 1, rn, J, Jl, _tangent(J, Jl, t)
            return False, u, it + 1, rn, empty[0], empty[1], empty[1]
    return False, u, max_iter, math.nan, empty[0], empty[1], empty[1]


@njit(cache=True)
def _tangent(J, Jl, t_prev):
    """The unit tangent at the corrected point, oriented by ``t_prev`` (as :func:`maglev.continuation.curve._tangent`);
    empty if its system is singular."""
    n = J.shape[0]
    A = np.empty((n + 1, n + 1))
    for r in range(n):
        for c in range(n):
            A[r, c] = J[r, c]
        A[r, n] = Jl[r]
    for c in range(n + 1):
        A[n, c] = t_prev[c]
    rhs = np.zeros(n + 1)
    rhs[n] = 1.0
    try:
        x = np.linalg.solve(A, rhs)
    except Exception:
        return np.empty(0)
    return x / math.sqrt(np.dot(x, x))


def warm_up() -> None:
    """Compile the corrector (or load it from the disk cache)."""
    E, one = np.ones((3, 1)), np.ones(1)
    for lam_map in (LOG, LINEAR):
        gap_corrector(np.array([0.1, 0.5]), np.array([0.0, 1.0]), one, one, lam_map, 1.0, 1e-9, 1e-10, 8,
                      np.ones((3, 1, 1)), np.zeros(1), 1, E, E, np.full((1, 3), 1 / 3), 1, np.ones(11), one, one,
                      one)
