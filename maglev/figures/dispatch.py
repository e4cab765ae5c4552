"""Which figure a result gets: dispatched on the result's class (:func:`functools.singledispatch`).

The result classes live in study packages that are costly to import (the compiled kernels, xarray), and
drawing a lift curve must not load the ride study. So each class is named here by its module and
registered with :func:`figure_of`'s dispatcher only once its module is imported, which it always is when
an instance of it exists. Dispatch then follows the class and its bases, never the class's name: a
subclass gets its base's figure, and two classes that share a name never meet.
"""

from __future__ import annotations

import functools
import importlib
import sys
import threading
from collections.abc import Callable

from .chart import Figure

#: the result class (module, name) and its figure builder (module in maglev.figures, function)
FIGURES: tuple[tuple[str, str, str, str], ...] = (
    ("maglev.periodic.results", "Curve", "studies", "curve_figure"),
    ("maglev.periodic.results", "PeriodicSolution", "studies", "orbit_figure"),
    ("maglev.studies.lift.results", "LiftSimResult", "studies", "lift_run_figure"),
    ("maglev.studies.coupled.results", "CoupledSimResult", "studies", "coupled_run_figure"),
    ("maglev.studies.coupled.multispan", "TravelResult", "studies", "travel_figure"),
    ("maglev.studies.coupled.multispan", "SpeedSweep", "studies", "speed_sweep_figure"),
    ("maglev.studies.guideway.simulation", "GuidewaySim", "studies", "guideway_run_figure"),
    ("maglev.studies.guideway.sweep", "GainSweep", "studies", "gain_sweep_figure"),
    ("maglev.studies.duffing", "DuffingCurve", "studies", "duffing_figure"),
    ("xarray", "Dataset", "studies", "map_figure"),
    ("maglev.studies.ride.results", "RideResult", "ride", "ride_run_figure"),
    ("maglev.studies.ride.results", "RideCurve", "ride", "ride_speed_figure"),
    ("maglev.boundaries.results", "Boundary", "boundary", "boundary_figure"),
    ("maglev.loop.margins", "LoopAnalysis", "control", "loop_figure"),
    ("maglev.loop.locus", "RootLocus", "control", "locus_figure"),
    ("maglev.loop.specs", "StepReport", "control", "step_figure"),
    ("maglev.loop.robust", "Robustness", "control", "robust_figure"),
    ("maglev.studies.vehicle.lift", "VehicleLiftResponse", "vehicle", "lift_response_figure"),
    ("maglev.studies.vehicle.travel", "VehicleTravel", "vehicle", "vehicle_travel_figure"),
    ("maglev.studies.vehicle.results", "VehicleRide", "vehicle", "vehicle_ride_figure"),
    ("maglev.studies.vehicle.results", "VehicleRideCurve", "vehicle", "vehicle_speeds_figure"),
)
_registered: set[tuple[str, str]] = set()
_LOCK = threading.Lock()


@functools.singledispatch
def _builder(result) -> Callable[..., Figure] | None:
    return None


def _register_imported() -> None:
    """Register every result class whose module is imported (a class not imported has no instance)."""
    with _LOCK:
        for module, name, where, builder in FIGURES:
            if (module, name) in _registered or module not in sys.modules:
                continue
            cls = getattr(sys.modules[module], name)
            build = getattr(importlib.import_module(f"{__package__}.{where}"), builder)
            _builder.register(cls, functools.partial(_constant, build))
            _registered.add((module, name))


def _constant(build, _result):
    return build


def builder_of(result) -> Callable[..., Figure]:
    """The figure builder for ``result``'s class (or the nearest of its bases); ``TypeError`` if none."""
    build = _builder(result)
    if build is None:
        _register_imported()
        build = _builder(result)
    if build is None:
        raise TypeError(f"no figure for a {type(result).__name__}")
    return build


def figure_of(result, **kwargs) -> Figure:
    """The figure of ``result`` (a curve, run, sweep, loop analysis, boundary or map Dataset)."""
    return builder_of(result)(result, **kwargs)
