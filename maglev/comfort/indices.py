"""Ride indices from a PSD (the spectral method) or from time histories (one Monte Carlo sample).

Both give the same :class:`Indices`: the car body's vertical acceleration RMS,
unweighted and ISO 2631-1 Wk-weighted, Sperling's ``Wz`` (B-weighted RMS over
0.5..30 Hz, see :mod:`.weighting`), the gap change's RMS, the share of time
and the rate per km at which the gap closes to the skid clearance
(``delta0 + s <= skid_gap``), the coil current deviation's RMS and the shares
of time with the total current ``I0 + i`` at or below zero and at or above
``i_max``. From a PSD the shares and rates are those of a Gaussian process
(``Phi(-d / sigma)`` and Rice's formula ``nu = sigma' / (2 pi sigma)
exp(-d^2 / (2 sigma^2))`` for the crossings of the level ``-d``); from a
record they are counted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .weighting import sperling_index, sperling_weight, wk

#: names of the scalar indices, with their units
INDEX_UNITS = {
    "acc_rms": "m/s^2", "acc_wk_rms": "m/s^2", "sperling_wz": "-", "gap_rms": "m", "gap_rate_rms": "m/s",
    "skid_share": "-", "skid_per_km": "1/km", "current_rms": "A", "current_zero_share": "-",
    "current_saturated_share": "-", "peak_gap": "m", "min_current": "A",
}


@dataclass
class Indices:
    """The scalar ride indices of one run (SI; see :data:`INDEX_UNITS`)."""

    acc_rms: float
    acc_wk_rms: float
    sperling_wz: float
    gap_rms: float
    gap_rate_rms: float
    skid_share: float  # share of time with the gap at or below the skid clearance
    skid_per_km: float  # closures of the gap to the skid clearance per km travelled
    current_rms: float  # of the current deviation i [A]
    current_zero_share: float  # share of time with I0 + i <= 0
    current_saturated_share: float  # share of time with I0 + i >= i_max
    peak_gap: float  # largest |s| (a record), or 4 sigma (a PSD) [m]
    min_current: float  # smallest I0 + i (a record), or I0 - 4 sigma (a PSD) [A]

    def to_dict(self) -> dict:
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}

    @staticmethod
    def names() -> tuple[str, ...]:
        return tuple(f.name for f in fields(Indices))


@dataclass(frozen=True)
class Limits:
    """What a run is measured against: clearance to the skids, equilibrium current and amplifier limit, speed."""

    clearance: float  # delta0 - skid_gap [m]
    I0: float  # [A]
    i_max: float  # [A]
    v: float  # [m/s]


def _phi_lower(x: float) -> float:
    """``P(N(0, 1) <= -x)``."""
    return 0.5 * math.erfc(x / math.sqrt(2.0))


def from_psd(f: np.ndarray, G: dict[str, np.ndarray], lim: Limits) -> Indices:
    """Indices of one-sided PSDs per Hz on the frequency grid ``f`` [Hz] (log-spaced): ``G["acc"]``
    [(m/s^2)^2/Hz], ``G["gap"]`` [m^2/Hz], ``G["gap_rate"]``, ``G["current"]`` [A^2/Hz]; lines (a periodic lift)
    may be added as variances in ``G["lines"]`` (a dict of the same keys plus ``acc_wk``, ``acc_b``)."""
    def integral(y):
        return float(np.trapezoid(y * f, np.log(f))) if f.size > 1 else 0.0

    lines = G.get("lines", {})
    var = {k: integral(G[k]) + lines.get(k, 0.0) for k in ("acc", "gap", "gap_rate", "current")}
    var["acc_wk"] = integral(G["acc"] * wk(f) ** 2) + lines.get("acc_wk", 0.0)
    var["acc_b"] = integral(G["acc"] * sperling_weight(f) ** 2) + lines.get("acc_b", 0.0)
    sd = {k: math.sqrt(max(v, 0.0)) for k, v in var.items()}
    s, ds, i = sd["gap"], sd["gap_rate"], sd["current"]
    share = _phi_lower(lim.clearance / s) if s > 0 else 0.0
    rate = ds / (2 * math.pi * s) * math.exp(-0.5 * (lim.clearance / s) ** 2) if s > 0 else 0.0
    return Indices(
        acc_rms=sd["acc"], acc_wk_rms=sd["acc_wk"], sperling_wz=sperling_index(sd["acc_b"]), gap_rms=s,
        gap_rate_rms=ds, skid_share=share, skid_per_km=rate * 1000.0 / lim.v, current_rms=i,
        current_zero_share=_phi_lower(lim.I0 / i) if i > 0 else 0.0,
        current_saturated_share=_phi_lower((lim.i_max - lim.I0) / i) if i > 0 else 0.0,
        peak_gap=4.0 * s, min_current=lim.I0 - 4.0 * i)


def weighted_rms(a: np.ndarray, dt: float, weight) -> float:
    """RMS of ``a`` filtered by the magnitude ``weight(f)`` (FFT of the mean-free record; zero phase)."""
    a = np.asarray(a, dtype=float) - float(np.mean(a))
    X = np.fft.rfft(a)
    f = np.fft.rfftfreq(a.size, dt)
    P = np.abs(X * weight(f)) ** 2
    P[1:] *= 2.0
    if a.size % 2 == 0:
        P[-1] /= 2.0
    return math.sqrt(float(P.sum()) / a.size**2)


def _crossings_down(x: np.ndarray, level: float) -> int:
    """How often ``x`` falls through ``level`` (from above to at or below)."""
    below = x <= level
    return int(np.count_nonzero(below[1:] & ~below[:-1]) + (1 if below.size and below[0] else 0))


def from_record(dt: float, acc: np.ndarray, gap: np.ndarray, current: np.ndarray, lim: Limits) -> Indices:
    """Indices of one record sampled every ``dt`` [s]: car-body acceleration, gap change ``s``, current
    deviation ``i`` (the controller's demand; a ``bounded`` magnet clips ``I0 + i`` to ``[0, i_max]``)."""
    acc, gap, current = (np.asarray(x, dtype=float) for x in (acc, gap, current))
    n = acc.size
    rate = np.gradient(gap, dt) if n > 2 else np.zeros(n)
    total = lim.I0 + current
    length_km = max(lim.v * dt * max(n - 1, 1), 1e-12) / 1000.0
    return Indices(
        acc_rms=float(np.sqrt(np.mean((acc - acc.mean()) ** 2))), acc_wk_rms=weighted_rms(acc, dt, wk),
        sperling_wz=sperling_index(weighted_rms(acc, dt, sperling_weight)),
        gap_rms=float(np.sqrt(np.mean(gap**2))), gap_rate_rms=float(np.sqrt(np.mean(rate**2))),
        skid_share=float(np.mean(gap <= -lim.clearance)),
        skid_per_km=_crossings_down(gap, -lim.clearance) / length_km,
        current_rms=float(np.sqrt(np.mean(current**2))), current_zero_share=float(np.mean(total <= 0.0)),
        current_saturated_share=float(np.mean(total >= lim.i_max)), peak_gap=float(np.max(np.abs(gap))),
        min_current=float(np.min(total)))


#: indices that are root-mean-square values: their samples are averaged in the mean square
RMS_INDICES = ("acc_rms", "acc_wk_rms", "gap_rms", "gap_rate_rms", "current_rms")


def combine(samples: list[Indices], t_crit: float | None) -> tuple[Indices, dict[str, list[float]]]:
    """The mean over Monte Carlo samples and a confidence interval per index (``t_crit`` Student's quantile;
    ``None`` with one sample: no interval). RMS values are averaged as mean squares (the interval of the mean
    square, square-rooted); Sperling's ``Wz`` follows from the mean B-weighted mean square; peaks are maxima,
    the smallest current a minimum."""
    names = Indices.names()
    data = {k: np.array([getattr(s, k) for s in samples]) for k in names}
    data["acc_b_ms"] = np.array([(s.sperling_wz / 4.42) ** (2 / 0.3) for s in samples])
    mean, ci = {}, {}
    n = len(samples)

    def interval(x: np.ndarray) -> tuple[float, float, float]:
        m = float(x.mean())
        if n < 2 or t_crit is None:
            return m, math.nan, math.nan
        half = t_crit * float(x.std(ddof=1)) / math.sqrt(n)
        return m, m - half, m + half

    for k in names:
        if k in RMS_INDICES:
            m, lo, hi = interval(data[k] ** 2)
            mean[k], ci[k] = math.sqrt(m), [math.sqrt(max(lo, 0.0)), math.sqrt(max(hi, 0.0))]
        elif k == "sperling_wz":
            m, lo, hi = interval(data["acc_b_ms"])
            mean[k] = sperling_index(math.sqrt(m))
            ci[k] = [sperling_index(math.sqrt(max(lo, 0.0))), sperling_index(math.sqrt(max(hi, 0.0)))]
        elif k == "peak_gap":
            mean[k], ci[k] = float(data[k].max()), [math.nan, math.nan]
        elif k == "min_current":
            mean[k], ci[k] = float(data[k].min()), [math.nan, math.nan]
        else:
            m, lo, hi = interval(data[k])
            mean[k], ci[k] = m, [max(lo, 0.0), hi]
    if n < 2 or t_crit is None:
        ci = {k: [math.nan, math.nan] for k in names}
    return Indices(**mean), ci


CONFIDENCE = 0.95  # of the interval over samples
GRID = 1200  # points of the Omega grid over the band of a spectral estimate


def t_quantile(n: int) -> float | None:
    """Student's two-sided :data:`CONFIDENCE` quantile for ``n`` samples (``None`` below 2)."""
    if n < 2:
        return None
    from scipy.special import stdtrit

    return float(stdtrit(n - 1, 0.5 + 0.5 * CONFIDENCE))


__all__ = ["INDEX_UNITS", "Indices", "Limits", "from_psd", "weighted_rms", "from_record", "RMS_INDICES", "combine",
           "CONFIDENCE", "GRID", "t_quantile"]
