"""Ride quality over a rough guideway: comfort indices and safety margins against speed.

The rail's random vertical profile (:mod:`maglev.models.irregularity`) enters
Study C's vehicle through the gap (:mod:`.model`). Two methods, cross-checked:

- :mod:`.spectral`: the linearised closed loop on the rigid guideway in the
  frequency domain, ``|H(j omega)|^2 S(omega / v) / v`` (the fast path: a few ms
  per speed);
- :mod:`.montecarlo`: seeded samples through the nonlinear model (any force
  model, rigid guideway by the compiled TR-BDF2 integrator of :mod:`.kernel`,
  or the flexible multi-span guideway, :mod:`.flexible`), mean and 95 %
  confidence interval.

Indices (:mod:`.indices`, :mod:`.weighting`): car-body acceleration RMS,
ISO 2631-1 Wk-weighted RMS and its comfort band, Sperling's ``Wz``, gap-change
RMS and closures to the skid clearance, the coil current's RMS and its shares
at zero and saturated. :func:`ride` runs one speed, :func:`speed_curve` a
range, :func:`comfort_limit` finds where the ride stops being "not
uncomfortable".
"""

from ...comfort.indices import INDEX_UNITS, Indices
from ...comfort.weighting import COMFORT_BANDS, NOT_UNCOMFORTABLE, comfort, sperling_weight, wk
from .model import RideModel, speed_params
from .montecarlo import DEFAULT_LENGTH, montecarlo_ride
from .results import METHODS, IrregularityReport, RideCurve, RideResult, RideSeries
from .spectral import linear_series, spectral_ride
from .speeds import comfort_limit, irregularity_report, resolve_method, ride, speed_curve

__all__ = [
    "INDEX_UNITS", "Indices", "RideModel", "speed_params", "DEFAULT_LENGTH", "montecarlo_ride", "METHODS",
    "IrregularityReport", "RideCurve", "RideResult", "RideSeries", "spectral_ride", "linear_series", "comfort_limit",
    "irregularity_report", "resolve_method", "ride", "speed_curve", "COMFORT_BANDS", "NOT_UNCOMFORTABLE", "comfort",
    "sperling_weight", "wk",
]
