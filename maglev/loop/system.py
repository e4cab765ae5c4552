"""A state-feedback loop broken at the plant input: ``x' = A x + B u``, ``u = -K x``.

Every controller of the studies is written this way: Study B's full-state feedback ``u' = -K x`` directly,
Study A's and Study C's PD law ``i = kp s + kd s'`` as ``K = -(kp e_s + kd e_s')`` on the plant's states (the
gap and its rate are states), Study C's state feedback as ``K`` on the coupled model's states. Breaking the
loop at ``u`` gives the return ratio ``L(s) = K (sI - A)^-1 B``; the closed loop with the loop gain multiplied
by ``k`` is ``A - k B K``. ``H`` is the output that the step specifications and the Gang of Four use (the gap).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..models.system import companion_matrix


@dataclass(frozen=True)
class Loop:
    """A single-input state-feedback loop: plant ``(A, B)``, gain ``K`` (``u = -K x``), output ``y = H x``."""

    A: np.ndarray  #: (n, n) plant matrix (deviations about the operating point)
    B: np.ndarray  #: (n, 1) input column
    K: np.ndarray  #: (n,) feedback row, u = -K x
    H: np.ndarray  #: (n,) output row (the gap)
    input_name: str = "u"
    input_unit: str = "A"
    output_unit: str = "m"
    where: str = "plant input"  #: where the loop is broken (text for results)

    def __post_init__(self) -> None:
        A = np.atleast_2d(np.asarray(self.A, dtype=float))
        n = A.shape[0]
        if A.shape != (n, n):
            raise ParameterError(f"the plant matrix must be square, not {A.shape[0]}x{A.shape[1]}")
        B = np.asarray(self.B, dtype=float).reshape(n, 1)
        K = np.asarray(self.K, dtype=float).ravel()
        H = np.asarray(self.H, dtype=float).ravel()
        if K.size != n or H.size != n:
            raise ParameterError(f"the gain and output rows need {n} entries, got {K.size} and {H.size}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(K))):
            raise ParameterError("the loop's matrices and gain must be finite")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "H", H)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    def closed(self, k: float = 1.0) -> np.ndarray:
        """``A - k B K``: the closed loop with the loop gain multiplied by ``k``."""
        return self.A - k * self.B @ self.K[None, :]

    def poles(self, k: float = 1.0) -> np.ndarray:
        """Closed-loop eigenvalues at ``k K``, sorted by real part then imaginary part."""
        e = np.linalg.eigvals(self.closed(k))
        return e[np.lexsort((e.imag, e.real))]

    def stable(self, k: float = 1.0) -> bool:
        return bool(np.max(self.poles(k).real) < 0.0)

    def open_loop_poles(self) -> np.ndarray:
        e = np.linalg.eigvals(self.A)
        return e[np.lexsort((e.imag, e.real))]

    def return_ratio(self, omega) -> np.ndarray:
        """``L(j omega) = K (j omega I - A)^-1 B`` on a grid of angular frequencies [rad/s]."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        X = _resolvent(self.A, self.B[:, 0], w)
        return X @ self.K

    def plant_output(self, omega) -> np.ndarray:
        """``P(j omega) = H (j omega I - A)^-1 B``: input to output, the loop open."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        return _resolvent(self.A, self.B[:, 0], w) @ self.H

    def frequency_range(self) -> tuple[float, float]:
        """A band of angular frequencies [rad/s] that holds every pole of the open and the closed loop."""
        mags = np.abs(np.concatenate([np.linalg.eigvals(self.A), np.linalg.eigvals(self.closed())]))
        mags = mags[mags > 1e-9]
        lo = float(mags.min()) if mags.size else 1.0
        hi = float(mags.max()) if mags.size else 1.0
        return lo / 100.0, hi * 100.0

    def grid(self, points: int = 600) -> np.ndarray:
        lo, hi = self.frequency_range()
        return np.logspace(np.log10(lo), np.log10(hi), points)


def mechanical_loop(M, C, K, b, gain: float, cq, cv, **names) -> Loop:
    """The loop of ``M q'' + C q' + K q + b dF = 0`` with ``dF = gain * i`` and the current law
    ``i = cq . q + cv . q'``: states ``(q, q')``, ``A`` the companion matrix of the open loop (the magnet's
    negative stiffness in ``K``), ``B = (0, -M^-1 b gain)``, ``K_loop = -(cq, cv)`` and the output ``b . q``."""
    M = np.asarray(M, dtype=float)
    b = np.asarray(b, dtype=float)
    B = np.r_[np.zeros(b.size), -np.linalg.solve(M, b) * float(gain)]
    return Loop(companion_matrix(M, C, K), B, -np.r_[cq, cv], np.r_[b, np.zeros(b.size)], **names)


def _resolvent(A: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rows ``((j w_k I - A)^-1 b)`` for every ``w_k`` (one batched solve)."""
    n = A.shape[0]
    M = 1j * w[:, None, None] * np.eye(n)[None, :, :] - A[None, :, :]
    rhs = np.broadcast_to(b.astype(complex), (w.size, n))[..., None]
    return np.linalg.solve(M, rhs)[..., 0]
