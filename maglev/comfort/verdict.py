"""The validity rule of ride indices estimated from a PSD (a Gaussian process): the gap change and the
current deviation at :data:`~maglev.validity.SIGMAS` standard deviations held to the limits of
:mod:`maglev.validity`, and what they are measured against (:func:`limits`).

``p`` is any parameter set of a vehicle with a magnet (Study C's ``CoupledParams``, the whole car's magnet):
``delta0``, ``skid_gap``, ``i_max``, ``v`` and ``derived().I0``.
"""

from __future__ import annotations

from ..status import Status
from ..validity import SIGMAS, gaussian_current_reverses, gaussian_gap_beyond
from .indices import Limits


def limits(p) -> Limits:
    """Clearance to the skids, equilibrium current, amplifier limit and speed of the parameters ``p``."""
    return Limits(p.delta0 - p.skid_gap, p.derived().I0, p.i_max, p.v)



def verdict(ind, p, what: str) -> tuple[Status, str]:
    """The status and the words of the validity rule on the indices ``ind`` of the parameters ``p``."""
    lim = limits(p)
    problems = []
    if gaussian_gap_beyond(ind.gap_rms, p.delta0):
        problems.append(f"the gap change ({ind.gap_rms * 1e3:.3g} mm RMS) exceeds half the nominal gap at "
                        f"{SIGMAS:g} sigma, beyond the linear model")
    if gaussian_current_reverses(ind.current_rms, lim.I0):
        problems.append(f"the coil current would reverse ({ind.current_rms:.3g} A RMS against I0 = {lim.I0:.3g} A, "
                        f"share of time {ind.current_zero_share:.2g}), which a real magnet cannot do")
    if problems:
        return Status.INVALID, f"{what}; " + "; ".join(problems)
    return Status.COMPLETE, what


__all__ = ["SIGMAS", "limits", "verdict"]
