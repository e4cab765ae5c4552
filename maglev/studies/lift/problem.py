"""Study A's model as the periodic-orbit layer sees it (:class:`LiftModel`): the lift suspension with its
magnet force, the parameters a sweep may continue in, and the stability of its equilibrium.

Everything else (the methods, scaling, validity, curves and their checks) is :mod:`maglev.periodic`'s.
"""

from __future__ import annotations

import numpy as np

from ...models.lift import DOFS, LiftParams, equilibrium_eigenvalues, lift_system, require_stable_equilibrium
from ...models.magnet_force import check_force_model
from ...periodic import OMEGA_REF, OrbitModel

SWEEP_SCALES = {"C_L": 1.0, "kp": 1000.0, "kd": 10.0, "A0": 1.0e4}
SWEEP_UNITS = {"C_L": "-", "kp": "A/m", "kd": "A s/m", "A0": "N"}
#: the ranges the paper studies (kp 700..7000, kd 10..70, C_L in [-1.6, 1.6], A0 up to its 25 kN), widened
PARAMETER_RANGES = {"kp": (0.0, 10000.0), "kd": (0.0, 150.0), "C_L": (-1.6, 1.6), "A0": (0.0, 40000.0)}


class LiftModel(OrbitModel):
    """The 3-DOF lift suspension (``z_c, z_f, s``) with force model ``force``."""

    dofs = DOFS
    sweep_scales = SWEEP_SCALES
    sweep_units = SWEEP_UNITS
    equilibrium_parameters = ("kp", "kd", "C_L")
    parameter_ranges = PARAMETER_RANGES

    def __init__(self, params: LiftParams, force: str = "taylor3"):
        super().__init__(params, check_force_model(force))

    def build(self):
        return lift_system(self.params, self.force)

    def require_stable(self) -> None:
        require_stable_equilibrium(self.params)

    def equilibrium_stable(self) -> bool:
        return bool(np.max(self.equilibrium_eigenvalues().real) < 0)

    def equilibrium_eigenvalues(self) -> np.ndarray:
        return equilibrium_eigenvalues(self.params)


__all__ = ["LiftModel", "SWEEP_SCALES", "SWEEP_UNITS", "PARAMETER_RANGES", "OMEGA_REF"]
