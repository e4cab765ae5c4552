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
- :mod:`.modes`: ``linear_modes``;
- :mod:`.checks`: ``h_convergence``, ``h_difference`` (convergence in H) and
  ``solutions_at`` (the orbits at exactly a picked frequency).
"""

from __future__ import annotations

from ...continuation import Fold
from ...models.lift import DOFS, LiftParams
from ...models.magnet_force import FORCE_MODELS
from .checks import H_TOLERANCE, h_convergence, h_difference, solutions_at
from .harmonic_balance import SPURIOUS_TURNS, frequency_response, parameter_sweep, periodic_solution
from .modes import linear_modes
from .problem import OMEGA_REF, SWEEP_SCALES, SWEEP_UNITS, VALIDITY_SAMPLES, LiftHB, SweepProblem, assess_validity
from .results import (
    INSTABILITIES,
    PHASE_WORDS,
    Curve,
    HConvergence,
    LiftModes,
    LiftSimResult,
    PeriodicSolution,
    Validity,
    loss_of_stability,
)
from .simulation import AGREEMENT_TOLERANCE, Agreement, compare_with_time_integration, last_period, time_simulation

__all__ = [
    "FORCE_MODELS", "DOFS", "LiftParams", "Validity", "PeriodicSolution", "Fold", "Curve", "LiftModes",
    "linear_modes", "periodic_solution", "frequency_response", "parameter_sweep", "time_simulation",
    "LiftSimResult", "assess_validity", "LiftHB", "SweepProblem", "OMEGA_REF", "SWEEP_SCALES", "SWEEP_UNITS",
    "VALIDITY_SAMPLES", "Agreement", "AGREEMENT_TOLERANCE", "compare_with_time_integration", "last_period",
    "solutions_at", "h_convergence", "h_difference", "H_TOLERANCE", "HConvergence", "SPURIOUS_TURNS",
    "loss_of_stability", "INSTABILITIES", "PHASE_WORDS",
]
