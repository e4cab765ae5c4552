"""The first-order system a time stepper integrates, built once by the model.

``y' = A y + u dF(s, r) + lift phi(t)`` with ``s = cs . y + s_r(t)`` and ``r = cr . y + r_r(t)``:

- ``A`` is the companion matrix of the passive ``M q'' + C q' + K q`` (built by the one
  :func:`maglev.models.system.companion_matrix`);
- ``dF`` is the magnet force change, a scalar function of two linear functionals of the state: ``s`` the
  gap change and ``r`` the force model's second argument (``s'`` under PD, the current deviation under
  state feedback); ``u`` carries it into the magnet's equation;
- the known inputs are the rail's offsets of the two arguments, ``s_r, r_r`` (a rough rail,
  :func:`maglev.models.coupled.rail_offsets`), and a periodic lift ``phi(t) = sin(2 pi f t)``
  along ``lift``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models.system import companion_matrix


@dataclass(frozen=True)
class FirstOrderSystem:
    """``y' = A y + u dF(s, r) + lift sin(2 pi f t)`` with ``s = cs . y + s_r``, ``r = cr . y + r_r``."""

    A: np.ndarray
    u: np.ndarray
    cs: np.ndarray
    cr: np.ndarray
    lift: np.ndarray
    lift_f: float | None
    n: int  # DOFs (the state has 2 n entries: displacements, then rates)

    @classmethod
    def of(cls, M, C, K, *, force_dof: int, mass: float, cs, cr, lift=None, lift_f: float | None = None):
        """The system of the passive matrices ``M, C, K`` with the magnet force change ``dF`` pulling DOF
        ``force_dof`` (of ``mass`` [kg]) up (``-dF / mass``), the force's arguments on the rows ``cs, cr``
        (``2 n`` each) and the lift's state row ``lift`` (zeros when ``None``)."""
        A = companion_matrix(np.asarray(M, float), np.asarray(C, float), np.asarray(K, float))
        n = A.shape[0] // 2
        u = np.zeros(2 * n)
        u[n + force_dof] = -1.0 / mass
        lift_row = np.zeros(2 * n) if lift is None else np.asarray(lift, dtype=float)
        return cls(A, u, np.asarray(cs, float), np.asarray(cr, float), lift_row, lift_f, n)

    def lift_at(self, t: np.ndarray) -> np.ndarray:
        """``sin(2 pi f t)`` at ``t`` (zeros without a periodic lift)."""
        if self.lift_f is None:
            return np.zeros(np.shape(t))
        return np.sin(2 * math.pi * self.lift_f * np.asarray(t, dtype=float))

    def rhs(self, t: float, y: np.ndarray, dF: float) -> np.ndarray:
        """``y'`` at ``(t, y)`` for a force change ``dF`` (the reference integrations call it)."""
        return self.A @ y + self.u * dF + self.lift * float(self.lift_at(t))


__all__ = ["FirstOrderSystem"]
