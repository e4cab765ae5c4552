"""Comfort weightings of vertical acceleration: ISO 2631-1:1997 Wk, Sperling's ride index, the comfort bands.

- :func:`wk` is the frequency weighting Wk of ISO 2631-1:1997 (vertical,
  seated, Annex A): the product of a band-limiting second-order high pass
  (``f1`` = 0.4 Hz) and low pass (``f2`` = 100 Hz), both with ``Q = 1/sqrt(2)``,
  the acceleration-velocity transition
  ``(1 + p/w3) / (1 + p/(Q4 w4) + (p/w4)^2)`` and the upward step
  ``(p^2 + p w5/Q5 + w5^2) / (p^2 + p w6/Q6 + w6^2)`` with the constants of
  :data:`WK_CONSTANTS`. Its gain is 0.5 below about 1 Hz and near 1 from 4 to
  12.5 Hz, where seated people are most sensitive to vertical vibration.
- :func:`sperling_weight` is the frequency weighting of Sperling's ride index
  written as a filter (Garg and Dukkipati, *Dynamics of Railway Vehicle
  Systems*, 1984): ``B(f) = 0.588 sqrt((1.911 f^2 + (0.25 f^2)^2) /
  ((1 - 0.277 f^2)^2 + (1.563 f - 0.0368 f^3)^2))``. :func:`sperling_index`
  is ``Wz = 4.42 a_B^0.3`` with ``a_B`` the B-weighted RMS acceleration in
  m/s^2 over 0.5 to 30 Hz (:data:`SPERLING_BAND`), the energy form of
  Sperling's ``Wz = 0.896 (b^3 F(f) / f)^(1/10)`` (``b`` the amplitude of a
  harmonic acceleration in cm/s^2): for one harmonic the two agree within 2.5 %
  from 1 to 10 Hz (tested; the classic ``F(f)`` has a corner at 5.9 Hz, the
  filter is smooth) and 5 % at 20 Hz; for a spectrum this form sums energies
  instead of ``Wz^10`` over frequency bands.
- :data:`COMFORT_BANDS` are the approximate reactions of ISO 2631-1:1997,
  Annex C.2.3 (public transport), which overlap on purpose; :func:`comfort`
  names every band a weighted RMS value lies in.
"""

from __future__ import annotations

import math

import numpy as np

#: ISO 2631-1:1997 Annex A, weighting Wk: band limits f1, f2 [Hz]; transition f3, f4 [Hz], Q4; upward step
#: f5, f6 [Hz], Q5, Q6. The band-limiting filters are Butterworth (Q1 = Q2 = 1/sqrt(2)).
WK_CONSTANTS = {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63, "f5": 2.37, "Q5": 0.91,
                "f6": 3.35, "Q6": 0.91}
#: Sperling's ride index: the band of the evaluation [Hz]
SPERLING_BAND = (0.5, 30.0)
#: ISO 2631-1:1997 Annex C: (lower bound, upper bound) of the weighted RMS acceleration [m/s^2] and the reaction
COMFORT_BANDS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)
#: the upper bound of "not uncomfortable" [m/s^2]
NOT_UNCOMFORTABLE = 0.315
#: Sperling's scale for passengers' comfort (Wz and what it means)
SPERLING_SCALE = ((1.0, "just noticeable"), (2.0, "clearly noticeable"), (2.5, "more pronounced, not unpleasant"),
                  (3.0, "strong, irregular, still tolerable"), (3.25, "very irregular"),
                  (3.5, "extremely irregular, unpleasant, annoying"), (4.0, "extremely unpleasant"))


def wk_response(f) -> np.ndarray:
    """The complex frequency response of ISO 2631-1 Wk at ``f`` [Hz] (``f >= 0``)."""
    c = WK_CONSTANTS
    p = 2j * math.pi * np.asarray(f, dtype=float)
    w1, w2, w3, w4, w5, w6 = (2 * math.pi * c[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))
    q = 1.0 / math.sqrt(2.0)
    high = p**2 / (p**2 + p * w1 / q + w1**2)
    low = w2**2 / (p**2 + p * w2 / q + w2**2)
    transition = (1 + p / w3) / (1 + p / (c["Q4"] * w4) + (p / w4) ** 2)
    step = (p**2 + p * w5 / c["Q5"] + w5**2) / (p**2 + p * w6 / c["Q6"] + w6**2)
    return high * low * transition * step


def wk(f) -> np.ndarray:
    """``|Wk(f)|``, the ISO 2631-1:1997 vertical weighting at ``f`` [Hz]."""
    return np.abs(wk_response(f))


def sperling_weight(f) -> np.ndarray:
    """Sperling's vertical weighting ``B(f)`` (Garg and Dukkipati) at ``f`` [Hz], zero outside 0.5..30 Hz."""
    f = np.asarray(f, dtype=float)
    B = 0.588 * np.sqrt((1.911 * f**2 + (0.25 * f**2) ** 2)
                        / ((1 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2))
    lo, hi = SPERLING_BAND
    return np.where((f >= lo) & (f <= hi), B, 0.0)


def sperling_index(a_b: float) -> float:
    """``Wz = 4.42 a_B^0.3`` from the B-weighted RMS acceleration ``a_B`` [m/s^2]."""
    return 4.42 * float(a_b) ** 0.3 if a_b > 0 else 0.0


def sperling_classic(b_cm: float, f: float) -> float:
    """Sperling's formula for one harmonic: ``0.896 (b^3 F(f) / f)^(1/10)``, ``b`` its amplitude in cm/s^2
    (vertical ``F = 0.325 f^2`` to 5.9 Hz, ``400 / f^2`` to 20 Hz, 1 above): the check of :func:`sperling_index`."""
    F = 0.325 * f**2 if f < 5.9 else (400.0 / f**2 if f < 20.0 else 1.0)
    return 0.896 * (b_cm**3 * F / f) ** 0.1


def comfort(a_w: float) -> str:
    """The ISO 2631-1 Annex C reactions a weighted RMS acceleration ``a_w`` [m/s^2] lies in (overlaps joined)."""
    if not math.isfinite(a_w):
        return "unknown"
    names = [name for lo, hi, name in COMFORT_BANDS if lo <= a_w < hi]
    return " / ".join(names)


def sperling_meaning(wz: float) -> str:
    """The comfort scale's words for a ride index ``wz``."""
    if not math.isfinite(wz):
        return "unknown"
    words = "imperceptible"
    for lo, text in SPERLING_SCALE:
        if wz >= lo:
            words = text
    return words


__all__ = ["WK_CONSTANTS", "SPERLING_BAND", "COMFORT_BANDS", "NOT_UNCOMFORTABLE", "SPERLING_SCALE", "wk_response",
           "wk", "sperling_weight", "sperling_index", "sperling_classic", "comfort", "sperling_meaning"]
