"""The registry of map studies: every :class:`~maglev.maps.studies.MapStudy` by its name.

It stands above the modules that define the studies (:mod:`~maglev.maps.studies` and
:mod:`~maglev.maps.vehicle_study`), so those never import each other to reach it.
"""

from __future__ import annotations

from ..errors import ParameterError
from ..models.coupled import CoupledParams
from ..models.guideway import GuidewayParams
from ..models.lift import LiftParams
from .studies import (
    COUPLED_METRICS,
    GAIN_AXES,
    GUIDEWAY_METRICS,
    LIFT_METRICS,
    RIDE_METRICS,
    SPEED_AXIS,
    SPEED_CHECK,
    TRAVEL_METRICS,
    MapStudy,
    check_guideway_settings,
    check_lift_settings,
    check_ride_settings,
    check_travel_settings,
    coupled_cell,
    guideway_cell,
    lift_cell,
    ride_cell,
    travel_cell,
)
from .vehicle_study import vehicle_study

_CURVE_HELP = {"fmin": "start of each curve [Hz]", "fmax": "end of each curve [Hz]",
               "harmonics": "harmonics incl. the constant term", "force": "magnet force model",
               "method": "periodic orbits by hb, shooting or auto (harmonic balance, shooting where orbits switch)"}

STUDIES: dict[str, MapStudy] = {
    "lift": MapStudy(
        name="lift", title="Study A: frequency-response curve of the two-stage suspension per cell",
        params=LiftParams, metrics=LIFT_METRICS, check_settings=check_lift_settings, cell=lift_cell,
        settings={"fmin": 0.2, "fmax": 30.0, "harmonics": 5, "force": "taylor3", "method": "auto"},
        settings_help=_CURVE_HELP),
    "guideway": MapStudy(
        name="guideway", title="Study B: nonlinear closed-loop run of the levitation point per cell",
        params=GuidewayParams, metrics=GUIDEWAY_METRICS, check_settings=check_guideway_settings,
        cell=guideway_cell, extra_axes=GAIN_AXES,
        settings={"gain": "K", "scenario": "liftoff", "current": "ideal", "t_end": 3.0},
        settings_help={"gain": "base gain: a preset (K, K1, K2, K3) or f1,f2,f3,f4",
                       "scenario": "liftoff, step or disturbance", "current": "ideal or coil",
                       "t_end": "length of each run [s]"}),
    "coupled": MapStudy(
        name="coupled", title="Study C: frequency-response curve of the vehicle on the elastic guideway per cell",
        params=CoupledParams, metrics=COUPLED_METRICS, check_settings=check_lift_settings, cell=coupled_cell,
        settings={"fmin": 0.2, "fmax": 30.0, "harmonics": 5, "force": "taylor3", "method": "auto"},
        settings_help=_CURVE_HELP),
    "coupled-travel": MapStudy(
        name="coupled-travel", title="Study C: one passage of the vehicle over the multi-span guideway per cell",
        params=CoupledParams, metrics=TRAVEL_METRICS, check_settings=check_travel_settings, cell=travel_cell,
        extra_axes=SPEED_AXIS, axis_checks=SPEED_CHECK, settings={"force": "taylor3", "dt": 1e-3},
        settings_help={"force": "magnet force model", "dt": "time step of each run [s]"}),
    "ride": MapStudy(
        name="ride", title="Ride quality: comfort indices and margins of the vehicle on a rough guideway per cell",
        params=CoupledParams, metrics=RIDE_METRICS, check_settings=check_ride_settings, cell=ride_cell,
        extra_axes=SPEED_AXIS, axis_checks=SPEED_CHECK,
        settings={"spectrum": "german-low", "level": 1.0, "lambda_min": 1.0, "lambda_max": 100.0, "method": "auto",
                  "seeds": 4, "length": 2000.0, "force": "taylor3"},
        settings_help={"spectrum": "german-low, german-high or a PSD table's CSV file",
                       "level": "factor on the profile's amplitude", "lambda_min": "shortest wavelength [m]",
                       "lambda_max": "longest wavelength [m]",
                       "method": "auto (spectral on a rigid guideway, Monte Carlo on the flexible one), spectral "
                                 "or montecarlo", "seeds": "Monte Carlo samples per cell",
                       "length": "metres per Monte Carlo sample", "force": "magnet force model"}),
    "vehicle": vehicle_study(),
}


def get_study(name: str) -> MapStudy:
    if name not in STUDIES:
        raise ParameterError(f"unknown map study {name!r} (known: {', '.join(STUDIES)})")
    return STUDIES[name]
