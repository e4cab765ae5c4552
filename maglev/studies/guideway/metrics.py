"""Study B, performance indices of a run: the paper's alpha, beta, gamma, ripple, reach and settling time."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RunIndices:
    """Indices of one run on its output grid (paper eq. 34-36), SI units.

    ``alpha = ∫|z - z_ref| dt``, ``beta = ∫|z_e - (z_ref + g0)| dt``,
    ``gamma = ∫|z_g - g0| dt`` [m*s]; ``ripple``: the largest deviation of the
    magnet, the gap and the beam [m] after ``ripple_start`` (None when the run
    ended before); ``reach_time`` / ``settling_time``: first entry / last exit
    of the gap into / from ``±band`` around its reference after ``t_from`` [s]
    (``settling_time`` None when the run ended on an event or never settled).
    """

    indices: dict
    ripple: dict
    reach_time: float | None
    settling_time: float | None

    @classmethod
    def of(cls, t: np.ndarray, gap: np.ndarray, z_e: np.ndarray, z_g: np.ndarray, *, z_ref: np.ndarray,
           g0: float, t_from: float, ripple_start: float, band: float, ended: bool) -> RunIndices:
        """``z_ref`` is the gap reference on ``t``; ``ended``: the run stopped on an event."""
        ze_ref = z_ref + g0
        indices = {
            "alpha": float(np.trapezoid(np.abs(gap - z_ref), t)),
            "beta": float(np.trapezoid(np.abs(z_e - ze_ref), t)),
            "gamma": float(np.trapezoid(np.abs(z_g - g0), t)),
        }
        win = t >= ripple_start
        ripple = {  # None when the run ended (event) before the ripple window
            "magnet": float(np.max(np.abs(z_e[win] - ze_ref[win]))) if win.any() else None,
            "gap": float(np.max(np.abs(gap[win] - z_ref[win]))) if win.any() else None,
            "beam": float(np.max(np.abs(z_g[win] - g0))) if win.any() else None,
        }
        reach, settle = _reach_and_settle(t, np.abs(gap - z_ref) <= band, max(t_from, 0.0), ended)
        return cls(indices=indices, ripple=ripple, reach_time=reach, settling_time=settle)


def _reach_and_settle(t: np.ndarray, inside: np.ndarray, t_from: float,
                      ended: bool) -> tuple[float | None, float | None]:
    after = t >= t_from
    idx = np.nonzero(after & inside)[0]
    reach = float(t[idx[0]]) if idx.size else None
    if ended:
        return reach, None
    outside = np.nonzero(after & ~inside)[0]
    if outside.size == 0:
        return reach, float(t_from)
    if outside[-1] < t.size - 1:
        return reach, float(t[outside[-1] + 1])
    return reach, None
