"""Transformed y axes for uPlot charts: logarithmic and signed-logarithmic, drawn on a linear scale.

Pure functions of :class:`app.plots.PlotData`, no GUI. The values are drawn transformed
(``log10(y)``; ``sign(y) log10(1 + |y| / t)``) and the axis gets ticks placed and labelled at the
decades in the data's own unit (0.001, 0.01, 0.1 mm), because uPlot's ``distr: 3`` log scale draws
the NaN gaps of aligned data as lines to the bottom of the chart (see :class:`app.panels.common.PlotWidget`).
"""

from __future__ import annotations

import numpy as np

from . import plots

LOG_DECADES = 4  # most decades a log axis shows below its top: smaller values are of no interest on a chart


def log_range(pd: plots.PlotData) -> tuple[float, float]:
    """Whole decades around the positive data of ``pd`` (a log axis' range), at most LOG_DECADES deep."""
    ys = np.concatenate([np.asarray(y, dtype=float) for y in pd.data[1:]]) if len(pd.data) > 1 else np.zeros(0)
    pos = ys[np.isfinite(ys) & (ys > 0)]
    if pos.size == 0:
        return (0.1, 10.0)
    hi = float(np.ceil(np.log10(pos.max())))
    lo = max(float(np.floor(np.log10(pos.min()))), hi - LOG_DECADES)
    return (float(10.0 ** lo), float(10.0 ** max(hi, lo + 1)))


def decade_ticks(rng: tuple[float, float]) -> tuple[list[float], list[str]]:
    """Tick positions (log10) and labels of a log axis over ``rng``: each decade labelled in the axis' unit,
    2 and 5 between them (labelled too when the axis spans two decades or less)."""
    lo, hi = (round(float(np.log10(v))) for v in rng)
    label_minor = hi - lo <= 2
    splits, values = [], []
    for d in range(lo, hi + 1):
        for m in (1, 2, 5):
            if d == hi and m > 1:
                break
            splits.append(float(np.log10(m * 10.0 ** d)))
            values.append(_plain(m * 10.0 ** d) if m == 1 or label_minor else "")
    return splits, values


def _plain(v: float) -> str:
    return np.format_float_positional(v, precision=12, trim="-")  # 0.0001, never 1e-04


Y_SCALES = ("linear", "log", "symlog")
SYMLOG_DECADES = 3  # a signed log axis resolves values down to this many decades below the largest


class YAxis:
    """A transformed y axis drawn on uPlot's linear scale: the transform, its range and its ticks."""

    def __init__(self, kind: str, pd: plots.PlotData) -> None:
        self.kind, self.pd = kind, pd
        ys = np.concatenate([np.asarray(y, dtype=float) for y in pd.data[1:]]) if len(pd.data) > 1 else np.zeros(0)
        self.ys = ys[np.isfinite(ys)]
        top = float(np.abs(self.ys).max()) if self.ys.size and np.any(self.ys) else 1.0
        self.t = float(10.0 ** (np.floor(np.log10(top)) - SYMLOG_DECADES))  # symlog: linear below t

    @classmethod
    def of(cls, kind: str, pd: plots.PlotData) -> YAxis:
        return cls(kind, pd)

    def transform(self, y) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.kind == "log":  # zero and negative values are gaps
                return np.where(y > 0, np.log10(y), np.nan)
            return np.sign(y) * np.log10(1.0 + np.abs(y) / self.t)

    def range(self) -> tuple[float, float]:
        if self.kind == "log":
            lo, hi = log_range(self.pd)
            return (float(np.log10(lo)), float(np.log10(hi)))
        lo, hi = (float(min(self.ys.min(), 0.0)), float(max(self.ys.max(), 0.0))) if self.ys.size else (-1.0, 1.0)
        a, b = float(self.transform(lo)), float(self.transform(hi))
        pad = 0.06 * max(b - a, 1.0)
        return (a - pad if a < 0 else 0.0, b + pad if b > 0 else 0.0)

    def value_range(self) -> tuple[float, float]:
        """symlog: :meth:`range` back in the data's unit."""
        return tuple(float(np.sign(u) * self.t * (10.0 ** abs(u) - 1.0)) for u in self.range())

    def ticks(self) -> tuple[list[float], list[str]]:
        if self.kind == "log":
            return decade_ticks(log_range(self.pd))
        lo, hi = self.value_range()
        values = [0.0]
        d = np.log10(self.t) + 1
        while 10.0 ** d <= max(abs(lo), abs(hi)) * (1 + 1e-9):
            values += [v for v in (-(10.0 ** d), 10.0 ** d) if lo <= v <= hi]
            d += 1
        values.sort()
        return [float(self.transform(v)) for v in values], [_plain(v) if v else "0" for v in values]


MIN_TICKS = 3  # labelled ticks on every axis: two ticks give no scale to read between
MAX_TICKS = 6  # more labels than this crowd a chart a few hundred pixels wide


def linear_ticks(lo: float, hi: float) -> tuple[list[float], list[str]]:
    """Ticks of a linear axis over ``[lo, hi]``: multiples of a 1-2-5 step, MIN_TICKS to MAX_TICKS of them,
    labelled with the step's decimals (never "-0", never "1.389")."""
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        return [], []
    step = plots.nice_step(hi - lo)
    ladder = [m * 10.0 ** e for e in range(int(np.floor(np.log10(step))) - 2, int(np.floor(np.log10(step))) + 3)
              for m in (1.0, 2.0, 5.0)]
    best = None
    for s in sorted(ladder, key=lambda s: abs(np.log(s / step))):  # the nearest step that gives a good count
        ks = np.arange(np.ceil(lo / s - 1e-9), np.floor(hi / s + 1e-9) + 1)
        if MIN_TICKS <= ks.size <= MAX_TICKS:
            best = s, ks
            break
    if best is None:
        s = step
        ks = np.arange(np.ceil(lo / s - 1e-9), np.floor(hi / s + 1e-9) + 1)
    else:
        s, ks = best
    decimals = max(0, -int(np.floor(np.log10(s) + 1e-9)))
    values = [float(k * s) for k in ks]
    return values, [_fixed(v, decimals) for v in values]


def _fixed(v: float, decimals: int) -> str:
    text = f"{v:.{decimals}f}"
    return "0" if float(text) == 0.0 else text  # "-0.00" is zero


def log_ticks(lo: float, hi: float) -> tuple[list[float], list[str]]:
    """Ticks of a logarithmic axis over ``[lo, hi]`` (positions in the data's unit): decades labelled, then
    5, then 2, then 3 and 7 between them as long as fewer than MIN_TICKS are labelled; the others as
    unlabelled minor ticks; a range too narrow for any of that gets linear ticks."""
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo <= 0 or hi <= lo:
        return [], []
    d0, d1 = int(np.floor(np.log10(lo))), int(np.ceil(np.log10(hi)))
    inside = [(m, m * 10.0 ** d) for d in range(d0, d1 + 1) for m in range(1, 10)
              if lo * (1 - 1e-9) <= m * 10.0 ** d <= hi * (1 + 1e-9)]
    for mantissas in ((1,), (1, 5), (1, 2, 5), (1, 2, 3, 5, 7), tuple(range(1, 10))):
        labelled = [v for m, v in inside if m in mantissas]
        if len(labelled) >= MIN_TICKS:
            break
    else:
        return linear_ticks(lo, hi)
    keep = set(mantissas)
    return [v for _, v in inside], [_plain(float(f"{v:.12g}")) if m in keep else "" for m, v in inside]
