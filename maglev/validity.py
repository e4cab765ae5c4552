"""The validity rules every result is judged by, in one place: where the small-gap model stops, where a coil
current reverses, and how a Gaussian (spectral) estimate is held to the same limits.

The periodic-orbit layer (:mod:`maglev.periodic.validity`, an orbit's indicators), the ride's sample verdict
(:mod:`maglev.studies.ride.verdict`, one Monte Carlo record) and the spectral thresholds
(:mod:`maglev.comfort.verdict`, a PSD's RMS values at :data:`SIGMAS`) all read their limits here. The words
around them stay with each result (an orbit's peak, a record's share of time, a Gaussian's sigma).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: ``|s| / delta0`` beyond which the small-gap linearisation (and the third-order force) no longer holds
SMALL_GAP = 0.5
#: ``|s| / delta0`` at which an orbit leaves the physical gap
PHYSICAL_GAP = 1.0
#: standard deviations of a Gaussian estimate held to a limit (the spectral method's validity rule)
SIGMAS = 4.0
#: the share of a time run (a ride sample, a travel run) the coil current of a magnet model without clipping may
#: spend below zero with the run still taken as the model's answer (docs/ride.md: "When is a run outside?")
REVERSAL_SHARE = 1e-2


def beyond_small_gap(gap_ratio: float) -> bool:
    """True when a gap change of ``gap_ratio = |s| / delta0`` is beyond the small-gap model."""
    return gap_ratio > SMALL_GAP


def gaussian_gap_beyond(gap_rms: float, delta0: float) -> bool:
    """True when :data:`SIGMAS` standard deviations of the gap change exceed the small-gap limit."""
    return SIGMAS * gap_rms > SMALL_GAP * delta0


def gaussian_current_reverses(current_rms: float, I0: float) -> bool:
    """True when :data:`SIGMAS` standard deviations of the current deviation reach the equilibrium current."""
    return SIGMAS * current_rms >= I0


@dataclass(frozen=True)
class Reversal:
    """Where a time run's coil current ``I0 + i`` goes below zero: the share of the run, the minimum [A] and its
    sample index. ``outside``: for longer than :data:`REVERSAL_SHARE` (the run is then ``INVALID``)."""

    share: float
    minimum: float
    index: int

    @property
    def outside(self) -> bool:
        return self.share > REVERSAL_SHARE

    def words(self, where: str) -> str:
        """The reversal in words (``where``: "x = 750 m", say), or "" when the current never reverses."""
        if self.share <= 0:
            return ""
        if self.outside:
            return (f"the coil current becomes negative for {100 * self.share:.2g} % of the time, more than the "
                    f"{100 * REVERSAL_SHARE:.2g} % a run may spend there ({self.minimum:.3g} A at {where}), which a "
                    "real magnet cannot do")
        return (f"the coil current is negative for only {100 * self.share:.2g} % of the time ({self.minimum:.3g} A "
                f"at {where}; at most {100 * REVERSAL_SHARE:.2g} % allowed): a real magnet clips it there and the "
                "indices hardly change")


def reversal(current: np.ndarray) -> Reversal:
    """The :class:`Reversal` of the coil current ``current`` [A] sampled evenly over a run."""
    cur = np.asarray(current, dtype=float)
    k = int(np.argmin(cur))
    return Reversal(float(np.mean(cur < 0)), float(cur[k]), k)


__all__ = ["SMALL_GAP", "PHYSICAL_GAP", "SIGMAS", "REVERSAL_SHARE", "beyond_small_gap", "gaussian_gap_beyond",
           "gaussian_current_reverses", "Reversal", "reversal"]
