"""Study B: elastic guideway, full-state feedback with precompensation.

Composes :mod:`maglev.models.guideway` (parameters, matrices, the nonlinear
plant and control law) with :mod:`maglev.control` (python-control design
tools), :mod:`maglev.timeint` and :mod:`maglev.rosenbrock` (integrators):

- :mod:`.design`: :func:`open_loop` (poles, zeros, ranks of the paper's
  5th-order model), :func:`closed_loop`, :func:`lqr_design`,
  :func:`place_design`, :func:`cancel_zeros`, :func:`precompensation` --
  design on the reduced (current-driven) model, ``u' = -K x + (M + K N) r``;
  the study's constants (``GAIN_NAMES``, ``GAIN_UNITS``, ``SWEEP_UNITS``,
  ``GAIN_RANGES``, ``CURRENT_SOURCES``, ``SCENARIOS`` ...);
- :mod:`.simulation`: :func:`simulate`, the nonlinear closed loop (ideal
  current source or coil voltage with an inner current loop), scenarios
  ``liftoff``, ``step``, ``disturbance``; :func:`analyse_and_simulate`, the
  closed-loop analysis followed by the run when the loop is stable;
- :mod:`.metrics`: indices alpha, beta, gamma, ripple, reach and settling time;
- :mod:`.sweep`: :func:`gain_sweep`, one gain varied, all stable gains
  integrated together as one batched state array by a fixed-step L-stable
  Rosenbrock scheme (validated against ``solve_ivp`` in the tests), unstable
  gains marked from the closed-loop eigenvalues and never integrated.

Conventions (see ``docs/reproduction-guideway.md``): coordinates positive
downward, ``z_g`` beam at the magnet (0 = unloaded), ``z_e`` magnet from the
unloaded rail, gap ``z = z_e - z_g``. The controller's states are deviations
from the loaded equilibrium ``(g0, 0, z0 + g0, 0)`` with ``g0`` the static
deflection; the coil current is ``i = i0 + u'`` limited to ``[0, i_max]``.
Every result carries ``status`` (:class:`maglev.status.Status`), ``success``
and ``message``.
"""

from __future__ import annotations

from ...models.guideway import PRESETS, GuidewayParams
from .design import (
    CURRENT_SOURCES,
    DEFAULT_INITIAL_GAP,
    GAIN_NAMES,
    GAIN_RANGES,
    GAIN_STATES,
    GAIN_UNITS,
    PAPER_LQR_WEIGHTS,
    SCENARIOS,
    SWEEP_RANGES,
    SWEEP_UNITS,
    ClosedLoopAnalysis,
    GainDesign,
    OpenLoopAnalysis,
    cancel_zeros,
    closed_loop,
    gain_index,
    linear_response,
    lqr_design,
    open_loop,
    place_design,
    precompensation,
    resolve_gain,
)
from .metrics import RunIndices
from .simulation import (
    EVENT_STATUS,
    SIM_UNITS,
    GuidewayRun,
    GuidewaySim,
    Scenario,
    analyse_and_simulate,
    gap_events,
    scenario_setup,
    simulate,
)
from .sweep import BatchIndices, GainSweep, gain_sweep, integrate_batch

__all__ = [
    "GuidewayParams", "PRESETS", "SCENARIOS", "CURRENT_SOURCES", "DEFAULT_INITIAL_GAP",
    "OpenLoopAnalysis", "ClosedLoopAnalysis", "GainDesign", "GuidewaySim", "GainSweep",
    "open_loop", "closed_loop", "lqr_design", "place_design", "cancel_zeros", "precompensation",
    "resolve_gain", "simulate", "gain_sweep", "linear_response", "SWEEP_RANGES", "PAPER_LQR_WEIGHTS",
    "integrate_batch", "gain_index",
    # added with the package split
    "GAIN_NAMES", "GAIN_UNITS", "GAIN_STATES", "GAIN_RANGES", "SWEEP_UNITS", "SIM_UNITS", "EVENT_STATUS",
    "RunIndices", "Scenario", "scenario_setup", "gap_events", "GuidewayRun", "analyse_and_simulate",
    "BatchIndices",
]
