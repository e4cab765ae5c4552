"""The travel run's compiled stepper now lives in :mod:`maglev.kernels.trapezoid`, with the closed-loop force
in :mod:`maglev.kernels.gap_force` and the end codes in :mod:`maglev.kernels.codes`; these names stay
importable from here."""

from ...kernels.codes import DIVERGED, GAP_CLOSED
from ...kernels.codes import OK as COMPLETE
from ...kernels.gap_force import KINDS, force_parameters
from ...kernels.trapezoid import passage

__all__ = ["KINDS", "force_parameters", "passage", "COMPLETE", "GAP_CLOSED", "DIVERGED"]
