"""TR-BDF2, compiled: ``y' = A y + u dF(s, r) + w phi(t)`` with the magnet force solved exactly at each stage.

``y' = A y + u dF(s, r) + w phi(t)`` with ``s = cs . y + s_r(t)`` and
``r = cr . y + r_r(t)``: a linear vehicle, one scalar nonlinear force on
two linear functionals of the state, and known inputs (the rail's offsets
``s_r, r_r`` and a periodic lift ``phi``). TR-BDF2 with ``gamma = 2 - sqrt 2``
(Bank et al., "Transient simulation of silicon devices and circuits", 1985;
Hosea and Shampine, "Analysis and implementation of TR-BDF2", 1996) is
second order and L-stable, so the stiff magnet mode (a real eigenvalue near
-1650 1/s) is damped at any step; both of its stages solve
``y = b + d f(y)`` with the same ``d = gamma h / 2``, so
``y = M b + q F`` (``M = (I - d A)^-1``, ``q = d M u``) and each stage is one
scalar equation ``F = dF(s(F), r(F))`` for the force, solved by Newton's
method. The force models are Study A's (``linear``, ``taylor3``, ``exact``,
``bounded``) in the closed loop, :func:`maglev.kernels.gap_force.force` over the
one compiled definition in :mod:`maglev.kernels.magnet` that harmonic balance
and shooting use too.

Compiled with numba (``cache=True``: the first call in a fresh environment
compiles for a few seconds, later processes load the cache).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .codes import DIVERGED, GAP_CLOSED, OK
from .gap_force import FP_D0, FP_F0, current, force

GAMMA = 2.0 - math.sqrt(2.0)
NEWTON_ITERATIONS = 40


@numba.njit(cache=True)
def _stage(M, q, cs, cr, b, so, ro, F, kind, fp, y):
    """Solve ``y = M b + q F`` with ``F = dF(cs.y + so, cr.y + ro)``; writes ``y``, returns ``(F, r, ok)``."""
    n2 = b.size
    sp, rp, al, be = so, ro, 0.0, 0.0
    for i in range(n2):
        acc = 0.0
        for j in range(n2):
            acc += M[i, j] * b[j]
        y[i] = acc
        sp += cs[i] * acc
        rp += cr[i] * acc
        al += cs[i] * q[i]
        be += cr[i] * q[i]
    scale = 1e-12 * fp[FP_F0] + 1e-9
    ok = False
    r = rp
    for _ in range(NEWTON_ITERATIONS):
        s = sp + al * F
        r = rp + be * F
        dF, Fs, Fr, good = force(kind, fp, s, r)
        if not good or not math.isfinite(dF):
            return F, r, False
        step = (F - dF) / (1.0 - Fs * al - Fr * be)
        F -= step
        if abs(step) <= scale:
            ok = True
            break
    for i in range(n2):
        y[i] += q[i] * F
    return F, rp + be * F, ok


@numba.njit(cache=True)
def _rhs(A, u, w, y, F, phi, f):
    n2 = y.size
    for i in range(n2):
        acc = u[i] * F + w[i] * phi
        for j in range(n2):
            acc += A[i, j] * y[j]
        f[i] = acc


@numba.njit(cache=True)
def _step(A, M, q, u, w, cs, cr, h, y, f, F, so, ro, phi, k, kind, fp, yg, b):
    """One TR-BDF2 step of one member from ``y`` (``f`` its right-hand side): writes ``y``; ``(F, r, ok)``."""
    n2 = y.size
    d = 0.5 * GAMMA * h
    a1 = 1.0 / (GAMMA * (2.0 - GAMMA))
    a0 = -((1.0 - GAMMA) ** 2) / (GAMMA * (2.0 - GAMMA))
    for i in range(n2):  # stage 1: the trapezoidal rule to t + gamma h
        b[i] = y[i] + d * (f[i] + w[i] * phi[k, 1])
    Fg, r, ok = _stage(M, q, cs, cr, b, so[k, 1], ro[k, 1], F, kind, fp, yg)
    if not ok:
        return Fg, r, False
    for i in range(n2):  # stage 2: BDF2 to t + h
        b[i] = a1 * yg[i] + a0 * y[i] + d * w[i] * phi[k + 1, 0]
    return _stage(M, q, cs, cr, b, so[k + 1, 0], ro[k + 1, 0], Fg, kind, fp, y)


@numba.njit(cache=True)
def _member(A, M, q, u, cs, cr, w, car, h, so, ro, phi, kind, fp, y, out):
    """March one member from its state ``y``; ``(end code, last step)``."""
    n2 = y.size
    yg, f, b = np.zeros(n2), np.zeros(n2), np.zeros(n2)
    s, r = so[0, 0], ro[0, 0]
    for i in range(n2):
        s += cs[i] * y[i]
        r += cr[i] * y[i]
    F, _, _, ok = force(kind, fp, s, r)
    N1 = so.shape[0]
    for k in range(N1):
        _rhs(A, u, w, y, F, phi[k, 0], f)
        s = so[k, 0]
        for i in range(n2):
            s += cs[i] * y[i]
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = f[car], s, current(fp, s, r), F
        for i in range(out.shape[1] - 4):
            out[k, 4 + i] = y[i]
        if not ok or not math.isfinite(F):
            return DIVERGED, k
        if s <= -0.999 * fp[FP_D0]:
            return GAP_CLOSED, k
        if k < N1 - 1:
            F, r, ok = _step(A, M, q, u, w, cs, cr, h, y, f, F, so, ro, phi, k, kind, fp, yg, b)
    return OK, N1 - 1


@numba.njit(cache=True, nogil=True)  # releases the GIL: the dashboard's threads go on while it runs
def integrate(A, M, u, cs, cr, w, car, h, so, ro, phi, kind, fp, y0, out):
    """March every member over ``so.shape[1] - 1`` steps of ``h`` from its state ``y0[m]``.

    ``so, ro`` (members, steps + 1, 2): the rail offsets at each step ``[k, 0]`` and
    at its TR-BDF2 stage ``t_k + gamma h`` ``[k, 1]``; ``phi`` (steps + 1, 2) the lift's
    time function likewise. ``out`` (members, steps + 1, 4 + k) receives the car-body
    acceleration (row ``car`` of ``y'``), ``s``, the current deviation, ``dF`` and the first ``k`` states.
    Returns per member the end code (:mod:`maglev.kernels.codes`: ``OK``, ``GAP_CLOSED``, ``DIVERGED``)
    and the last step.
    """
    S = so.shape[0]
    q = d_times(M, u, 0.5 * GAMMA * h)
    codes = np.zeros(S, np.int64)
    last = np.zeros(S, np.int64)
    for m in range(S):
        y = y0[m].copy()
        codes[m], last[m] = _member(A, M, q, u, cs, cr, w, car, h, so[m], ro[m], phi, kind, fp, y,
                                    out[m])
    return codes, last


@numba.njit(cache=True)
def d_times(M, u, d):
    """``d M u``."""
    n2 = u.size
    q = np.empty(n2)
    for i in range(n2):
        acc = 0.0
        for j in range(n2):
            acc += M[i, j] * u[j]
        q[i] = d * acc
    return q


__all__ = ["GAMMA", "NEWTON_ITERATIONS", "integrate", "d_times"]
