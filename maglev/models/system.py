"""The description of a forced mechanical system, as models provide it and methods solve it.

``M q'' + C q' + K q + B g(W q, W q') = f_cos cos(wt) + f_sin sin(wt)``

The nonlinearity reads ``m`` inputs ``u = W q`` (and their rates
``u' = W q'``) and returns ``r`` forces that enter the equations through the
direction matrix ``B`` (``n x r``). The default, ``W = e_j^T`` and
``B = e_j``, is one scalar force ``g(q_j, q_j')`` on DOF ``j = nl_dof`` (the
magnet gap of the lift model, the Duffing oscillator). A force on a
*difference* of DOFs (the air gap ``s = z_e - z_g`` between a magnet and an
elastic beam) is ``W = B^T = e_e - e_g``; a force that depends on a current
``i = -K x`` from full-state feedback reads the DOFs the gain uses.

A model (lift suspension, Duffing oscillator, the coupled vehicle-guideway
model) builds a :class:`ForcedSystem`; the methods (harmonic balance in
:mod:`maglev.hb`, time integration in :mod:`maglev.timeint`, Floquet
stability) take it as input. Nothing here imports a method.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

# g(x, v) -> (g, dg/dx, dg/dv). Scalar form (inputs/directions None): each an array like x (dg/dv may be
# None: no velocity dependence). Vector form: x, v of shape (m, N) -> forces (r, N) and the partial
# derivatives (r, m, N) (dg/dv may be None).
NonlinearForce = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class ForcedSystem:
    """``M q'' + C q' + K q + B g(W q, W q') = f_cos cos(wt) + f_sin sin(wt)``.

    ``degree`` is the polynomial degree of ``g`` (sets the alias-free sample
    count) or ``None`` for a non-polynomial force (a generous count is used).
    ``g = None`` means the system is linear. ``inputs`` (``W``, ``m x n``) and
    ``directions`` (``B``, ``n x r``) left ``None`` mean the scalar force on
    ``nl_dof``, called with 1-D sample arrays; set either and ``g`` is called
    in the vector form (see :data:`NonlinearForce`).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    f_cos: np.ndarray
    f_sin: np.ndarray
    nl_dof: int = 0
    g: NonlinearForce | None = None
    degree: int | None = None
    dof_names: tuple[str, ...] = field(default_factory=tuple)
    inputs: np.ndarray | None = None
    directions: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.inputs is None and self.directions is None:
            return
        n = self.n
        e = np.zeros((1, n))
        e[0, self.nl_dof] = 1.0
        W = e if self.inputs is None else np.atleast_2d(np.asarray(self.inputs, dtype=float))
        B = e.T if self.directions is None else np.asarray(self.directions, dtype=float).reshape(n, -1)
        if W.shape[1] != n:
            raise ValueError(f"inputs must have {n} columns (one per DOF), not {W.shape[1]}")
        self.inputs, self.directions = W, B

    @property
    def n(self) -> int:
        return self.M.shape[0]

    @property
    def scalar(self) -> bool:
        """True for the one scalar force on ``nl_dof`` (``inputs``/``directions`` not set)."""
        return self.inputs is None

    def input_matrix(self) -> np.ndarray:
        """``W`` (``m x n``): ``e_j^T`` for the scalar force."""
        if self.inputs is not None:
            return self.inputs
        e = np.zeros((1, self.n))
        e[0, self.nl_dof] = 1.0
        return e

    def direction_matrix(self) -> np.ndarray:
        """``B`` (``n x r``): ``e_j`` for the scalar force."""
        if self.directions is not None:
            return self.directions
        return self.input_matrix().T.copy()

    def force_jacobians(self, x: np.ndarray, v: np.ndarray):
        """``(F (r, N), dF/dx (r, m, N), dF/dv (r, m, N) or None)`` in the vector form, for either form."""
        if self.scalar:
            g, gx, gv = self.g(x[0], v[0])
            return g[None], gx[None, None], None if gv is None else gv[None, None]
        return self.g(x, v)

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
