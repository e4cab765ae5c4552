"""The period map of a forced system with a (piecewise) magnet law, compiled: Dormand-Prince 5(4)
with event location at the law's switching surfaces, the variational equations and saltation matrices.

The system (``n`` DOFs, state ``y = (q, q')``, time ``tau = omega t``)::

    M q'' + C q' + K q + sum_l b_l g_l(s_l, sd_l, i_l) = mu (f_cos cos tau + f_sin sin tau)
    s_l = b_l.q,  sd_l = b_l.q',  i_l = cq_l.q + cv_l.q'

(one law, ``l = 0``, for Studies A and C; several for a model with several magnets, each with its own
law, gap and current: :func:`integrate_laws`; law ``l``'s sides are entries ``l N_SURFACES ..`` of the mode)

is integrated from ``tau0`` to ``tau1`` together with (optionally) the
variational matrix ``Phi = dy/dy0`` and the sensitivity ``z = dy/domega``,
packed as the columns of one array ``Y = [y | Phi | z]``. Each step is taken
in one *mode* (the sides of the law's switching surfaces, see
:mod:`maglev.kernels.magnet`): a sign change of a surface over a step is
located on the step's dense output, the step is re-taken up to the crossing,
the mode flips, and ``Phi``, ``z`` are mapped through the saltation matrix
``S = I + (f+ - f-) n^T / (n . f-)`` (``n`` the surface's gradient, ``f-``,
``f+`` the field before and after; ``S = I`` where the field is continuous).
Error control acts on ``y`` only. Quadratures of ``q``, ``q cos tau`` and
``q sin tau`` over the run (the offset and first harmonic of a periodic
orbit, to the integrator's accuracy) and dense samples on a grid are optional.

Status codes: 0 reached ``tau1``; 1 too many steps; 2 step size underflow;
3 the terminal surface was crossed (the gap closed); 4 a non-finite state;
5 chattering at a switching surface (sliding motion, not handled).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .codes import CHATTER, MAX_STEPS, OK, UNDERFLOW
from .codes import DIVERGED as NONFINITE
from .codes import GAP_CLOSED as TERMINAL
from .magnet import N_SURFACES, law_value

RATE_SURFACE = 4  # the law's contact-rate surface (its mode index): followed only while in contact

_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
_B1, _B3, _B4, _B5, _B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
_E1, _E3, _E4, _E5, _E6, _E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                                22.0 / 525.0, -1.0 / 40.0)
_C2, _C3, _C4, _C5 = 0.2, 0.3, 0.8, 8.0 / 9.0
_D1, _D3, _D4 = -12715105075.0 / 11282082432.0, 87487479700.0 / 32700410799.0, -10690763975.0 / 1880347072.0
_D5, _D6, _D7 = 701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0


def pack(MK, MC, fc, fs, Mb, b, cq, cv) -> np.ndarray:
    """The system as the integrator takes it: one ``(n, 2n + 6)`` array
    ``[M^-1 K | M^-1 C | M^-1 f_cos | M^-1 f_sin | M^-1 b | b | cq | cv]`` (one argument is a cheap call)."""
    return np.ascontiguousarray(np.hstack([MK, MC, np.stack([fc, fs, Mb, b, cq, cv], axis=1)]), dtype=np.float64)


def pack_laws(MK, MC, fc, fs, Mb, b, cq, cv) -> np.ndarray:
    """:func:`pack` for ``L`` laws (``Mb``, ``b``, ``cq``, ``cv`` each ``(n, L)``, one column a law): the
    ``(n, 2n + 2 + 4L)`` array ``[M^-1 K | M^-1 C | M^-1 f_cos | M^-1 f_sin | M^-1 B | B | Cq | Cv]``; with one
    law it is :func:`pack`'s."""
    return np.ascontiguousarray(np.hstack([MK, MC, fc[:, None], fs[:, None], Mb, b, cq, cv]), dtype=np.float64)


@njit(cache=True, inline="always")
def _law_inputs(Y, P, li):
    """``(s, sd, i)`` of law ``l`` on the state column: its gap change, its rate and its current deviation."""
    n = P.shape[0]
    L = (P.shape[1] - 2 * n - 2) // 4
    cb, cq, cv = 2 * n + 2 + L + li, 2 * n + 2 + 2 * L + li, 2 * n + 2 + 3 * L + li
    s = 0.0
    sd = 0.0
    i = 0.0
    for k in range(n):
        s += P[k, cb] * Y[k, 0]
        sd += P[k, cb] * Y[n + k, 0]
        i += P[k, cq] * Y[k, 0] + P[k, cv] * Y[n + k, 0]
    return s, sd, i


@njit(cache=True, inline="always")
def _sensitivity_source(out, zc, inv):
    for r in range(out.shape[0]):
        out[r, zc] -= out[r, 0] * inv


@njit(cache=True, inline="always")
def _laws_at(Y, P, kinds, prms, mode, work):
    """Every law's ``(g, g_s, g_sd, g_i)`` at the state column into ``work`` ``(4, L)``; returns the sum of
    the ``g``."""
    gsum = 0.0
    for li in range(kinds.size):
        s, sd, i = _law_inputs(Y, P, li)
        work[0, li], work[1, li], work[2, li], work[3, li] = law_value(kinds[li], prms[li], s, sd, i,
                                                                       mode[li * N_SURFACES:(li + 1) * N_SURFACES])
        gsum += work[0, li]
    return gsum


@njit(cache=True, inline="always")
def _law_variations(Y, ncol, P, work, out):
    """Subtract every law's change along each variational column, ``M^-1 b_l (w_l . Y[:, c])``."""
    n = P.shape[0]
    L = work.shape[1]
    for li in range(L):
        MB, B, CQ, CV = 2 * n + 2 + li, 2 * n + 2 + L + li, 2 * n + 2 + 2 * L + li, 2 * n + 2 + 3 * L + li
        gs, gsd, gi = work[1, li], work[2, li], work[3, li]
        for c in range(1, ncol):
            wv = 0.0
            for k in range(n):
                wv += (gs * P[k, B] + gi * P[k, CQ]) * Y[k, c] + (gsd * P[k, B] + gi * P[k, CV]) * Y[n + k, c]
            for r in range(n):
                out[n + r, c] -= P[r, MB] * wv


@njit(cache=True)
def _field(tau, Y, ncol, mode, P, kinds, prms, omega, mu, out, work):
    """``out = dY/dtau`` in ``mode``; returns the sum of the laws' values (NaN if the state is not finite).
    ``work`` ``(4, L)`` receives every law's ``(g, g_s, g_sd, g_i)``."""
    n = P.shape[0]
    L = kinds.size
    FC, FS = 2 * n, 2 * n + 1
    gsum = _laws_at(Y, P, kinds, prms, mode, work)
    inv = 1.0 / omega
    ct = mu * np.cos(tau)
    st = mu * np.sin(tau)
    for r in range(n):  # positions move with the velocities
        for c in range(ncol):
            out[r, c] = Y[n + r, c] * inv
    for r in range(n):
        for c in range(ncol):
            acc = 0.0
            for k in range(n):
                acc -= P[r, k] * Y[k, c] + P[r, n + k] * Y[n + k, c]
            out[n + r, c] = acc
        acc = P[r, FC] * ct + P[r, FS] * st
        for li in range(L):
            acc -= P[r, 2 * n + 2 + li] * work[0, li]
        out[n + r, 0] += acc
    _law_variations(Y, ncol, P, work, out)
    for r in range(n):
        for c in range(ncol):
            out[n + r, c] *= inv
    if ncol > 1 + 2 * n:  # z = dy/domega: z' = J z - y'/omega
        _sensitivity_source(out, ncol - 1, inv)
    return gsum


@njit(cache=True)
def _surface(SA, S0, j, y):
    h = S0[j]
    for k in range(y.size):
        h += SA[j, k] * y[k]
    return h


@njit(cache=True)
def _dense_h(SA, S0, j, y0, y1, hk1, hk7, dk, theta):
    """Surface ``j`` on the step's dense output at ``theta`` (state column only)."""
    r1 = _surface(SA, S0, j, y0)
    r2 = 0.0
    r3 = 0.0
    r4 = 0.0
    r5 = 0.0
    for k in range(y0.size):
        d2 = y1[k] - y0[k]
        d3 = hk1[k] - d2
        r2 += SA[j, k] * d2
        r3 += SA[j, k] * d3
        r4 += SA[j, k] * (d2 - hk7[k] - d3)
        r5 += SA[j, k] * dk[k]
    t = theta
    return r1 + t * (r2 + (1.0 - t) * (r3 + t * (r4 + (1.0 - t) * r5)))


@njit(cache=True)
def _first_root(SA, S0, j, y0, y1, hk1, hk7, dk, side):
    """Smallest theta in (0, 1] where surface ``j`` leaves side ``side`` on the dense output."""
    lo = 0.0
    n_scan = 8
    for q in range(1, n_scan + 1):
        hi = q / n_scan
        if _dense_h(SA, S0, j, y0, y1, hk1, hk7, dk, hi) * side <= 0.0:
            fa = _dense_h(SA, S0, j, y0, y1, hk1, hk7, dk, lo) * side
            fb = _dense_h(SA, S0, j, y0, y1, hk1, hk7, dk, hi) * side
            a, b = lo, hi
            for _ in range(80):  # Illinois
                m = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
                if not (a < m < b):
                    m = 0.5 * (a + b)
                fm = _dense_h(SA, S0, j, y0, y1, hk1, hk7, dk, m) * side
                if fm > 0.0:
                    a, fa = m, fm
                    fb *= 0.5
                else:
                    b, fb = m, fm
                    fa *= 0.5
                if b - a < 1e-15:
                    break
            return b
        lo = hi
    return 1.0


_TABLEAU = np.array([  # rows: the stage states 2..6 and the 5th-order solution, as combinations of K1..K6
    [_A21, 0.0, 0.0, 0.0, 0.0, 0.0],
    [_A31, _A32, 0.0, 0.0, 0.0, 0.0],
    [_A41, _A42, _A43, 0.0, 0.0, 0.0],
    [_A51, _A52, _A53, _A54, 0.0, 0.0],
    [_A61, _A62, _A63, _A64, _A65, 0.0],
    [_B1, 0.0, _B3, _B4, _B5, _B6],
])
_NODES = np.array([_C2, _C3, _C4, _C5, 1.0, 1.0])


@njit(cache=True)
def _rk_step(tau, h, Y, ncol, mode, P, kinds, prms, omega, mu, K1, ks, Ynew, work):
    """One Dormand-Prince step of length ``h`` from ``Y`` (``K1 = f(tau, Y)`` given); ``Ynew``, and the
    stages K2..K7 in ``ks[0..5]`` (``ks[6]`` is the stage state)."""
    m = Y.shape[0]
    T = ks[6]
    for j in range(6):
        a = _TABLEAU[j]
        out = Ynew if j == 5 else T
        for r in range(m):
            for c in range(ncol):
                acc = a[0] * K1[r, c]
                for q in range(1, j + 1):
                    acc += a[q] * ks[q - 1, r, c]
                out[r, c] = Y[r, c] + h * acc
        _field(tau + _NODES[j] * h, out, ncol, mode, P, kinds, prms, omega, mu, ks[j], work)


@njit(cache=True)
def _error(h, Y, Ynew, K1, ks, atol, rtol):
    K3, K4, K5, K6, K7 = ks[1], ks[2], ks[3], ks[4], ks[5]
    m = Y.shape[0]
    err = 0.0
    for r in range(m):
        e = h * (_E1 * K1[r, 0] + _E3 * K3[r, 0] + _E4 * K4[r, 0] + _E5 * K5[r, 0] + _E6 * K6[r, 0]
                 + _E7 * K7[r, 0])
        sc = atol[r] + rtol * max(abs(Y[r, 0]), abs(Ynew[r, 0]))
        err += (e / sc) ** 2
    return np.sqrt(err / m)


@njit(cache=True)
def _dense_coefficients(h, K1, ks, dk):
    K3, K4, K5, K6, K7 = ks[1], ks[2], ks[3], ks[4], ks[5]
    for r in range(dk.size):
        dk[r] = h * (_D1 * K1[r, 0] + _D3 * K3[r, 0] + _D4 * K4[r, 0] + _D5 * K5[r, 0] + _D6 * K6[r, 0]
                     + _D7 * K7[r, 0])


@njit(cache=True)
def _quadrature(tau, h, Y, ks, K1, n, quad, Ynew):
    """Add ``int (q, q cos, q sin) dtau`` over the step by the 5th-order weights (stage states rebuilt)."""
    # the stage states are not kept; the step's Hermite-free estimate uses the dense output at the Gauss points
    y0 = Y[:, 0]
    y1 = Ynew[:, 0]
    hk1 = h * K1[:, 0]
    hk7 = h * ks[5][:, 0]
    dk = ks[7][:, 0]
    nodes = (0.5 - 0.5 * np.sqrt(3.0 / 5.0), 0.5, 0.5 + 0.5 * np.sqrt(3.0 / 5.0))
    weights = (5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0)
    for q in range(3):
        t = nodes[q]
        c = np.cos(tau + t * h)
        s = np.sin(tau + t * h)
        w = weights[q] * h
        for k in range(n):
            d2 = y1[k] - y0[k]
            d3 = hk1[k] - d2
            yk = y0[k] + t * (d2 + (1.0 - t) * (d3 + t * ((d2 - hk7[k] - d3) + (1.0 - t) * dk[k])))
            quad[0, k] += w * yk
            quad[1, k] += w * yk * c
            quad[2, k] += w * yk * s


@njit(cache=True)
def _sample(tau, h, Y, Ynew, K1, ks, grid, gi, samples):
    """Dense-output samples of the state at the grid points in ``(tau, tau + h]``; returns the next index."""
    y0 = Y[:, 0]
    y1 = Ynew[:, 0]
    hk7 = h * ks[5][:, 0]
    dk = ks[7][:, 0]
    while gi < grid.size and grid[gi] <= tau + h * (1.0 + 1e-14):
        t = (grid[gi] - tau) / h
        for k in range(y0.size):
            d2 = y1[k] - y0[k]
            d3 = h * K1[k, 0] - d2
            samples[gi, k] = y0[k] + t * (d2 + (1.0 - t) * (d3 + t * ((d2 - hk7[k] - d3) + (1.0 - t) * dk[k])))
        gi += 1
    return gi


@njit(cache=True)
def _saltation(tau, Y, ncol, mode, j_mode, SA, j, P, kinds, prms, omega, mu, Fm, Fp, work):
    """Map the variational columns of ``Y`` across surface ``j`` (mode index ``j_mode``, already flipped)."""
    mode[j_mode] = -mode[j_mode]
    _field(tau, Y, 1, mode, P, kinds, prms, omega, mu, Fm, work)
    mode[j_mode] = -mode[j_mode]
    _field(tau, Y, 1, mode, P, kinds, prms, omega, mu, Fp, work)
    m = Y.shape[0]
    den = 0.0
    jump = 0.0
    for r in range(m):
        den += SA[j, r] * Fm[r, 0]
        jump = max(jump, abs(Fp[r, 0] - Fm[r, 0]))
    if jump == 0.0 or abs(den) < 1e-300:
        return
    for c in range(1, ncol):
        nphi = 0.0
        for r in range(m):
            nphi += SA[j, r] * Y[r, c]
        f = nphi / den
        for r in range(m):
            Y[r, c] += (Fp[r, 0] - Fm[r, 0]) * f


@njit(cache=True, inline="always")
def _log_event(event_taus, events, tau, stuck, tiny):
    if events < event_taus.size:
        event_taus[events] = tau
    return events + 1, (stuck + 1 if tiny else 0)


@njit(cache=True, inline="always")
def _in_contact(mode, li):
    """Whether law ``l`` is in rail contact or set down."""
    return mode[li * N_SURFACES + 2] < 0 or mode[li * N_SURFACES + 3] > 0


@njit(cache=True)
def _switch(tau, Y, ncol, mode, j_mode, SA, j, P, kinds, prms, omega, mu, F2, work):
    """Cross surface ``j``: flip its side in ``mode`` and map the variational columns (saltation). Entering a
    contact takes the rate's side from the state (it is not followed outside a contact)."""
    mode[j_mode] = -mode[j_mode]
    li, k = j_mode // N_SURFACES, j_mode % N_SURFACES
    if (k == 2 or k == 3) and _in_contact(mode, li):
        _, sd, _ = _law_inputs(Y, P, li)
        mode[li * N_SURFACES + RATE_SURFACE] = 1 if sd > 0.0 else -1
    _saltation(tau, Y, ncol, mode, j_mode, SA, j, P, kinds, prms, omega, mu, F2[0], F2[1], work)


@njit(cache=True)
def _crossing(SA, S0, surf_mode, mode, Y, Ynew, h, K1, ks):
    """The first surface crossed over the step (index, theta), or (-1, 1.0)."""
    first, theta = -1, 1.0
    for j in range(S0.size):
        li = surf_mode[j] // N_SURFACES
        if surf_mode[j] % N_SURFACES == RATE_SURFACE and not _in_contact(mode, li):  # in contact only
            continue
        side = mode[surf_mode[j]]
        if _surface(SA, S0, j, Ynew[:, 0]) * side < 0.0:
            _dense_coefficients(h, K1, ks, ks[7][:, 0])
            th = _first_root(SA, S0, j, Y[:, 0], Ynew[:, 0], h * K1[:, 0], h * ks[5][:, 0], ks[7][:, 0], side)
            if th < theta or first < 0:
                first, theta = j, th
    return first, theta


@njit(cache=True)
def _start_mode(SA, S0, surf_mode, y, n_laws):
    """The mode of state ``y``: the side of every surface (``N_SURFACES`` entries per law)."""
    mode = np.zeros(N_SURFACES * n_laws, dtype=np.int64)
    for j in range(S0.size):
        mode[surf_mode[j]] = 1 if _surface(SA, S0, j, y) > 0.0 else -1
    return mode


@njit(cache=True)
def _record(tau, h, Y, Ynew, K1, ks, grid, gi, samples, quad, want_quad):
    """Dense samples on the grid and the quadratures over an accepted step; returns the next grid index."""
    if want_quad or gi < grid.size:
        _dense_coefficients(h, K1, ks, ks[7][:, 0])
        if want_quad:
            _quadrature(tau, h, Y, ks, K1, Y.shape[0] // 2, quad, Ynew)
        gi = _sample(tau, h, Y, Ynew, K1, ks, grid, gi, samples)
    return gi


@njit(cache=True)
def _next_first_stage(tau, Y, ncol, mode, P, kinds, prms, omega, mu, K1, ks, switched, work):
    """``K1`` of the next step: the last stage (first same as last), or a new evaluation after a switch.
    Returns False when the state is not finite."""
    if switched:
        return np.isfinite(_field(tau, Y, ncol, mode, P, kinds, prms, omega, mu, K1, work))
    K1[:, :ncol] = ks[5][:, :ncol]
    g = 0.0
    for r in range(Y.shape[0]):
        g += K1[r, 0]
    return np.isfinite(g)


@njit(cache=True)
def integrate(Y0, ncol, tau0, tau1, P, kind, prm, SA, S0, surf_mode, term, omega, mu, rtol, atol, h0,
              max_steps, grid, samples, quad, want_quad, event_taus):
    """Integrate ``Y0`` (columns ``y | Phi | z``, the first ``ncol`` used) from ``tau0`` to ``tau1`` with one
    law (``kind``, ``prm``; ``P`` from :func:`pack`).

    ``SA``, ``S0`` the law's surfaces in the state (``h = SA y + S0``), ``surf_mode`` their index in the
    law's mode vector; ``term = (gradient..., offset)`` the terminal surface (crossing below zero ends the
    run; all zero: none). Returns ``(status, Y, steps, events, h_last)``; ``samples`` (``grid`` points),
    ``quad`` (3 x n: int q, q cos, q sin dtau) and ``event_taus`` (the times of the first crossings, as many
    as it holds) are filled in place.
    """
    terms = term.reshape((1, term.size))[:1 if term[Y0.shape[0]] != 0.0 else 0]
    return integrate_laws(Y0, ncol, tau0, tau1, P, np.full(1, kind, dtype=np.int64), prm.reshape((1, prm.size)),
                          SA, S0, surf_mode, terms, omega, mu, rtol, atol, h0, max_steps, grid, samples, quad,
                          want_quad, event_taus)


@njit(cache=True)
def integrate_laws(Y0, ncol, tau0, tau1, P, kinds, prms, SA, S0, surf_mode, terms, omega, mu, rtol, atol, h0,
                   max_steps, grid, samples, quad, want_quad, event_taus):
    """:func:`integrate` with ``L`` laws: ``kinds`` ``(L,)``, ``prms`` ``(L, N_PRM)``, ``P`` from
    :func:`pack_laws`; ``surf_mode`` indexes the mode vector of ``N_SURFACES`` entries per law, and each row of
    ``terms`` ``(T, 2n + 1)`` is a terminal surface (the run ends when one goes below zero)."""
    m = Y0.shape[0]
    Y = Y0.copy()
    Ynew = np.empty_like(Y)
    K1 = np.empty_like(Y)
    ks = np.empty((8,) + Y.shape)
    F2 = np.empty((2, m, 1))
    work = np.empty((4, kinds.size))
    mode = _start_mode(SA, S0, surf_mode, Y[:, 0], kinds.size)
    tau, span = tau0, tau1 - tau0
    h = min(h0, span)
    gi = 0
    while gi < grid.size and grid[gi] <= tau0:
        samples[gi, :] = Y[:, 0]
        gi += 1
    if not np.isfinite(_field(tau, Y, ncol, mode, P, kinds, prms, omega, mu, K1, work)):
        return NONFINITE, Y, 0, 0, h
    steps, events, stuck = 0, 0, 0
    while tau < tau1:
        if steps >= max_steps or h < 1e-14 * span:
            return (MAX_STEPS if steps >= max_steps else UNDERFLOW), Y, steps, events, h
        last = tau1 - tau <= h * (1.0 + 1e-12)
        h = tau1 - tau if last else h
        _rk_step(tau, h, Y, ncol, mode, P, kinds, prms, omega, mu, K1, ks, Ynew, work)
        steps += 1
        err = _error(h, Y, Ynew, K1, ks, atol, rtol)
        if not err <= 1.0:  # rejected (or not finite)
            h *= 0.25 if not np.isfinite(err) else max(0.2, 0.9 * err ** -0.2)
            continue
        j, theta = _crossing(SA, S0, surf_mode, mode, Y, Ynew, h, K1, ks)
        h_next = h * min(5.0, max(0.2, 0.9 * max(err, 1e-10) ** -0.2))
        if j >= 0 and theta < 1.0:  # re-take the step up to the crossing
            h_next, h = h, max(theta * h, 1e-15 * span)
            _rk_step(tau, h, Y, ncol, mode, P, kinds, prms, omega, mu, K1, ks, Ynew, work)
        gi = _record(tau, h, Y, Ynew, K1, ks, grid, gi, samples, quad, want_quad)
        tau = tau + h if (not last or j >= 0) else tau1
        Y[:, :ncol] = Ynew[:, :ncol]
        if _below_terminal(terms, Y[:, 0]):
            return TERMINAL, Y, steps, events, h
        if j >= 0:
            events, stuck = _log_event(event_taus, events, tau, stuck, h <= 1e-12 * span)
            if stuck > 50:  # switching back and forth at one instant: a sliding motion
                return CHATTER, Y, steps, events, h
            _switch(tau, Y, ncol, mode, surf_mode[j], SA, j, P, kinds, prms, omega, mu, F2, work)
        if not _next_first_stage(tau, Y, ncol, mode, P, kinds, prms, omega, mu, K1, ks, j >= 0, work):
            return NONFINITE, Y, steps, events, h
        h = h_next
    while gi < grid.size:  # a grid point at tau1 lost to round-off
        samples[gi, :] = Y[:, 0]
        gi += 1
    return OK, Y, steps, events, h


@njit(cache=True)
def _below_terminal(terms, y):  # a terminal surface crossed
    for t in range(terms.shape[0]):
        if terms[t, y.size] != 0.0 and _surface_term(terms[t], y) < 0.0:
            return True
    return False


@njit(cache=True)
def _surface_term(term, y):
    m = y.size
    h = term[m]
    for k in range(m):
        h += term[k] * y[k]
    return h


def warm_up() -> None:
    """Compile the integrator for the shapes the studies use (or load it from the disk cache)."""
    n = 1
    P = pack(np.eye(n), np.eye(n), np.zeros(n), np.zeros(n), np.ones(n), np.ones(n), np.zeros(n), np.zeros(n))
    Y0 = np.zeros((2 * n, 2 * n + 2))
    Y0[:, 1:1 + 2 * n] = np.eye(2 * n)
    integrate(Y0, 2 * n + 2, 0.0, 1.0, P, 0, np.zeros(11), np.zeros((0, 2 * n)), np.zeros(0),
              np.zeros(0, dtype=np.int64), np.zeros(2 * n + 1), 1.0, 1.0, 1e-8, np.full(2 * n, 1e-10), 0.1,
              1000, np.zeros(0), np.zeros((0, 2 * n)), np.zeros((3, n)), False, np.zeros(0))
