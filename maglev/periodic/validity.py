"""Whether an orbit lies where its model means something: one set of indicators and warnings for every
study and every method, computed from samples of the orbit over one period.

The indicators (:class:`~maglev.periodic.results.Validity`): the peak gap change against ``delta0``, the
peak current deviation against ``I0``, whether the current reverses (a model without clipping), the
third-order force's error against the exact one, the shares of the period with the current clipped or in
contact (``bounded``), the share of the highest harmonic kept (harmonic balance), and the secondary
suspension's peak stroke against the model's assumed ``stroke_max`` (a note: the orbit is still the
model's). Every warning makes the orbit ``INVALID``.
"""

from __future__ import annotations

import numpy as np

from ..validity import PHYSICAL_GAP, REVERSAL_SHARE, Reversal, beyond_small_gap, reversal
from .model import OrbitModel
from .results import Validity

SAMPLES = 128  # per period, for a smooth force model
FINE_SAMPLES = 1024  # the bounded model: a contact lasting 1 % of a period spans 10 samples


def samples_per_period(model: OrbitModel) -> int:
    return SAMPLES if model.smooth else FINE_SAMPLES


def highest_harmonic_share(cos: np.ndarray, sin: np.ndarray) -> float:
    """``A_H / sqrt(sum_k A_k^2)`` of one series: the share of the highest harmonic kept (truncation); of
    several (rows: the gaps of several magnets), the largest."""
    if np.ndim(cos) == 2:
        return max((highest_harmonic_share(c, s) for c, s in zip(cos, sin, strict=True)), default=0.0)
    amp = np.hypot(cos, sin)
    total = float(np.sqrt(np.sum(amp * amp)))
    return float(amp[-1] / total) if total > 0 and amp.size else 0.0


def assess(model: OrbitModel, q: np.ndarray, v: np.ndarray, highest_harmonic: float = 0.0) -> Validity:
    """The validity of an orbit from its samples ``q``, ``q'`` (each ``(n, N)``, one period). With several
    magnets (:class:`~maglev.models.system.GapLaws`, a :class:`~maglev.models.magnet_force.MagnetSet`) every
    indicator is the worst magnet's."""
    law, mf = model.law, model.magnet
    limit = float(getattr(model.params, "stroke_max", np.inf))  # the Duffing oscillator has none
    s, sd, i = law.b @ q, law.b @ v, law.cq @ q + law.cv @ v
    if mf is None:  # a model without a magnet (the Duffing oscillator): nothing to limit
        return Validity(0.0, 0.0, False, None, [], highest_harmonic=highest_harmonic, stroke_limit=limit)
    gap = float(np.abs(s).max() / model.delta0)
    bounded = mf.kind == "bounded"
    cur_i = mf.current_at(i) - mf.I0 if bounded else i
    I0 = np.asarray(mf.I0, dtype=float)  # a column per magnet for several
    cur = float(np.max(np.abs(cur_i) / I0)) if np.all(I0 > 0) else np.inf
    rev = (not bounded) and bool(np.min(mf.I0 + i) < 0)
    terr = mf.taylor_error_at(s, i) if mf.kind == "taylor3" else None
    stroke = float(np.abs(model.stroke_row @ q).max())
    warns = []
    if model.smooth and gap >= PHYSICAL_GAP:
        warns.append(f"peak |s| is {gap:.2f} delta0: the orbit leaves the physical gap")
    elif model.smooth and beyond_small_gap(gap):
        warns.append(f"peak |s| is {gap:.2f} delta0: far outside small-gap linearisation")
    if rev:
        warns.append("the coil current I0 + i becomes negative, which a real magnet cannot do")
    if terr is not None and terr > 0.1:
        warns.append(f"the third-order force differs from the exact one by {100 * min(terr, 99.99):.0f} % "
                     "on this orbit")
    return Validity(gap, cur, rev, terr, warns, fractions=mf.shares(s, sd, i), highest_harmonic=highest_harmonic,
                    peak_stroke=stroke, stroke_limit=limit)


__all__ = ["SAMPLES", "FINE_SAMPLES", "samples_per_period", "highest_harmonic_share", "assess", "REVERSAL_SHARE",
           "Reversal", "reversal"]
