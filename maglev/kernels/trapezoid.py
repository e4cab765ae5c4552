"""The trapezoidal travel stepper, compiled: every step of every speed of a passage over simply supported
spans in one call (the engine around it: :mod:`maglev.timedomain.travel`).

The algorithm: the trapezoidal rule with the
linearised force implicit (Sherman-Morrison on ``P = (I - h A)^-1``) and the
force model's remainder by up to four predictor-corrector passes, which stop
when every speed's remainder has settled. Here the loops over speeds, modes
and state entries are plain compiled loops instead of a few dozen numpy calls
on arrays of a dozen numbers per step, which was the whole cost of a run.

The force laws are the closed-loop ones of :mod:`maglev.kernels.gap_force`
(:func:`~maglev.kernels.gap_force.remainder`, over the one compiled definition
of each law in :mod:`maglev.kernels.magnet`, held equal to
:class:`maglev.models.magnet_force.MagnetForce` by a test). Compiled with numba, ``cache=True``: the first
call in a fresh environment compiles for a few seconds (:func:`maglev.timedomain.travel.warm` pays it
off the caller's path), later processes load the cache.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .codes import DIVERGED, GAP_CLOSED
from .gap_force import current
from .gap_force import remainder as _remainder

__all__ = ["passage", "PASSES", "SETTLED"]

PASSES = 4  # predictor-corrector passes per step at most
SETTLED = 1e-7  # a pass is settled when the remainder changes by less than this (relative; floor 1e-4 F0)


@numba.njit(cache=True)
def _rows(phi, dphi, v, lay, cfg, cs, cr, u, ub, c, mu1, mu2):
    """The rows ``c_s, c_r, u, u_b`` and ``c = mu1 c_s + mu2 c_r`` of one speed at shapes ``phi, dphi``.

    ``lay = (nv, n, vehicle, pd)``, ``cfg = (m_b, m_e, f1, f2, f3, f4)``
    (see :meth:`maglev.timedomain.travel.Guideway.rows`).
    """
    nv, n, vehicle, pd = lay[0], lay[1], lay[2] == 1, lay[3] == 1
    nm = phi.size
    cs[:] = 0.0
    cr[:] = 0.0
    u[:] = 0.0
    for i in range(nm):
        u[n + nv + i] = phi[i] * (1.0 / cfg[0])
    ub[:] = u
    if vehicle:
        u[n + 2] = -1.0 / cfg[1]
        cs[2] = 1.0
        f1, f2, f3, f4 = cfg[2], cfg[3], cfg[4], cfg[5]
        if pd:
            cr[n + 2] = 1.0
        else:
            cr[2], cr[n + 2] = -f3, -f4
        for i in range(nm):
            cs[nv + i] = -phi[i]
            if pd:  # s' = z_e' - phi.Q' - v dphi.Q
                cr[n + nv + i] = -phi[i]
                cr[nv + i] = -v * dphi[i]
            else:  # i = -(f1 w + f2 w' + f3 z_e + f4 z_e')
                cr[nv + i] = -(f1 * phi[i] + f2 * v * dphi[i])
                cr[n + nv + i] = -f2 * phi[i]
    for i in range(c.size):
        c[i] = mu1 * cs[i] + mu2 * cr[i]


@numba.njit(cache=True)
def _dot(a, b):
    acc = 0.0
    for i in range(a.size):
        acc += a[i] * b[i]
    return acc


@numba.njit(cache=True)
def _state(A, y, cs, cr, u, ub, c, F0, lin, rem, so, ro, fp, lay, cfg, f, out):
    """Right-hand side ``f`` and outputs ``out = (dF, s, w, i)`` of one speed at ``y`` (``rem``: its remainder)."""
    nv, n, vehicle = lay[0], lay[1], lay[2] == 1
    s = _dot(y, cs) + so
    r = _dot(cr, y) + ro
    dF = _dot(c, y) + lin + rem
    n2 = y.size
    for i in range(n2):
        acc = 0.0
        for j in range(n2):
            acc += A[i, j] * y[j]
        f[i] = acc + dF * u[i] + F0 * ub[i]
    w = 0.0
    if vehicle:  # w = phi.Q = -c_s[nv:n].Q
        for i in range(nv, n):
            w += y[i] * -cs[i]
    else:
        for i in range(n):
            w += y[i] * (u[n + i] * cfg[0])
    out[0], out[1], out[2] = dF, s, w
    out[3] = current(fp, s, r)


@numba.njit(cache=True)
def _pass(P, y, base, pu, den, h, t, c, x, z):
    """``z = x + Pu h (c.x) / den`` with ``x = P (base + t u)``: one pass of Sherman-Morrison (``pu = P u``)."""
    n2 = y.size
    for i in range(n2):
        acc = 0.0
        for j in range(n2):
            acc += P[i, j] * (base[j] + t[j])
        x[i] = acc
    fac = h * _dot(c, x) / den
    for i in range(n2):
        z[i] = x[i] + pu[i] * fac


@numba.njit(cache=True)
def _step(P, h, F0, Y, f, rem, lin, so, ro, rows, kind, fp, nonlinear, work, tx):
    """One trapezoidal step of every speed from ``Y`` (``f`` its right-hand side, ``rem`` its remainder):
    writes ``Y`` and ``rem``; the passes go on until every speed's remainder has settled (at most PASSES)."""
    cs, cr, u, ub, c = rows[0], rows[1], rows[2], rows[3], rows[4]
    pu, base, Z, t, x = work[0], work[1], work[2], tx[0], tx[1]
    S, n2 = Y.shape
    den = np.empty(S)
    for s in range(S):
        for i in range(n2):
            acc = 0.0
            for j in range(n2):
                acc += P[s, i, j] * u[s, j]
            pu[s, i] = acc
        den[s] = 1.0 - h[s] * _dot(c[s], pu[s])
        for i in range(n2):
            base[s, i] = Y[s, i] + h[s] * (f[s, i] + F0[s] * ub[s, i])
    for _ in range(PASSES):
        settled = True
        for s in range(S):
            a = h[s] * (rem[s] + lin[s])
            for i in range(n2):
                t[i] = a * u[s, i]
            _pass(P[s], Y[s], base[s], pu[s], den[s], h[s], t, c[s], x, Z[s])
            g = 0.0
            if nonlinear:
                g = _remainder(kind, fp[s], _dot(Z[s], cs[s]) + so[s], _dot(cr[s], Z[s]) + ro[s])
            if abs(g - rem[s]) > SETTLED * (abs(g) + 1e-4 * F0[s]):
                settled = False
            rem[s] = g
        if settled:
            break
    Y[:, :] = Z


@numba.njit(cache=True)
def _record(k, Y, f, out, lay, rec, modal, acc):
    nv, n = lay[0], lay[1]
    nm = n - nv
    for s in range(Y.shape[0]):
        rec[k, s, :4] = out[s]
        rec[k, s, 4:] = Y[s, :nv]
        acc[k, s] = f[s, n] if lay[2] == 1 else math.nan  # the car body's row: no magnet force acts on it
        modal[k, s, :nm] = Y[s, nv:n]
        modal[k, s, nm:] = Y[s, n + nv:]


@numba.njit(cache=True)
def _ends(k, out, delta0, vehicle, alive, code, last) -> int:
    """Speeds whose force is not finite (diverged) or whose gap closed end at step ``k``; returns how many go on."""
    left = 0
    for s in range(out.shape[0]):
        if alive[s]:
            closed = vehicle and out[s, 1] <= -0.999 * delta0
            if closed or not math.isfinite(out[s, 0]):
                code[s] = GAP_CLOSED if closed else DIVERGED
                last[s], alive[s] = k, False
            else:
                left += 1
    return left


@numba.njit(cache=True)
def _at(j, k, PHI, DPHI, v, mu, SR, RR, lay, cfg, rows, lin):
    """The rows of every speed at position ``j`` of a span and the rail's linear force at step ``k``."""
    for s in range(v.size):
        _rows(PHI[j], DPHI[j], v[s], lay, cfg, rows[0, s], rows[1, s], rows[2, s], rows[3, s], rows[4, s],
              mu[s, 0], mu[s, 1])
        lin[s] = mu[s, 0] * SR[k, s] + mu[s, 1] * RR[k, s]


@numba.njit(cache=True)
def _states(k, A, Y, F0, lin, rem, fresh, SR, RR, rows, kind, fp, lay, cfg, f, out):
    """Right-hand sides and outputs of every speed at step ``k`` (``fresh``: the remainder is computed here)."""
    nonlinear = lay[2] == 1 and kind != 0
    for s in range(Y.shape[0]):
        cs, cr = rows[0, s], rows[1, s]
        if fresh:
            rem[s] = 0.0
            if nonlinear:
                rem[s] = _remainder(kind, fp[s], _dot(Y[s], cs) + SR[k, s], _dot(cr, Y[s]) + RR[k, s])
        _state(A, Y[s], cs, cr, rows[2, s], rows[3, s], rows[4, s], F0[s], lin[s], rem[s], SR[k, s], RR[k, s],
               fp[s], lay, cfg, f[s], out[s])


@numba.njit(cache=True, nogil=True)
def passage(A, P, h, F0, mu, fp, kind, v, PHI, DPHI, SR, RR, lay, cfg, delta0, rec, modal, exits, acc,
            code, last):
    """Every speed over the spans (see the module doc); fills ``rec``, ``modal``, ``exits``, ``acc``, ``code``,
    ``last`` (the arrays of :class:`maglev.timedomain.travel.Passage`; ``rec`` and ``acc`` NaN, the others zero
    on entry).

    ``PHI, DPHI (sps + 1, n_modes)``: the mode shapes at the steps of a span; ``SR, RR (steps + 1, S)``: the
    rail's offsets of the force's arguments (zeros: a smooth rail); ``mu (S, 2)``: ``mu1, mu2``.
    """
    S, n2 = P.shape[0], A.shape[0]
    nv, n = lay[0], lay[1]
    sps = PHI.shape[0] - 1
    N = rec.shape[0] - 1
    vehicle = lay[2] == 1
    nonlinear = vehicle and kind != 0
    Y, f, out = np.zeros((S, n2)), np.zeros((S, n2)), np.zeros((S, 4))
    rem, lin = np.zeros(S), np.zeros(S)
    rows, work, tx = np.zeros((5, S, n2)), np.zeros((3, S, n2)), np.zeros((2, n2))
    alive = np.ones(S, np.bool_)
    _at(0, 0, PHI, DPHI, v, mu, SR, RR, lay, cfg, rows, lin)
    _states(0, A, Y, F0, lin, rem, True, SR, RR, rows, kind, fp, lay, cfg, f, out)
    for k in range(N + 1):
        _record(k, Y, f, out, lay, rec, modal, acc)
        if _ends(k, out, delta0, vehicle, alive, code, last) == 0 or k == N:
            break
        at_pier = (k + 1) % sps == 0
        _at(sps if at_pier else (k + 1) % sps, k + 1, PHI, DPHI, v, mu, SR, RR, lay, cfg, rows, lin)
        _step(P, h, F0, Y, f, rem, lin, SR[k + 1], RR[k + 1], rows, kind, fp, nonlinear, work, tx)
        for s in range(S):
            if not alive[s]:
                Y[s, :] = math.nan
        if at_pier:  # exit: store the span's state; the next span starts at rest
            span = (k + 1) // sps - 1
            for s in range(S):
                exits[s, span, :n - nv] = Y[s, nv:n]
                exits[s, span, n - nv:] = Y[s, n + nv:]
                Y[s, nv:n] = 0.0
                Y[s, n + nv:] = 0.0
            _at(0, k + 1, PHI, DPHI, v, mu, SR, RR, lay, cfg, rows, lin)
        _states(k + 1, A, Y, F0, lin, rem, at_pier, SR, RR, rows, kind, fp, lay, cfg, f, out)
