"""The rigid-guideway ride run's integrator now lives in :mod:`maglev.kernels.trbdf2` (the stepper), with
the closed-loop force in :mod:`maglev.kernels.gap_force` and the end codes in :mod:`maglev.kernels.codes`;
these names stay importable from here."""

from ...kernels.codes import DIVERGED, GAP_CLOSED, OK
from ...kernels.gap_force import KINDS, force_parameters, force_values, remainder
from ...kernels.trbdf2 import GAMMA, integrate

__all__ = ["GAMMA", "KINDS", "OK", "GAP_CLOSED", "DIVERGED", "force_parameters", "integrate", "force_values",
           "remainder"]
