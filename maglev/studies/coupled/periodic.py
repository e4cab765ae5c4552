"""Study C1's periodic responses: one orbit, amplitude-frequency curves and parameter sweeps, by harmonic
balance and shooting: the periodic-orbit layer (:mod:`maglev.periodic`), the same as Study A's, on Study C's
model (:class:`CoupledModel`). A rigid guideway under PD is Study A's system exactly, so the two studies'
curves agree point for point there.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ... import periodic
from ...models.coupled import CoupledParams, dofs, equilibrium_eigenvalues, require_stable_equilibrium
from ...models.coupled import coupled_system as _coupled_system
from ...models.magnet_force import check_force_model
from ...parameters import positive_number
from ...periodic import OMEGA_REF, OrbitModel
from ...periodic.results import Curve, PeriodicSolution

SWEEP_SCALES = {"C_L": 1.0, "kp": 1000.0, "kd": 10.0, "A0": 1.0e4, "f1": 1000.0, "f2": 10.0, "f3": 1000.0,
                "f4": 10.0, "omega1": 1.0}
SWEEP_UNITS = {"C_L": "-", "kp": "A/m", "kd": "A s/m", "A0": "N", "f1": "A/m", "f2": "A s/m", "f3": "A/m",
               "f4": "A s/m", "omega1": "rad/s"}
#: Study A's ranges, Study B's gain sweeps (f1 -900..10000, f2 -2000..1200, f3 -9000..900, f4 -10000..-20) and a
#: beam from 1 to 50 rad/s
PARAMETER_RANGES = {"kp": (0.0, 10000.0), "kd": (0.0, 150.0), "C_L": (-1.6, 1.6), "A0": (0.0, 40000.0),
                    "f1": (-900.0, 10000.0), "f2": (-2000.0, 1200.0), "f3": (-9000.0, 900.0),
                    "f4": (-10000.0, -20.0), "omega1": (1.0, 50.0)}


class CoupledModel(OrbitModel):
    """Study A's vehicle on Study B's beam (``z_c, z_f, z_e, z_g``; without the beam on a rigid guideway)."""

    sweep_scales = SWEEP_SCALES
    sweep_units = SWEEP_UNITS
    equilibrium_parameters = ("kp", "kd", "C_L", "f1", "f2", "f3", "f4", "omega1")
    parameter_ranges = PARAMETER_RANGES

    def __init__(self, params: CoupledParams, force: str = "taylor3"):
        super().__init__(params, check_force_model(force))
        self.dofs = dofs(params)

    def __setstate__(self, state: dict) -> None:
        super().__setstate__(state)
        self.dofs = dofs(self.params)

    def build(self):
        return _coupled_system(self.params, self.force)

    def require_stable(self) -> None:
        require_stable_equilibrium(self.params)

    def equilibrium_stable(self) -> bool:
        return bool(np.max(self.equilibrium_eigenvalues().real) < 0)

    def equilibrium_eigenvalues(self) -> np.ndarray:
        return equilibrium_eigenvalues(self.params)

    @property
    def scale_frequencies(self) -> tuple[float, ...]:
        # the lightly damped beam mode (eta = 2 %) answers ~25x its static deflection: scaled by the linear
        # response at its resonance, the arclength is not all beam and a curve needs ~4x fewer points
        return (float(self.params.omega1),) if self.params.flexible else ()


def periodic_solution(params: CoupledParams, f: float, *, force: str = "taylor3", harmonics: int = 5,
                      stability: bool = True, h_check: bool = periodic.orbit.H_CHECK,
                      initial: PeriodicSolution | None = None,
                      method: str = "hb") -> PeriodicSolution:
    """The periodic response at lift frequency ``f`` [Hz]; ``h_check`` compares with ``H + 2`` harmonics."""
    f = positive_number(f, "f", "Hz")
    periodic.curves.check_method(method)
    require_stable_equilibrium(params)
    model = CoupledModel(params, force)
    return periodic.periodic_solution(model, f, method=method, harmonics=harmonics, initial=initial,
                                      stability=stability, h_check=h_check)


def frequency_response(params: CoupledParams, fmin: float = 0.2, fmax: float = 30.0, *, force: str = "taylor3",
                       harmonics: int = 5, stability: bool = True, h_check: bool = True,
                       callback: Callable | None = None, max_points: int | None = None, method: str = "auto",
                       agreement: bool = True, draft: Callable[[Curve], Any] | None = None) -> Curve:
    """Amplitude-frequency curve from ``fmin`` to ``fmax`` [Hz] (see :func:`maglev.periodic.frequency_response`,
    ``draft`` included)."""
    return periodic.frequency_response(CoupledModel(params, force), fmin, fmax, method=method, harmonics=harmonics,
                                       stability=stability, callback=callback, max_points=max_points,
                                       h_check=h_check, agreement=agreement, draft=draft)


def parameter_sweep(params: CoupledParams, name: str, start: float, stop: float, *, f: float,
                    force: str = "taylor3", harmonics: int = 5, stability: bool = True, h_check: bool = True,
                    callback: Callable | None = None, max_points: int | None = None, method: str = "auto",
                    agreement: bool = True) -> Curve:
    """Periodic solutions at fixed ``f`` [Hz] while ``name`` goes from ``start`` to ``stop``."""
    return periodic.parameter_sweep(CoupledModel(params, force), name, start, stop, f=f, method=method,
                                    harmonics=harmonics, stability=stability, callback=callback,
                                    max_points=max_points, h_check=h_check, agreement=agreement)


__all__ = ["CoupledModel", "periodic_solution", "frequency_response", "parameter_sweep", "SWEEP_SCALES",
           "SWEEP_UNITS", "OMEGA_REF"]
