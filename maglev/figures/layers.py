"""The one drawing of each result: the labelled lines a chart of it holds, for the figures and the dashboard.

A result becomes :class:`~maglev.figures.chart.Line` objects here and nowhere else: which quantity in which
displayed unit (mm), which colour, the stable runs solid and the unstable runs dashed red (labelled
``"<name> unstable"``), the folds as rings, the points shooting made as dots, a sweep's gains that are not
stable left out, the comfort bands as dashed levels. :mod:`maglev.figures` draws these lines with
matplotlib and ``app.plots`` turns the very same lines into uPlot series, so a chart on screen, its PNG
export and the CLI's ``--plot`` are one drawing with one legend. No GUI, no matplotlib.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..status import good_cells
from .chart import Line

# the palette (CSS colours, one for the figures, the dashboard and its HTML legends) and the mm scale
from .style import BLUE, DARK, DOWN, GREEN, GREY, MM, ORANGE, PURPLE, RED, UP  # noqa: F401 - re-exported

UNSTABLE_DASH = (6.0, 4.0)
SHOOTING_LABEL = "shooting"  #: the legend entry of the points shooting solved (``"shooting (...)"``)
FOLD_LABEL = "fold"
NOT_COMPLETE = "not complete"  #: the legend entry of the points whose status is not good


def unstable_label(label: str) -> str:
    """The legend entry of a curve's unstable runs: ``"magnet s unstable"`` (``"unstable"`` alone unnamed)."""
    return f"{label} unstable" if label else "unstable"


def runs(mask: np.ndarray) -> list[tuple[int, int, bool]]:
    """Maximal runs of equal truth value: ``(start, stop_exclusive, value)``.

    Consecutive runs share their boundary point so a curve split into stable
    and unstable runs has no visual gap.
    """
    mask = np.asarray(mask, dtype=bool)
    n = mask.size
    if n == 0:
        return []
    edges = np.flatnonzero(np.diff(mask.astype(np.int8))) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [n]])
    out = []
    for i, (a, b) in enumerate(zip(starts, stops, strict=True)):
        b_draw = min(int(b) + 1, n) if i < len(starts) - 1 else int(b)
        out.append((int(a), b_draw, bool(mask[a])))
    return out


def branch_lines(x, y, stable, *, color: str, label: str = "", segments=None, width: float = 2.0,
                 dash: tuple[float, ...] | None = None, unstable_color: str = RED) -> list[Line]:
    """A curve as solid stable runs in ``color`` and dashed unstable runs (``unstable_color``), per branch.

    ``stable`` holds True/False/None per point (None: not judged, drawn as stable); ``stable=None`` draws
    the whole curve as one unjudged line. ``segments`` (index arrays, e.g. a curve traced from both ends)
    are drawn apart, so no line crosses the gap between them.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    segments = segments if segments is not None else [np.arange(x.size)]
    st = None if stable is None else np.array([True if s is None else bool(s) for s in stable], dtype=bool)
    out = []
    for idx in segments:
        idx = np.asarray(idx, dtype=int)
        if idx.size == 0:
            continue
        if st is None:
            out.append(Line(x[idx], y[idx], color=color, label=label, width=width, dash=dash))
            continue
        for a, b, ok in runs(st[idx]):
            part = idx[a:b]
            out.append(Line(x[part], y[part], color=color if ok else unstable_color, width=width,
                            dash=dash if ok else UNSTABLE_DASH, label=label if ok else unstable_label(label)))
    return out


def stable_or_none(curve: Any) -> np.ndarray | None:
    """The curve's stability per point (None judged stable), or ``None`` when no point was judged."""
    st = getattr(curve, "stable", None)
    if st is None:
        return None
    st = list(st)
    if all(s is None for s in st):
        return None
    return np.asarray([True if s is None else bool(s) for s in st])


def _of_dof(curve: Any, quantity: str, dof: int) -> tuple[np.ndarray, np.ndarray]:
    """The curve's parameter values and ``quantity`` of one DOF [mm]."""
    x = np.asarray(curve.values, dtype=float)
    return x, np.asarray(getattr(curve, quantity), dtype=float).reshape(x.size, -1)[:, dof] * MM


def curve_lines(curve: Any, quantity: str, dof: int, *, color: str, label: str, grey: bool = False,
                width: float | None = None) -> list[Line]:
    """Amplitude (``"amplitude1"``), offset (``"a0"``) or gap amplitude of one DOF against the curve's
    parameter [mm], split into stable and unstable runs per branch (``curve.segments()``). ``grey``: a
    reference curve (a pin), all in its own colour, thinner, unsplit."""
    x, y = _of_dof(curve, quantity, dof)
    segments = curve.segments() if callable(getattr(curve, "segments", None)) else None
    return branch_lines(x, y, None if grey else stable_or_none(curve), color=color, label=label, segments=segments,
                        width=width if width is not None else (1.5 if grey else 2.0))


def fold_line(curve: Any, quantity: str | None = None, dof: int = 0, *, x=None, y=None) -> Line:
    """Rings at the curve's turning points: of ``quantity``'s DOF [mm], or on the given ``x``, ``y``."""
    if x is None or y is None:
        x, y = _of_dof(curve, quantity, dof)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    idx = [int(f.index) for f in getattr(curve, "folds", []) if 0 <= int(f.index) < y.size]
    return Line(x[idx], y[idx], color=DARK, markers=True, hollow=True, marker_size=9.0, label=FOLD_LABEL)


def shooting_line(curve: Any, quantity: str, dof: int) -> Line | None:
    """Dots on the points shooting solved (``None`` when harmonic balance made every point): the method is a
    property of the point, shown on top of the one line."""
    methods = np.asarray(getattr(curve, "methods", ()), dtype=object)
    shot = methods == "shooting"
    if not shot.any():
        return None
    x, y = _of_dof(curve, quantity, dof)
    label = SHOOTING_LABEL + (" (every point solved by shooting)" if shot.all() else
                              " (the points solved by shooting, the rest by harmonic balance)")
    return Line(x[shot], y[shot], color=DARK, markers=True, marker_size=4.0, label=label)


def orbit_curve_lines(curve: Any, quantity: str, dof: int, *, color: str, label: str,
                      width: float | None = None) -> list[Line]:
    """One DOF of a periodic-orbit curve (Study A or C) as a chart draws it: the split curve, then the points
    shooting made, then the folds (when it has any)."""
    lines = curve_lines(curve, quantity, dof, color=color, label=label, width=width)
    shot = shooting_line(curve, quantity, dof)
    lines += [shot] if shot is not None else []
    return lines + ([fold_line(curve, quantity, dof)] if len(getattr(curve, "folds", ())) else [])


def masked_lines(x, y, ok, *, color: str, label: str, width: float = 2.0) -> list[Line]:
    """Only the runs where ``ok`` holds and ``y`` is finite (a sweep's stable gains, a speed curve's complete
    speeds): what is left out is a gap, never a line through it."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.asarray(ok, dtype=bool) & np.isfinite(y)
    return [Line(x[a:b], y[a:b], color=color, label=label, width=width) for a, b, good in _plain_runs(ok) if good]


def _plain_runs(mask: np.ndarray) -> list[tuple[int, int, bool]]:
    edges = np.flatnonzero(np.diff(mask.astype(np.int8))) + 1
    bounds = [0, *edges.tolist(), mask.size]
    return [(a, b, bool(mask[a])) for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]


def not_complete_lines(x, y, statuses, *, color: str = DARK, hollow: bool = True) -> list[Line]:
    """Markers (rings by default) on every point whose status is not good (:func:`maglev.status.good_cells`),
    one set per status, named in the legend ``"not complete (<status>, see the note)"``."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    status = _values(statuses)
    bad = ~good_cells(status)
    return [Line(x[status == st], y[status == st], color=color, markers=True, hollow=hollow, marker_size=6.0,
                 label=f"{NOT_COMPLETE} ({st}, see the note)") for st in sorted(set(status[bad]))]


def _values(statuses) -> np.ndarray:
    return np.array([str(getattr(s, "value", s)) for s in statuses], dtype=object).astype(str)


# -- one line set per result type ------------------------------------------------------------------------

def duffing_lines(curve: Any, sweeps=()) -> list[Line]:
    """The Duffing curve (split, folds) and the sweeps: up as large rings, down as small dots over them, so
    where the two agree a dot sits in a ring and on the hysteresis loop each shows alone."""
    w, a = np.asarray(curve.omega, dtype=float), np.asarray(curve.amplitude1, dtype=float)
    lines = branch_lines(w, a, curve.stable, color=BLUE, label="harmonic balance")
    lines += [fold_line(curve, x=w, y=a)] if len(curve.folds) else []
    for s in sorted(sweeps, key=lambda s: s.direction != "up"):
        up = s.direction == "up"
        order = np.argsort(s.omega)
        lines.append(Line(np.asarray(s.omega)[order], np.asarray(s.amplitude1)[order], color=UP if up else DOWN,
                          markers=True, marker_size=11.0 if up else 5.0, hollow=up, label=f"sweep {s.direction}"))
    return lines


GAIN_INDICES = (("alpha", BLUE), ("beta", PURPLE), ("gamma", ORANGE))


def gain_sweep_lines(sw: Any) -> list[Line]:
    """Study B's indices alpha, beta, gamma [mm·s] against the swept gain, the unstable gains left out."""
    x = np.asarray(sw.values, dtype=float)
    ok = np.asarray(sw.stable, dtype=bool)
    out = []
    for name, color in GAIN_INDICES:
        y = np.ma.filled(np.ma.asarray(getattr(sw, name), dtype=float), np.nan) * MM
        out += masked_lines(x, y, ok, color=color, label=name)
    return out


def ride_speed_lines(curve: Any, *, color: str = BLUE, label: str = "") -> list[Line]:
    """The Wk-weighted RMS acceleration [m/s^2] against speed: drawn where complete, every other speed a
    red dot, by its status (beyond the model's range the curve goes on as dots)."""
    v = np.asarray(curve.v_kmh, dtype=float)
    a = np.asarray(curve.values("acc_wk_rms"), dtype=float)
    ok = good_cells(_values(curve.statuses))
    return (masked_lines(v, a, ok, color=color, label=label or f"a_w ({curve.method}, {curve.guideway})")
            + not_complete_lines(v, a, curve.statuses, color=RED, hollow=False))


BAND_COLORS = ("#e0b000", "#e08a1e", "#d1352b", "#a3241c", "#6e1410")


def band_top(a_max: float) -> float:
    """The highest level [m/s^2] a speed chart whose largest a_w is ``a_max`` draws comfort bands up to: a
    tenth above it, and at least the end of "not uncomfortable" (the margin a reader looks for)."""
    from ..studies.ride.weighting import NOT_UNCOMFORTABLE

    a_max = float(a_max) if np.isfinite(a_max) else 0.0
    return max(a_max, NOT_UNCOMFORTABLE) * 1.1


def comfort_band_lines(v_range, top: float) -> list[Line]:
    """The lower bounds of ISO 2631-1's comfort bands up to ``top`` [m/s^2] (:func:`band_top`), dashed across
    ``v_range`` [km/h]."""
    from ..studies.ride.weighting import COMFORT_BANDS

    bands = [(lo, name) for lo, _, name in COMFORT_BANDS if 0 < lo <= top]
    v = [float(min(v_range)), float(max(v_range))]
    return [Line(v, [lo, lo], color=color, width=1.2, dash=(6.0, 4.0), label=f"{name} from {lo:g} m/s^2")
            for (lo, name), color in zip(bands, BAND_COLORS, strict=False)]
