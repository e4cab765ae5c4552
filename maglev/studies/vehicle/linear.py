"""The linearised car's transfer functions: from the rail under every magnet, and from the periodic lift.

Magnet ``k`` at ``x_k`` (forward of the body's centre) meets the rail ``x_k / v`` before the centre does,
so per unit rail displacement ``Z_r e^(j omega t)`` at the centre it sees ``Z_r e^(j omega x_k / v)``. Its
linearised force ``mu1 s + mu2 r`` with ``s = b_k . q - z_r`` moves the car with
``sum_k b_k (mu1,k + mu2,k rho(omega)) e^(j omega x_k / v)`` (``rho = j omega`` under PD, ``f1 + j omega f2``
under state feedback, as in :mod:`maglev.studies.ride.model`). One solve per frequency gives every DOF;
the body's acceleration at ``x`` is ``-omega^2 (z_b + x theta)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ...models.vehicle import (
    DofMap,
    VehicleParams,
    current_rows,
    gap_rows,
    lift_loads,
    linear_matrices,
    magnet_forces,
    require_stable_equilibrium,
)

#: where the ride is judged: the body's front end, its centre and its rear end
POSITIONS = ("front", "centre", "rear")


@dataclass(frozen=True)
class VehicleLinear:
    """The linearised car at speed ``params.v`` (rigid or flexible guideway; the flexible one frozen in place)."""

    params: VehicleParams

    def __post_init__(self) -> None:
        require_stable_equilibrium(self.params)

    @cached_property
    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return linear_matrices(self.params)

    @cached_property
    def dofs(self) -> DofMap:
        return DofMap(self.params.layout)

    @cached_property
    def mu(self) -> np.ndarray:
        """``(n_magnets, 2)``: every magnet's ``mu1`` [N/m], ``mu2`` [N s/m or N/A]."""
        return np.array([mf.mu[:2] for mf in magnet_forces(self.params, "linear")])

    @property
    def x_magnets(self) -> np.ndarray:
        return self.params.layout.x_magnets.ravel()

    def position(self, name: str) -> float:
        """``x`` [m] of a ride position (:data:`POSITIONS`)."""
        half = 0.5 * self.params.body_length
        return {"front": half, "centre": 0.0, "rear": -half}[name]

    def rail_gain(self, w: np.ndarray) -> np.ndarray:
        p = self.params
        return 1j * w if p.controller == "pd" else p.f1 + 1j * w * p.f2

    def _current_gain(self, w: np.ndarray) -> np.ndarray:
        """The current deviation per unit rail displacement under the magnet (holding the car still)."""
        p = self.params
        return -(p.kp + 1j * w * p.kd) if p.controller == "pd" else -(p.f1 + 1j * w * p.f2)

    def delays(self, w: np.ndarray) -> np.ndarray:
        """``(len(w), n_magnets)``: ``e^(j omega x_k / v)``, the rail under each magnet against the centre's."""
        return np.exp(1j * np.outer(w, self.x_magnets) / float(self.params.v))

    def _solve(self, w: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        M, C, K = self.matrices
        Z = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * C[None]
        return np.ascontiguousarray(np.linalg.solve(Z, rhs[..., None])[..., 0])

    @cached_property
    def rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(B, Cq, Cv)`` of :func:`~maglev.models.vehicle.gap_rows` and :func:`~maglev.models.vehicle.current_rows`
        (complex, for the products with the complex responses)."""
        Cq, Cv = current_rows(self.params)
        return gap_rows(self.params).astype(complex), Cq.astype(complex), Cv.astype(complex)

    def _rail_forces(self, w: np.ndarray) -> np.ndarray:
        """``(len(w), n_magnets)``: ``mu1 + mu2 rho(omega)``, each magnet's force per unit rail under it."""
        return self.mu[None, :, 0] + self.mu[None, :, 1] * self.rail_gain(w)[:, None]

    def magnet_inputs(self, w: np.ndarray) -> np.ndarray:
        """``(len(w), n, n_magnets)``: the generalised force of a unit rail displacement under each magnet."""
        return self.rows[0].T[None] * self._rail_forces(w)[:, None, :]

    def rail_response(self, omega) -> dict:
        """Per unit rail displacement at the body's centre, at ``omega`` [rad/s]: ``q`` (every DOF), ``acc``
        (the body at each of :data:`POSITIONS`, [1/s^2]), and per magnet ``gap`` [-], ``gap_rate`` [1/s],
        ``current`` [A/m]."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        e = self.delays(w)
        q = self._solve(w, (self._rail_forces(w) * e) @ self.rows[0])
        return self._outputs(w, q, e)

    def _outputs(self, w: np.ndarray, q: np.ndarray, e: np.ndarray) -> dict:
        B, Cq, Cv = self.rows
        lay, dm = self.params.layout, self.dofs
        gap = q @ B.T - e
        if self.params.controller == "pd":
            cur = (self.params.kp + 1j * w[:, None] * self.params.kd) * gap
        else:
            cur = q @ Cq.T + 1j * w[:, None] * (q @ Cv.T) + self._current_gain(w)[:, None] * e
        rows = np.array([dm.body_row(self.position(k), lay) for k in POSITIONS], dtype=complex)
        body = q @ rows.T
        acc = {k: -(w**2) * body[:, j] for j, k in enumerate(POSITIONS)}
        return {"q": q, "acc": acc, "gap": gap, "gap_rate": 1j * w[:, None] * gap, "current": cur}

    def lift_response(self, omega) -> dict:
        """The same outputs per unit of the periodic lift ``A0`` (:func:`~maglev.models.vehicle.lift_loads`
        divided by ``A0``) at ``omega`` [rad/s]."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        f = lift_loads(self.params.replace(A0=1.0))
        q = self._solve(w, np.broadcast_to(f.astype(complex), (w.size, f.size)))
        return self._outputs(w, q, np.zeros((w.size, self.x_magnets.size)))


__all__ = ["POSITIONS", "VehicleLinear"]
