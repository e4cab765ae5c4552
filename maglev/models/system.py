"""The description of a forced mechanical system, as models provide it and methods solve it.

``M q'' + C q' + K q + e_j g(q_j, q_j') = f_cos cos(wt) + f_sin sin(wt)``

A model (lift suspension, Duffing oscillator) builds a :class:`ForcedSystem`;
the methods (harmonic balance in :mod:`maglev.hb`, time integration in
:mod:`maglev.timeint`, Floquet stability) take it as input. Nothing here
imports a method.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

# g(x, v) -> (g, dg/dx, dg/dv), each an array like x (dg/dv may be None: no velocity dependence)
NonlinearForce = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class ForcedSystem:
    """``M q'' + C q' + K q + e_j g(q_j, q_j') = f_cos cos(wt) + f_sin sin(wt)``.

    ``degree`` is the polynomial degree of ``g`` (sets the alias-free sample
    count) or ``None`` for a non-polynomial force (a generous count is used).
    ``g = None`` means the system is linear.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    f_cos: np.ndarray
    f_sin: np.ndarray
    nl_dof: int = 0
    g: Optional[NonlinearForce] = None
    degree: Optional[int] = None
    dof_names: tuple[str, ...] = field(default_factory=tuple)

    @property
    def n(self) -> int:
        return self.M.shape[0]

    def first_order(self) -> np.ndarray:
        """The linear part as a first-order state matrix ``[[0, I], [-M^-1 K, -M^-1 C]]`` (state ``(q, q')``)."""
        return companion_matrix(self.M, self.C, self.K)


def companion_matrix(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """``[[0, I], [-M^-1 K, -M^-1 C]]``: the one place the companion state matrix is built."""
    n = M.shape[0]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(M, K)
    A[n:, n:] = -np.linalg.solve(M, C)
    return A
