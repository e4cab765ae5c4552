"""Compiled harmonic-balance residual of a forced system whose nonlinearity is one gap force law (or several:
:func:`laws_residual`, a model with several magnets, each law on its own gap and current).

The system is ``M q'' + C q' + K q + b g(s, sd, i) = f`` with the gap change ``s = b.q``, its rate
``sd = b.q'`` and the current deviation ``i = cq.q + cv.q'`` (:class:`maglev.models.system.GapLaw`;
the law itself is :func:`maglev.kernels.magnet.law_value`). Unknowns: the Fourier coefficients
``[a0, cos 1..H, sin 1..H]`` of every DOF [m], stacked DOF by DOF, and ``omega`` [rad/s]; the
residual is in N. One call gives what :meth:`maglev.hb.residual.HBResidual.evaluate` does in numpy
(the linear part ``L(w) a - F`` exact in coefficient space, the force by alternating frequency-time),
with the Jacobian by the chain rule through ``s``, ``sd`` and ``i``::

    dR/dq_l  += b_k (P diag(g_s b_l + g_i cq_l) E + w P diag(g_sd b_l + g_i cv_l) E D)   (block k, l)
    dR/dw    += b_k P (g_sd sd_tau + g_i i_tau)

(``E``, ``ED`` sample the coefficients and their ``tau``-derivative, ``P`` projects samples back;
``sd_tau``, ``i_tau`` are the ``tau``-derivative parts of ``sd`` and ``i``.) It serves the scalar
force (Study A's magnet, the Duffing spring: ``b = e_j``) and the force on a difference of DOFs
(Study C's air gap) alike.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .magnet import KIND_LINEAR, N_SURFACES, law_value


@njit(cache=True)
def _linear_part(a, omega, L3, F, jacobian):
    """``R = L(w) a - F`` and, with ``jacobian``, ``L(w)`` and ``dL/dw a`` (``L3`` = ``[LK, LC, LM]``)."""
    N = a.size
    w2 = omega * omega
    R = -F.copy()
    J = np.empty((N, N)) if jacobian else np.empty((0, 0))
    Jw = np.zeros(N) if jacobian else np.empty(0)
    for r in range(N):
        acc = 0.0
        accw = 0.0
        for c in range(N):
            lk, lc, lm = L3[0, r, c], L3[1, r, c], L3[2, r, c]
            v = lk + omega * lc + w2 * lm
            acc += v * a[c]
            if jacobian:
                J[r, c] = v
                accw += (lc + 2.0 * omega * lm) * a[c]
        R[r] += acc
        if jacobian:
            Jw[r] = accw
    return R, J, Jw


@njit(cache=True)
def gap_samples(a, omega, n, E, ED, b, cq, cv):
    """Samples of ``s``, ``sd``, ``i`` and the ``tau``-derivative parts ``sd_tau``, ``i_tau`` (each ``(N,)``)."""
    m = E.shape[1]
    cb, cqv, cvv = np.zeros(m), np.zeros(m), np.zeros(m)  # coefficients of b.q, cq.q, cv.q
    for k in range(n):
        for h in range(m):
            x = a[k * m + h]
            cb[h] += b[k] * x
            cqv[h] += cq[k] * x
            cvv[h] += cv[k] * x
    Ns = E.shape[0]  # (loops, not BLAS: for these 21 x 11 products the calls cost more than the arithmetic)
    s, sd, i, sdt, it = np.empty(Ns), np.empty(Ns), np.empty(Ns), np.empty(Ns), np.empty(Ns)
    for t in range(Ns):
        xs = xsd = xi = xit = 0.0
        for h in range(m):
            e, ed = E[t, h], ED[t, h]
            xs += e * cb[h]
            xsd += ed * cb[h]
            xi += e * cqv[h]
            xit += ed * cvv[h]
        s[t], sdt[t], i[t], it[t] = xs, xsd, xi, xit
        sd[t] = omega * xsd
    for t in range(Ns):
        i[t] += omega * it[t]
    return s, sd, i, sdt, it


@njit(cache=True)
def _galerkin_block(P, E, ED, wx, wv, omega, G):
    """``G = P diag(wx) E + w P diag(wv) ED`` (``m x m``)."""
    m, Ns = P.shape[0], P.shape[1]
    Q = np.empty((Ns, m))  # diag(wx) E + w diag(wv) ED, then G = P Q with the contiguous index innermost
    for t in range(Ns):
        x, v = wx[t], omega * wv[t]
        for c in range(m):
            Q[t, c] = x * E[t, c] + v * ED[t, c]
    G[:, :] = 0.0
    for r in range(m):
        for t in range(Ns):
            p = P[r, t]
            for c in range(m):
                G[r, c] += p * Q[t, c]


@njit(cache=True)
def _project(P, g, gsd, sdt, gi, it, jacobian):
    """``P g`` and (with ``jacobian``) ``P (g_sd sd_tau + g_i i_tau)``, each ``(m,)``."""
    m, Ns = P.shape[0], P.shape[1]
    Pg, Pw = np.zeros(m), np.zeros(m)
    for h in range(m):
        acc = accw = 0.0
        for t in range(Ns):
            acc += P[h, t] * g[t]
            if jacobian:
                accw += P[h, t] * (gsd[t] * sdt[t] + gi[t] * it[t])
        Pg[h], Pw[h] = acc, accw
    return Pg, Pw


@njit(cache=True)
def gap_residual(a, omega, L3, F, n, E, ED, P, kind, prm, b, cq, cv, jacobian):
    """``(R, dR/da, dR/dw)`` of the harmonic-balance residual (see the module doc); without ``jacobian``
    the last two are empty. ``a`` ``(n m,)`` [m], ``omega`` [rad/s], ``L3`` ``(3, n m, n m)``, ``F``
    ``(n m,)`` [N], ``E``/``ED`` ``(N, m)``, ``P`` ``(m, N)``, ``kind``/``prm`` the law, ``b``, ``cq``,
    ``cv`` ``(n,)``."""
    R, J, Jw = _linear_part(a, omega, L3, F, jacobian)
    _add_law(R, J, Jw, a, omega, n, E, ED, P, kind, prm, b, cq, cv, jacobian)
    return R, J, Jw


@njit(cache=True)
def laws_residual(a, omega, L3, F, n, E, ED, P, kinds, prms, B, CQ, CV, jacobian):
    """:func:`gap_residual` of a system with ``L`` laws, each on its own gap and current (several magnets):
    ``kinds`` ``(L,)``, ``prms`` ``(L, N_PRM)``, ``B``, ``CQ``, ``CV`` ``(L, n)`` (row ``l`` law ``l``'s ``b``,
    ``cq``, ``cv``); the laws' forces add."""
    R, J, Jw = _linear_part(a, omega, L3, F, jacobian)
    for li in range(kinds.size):
        _add_law(R, J, Jw, a, omega, n, E, ED, P, kinds[li], prms[li], B[li], CQ[li], CV[li], jacobian)
    return R, J, Jw


@njit(cache=True)
def _add_law(R, J, Jw, a, omega, n, E, ED, P, kind, prm, b, cq, cv, jacobian):
    """Add one law's force (and its Jacobians) to ``R`` (``J``, ``Jw``) in place."""
    if kind == KIND_LINEAR:
        return
    m, Ns = E.shape[1], E.shape[0]
    s, sd, i, sdt, it = gap_samples(a, omega, n, E, ED, b, cq, cv)
    g, gs, gsd, gi = np.empty(Ns), np.empty(Ns), np.empty(Ns), np.empty(Ns)
    mode = np.zeros(N_SURFACES, dtype=np.int64)
    for t in range(Ns):
        g[t], gs[t], gsd[t], gi[t] = law_value(kind, prm, s[t], sd[t], i[t], mode)
    Pg, Pw = _project(P, g, gsd, sdt, gi, it, jacobian)
    for k in range(n):
        if b[k] != 0.0:
            for h in range(m):
                R[k * m + h] += b[k] * Pg[h]
                if jacobian:
                    Jw[k * m + h] += b[k] * Pw[h]
    if not jacobian:
        return
    G = np.empty((m, m))
    for col in range(n):
        if b[col] == 0.0 and cq[col] == 0.0 and cv[col] == 0.0:
            continue
        _galerkin_block(P, E, ED, gs * b[col] + gi * cq[col], gsd * b[col] + gi * cv[col], omega, G)
        for k in range(n):
            if b[k] != 0.0:
                J[k * m:(k + 1) * m, col * m:(col + 1) * m] += b[k] * G


def warm_up() -> None:
    """Compile the residual (or load it from the disk cache)."""
    E, one = np.ones((3, 1)), np.ones(1)
    gap_residual(np.zeros(1), 1.0, np.zeros((3, 1, 1)), np.zeros(1), 1, E, E, np.full((1, 3), 1 / 3), 1,
                 np.ones(11), one, one, one, True)
    laws_residual(np.zeros(1), 1.0, np.zeros((3, 1, 1)), np.zeros(1), 1, E, E, np.full((1, 3), 1 / 3),
                  np.ones(1, dtype=np.int64), np.ones((1, 11)), np.ones((1, 1)), np.ones((1, 1)), np.ones((1, 1)),
                  True)
