"""Linear control tools over plain arrays, built on python-control.

State space, controllability/observability ranks, transmission zeros, LQR,
pole placement, precompensation for a reference and closed-loop poles of
``u = -K x``. Nothing here knows about maglev; :mod:`maglev.studies.guideway`
composes these with the guideway model. Bad input (non-square, singular or
indefinite weights, an uncontrollable pair, impossible pole sets) raises
:class:`~maglev.errors.DesignError` with a one-line reason.

python-control is imported on first use (:func:`_ct`): importing it loads
``scipy.signal`` and ``matplotlib.pyplot`` (about a second), which the
command line and the functions on plain arrays do not need.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np

from .errors import DesignError

if TYPE_CHECKING:
    import control

__all__ = [
    "state_space", "ranks", "zeros", "lqr_gain", "place_gain", "precompensation",
    "closed_loop_poles", "closed_loop_poles_batch", "stability_margin", "as_weight",
    "step_states", "lqr_family",
]


def _ct():
    """The python-control module, imported on first use (see the module docstring)."""
    import control

    return control


def state_space(A, B, C, D=None) -> control.StateSpace:
    """A python-control ``StateSpace`` (continuous time)."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if D is None:
        D = np.zeros((C.shape[0], B.shape[1]))
    return _ct().ss(A, B, C, D)


def ranks(A, B, C) -> tuple[int, int]:
    """Ranks of the controllability and observability matrices (``control.ctrb``, ``control.obsv``).

    The rank is taken on the matrices with each column (row) scaled to unit
    norm, because their entries span many decades (the paper's ``U_c`` spans
    ``1e-1`` to ``1e5``) and an unscaled SVD threshold would misjudge it.
    """
    Uc = np.asarray(_ct().ctrb(A, B), dtype=float)
    Uo = np.asarray(_ct().obsv(A, C), dtype=float)
    return _scaled_rank(Uc, axis=0), _scaled_rank(Uo, axis=1)


def _scaled_rank(M: np.ndarray, axis: int) -> int:
    norms = np.linalg.norm(M, axis=axis, keepdims=True)
    norms[norms == 0] = 1.0
    return int(np.linalg.matrix_rank(M / norms))


def zeros(sys: control.StateSpace) -> np.ndarray:
    """Transmission zeros, sorted by imaginary part."""
    z = np.asarray(sys.zeros(), dtype=complex)
    return z[np.argsort(z.imag)]


def as_weight(W, n: int, name: str) -> np.ndarray:
    """A symmetric ``n x n`` weight from a scalar, a diagonal (length ``n``) or a full matrix."""
    try:
        W = np.asarray(W, dtype=float)
    except (TypeError, ValueError):
        raise DesignError(f"{name} must be numbers, not {W!r}") from None
    if W.ndim == 0:
        W = np.eye(n) * float(W)
    elif W.ndim == 1:
        if W.size != n:
            raise DesignError(f"{name} as a diagonal needs {n} entries, got {W.size}")
        W = np.diag(W)
    elif W.shape != (n, n):
        raise DesignError(f"{name} must be {n}x{n}, got {W.shape[0]}x{W.shape[1]}")
    if not np.all(np.isfinite(W)):
        raise DesignError(f"{name} must be finite")
    if not np.allclose(W, W.T, rtol=1e-10, atol=1e-12 * max(1.0, np.abs(W).max())):
        raise DesignError(f"{name} must be symmetric")
    return 0.5 * (W + W.T)


def lqr_gain(A, B, Q, R) -> tuple[np.ndarray, np.ndarray]:
    """LQR gain ``K`` (``u = -K x``) and closed-loop poles for ``J = ∫ x'Qx + u'Ru dt``.

    ``Q`` must be symmetric positive semidefinite, ``R`` symmetric positive
    definite; the pair must be stabilisable and ``(A, Q)`` detectable.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n, m = B.shape
    Qm = as_weight(Q, n, "Q")
    Rm = as_weight(R, m, "R")
    eq = np.linalg.eigvalsh(Qm)
    if eq.min() < -1e-10 * max(1.0, abs(eq).max()):
        raise DesignError(f"Q must be positive semidefinite (smallest eigenvalue {eq.min():.3g})")
    er = np.linalg.eigvalsh(Rm)
    if er.min() <= 0.0:
        kind = "singular" if abs(er.min()) <= 1e-300 else "indefinite"
        raise DesignError(f"R must be positive definite; it is {kind} (smallest eigenvalue {er.min():.3g})")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            K, _, E = _ct().lqr(A, B, Qm, Rm)
    except Exception as exc:  # slycot/scipy raise several types; one line for the user
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DesignError(f"LQR has no stabilising solution for this Q, R ({msg})") from None
    K = np.asarray(K, dtype=float)
    if not np.all(np.isfinite(K)):
        raise DesignError("LQR gave a non-finite gain (is (A, Q) detectable?)")
    return K, np.asarray(E, dtype=complex)


def lqr_family(A, B, Q, R):
    """``rho -> K(rho)``: the LQR gains for ``Q`` and ``rho R`` (the LQR root locus), weights checked once.

    Each gain comes from the stable invariant subspace of the Hamiltonian ``[[A, -B (rho R)^-1 B'], [-Q, -A']]``
    (``P = X2 X1^-1``, ``K = (rho R)^-1 B' P``): about 0.3 ms for four states, where ``control.lqr`` takes
    about 10 ms. The tests pin it to :func:`lqr_gain`.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n = A.shape[0]
    lqr_gain(A, B, Q, R)  # the checks (and a stabilising solution at rho = 1)
    Qm, Rm = as_weight(Q, n, "Q"), as_weight(R, B.shape[1], "R")

    def gain(rho: float) -> np.ndarray:
        if not (np.isfinite(rho) and rho > 0):
            raise DesignError(f"the weight factor rho must be a positive number, not {rho!r}")
        Rinv = np.linalg.inv(rho * Rm)
        ham = np.block([[A, -B @ Rinv @ B.T], [-Qm, -A.T]])
        e, V = np.linalg.eig(ham)
        idx = np.argsort(e.real)[:n]
        if not np.all(e[idx].real < 0):
            raise DesignError(f"LQR has no stabilising solution at rho = {rho:g}")
        P = np.real(V[n:, idx] @ np.linalg.inv(V[:n, idx]))
        return Rinv @ B.T @ P

    return gain


def place_gain(A, B, poles) -> np.ndarray:
    """State-feedback gain that places the closed-loop poles (``control.place``).

    Complex poles must come in conjugate pairs; the number of poles must equal
    the number of states.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    try:
        p = np.asarray(poles, dtype=complex).ravel()
    except (TypeError, ValueError):
        raise DesignError(f"poles must be numbers, not {poles!r}") from None
    n = A.shape[0]
    if p.size != n:
        raise DesignError(f"need {n} poles for {n} states, got {p.size}")
    if not np.all(np.isfinite(p)):
        raise DesignError("poles must be finite")
    scale = max(1.0, float(np.abs(p).max()))
    for pk in p:
        if abs(pk.imag) > 1e-12 * scale and np.min(np.abs(p - pk.conjugate())) > 1e-9 * scale:
            raise DesignError("complex poles must come in conjugate pairs")
    p = np.where(np.abs(p.imag) <= 1e-12 * scale, p.real, p)
    if B.shape[1] == 1:
        uniq, counts = np.unique(np.round(p, 9), return_counts=True)
        if counts.max() > 1:
            raise DesignError("a single-input system cannot have a repeated closed-loop pole; separate them")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            K = _ct().place(A, B, p)
    except Exception as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DesignError(f"pole placement failed ({msg})") from None
    K = np.asarray(K, dtype=float)
    if not np.all(np.isfinite(K)):
        raise DesignError("pole placement gave a non-finite gain")
    return K


def precompensation(A, B, H) -> tuple[np.ndarray, np.ndarray]:
    """``[N; M] = [[A, B], [H, 0]]^-1 [0; 1]`` (paper eq. 31).

    For a reference ``r`` of the output ``y = H x`` the steady state is
    ``x = N r`` with input ``u = M r``; ``u = -K x + (M + K N) r`` tracks ``r``
    with zero steady-state error for any stabilising ``K``. Returns ``N`` with
    shape ``(n, p)`` and ``M`` with shape ``(m, p)``.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    H = np.atleast_2d(np.asarray(H, dtype=float))
    m, p = B.shape[1], H.shape[0]
    if m != p:
        raise DesignError(f"precompensation needs as many inputs as outputs ({m} vs {p})")
    big = np.block([[A, B], [H, np.zeros((p, m))]])
    rhs = np.vstack([np.zeros((n, p)), np.eye(p)])
    if np.linalg.cond(big) > 1e14:
        raise DesignError("precompensation impossible: the plant has a zero at s = 0")
    sol = np.linalg.solve(big, rhs)
    return sol[:n], sol[n:]


def closed_loop_poles(A, B, K) -> np.ndarray:
    """Eigenvalues of ``A - B K``, sorted by real part (slowest last)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    K = np.asarray(K, dtype=float).reshape(B.shape[1], A.shape[0])
    e = np.linalg.eigvals(A - B @ K)
    return e[np.lexsort((e.imag, e.real))]


def stability_margin(poles) -> float:
    """``-max Re(poles)``: positive for an asymptotically stable loop."""
    return float(-np.max(np.real(np.asarray(poles))))


def closed_loop_poles_batch(A, B, Ks) -> np.ndarray:
    """Eigenvalues of ``A - B K`` for many gain rows ``Ks`` (shape ``(n_gains, n)``) at once."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    if B.shape[1] != 1:
        raise DesignError("closed_loop_poles_batch handles single-input systems only")
    Ks = np.atleast_2d(np.asarray(Ks, dtype=float))
    Acl = A[None, :, :] - B[None, :, :] @ Ks[:, None, :]
    return np.linalg.eigvals(Acl)


def step_states(A, B, t, u: float = 0.0, x0=None) -> np.ndarray:
    """States (n, len(t)) of ``x' = A x + B u`` with a constant input ``u`` (``control.forced_response``)."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    t = np.asarray(t, dtype=float)
    x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
    sys = _ct().ss(A, np.asarray(B, dtype=float).reshape(n, -1), np.eye(n), np.zeros((n, 1)))
    res = _ct().forced_response(sys, T=t, U=np.full(t.size, float(u)), X0=x0)
    return np.asarray(res.states)
