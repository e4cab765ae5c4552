"""What a study supplies to the periodic-orbit layer: its model.

An :class:`OrbitModel` is a parameter set and a force model, and the study's
answer to a few questions: the forced system with its force law
(:meth:`OrbitModel.build`), the DOF names, the parameters a sweep may
continue in (with their scales and units), whether the equilibrium is
stable. Everything else the methods need (the gap, current and stroke rows,
the scales of the unknowns and the residual) is derived here once, the same
way for every study.

Scaling (used by the continuation, see :class:`maglev.continuation.Scaling`):
each DOF's unknowns are divided by its static deflection under the force
scale ``F_ref = max(A0, 1 % F0)`` on the forced DOF (the car body moves
~60-100x more than the magnet), raised to the linear response at the
frequencies a study names (:attr:`OrbitModel.scale_frequencies`, e.g. a
lightly damped beam mode); the residual is divided by ``F_ref``.
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np

from ..models.magnet_force import MagnetForce
from ..models.system import ForcedSystem, GapLaw, companion_matrix
from ..parameters import ParameterSet


class OrbitModel:
    """A study's model at one parameter set (subclassed by each study; see the module doc)."""

    dofs: tuple[str, ...] = ()
    #: the parameters a sweep may continue in: name -> typical magnitude (the continuation's scale)
    sweep_scales: dict[str, float] = {}
    sweep_units: dict[str, str] = {}
    #: the stability boundaries the study has (:mod:`maglev.boundaries`): the orbit's fold, period doubling and
    #: Neimark-Sacker curves, and the equilibrium's boundary
    boundary_kinds: tuple[str, ...] = ("fold", "pd", "ns", "equilibrium")
    #: the parameters the linearised loop depends on (those of the equilibrium's boundary)
    equilibrium_parameters: tuple[str, ...] = ()
    #: default ranges of the parameters, where a boundary's P1 is one of them
    parameter_ranges: dict[str, tuple[float, float]] = {}

    def __init__(self, params: ParameterSet, force: str):
        self.params = params
        self.force = force

    # --- what a study supplies -------------------------------------------------------------------
    def build(self) -> tuple[ForcedSystem, MagnetForce | None]:  # pragma: no cover - every study overrides it
        """The forced system (with its :class:`~maglev.models.system.GapLaw`) and the magnet force (``None``
        for a model without a magnet)."""
        raise NotImplementedError

    def require_stable(self) -> None:  # pragma: no cover - every study overrides it
        """Raise :class:`~maglev.errors.UnstableEquilibriumError` unless the equilibrium is stable."""
        raise NotImplementedError

    def equilibrium_stable(self) -> bool:  # pragma: no cover - every study overrides it
        raise NotImplementedError

    def equilibrium_eigenvalues(self) -> np.ndarray:
        """Eigenvalues [1/s] of the loop linearised about the equilibrium (the forced system's linear part)."""
        sysm = self.system
        return np.linalg.eigvals(companion_matrix(sysm.M, sysm.C, sysm.K))

    @property
    def scale_frequencies(self) -> tuple[float, ...]:
        """Angular frequencies [rad/s] whose linear response also sets the scale of the unknowns."""
        return ()

    # --- derived, the same for every study ------------------------------------------------------
    def with_params(self, params: ParameterSet) -> OrbitModel:
        """The same model at other parameters."""
        return type(self)(params, self.force)

    def replace(self, **changes) -> OrbitModel:
        """The same model with parameters changed (validated: a bad value raises a typed error)."""
        return self.with_params(self.params.replace(**changes))

    def __getstate__(self) -> dict:  # the cached system holds closures: rebuild it after unpickling
        return {"params": self.params, "force": self.force}

    def __setstate__(self, state: dict) -> None:
        self.params, self.force = state["params"], state["force"]

    @cached_property
    def _built(self) -> tuple[ForcedSystem, MagnetForce]:
        return self.build()

    @property
    def system(self) -> ForcedSystem:
        return self._built[0]

    @property
    def magnet(self) -> MagnetForce | None:
        return self._built[1]

    @property
    def law(self) -> GapLaw:
        return self.system.law

    @property
    def gap_row(self) -> np.ndarray:
        """``b`` (``n``) with the gap change a curve reports ``s = b . q``: the law's own (a model with several
        magnets names the one it reports)."""
        return self.law.b

    @property
    def n(self) -> int:
        return self.system.n

    @property
    def forced(self) -> bool:
        """Whether the forcing is on (its amplitude non-zero): without it the orbit is the equilibrium."""
        return bool(np.any(self.system.f_cos) or np.any(self.system.f_sin))

    @property
    def smooth(self) -> bool:
        """False for a force model with switching surfaces (``bounded``)."""
        return self.law.smooth

    @property
    def delta0(self) -> float:
        return float(self.params.delta0)

    @property
    def gap_limit(self) -> float:
        """``|s|`` at which an orbit leaves the physical gap: ``delta0``, except where the model has contacts."""
        return self.delta0 if self.smooth else math.inf

    @cached_property
    def F_ref(self) -> float:
        """The force scale [N]: the lift amplitude, at least 1 % of the static magnet force."""
        return max(float(self.params.A0), 0.01 * float(self.params.derived().F0))

    @cached_property
    def stroke_row(self) -> np.ndarray:
        """``r`` with the secondary suspension's stroke ``z_c - z_f = r . q``."""
        r = np.zeros(self.n)
        r[0], r[1] = 1.0, -1.0
        return r

    @cached_property
    def dof_scale(self) -> np.ndarray:
        """Per DOF [m]: the scale of its unknowns (see the module doc)."""
        sysm = self.system
        load = np.zeros(self.n)
        load[int(np.argmax(np.abs(sysm.f_cos) + np.abs(sysm.f_sin)))] = self.F_ref  # on the forced DOF
        scale = np.maximum(np.abs(np.linalg.solve(sysm.K, load)), 1e-12)
        for w in self.scale_frequencies:
            scale = np.maximum(scale, np.abs(linear_response(sysm, w, self.F_ref)))
        return scale


def linear_response(sysm: ForcedSystem, omega: float, amplitude: float | None = None) -> np.ndarray:
    """Per DOF, the amplitude [m] of the linear part's steady response at ``omega`` (forcing scaled to
    ``amplitude`` on the forced DOF when given)."""
    f = sysm.f_cos + 1j * sysm.f_sin
    if amplitude is not None and np.any(f):
        f = f / np.max(np.abs(f)) * amplitude
    Z = sysm.K + 1j * omega * sysm.C - omega * omega * sysm.M
    return np.abs(np.linalg.solve(Z, f))
