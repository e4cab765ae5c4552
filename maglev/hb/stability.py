"""Stability of harmonic-balance solutions: Floquet multipliers (default) and Hill's method.

Default (:func:`floquet_stability`): the monodromy matrix of the variational
equations about the HB orbit, integrated over one period by the fourth-order
commutator-free Magnus method (Blanes & Moan 2006: per step two matrix
exponentials of the Jacobian sampled at the Gauss nodes); the exponentials
treat the stiff linear part exactly, so the 8e7 N/m primary spring needs no
small steps. The state is balanced by a diagonal similarity (positions
against velocities). The exponents of all sub-intervals are formed in one
call (compiled, :func:`maglev.kernels.floquet.gap_exponents`, for a force
given as a gap law, as every study's is; one batched numpy product for a force
given as a Python function), and their exponentials (Taylor, scaling and
squaring) and ordered product are one compiled kernel
(:func:`maglev.kernels.floquet.monodromy_product`; :func:`expm_batched` is the
same exponential in numpy). Tests compare it with a monodromy matrix from
adaptive time integration, and the compiled route with the numpy one.

Alternative (:func:`hill_stability`, for comparison; the studies use the
Floquet route), Hill's method. It agrees with the Floquet route on the
Duffing oscillator (tested) but its eigenvalue selection is fragile for the
lift model, whose stiff magnet modes (~40-270 Hz) lie far above H times the
forcing frequency:

A perturbation ``e^{lambda t} p(t)`` (``p`` periodic) of the orbit satisfies
the quadratic eigenproblem ``(lambda^2 D2 + lambda D1 + J) p = 0`` in
coefficient space, where ``J`` is the HB Jacobian, ``D2 = kron(M, I)`` and
``D1 = kron(C, I) + 2 w kron(M, D) + Galerkin(g_v)``. Its ``2n(2H+1)``
eigenvalues come in families ``lambda + i k w``; only ``2n`` are Floquet
exponents: those whose eigenvectors are centred on the lowest harmonics
(see :func:`select_exponents`). The multipliers are ``exp(lambda T)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dgeev as _dgeev

from ..kernels.floquet import _RENORMALISE, TAYLOR, gap_exponents, monodromy_product
from ..kernels.switch import compiled
from ..models.system import companion_matrix
from .basis import derivative_matrix
from .residual import HBResidual

STABILITY_TOL = 1e-7  # |multiplier| may exceed 1 by this much and still count as stable (fold points)


FLOQUET_STEPS = 64
REFINE_BAND = (0.8, 1.25)  # |multiplier| range where the decision is refined with 4x the steps
REFINE_STEPS = 256


@dataclass
class FloquetResult:
    """Floquet exponents and multipliers of a periodic orbit, and its stability."""

    exponents: np.ndarray  # (2n,) complex Floquet exponents [1/s]
    multipliers: np.ndarray  # (2n,) complex Floquet multipliers
    stable: bool
    max_abs_multiplier: float


class StabilityCache:
    """What the stability routines keep between calls for one :class:`HBResidual`: the Gauss-node grids
    of the Magnus monodromy (per step count) and the constant parts of Hill's matrix. The caller owns it
    (one per residual); without one, each call builds what it needs."""

    def __init__(self, res: HBResidual):
        self.res = res
        self.grids: dict[int, tuple] = {}
        self.hill_parts: tuple | None = None


def _cache(res: HBResidual, cache: StabilityCache | None) -> StabilityCache:
    if cache is None or cache.res is not res:
        return StabilityCache(res)
    return cache


def _hill_parts(res: HBResidual, cache: StabilityCache | None = None):
    """Constant parts of Hill's matrix."""
    cache = _cache(res, cache)
    if cache.hill_parts is None:
        sysm = res.system
        eye = np.eye(res.m)
        Minv = np.kron(np.linalg.inv(sysm.M), eye)
        D1c = np.kron(sysm.C, eye)
        D1m = 2.0 * np.kron(sysm.M, res.basis.D)
        cache.hill_parts = (Minv, D1c, D1m, np.eye(res.size))
    return cache.hill_parts


def hill_matrix(res: HBResidual, a: np.ndarray, omega: float, J: np.ndarray | None = None,
                cache: StabilityCache | None = None) -> np.ndarray:
    """First-order companion matrix of Hill's quadratic eigenproblem."""
    Minv, D1c, D1m, eye = _hill_parts(res, cache)
    if J is None:
        _, J, _ = res.evaluate(a, omega)
    D1 = D1c + omega * D1m
    if res.scalar:
        nl = res.nonlinear_samples(a, omega)
        if nl is not None and nl[4] is not None:
            gv = nl[4]
            b = res.basis
            D1[res.sl, res.sl] += b.P @ (gv[:, None] * b.E)
    else:
        blocks = res.nonlinear_blocks(a, omega)
        if blocks is not None and blocks[1] is not None:
            D1 += blocks[1]
    N = res.size
    A = np.zeros((2 * N, 2 * N))
    A[:N, N:] = eye
    A[N:, :N] = -Minv @ J
    A[N:, N:] = -Minv @ D1
    return A


def averaged_exponents(res: HBResidual, a: np.ndarray, omega: float) -> np.ndarray:
    """Eigenvalues of the linearisation with time-averaged nonlinear stiffness and damping."""
    sysm = res.system
    K = sysm.K.astype(float).copy()
    C = sysm.C.astype(float).copy()
    if sysm.g is not None:
        x, xt = res.input_samples(a)
        _, Fx, Fv = sysm.force_jacobians(x, omega * xt)
        B, W = res._B, res._W
        K += B @ Fx.mean(axis=-1) @ W
        if Fv is not None:
            C += B @ Fv.mean(axis=-1) @ W
    return np.linalg.eigvals(companion_matrix(sysm.M, C, K))


def select_exponents(lam: np.ndarray, vecs: np.ndarray, res: HBResidual, count: int, omega: float) -> np.ndarray:
    """Pick ``count`` Floquet exponents among Hill eigenvalues (eigenvector centring criterion).

    The eigenvector of the central member of a family ``lambda + ikw`` has
    its weight in the lowest harmonics; shifted members and truncation
    artefacts are pushed towards harmonic ``H``. For every eigenvector the
    mean harmonic index of its position part is computed and the ``count``
    smallest are kept (Lazarus & Thomas 2010), one per family: once a value
    is chosen, the other members of its family are excluded (a mode that the
    nonlinearity barely touches has exact copies at every harmonic shift).
    """
    n, m, H = res.n, res.m, res.H
    P = np.abs(vecs[: n * m, :]) ** 2  # (n m, 2N)
    P = P.reshape(n, m, -1).sum(axis=0)  # (m, 2N): weight per coefficient
    w = np.empty((H + 1, P.shape[1]))
    w[0] = P[0]
    w[1:] = P[1 : H + 1] + P[H + 1 :]
    k = np.arange(H + 1)[:, None]
    centre = (k * w).sum(axis=0) / np.maximum(w.sum(axis=0), 1e-300)
    order = np.argsort(centre + 1e-9 * np.abs(lam.imag), kind="stable")
    chosen: list[int] = []
    used = np.zeros(lam.size, bool)
    for i in order:
        if used[i]:
            continue
        chosen.append(int(i))
        if len(chosen) == count:
            break
        if omega:
            # exclude the rest of this family (lambda + i k w): uncoupled modes have exact duplicates
            li = lam[i]
            kk = (lam.imag - li.imag) / omega
            tol = 0.05 * omega + 1e-3 * abs(li)
            used |= (np.abs(kk - np.round(kk)) < 0.1) & (np.abs(lam.real - li.real) < tol)
        used[i] = True
    return lam[np.array(chosen, dtype=int)]


def hill_stability(res: HBResidual, a: np.ndarray, omega: float, J: np.ndarray | None = None,
                   cache: StabilityCache | None = None) -> FloquetResult:
    """Floquet exponents and multipliers of the periodic solution ``a`` at ``omega``."""
    A = hill_matrix(res, a, omega, J, cache)
    n2 = 2 * res.n
    if not np.all(np.isfinite(A)):
        nan = np.full(n2, np.nan + 0j)
        return FloquetResult(nan, nan, False, float("nan"))
    lam, vecs = np.linalg.eig(A)
    exps = select_exponents(lam, vecs, res, n2, omega)
    T = 2.0 * np.pi / omega
    with np.errstate(over="ignore", under="ignore"):
        mult = np.exp(exps * T)
    mx = float(np.max(np.abs(mult)))
    stable = bool(np.max(exps.real) * T < STABILITY_TOL)
    return FloquetResult(exps, mult, stable, mx)


def floquet_stability(res: HBResidual, a: np.ndarray, omega: float, steps: int | None = None,
                      cache: StabilityCache | None = None) -> FloquetResult:
    """Floquet multipliers of the HB orbit ``a`` from a piecewise-exponential monodromy matrix.

    Fourth-order commutator-free Magnus integrator (two exponentials per step
    at the Gauss nodes), vectorised over the steps of one period. With
    ``steps=None`` it uses :data:`FLOQUET_STEPS` and repeats with
    :data:`REFINE_STEPS` when the largest multiplier lies in
    :data:`REFINE_BAND`, where the stable/unstable decision is sensitive, and
    half the steps give a visibly different answer (strongly nonlinear orbits
    near folds need the finer grid).
    """
    cache = _cache(res, cache)
    if steps is None:
        r = _floquet(res, a, omega, FLOQUET_STEPS, cache)
        if REFINE_BAND[0] < r.max_abs_multiplier < REFINE_BAND[1]:
            coarse = _floquet(res, a, omega, FLOQUET_STEPS // 2, cache)
            if abs(coarse.max_abs_multiplier - r.max_abs_multiplier) > 1e-4:
                r = _floquet(res, a, omega, REFINE_STEPS, cache)
        return r
    return _floquet(res, a, omega, int(steps), cache)


def _floquet_grid(res: HBResidual, steps: int, owner: StabilityCache):
    """Per step count (kept in ``owner``): Gauss nodes' trig tables and the linear state matrix."""
    cache = owner.grids
    gap = res.system.law is not None and compiled()  # the compiled route's grid, or the numpy route's
    key = steps if gap else (steps, "numpy")
    grid = cache.get(key)
    if grid is None:
        sysm = res.system
        r3 = math.sqrt(3.0) / 6.0
        nodes = np.concatenate([(np.arange(steps) + 0.5 - r3), (np.arange(steps) + 0.5 + r3)]) / steps
        kt = np.outer(2.0 * np.pi * nodes, np.arange(1, res.H + 1))
        G = np.hstack([np.ones((2 * steps, 1)), np.cos(kt), np.sin(kt)])  # samples of [1, cos, sin]
        A0 = sysm.first_order()
        if gap:
            grid = cache[key] = _gap_grid(sysm, A0, G, res.H)
            return grid
        if not sysm.scalar:
            grid = cache[key] = _vector_grid(sysm, A0, G, res.H)
            return grid
        mj = np.linalg.inv(sysm.M)[:, sysm.nl_dof]
        # diagonal similarity D^-1 A D balancing positions against velocities: the multipliers are
        # unchanged, the exponentials' norms (and so the squarings) drop by ~100x for the lift model
        W = _balance(A0)
        j = sysm.nl_dof
        n = sysm.n
        mjw = np.stack([mj * W[n:, j], mj * W[n:, n + j]], axis=1)  # (n, 2): columns j and n + j
        # flattened: exponent / dt = A0h + wx Qx + wv Qv with the two varying columns in Q (2, 4 n^2)
        N2 = 2 * n
        Q = np.zeros((2, N2, N2))
        Q[0, n:, j] = -mjw[:, 0]
        Q[1, n:, n + j] = -mjw[:, 1]
        GG = np.concatenate([G, G @ derivative_matrix(res.H)])  # samples of x and x' / omega from the coefficients
        grid = cache[key] = (GG, A0 * W, mjw, (0.5 * A0 * W).ravel(), Q.reshape(2, N2 * N2))
    return grid


def _balance(A0: np.ndarray) -> np.ndarray:
    """The entrywise factors ``W`` of the diagonal similarity ``D^-1 A0 D = A0 * W`` that balances ``A0``."""
    from scipy.linalg import matrix_balance

    _, (sc, _) = matrix_balance(A0, permute=False, separate=True)
    return sc[None, :] / sc[:, None]


def _gap_grid(sysm, A0: np.ndarray, G: np.ndarray, H: int):
    """The Floquet grid of a gap-law force (:func:`maglev.kernels.floquet.gap_exponents`): node samples
    ``[G; G D]``, half the balanced ``A0`` (flattened), ``u = [0; M^-1 b]`` and the balance ``W``."""
    W = _balance(A0)
    u = np.concatenate([np.zeros(sysm.n), np.linalg.solve(sysm.M, sysm.law.b)])
    GG = np.ascontiguousarray(np.concatenate([G, G @ derivative_matrix(H)]))
    return GG, np.ascontiguousarray((0.5 * A0 * W).ravel()), u, np.ascontiguousarray(W)


def _monodromy_gap(res: HBResidual, a: np.ndarray, omega: float, steps: int, cache: StabilityCache):
    """:func:`_monodromy` for a force given as a compiled gap law: the exponents are compiled as well."""
    GG, A0h, u, W = _floquet_grid(res, steps, cache)
    T = 2.0 * np.pi / omega
    X, finite = gap_exponents(np.ascontiguousarray(a, dtype=float), float(omega), T / steps, GG,
                              *res.law_operands, A0h, u, W)
    if not finite:
        return None
    return monodromy_product(X, 2 * res.n, TAYLOR)


def monodromy_matrix(res: HBResidual, a: np.ndarray, omega: float, steps: int = FLOQUET_STEPS,
                     cache: StabilityCache | None = None) -> np.ndarray | None:
    """The monodromy matrix of the HB orbit ``a`` in the state ``(q, q')``, from ``t = 0`` over one period
    (the Magnus product :func:`floquet_stability` takes its multipliers from, unbalanced); ``None`` for a
    force that is not a compiled gap law, or an orbit that is not finite."""
    if res.system.law is None or not compiled():
        return None
    cache = _cache(res, cache)
    m = _monodromy_gap(res, a, omega, steps, cache)
    if m is None or not math.isfinite(float(np.abs(m[0]).max())) or m[1] > 700.0:
        return None
    W = _floquet_grid(res, steps, cache)[3]  # Phi_balanced = D^-1 Phi D with D^-1 A0 D = A0 * W
    return m[0] / W * math.exp(m[1])


def _floquet(res: HBResidual, a: np.ndarray, omega: float, steps: int, cache: StabilityCache) -> FloquetResult:
    n = res.system.n
    m = _monodromy(res, a, omega, steps, cache)
    if m is None:
        nan = np.full(2 * n, np.nan + 0j)
        return FloquetResult(nan, nan, False, float("nan"))
    return _multipliers(m[0], m[1], 2.0 * np.pi / omega, n)


def _monodromy(res: HBResidual, a: np.ndarray, omega: float, steps: int, cache: StabilityCache):
    """``(Phi, logscale)``: the balanced monodromy matrix ``exp(logscale) Phi`` (None if the orbit is not finite)."""
    sysm = res.system
    n2 = 2 * sysm.n
    T = 2.0 * np.pi / omega
    if sysm.law is not None and compiled():
        return _monodromy_gap(res, a, omega, steps, cache)
    if not sysm.scalar:
        return _monodromy_vector(res, a, omega, steps, cache)
    G, _, _, A0h, Q = _floquet_grid(res, steps, cache)
    dt = T / steps
    # per step the exponents dt (b1 A1 + b2 A2) and dt (b2 A1 + b1 A2), A_i = A(t_i) at the Gauss nodes;
    # A(t) = A0 - e_v(mj) (g_x e_j + g_v e_{n+j})^T, so only columns j and n + j vary (b1 + b2 = 1/2)
    if sysm.g is not None:
        xx = G @ a[res.sl]
        s2 = 2 * steps
        _, gx, gv = sysm.g(xx[:s2], omega * xx[s2:])
        gg = np.empty((2, 2, steps))  # (g_x | g_v, first | second Gauss node, step)
        gg[0] = np.reshape(gx, (2, steps))
        if gv is None:
            gg[1] = 0.0
        else:
            gg[1] = np.reshape(gv, (2, steps))
        w = (_GAUSS_MIX @ gg).reshape(2, 2 * steps)  # (g_x | g_v, exponential): the weighted node values
        if not math.isfinite(float(np.abs(w).max())):
            return None
        X = w.T @ Q
        X += A0h
    else:
        X = np.broadcast_to(A0h, (2 * steps, A0h.size)).copy()
    X *= dt
    return _product(X, n2)  # per step: first exp(dt(b1 A1 + b2 A2)), then the other


def _vector_grid(sysm, A0: np.ndarray, G: np.ndarray, H: int):
    """The Floquet grid of the vector-form force: Gauss-node samples, ``W``, and the flattened directions.

    ``A(t) = A0 - sum_{r,p} [0; M^-1 B_r] (dF_r/du_p W_p, dF_r/du'_p W_p)``: each product
    ``(M^-1 B_r) W_p^T`` placed in the position or the velocity columns is one row of ``Q``
    (flattened, balanced), so that the exponents of all steps are one product ``w Q``.
    """
    Wsc = _balance(A0)
    MB = np.linalg.solve(sysm.M, sysm.direction_matrix())  # (n, r)
    W = sysm.input_matrix()  # (m, n)
    n = sysm.n
    r, m = MB.shape[1], W.shape[0]
    Q = np.zeros((2, r, m, 2 * n, 2 * n))
    for k in range(2):
        for i in range(r):
            for p in range(m):
                Q[k, i, p, n:, k * n:(k + 1) * n] = -np.outer(MB[:, i], W[p]) * Wsc[n:, k * n:(k + 1) * n]
    GG = np.concatenate([G, G @ derivative_matrix(H)])
    return GG, W, (0.5 * A0 * Wsc).ravel(), Q.reshape(2 * r * m, 4 * n * n)


def _monodromy_vector(res: HBResidual, a: np.ndarray, omega: float, steps: int, cache: StabilityCache):
    """:func:`_monodromy` for the vector-form force (the varying part of the Jacobian is ``w Q``)."""
    sysm = res.system
    n = sysm.n
    T = 2.0 * np.pi / omega
    GG, W, A0h, Q = _floquet_grid(res, steps, cache)
    s2 = 2 * steps
    if sysm.g is not None:
        xx = (W @ a.reshape(n, res.m)) @ GG.T  # (m, 4 steps): inputs at the nodes, then their rates / omega
        _, Fx, Fv = sysm.force_jacobians(xx[:, :s2], omega * xx[:, s2:])
        if Fv is None:
            Fv = np.zeros_like(Fx)
        F = np.stack([Fx, Fv]).reshape(-1, 2, steps)  # (2 r m, Gauss node, step)
        w = (_GAUSS_MIX @ F).reshape(F.shape[0], s2)  # (2 r m, exponential)
        if not math.isfinite(float(np.abs(w).max())):
            return None
        X = w.T @ Q
        X += A0h
    else:
        X = np.broadcast_to(A0h, (s2, A0h.size)).copy()
    X *= T / steps
    return _product(X, 2 * n)


def _product(X: np.ndarray, n: int):
    """``(Phi, logscale)`` of the steps' exponents ``X`` (:func:`maglev.kernels.floquet.monodromy_product`),
    compiled, or in numpy on the Python route (:mod:`maglev.kernels.switch`): :func:`expm_batched` and the
    ordered product, rescaled as the kernel does."""
    if compiled():
        return monodromy_product(X, n, TAYLOR)
    steps = X.shape[0] // 2
    E = expm_batched(X.reshape(2 * steps, n, n))
    if not np.all(np.isfinite(E)):
        return np.full((n, n), np.nan), 0.0
    S = E[steps:] @ E[:steps]
    Phi, logscale = np.eye(n), 0.0
    for k in range(steps):
        Phi = S[k] @ Phi
        big = float(np.abs(Phi).max())
        if big > _RENORMALISE:
            logscale += math.log(big)
            Phi /= big
    return Phi, logscale


_R3 = math.sqrt(3.0) / 6.0
_GAUSS_MIX = np.array([[0.25 + _R3, 0.25 - _R3], [0.25 - _R3, 0.25 + _R3]])  # rows: the two exponents of a step


_TAYLOR_BLOCKS = TAYLOR[1:].reshape(4, 4)  # row i: coefficients of Y^1..Y^4 in block i (times Y^(4i))


def expm_batched(X: np.ndarray) -> np.ndarray:
    """``exp`` of a stack of small matrices ``(N, n, n)``: degree-16 Taylor with scaling and squaring.

    The stack is scaled to 1-norm <= 1 (where the truncation error
    ``1/17!`` is below round-off) and the polynomial is evaluated by
    Paterson-Stockmeyer (six batched products, no linear solve: a batched
    solve of small matrices costs ~20 products in numpy), then squared back.
    """
    X = np.asarray(X, dtype=float)
    N, n = X.shape[0], X.shape[-1]
    if N == 0:
        return X.copy()
    return _expm_flat(X.reshape(N, n * n), n)


_COLSUM: dict[int, np.ndarray] = {}


def _expm_flat(Xf: np.ndarray, n: int) -> np.ndarray:
    """:func:`expm_batched` of a stack given flattened ``(N, n*n)`` (row-major); returns ``(N, n, n)``."""
    N = Xf.shape[0]
    S = _COLSUM.get(n)
    if S is None:
        S = _COLSUM[n] = np.tile(np.eye(n), (n, 1))  # flattened entry (r, c) -> column c
    nrm = float((np.abs(Xf) @ S).max())  # largest column sum over the stack
    if not math.isfinite(nrm):
        return np.full((N, n, n), np.nan)
    sq = max(0, int(math.ceil(math.log2(nrm)))) if nrm > 1.0 else 0
    Y = (Xf * (0.5**sq) if sq else Xf).reshape(N, n, n)
    Pw = np.empty((4, N, n, n))  # Y, Y^2, Y^3, Y^4
    Pw[0] = Y
    np.matmul(Y, Y, out=Pw[1])
    np.matmul(Pw[1], Y, out=Pw[2])
    np.matmul(Pw[1], Pw[1], out=Pw[3])
    Y4 = Pw[3]
    # exp(Y) ~ I + sum_i Y4^i B_i with B_i = sum_k c_(4i+k) Y^k, k = 1..4 (Horner in Y4; the identity added once)
    B = (_TAYLOR_BLOCKS @ Pw.reshape(4, -1)).reshape(4, N, n, n)
    E = B[3]
    for i in (2, 1, 0):
        E = E @ Y4
        E += B[i]
    E.reshape(N, n * n)[:, :: n + 1] += 1.0
    for _ in range(sq):
        E = E @ E
    return E


def multipliers_of(Phi: np.ndarray, T: float) -> FloquetResult:
    """Floquet exponents and multipliers from a monodromy matrix ``Phi`` over the period ``T``."""
    return _multipliers(np.asarray(Phi, dtype=float), 0.0, T, Phi.shape[0] // 2)


def _multipliers(Phi: np.ndarray, logscale: float, T: float, n: int) -> FloquetResult:
    if not math.isfinite(float(Phi.sum())):  # (a NaN or an inf entry makes the sum NaN or inf)
        nan = np.full(2 * n, np.nan + 0j)
        return FloquetResult(nan, nan, False, float("nan"))
    wr, wi, _, _, info = _dgeev(Phi, compute_vl=0, compute_vr=0)  # LAPACK geev as np.linalg.eigvals, less overhead
    if info != 0:
        mu = np.linalg.eigvals(Phi).astype(complex)  # (raises LinAlgError as before)
    else:
        mu = wr + 1j * wi
    a = np.abs(mu)
    order = np.argsort(-a)
    mu, a = mu[order], a[order]
    if a[-1] > 0.0 and logscale < 700.0 and logscale + math.log(a[0]) < 700.0:
        # no zero multiplier, no overflow: no floating-point warnings to silence (numpy's errstate is slow), and
        # the largest real part of the exponents is that of the largest |mu| (sorted)
        exps = (np.log(mu) + logscale) / T
        top = math.log(a[0]) + logscale
        return FloquetResult(exps, mu * math.exp(logscale), bool(top < STABILITY_TOL), float(a[0] * math.exp(logscale)))
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        exps = (np.log(mu) + logscale) / T
        mult = mu * math.exp(min(logscale, 700.0)) if logscale < 700 else np.where(mu != 0, np.inf, 0.0)
    return FloquetResult(exps, mult, bool(np.max(exps.real) * T < STABILITY_TOL), float(np.max(np.abs(mult))))
