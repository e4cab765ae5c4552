"""The vehicle on a rough rigid guideway: the rail profile as an input of Study C's model.

The rail's profile ``z_r(x)`` (downward positive) moves the rail, so it
enters only through the gap: the gap is ``delta0 + s`` with ``s = z_e - z_r``
(on the flexible guideway ``s = z_e - z_g - z_r``, see :mod:`.flexible`), for
the magnet's force and for the controller, whose measured gap and rate are
``s`` and ``s' = z_e' - v dz_r/dx``. Under state feedback the rail's position
under the magnet takes the place of ``z_g``: ``i = -(f1 w + f2 w' + f3 z_e +
f4 z_e')`` with ``w = z_g + z_r``, so that ``K = (kp, kd, -kp, -kd)`` is the
PD law exactly.

With the force model's arguments written ``s = c_s . y + s_r(t)`` and
``r = c_r . y + r_r(t)`` (``r`` is ``s'`` under PD, the current deviation
under state feedback) the rail adds the known offsets ``s_r = -z_r`` and
``r_r = -v z_r'`` (PD) or ``-(f1 z_r + f2 v z_r')`` (state feedback). The
linearised force ``mu1 s + mu2 r`` then moves the magnet with
``(mu1 + mu2 rho(omega)) Z_r`` per unit rail amplitude, ``rho = j omega``
(PD) or ``f1 + j omega f2`` (state feedback): :meth:`RideModel.response`.

A periodic lift ``A0 sin(2 pi f_lift t)`` on the car body is applied only
when ``lift_f`` is given (a ride run has none by default); the steady lift
follows ``C_L`` and the speed through ``LiftParams.v``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...models.coupled import (
    CoupledParams,
    force_model,
    linear_matrices,
    passive_matrices,
    rail_offsets,
    require_stable_equilibrium,
)
from ...models.magnet_force import MagnetForce, check_force_model
from ...parameters import positive_number, speed_kmh
from ...timedomain.system import FirstOrderSystem

KMH = 1.0 / 3.6
#: outputs of the linear model per unit rail displacement, in :meth:`RideModel.response`
OUTPUTS = ("acc", "gap", "gap_rate", "current", "z_c", "z_e")


def speed_params(params: CoupledParams, v_kmh: float) -> CoupledParams:
    """The parameters at ``v_kmh`` [km/h]: the steady lift follows the speed (``LiftParams.v``)."""
    v_kmh = speed_kmh(v_kmh, "v")
    return params.replace(v=v_kmh * KMH)


@dataclass(frozen=True)
class RideModel:
    """Study C's vehicle (three DOFs ``z_c, z_f, z_e``) on a rigid rough guideway at speed ``v``."""

    params: CoupledParams  # v is the running speed
    force: str = "taylor3"
    lift_f: float | None = None  # [Hz] periodic lift on the car body (None: none)

    def __post_init__(self) -> None:
        check_force_model(self.force)
        if self.params.flexible:
            raise ParameterError("the rigid ride model needs guideway=rigid (the flexible guideway is a travel run)")
        if self.lift_f is not None:
            positive_number(self.lift_f, "lift_f", "Hz")
        require_stable_equilibrium(self.params)

    @property
    def v(self) -> float:
        return float(self.params.v)

    @property
    def pd(self) -> bool:
        return self.params.controller == "pd"

    @property
    def magnet(self) -> MagnetForce:
        """The force model of ``(s, r)`` (PD: ``r = s'``; state feedback: ``r`` is the current deviation)."""
        return force_model(self.params, self.force)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``M, C, K`` of the linearised closed loop (Study A's on a rigid guideway)."""
        return linear_matrices(self.params)

    def rail_gain(self, omega) -> np.ndarray:
        """``rho(omega)``: the force argument ``r`` per unit rail displacement is ``-rho Z_r``."""
        w = np.asarray(omega, dtype=float)
        if self.pd:
            return 1j * w
        return self.params.f1 + 1j * w * self.params.f2

    def state_response(self, omega) -> np.ndarray:
        """``(len(omega), 3)``: ``z_c, z_f, z_e`` per unit rail displacement at ``omega`` [rad/s]."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        M, C, K = self.matrices()
        mu = self.magnet.mu
        Z = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * C[None]
        rhs = np.zeros((w.size, 3, 1), complex)
        rhs[:, 2, 0] = mu[0] + mu[1] * self.rail_gain(w)
        return np.linalg.solve(Z, rhs)[..., 0]

    def response(self, omega) -> dict[str, np.ndarray]:
        """Complex responses per unit rail displacement at ``omega`` [rad/s]: car-body acceleration ``acc``
        [1/s^2], gap change ``gap`` [-], its rate ``gap_rate`` [1/s], current deviation ``current`` [A/m],
        and the displacements ``z_c``, ``z_e`` [-] (see :data:`OUTPUTS`)."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        H = self.state_response(w)
        gap = H[:, 2] - 1.0
        p = self.params
        current = (self.magnet.control_current(gap, 1j * w * gap) if self.pd  # the PD law on the phasors
                   else -self.rail_gain(w) - (p.f3 + 1j * w * p.f4) * H[:, 2])
        return {"acc": -(w**2) * H[:, 0], "gap": gap, "gap_rate": 1j * w * gap, "current": current,
                "z_c": H[:, 0], "z_e": H[:, 2]}

    def lift_state_response(self, omega: float) -> np.ndarray:
        """``z_c, z_f, z_e`` per newton of car-body lift force ``e^(j omega t)``."""
        M, C, K = self.matrices()
        return np.linalg.solve(K - omega**2 * M + 1j * omega * C, np.array([1.0, 0.0, 0.0], complex))

    def lift_response(self, omega: float) -> dict[str, complex]:
        """Complex responses per newton of car-body lift force ``e^(j omega t)`` (for the periodic lift)."""
        H = self.lift_state_response(omega)
        p = self.params
        current = (self.magnet.control_current(H[2], 1j * omega * H[2]) if self.pd
                   else -(p.f3 + 1j * omega * p.f4) * H[2])
        return {"acc": -omega**2 * H[0], "gap": H[2], "gap_rate": 1j * omega * H[2], "current": current,
                "z_c": H[0], "z_e": H[2]}

    def system(self) -> FirstOrderSystem:
        """The first-order system of the time-domain run (passive matrices plus the full magnet force)."""
        M, C, K = passive_matrices(self.params)
        n = 3
        cs = np.zeros(2 * n)
        cs[2] = 1.0  # s = z_e + s_r
        cr = np.zeros(2 * n)
        if self.pd:
            cr[n + 2] = 1.0  # s' = z_e' + r_r
        else:
            cr[2], cr[n + 2] = -self.params.f3, -self.params.f4
        lift = np.zeros(2 * n)
        if self.lift_f is not None:
            lift[n] = self.params.A0 / self.params.m_c
        # the magnet force change dF pulls the magnet up (-z_e)
        return FirstOrderSystem.of(M, C, K, force_dof=2, mass=self.params.m_e, cs=cs, cr=cr, lift=lift,
                                   lift_f=self.lift_f)

    def rail_offsets(self, z: np.ndarray, dz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s_r, r_r)``: the force arguments' offsets for rail displacement ``z`` and slope ``dz`` (d/dx)."""
        return rail_offsets(self.params, z, dz)


TimeSystem = FirstOrderSystem  # the name this module gave it before the time-domain layer


__all__ = ["KMH", "OUTPUTS", "speed_params", "RideModel", "rail_offsets", "TimeSystem"]
