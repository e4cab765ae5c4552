"""Study A: periodic response of the lift model by harmonic balance, continuation and time integration.

Composes :mod:`maglev.models.lift` (the model and its magnet force),
:mod:`maglev.hb` (residual, Floquet stability), :mod:`maglev.continuation`
(the generic engine) and :mod:`maglev.studies.two_sided` (a range traced from
both ends). No I/O. The rooms:

- :mod:`.results`: the result types (``PeriodicSolution``, ``Curve``,
  ``Validity``, ``LiftModes``, ``LiftSimResult``), each with ``status`` and ``table()``;
- :mod:`.problem`: the scaled HB problem (``LiftHB``) and ``assess_validity``;
- :mod:`.harmonic_balance`: ``periodic_solution``, ``frequency_response``, ``parameter_sweep``;
- :mod:`.simulation`: ``time_simulation`` and ``compare_with_time_integration``;
- :mod:`.modes`: ``linear_modes``.
"""

from __future__ import annotations

from ...continuation import Fold
from ...models.lift import DOFS, LiftParams
from ...models.magnet_force import FORCE_MODELS
from .harmonic_balance import frequency_response, parameter_sweep, periodic_solution
from .modes import linear_modes
from .problem import OMEGA_REF, SWEEP_SCALES, SWEEP_UNITS, VALIDITY_SAMPLES, LiftHB, SweepProblem, assess_validity
from .results import Curve, LiftModes, LiftSimResult, PeriodicSolution, Validity
from .simulation import AGREEMENT_TOLERANCE, Agreement, compare_with_time_integration, last_period, time_simulation

__all__ = [
    "FORCE_MODELS", "DOFS", "LiftParams", "Validity", "PeriodicSolution", "Fold", "Curve", "LiftModes",
    "linear_modes", "periodic_solution", "frequency_response", "parameter_sweep", "time_simulation",
    "LiftSimResult", "assess_validity", "LiftHB", "SweepProblem", "OMEGA_REF", "SWEEP_SCALES", "SWEEP_UNITS",
    "VALIDITY_SAMPLES", "Agreement", "AGREEMENT_TOLERANCE", "compare_with_time_integration", "last_period",
]
