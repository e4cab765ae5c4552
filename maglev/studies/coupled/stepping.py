"""Study C's travel engine now lives in the time-domain layer, :mod:`maglev.timedomain.travel` (its compiled
stepper in :mod:`maglev.kernels.trapezoid`); these names stay importable from here."""

from ...timedomain.travel import Guideway, Passage, free_vibration, midspans, run, warm

__all__ = ["Guideway", "Passage", "run", "warm", "free_vibration", "midspans"]
