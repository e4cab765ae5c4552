"""The lines of a result to uPlot's plot data: pure functions, no GUI.

What a result's chart holds (its labelled lines: colour, dash, the stable and
unstable runs, folds, markers) is drawn once, in :mod:`maglev.figures.layers`,
for the figures and this dashboard alike; the names the panels call
(``curve_layers``, ``branch_layers``, ``fold_layer``, ...) are those lines.
This module turns them into what viser's uPlot widget takes.

The dashboard draws with viser's uPlot widget, whose "aligned" mode wants
one shared, ascending x array. Amplitude-frequency curves fold back (x is
not monotonic) and are split into stable and unstable runs, and pinned
reference curves have their own x values, so every drawable piece is a
:class:`Layer` (a polyline or a set of markers) and :func:`compose` merges
them into one sorted x array with one series per monotone piece. Ranges are
computed here because uPlot cannot auto-range data that contain NaN.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

import numpy as np

from maglev.figures import layers as _layers
from maglev.figures.chart import Line
from maglev.figures.layers import BLUE, DARK, GREEN, GREY, MM, ORANGE, PURPLE, RED, runs, stable_or_none  # noqa: F401

# the one drawing of each result (maglev.figures.layers), under the names the panels call
branch_layers = _layers.branch_lines
curve_layers = _layers.curve_lines
fold_layer = _layers.fold_line
masked_layers = _layers.masked_lines
shooting_layer = _layers.shooting_line


#: one polyline (or, with ``markers``, a set of points) to draw: the library's figure line, so a chart on
#: screen and its PNG/SVG export are the same data
Layer = Line


@dataclass
class PlotData:
    """What a uPlot widget needs: ``data`` and ``series`` plus fixed ranges."""

    data: tuple[np.ndarray, ...]
    series: tuple[dict[str, Any], ...]
    x_range: tuple[float, float]
    y_range: tuple[float, float]
    layers: list[Layer] = field(default_factory=list)

    @property
    def n_points(self) -> int:
        return int(self.data[0].size)


def nice_step(span: float) -> float:
    """A 1-2-5 step of about a fifth of ``span``."""
    raw = span / 5.0
    mag = 10.0 ** np.floor(np.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * mag:
            return float(m * mag)
    return float(10.0 * mag)


def _range(values: np.ndarray, pad: float = 0.04, fixed: tuple[float, float] | None = None) -> tuple[float, float]:
    """Padded data range rounded out to a 1-2-5 step.

    Rounding keeps the range unchanged for small changes of the data, so a
    redraw usually sends new data only (a changed range rebuilds the chart).
    """
    if fixed is not None:
        return (float(fixed[0]), float(fixed[1]))
    v = values[np.isfinite(values)]
    if v.size == 0:
        return (0.0, 1.0)
    lo, hi = float(v.min()), float(v.max())
    span = hi - lo
    if span <= 1e-12 * max(1.0, abs(hi)):
        span = max(abs(hi), 1.0) * 0.1
        lo, hi = lo - span, hi + span
        span = hi - lo
    nonneg, nonpos = lo >= 0.0, hi <= 0.0
    lo, hi = lo - pad * span, hi + pad * span
    step = nice_step(hi - lo)
    lo, hi = float(np.floor(lo / step) * step), float(np.ceil(hi / step) * step)
    # amplitudes never get a negative axis (nor negative data a positive one)
    return (0.0 if nonneg and lo < 0 else lo, 0.0 if nonpos and hi > 0 else hi)


def _x_window(xs: np.ndarray, fixed: tuple[float, float] | None) -> tuple[float, float]:
    """The x range, strictly wider than the data.

    uPlot finds the drawn index window by binary search on x, which assumes
    sorted x. Our x is a concatenation of layers (and folds back), but when
    the scale's min lies below every x and its max above every x, that search
    returns the first and the last index, so every layer is drawn.
    """
    finite = xs[np.isfinite(xs)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if fixed is not None:
        lo, hi = min(lo, float(fixed[0])), max(hi, float(fixed[1]))
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    eps = 1e-6 * (hi - lo)
    return (lo - eps, hi + eps)


def monotone_pieces(layer: Layer) -> list[Layer]:
    """Split a polyline where x turns back; each piece is returned with increasing x.

    Pieces share their end points so the drawn line is unbroken.
    """
    x, y = layer.x, layer.y
    if layer.markers or x.size < 3:
        order = np.argsort(x, kind="stable") if not layer.markers else np.arange(x.size)
        return [Layer(x[order], y[order], **_style(layer))] if not layer.markers else [layer]
    dx = np.sign(np.diff(x))
    # carry the last non-zero direction over flat steps
    for i in range(1, dx.size):
        if dx[i] == 0:
            dx[i] = dx[i - 1]
    cuts = np.flatnonzero(dx[1:] * dx[:-1] < 0) + 1
    bounds = [0, *cuts.tolist(), x.size - 1]
    out = []
    for a, b in pairwise(bounds):
        xs, ys = x[a : b + 1], y[a : b + 1]
        if xs[-1] < xs[0]:
            xs, ys = xs[::-1], ys[::-1]
        out.append(Layer(xs, ys, **_style(layer)))
    return out


def bridge(x: np.ndarray, y: np.ndarray, *, log_x: bool = False) -> np.ndarray:
    """A line series of aligned data with its interior gaps filled on its own straight segments.

    In uPlot's aligned model every series has a value (or NaN) at every x of
    the shared grid. When a chart holds at least four points per pixel column
    (at a device-pixel ratio of 1 far sooner than at 2) uPlot draws each column
    as the min and max of the values in it, and a NaN (which it does not take
    for a gap, unlike ``null``, which typed arrays cannot hold) poisons that
    column's min and max: a sparse series among dense ones then loses whole
    segments. Filling the NaN between a series' first and last value with points
    on its own segments (straight in log10 x on a log axis) draws the same line
    and leaves nothing to poison. NaN stays outside the series' extent.
    """
    y = np.array(y, dtype=float)
    ok = np.isfinite(y)
    idx = np.flatnonzero(ok)
    if idx.size < 2 or idx[-1] - idx[0] + 1 == idx.size:
        return y
    x = np.asarray(x, dtype=float)
    u = np.log10(np.where(x > 0, x, np.nan)) if log_x and np.all(x[idx] > 0) else x
    inner = np.zeros(y.size, dtype=bool)
    inner[idx[0] : idx[-1] + 1] = True
    fill = inner & ~ok & np.isfinite(u)
    y[fill] = np.interp(u[fill], u[idx], y[idx])
    return y


def is_line(series: dict[str, Any]) -> bool:
    """Whether a uPlot series (of :func:`compose`) is a polyline, not markers."""
    return not (series.get("points") or {}).get("show", False)


def finite_runs(layer: Layer) -> list[Layer]:
    """A polyline split where its y is not finite (a gap in the data stays a gap on the chart)."""
    ok = np.isfinite(layer.y)
    if layer.markers or ok.all():
        return [layer]
    edges = np.flatnonzero(np.diff(ok.astype(np.int8))) + 1
    bounds = [0, *edges.tolist(), ok.size]
    return [Layer(layer.x[a:b], layer.y[a:b], **_style(layer)) for a, b in pairwise(bounds) if ok[a]]


def _style(layer: Layer) -> dict[str, Any]:
    return dict(color=layer.color, label=layer.label, width=layer.width, dash=layer.dash, markers=layer.markers,
                marker_size=layer.marker_size, hollow=layer.hollow)


def compose(
    layers: Sequence[Layer],
    *,
    x_label: str = "x",
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    include_zero: bool = False,
) -> PlotData:
    """Merge layers into one aligned uPlot data set with explicit ranges.

    uPlot's aligned mode wants one ascending x array: every point of every
    layer goes into it (sorted, stable), and each layer's series holds its own
    y there and NaN elsewhere. uPlot draws a line through the NaN entries
    between a layer's points, so each layer must be monotone in x: polylines
    that fold back are split first (:func:`monotone_pieces`).
    """
    given = [layer for layer in layers if layer.x.size > 0]
    if (given and all(not g.markers for g in given) and all(np.array_equal(g.x, given[0].x) for g in given[1:])
            and np.all(np.diff(given[0].x) >= 0) and all(np.isfinite(g.y).all() for g in given)):
        return _aligned(given, x_label=x_label, x_range=x_range, y_range=y_range, include_zero=include_zero)
    pieces: list[Layer] = []
    for layer in given:
        for run in finite_runs(layer):
            pieces += monotone_pieces(run)
    if not pieces:  # uPlot needs at least one (x, y) pair
        pieces = [Layer(np.array([0.0]), np.array([np.nan]), color=GREY, label="(no data)")]
    xs_all = np.concatenate([p.x for p in pieces])
    owner = np.concatenate([np.full(p.x.size, k) for k, p in enumerate(pieces)])
    order = np.argsort(xs_all, kind="stable")
    xs = xs_all[order]
    owner = owner[order]
    ys_all = np.concatenate([p.y for p in pieces])[order]
    data = [xs]
    series: list[dict[str, Any]] = [{"label": x_label}]
    for k, layer in enumerate(pieces):
        y = np.full(xs.size, np.nan)
        mine = owner == k
        y[mine] = ys_all[mine]
        data.append(y)
        s = _series_style(layer)
        series.append(s)
    ys = ys_all if not include_zero else np.concatenate([ys_all, [0.0]])
    return PlotData(
        data=tuple(data),
        series=tuple(series),
        x_range=_x_window(xs, x_range),
        y_range=_range(ys, fixed=y_range),
        layers=list(given),
    )


def decimate(x: np.ndarray, y: np.ndarray, max_points: int = 800) -> tuple[np.ndarray, np.ndarray]:
    """Min-max decimation for display: at most ``max_points`` samples, every bucket's extremes kept.

    A plot a few hundred pixels wide cannot show more; keeping each bucket's
    minimum and maximum (in time order) preserves peaks and ripple amplitudes.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n <= max_points:
        return x, y
    buckets = max(max_points // 2 - 1, 1)
    edges = np.linspace(1, n - 1, buckets + 1).astype(int)  # first and last samples kept apart
    keep = [0]
    for a, b in pairwise(edges):
        if b <= a:
            continue
        seg = y[a:b]
        i, j = a + int(np.argmin(seg)), a + int(np.argmax(seg))
        keep += sorted({i, j})
    keep.append(n - 1)
    idx = np.unique(np.asarray(keep))
    return x[idx], y[idx]


def _series_style(layer: Layer) -> dict[str, Any]:
    s: dict[str, Any] = {"label": layer.label or "series", "spanGaps": False}
    if layer.markers:
        s["stroke"] = "rgba(0,0,0,0)"
        s["width"] = 0.0
        s["points"] = {
            "show": True,
            "size": layer.marker_size,
            "stroke": layer.color,
            "fill": "#ffffff" if layer.hollow else layer.color,
            "width": 2.0,
            "space": 0,
        }
    else:
        s["stroke"] = layer.color
        s["width"] = layer.width
        s["points"] = {"show": False}
        if layer.dash:
            s["dash"] = tuple(layer.dash)
    return s


def _aligned(layers: list[Layer], *, x_label: str, x_range, y_range, include_zero: bool) -> PlotData:
    """Layers that share one ascending x array: plain aligned data, no NaN padding."""
    x = layers[0].x
    ys = np.concatenate([lay.y for lay in layers] + ([np.array([0.0])] if include_zero else []))
    return PlotData(
        data=(x, *[lay.y for lay in layers]),
        series=({"label": x_label}, *[_series_style(lay) for lay in layers]),
        x_range=_x_window(x, x_range),
        y_range=_range(ys, fixed=y_range),
        layers=list(layers),
    )


def stem_layers(k: np.ndarray, amp: np.ndarray, *, color: str = BLUE, label: str = "") -> list[Layer]:
    """A line spectrum: one vertical stem per harmonic plus a marker on top."""
    layers = [Layer(np.array([kk, kk]), np.array([0.0, aa]), color=color, width=3.0, label=label)
              for kk, aa in zip(k, amp, strict=True)]
    layers.append(Layer(np.asarray(k, float), np.asarray(amp, float), color=color, markers=True, label=label))
    return layers


def legend_html(items: Iterable[tuple[str, str, bool]]) -> str:
    """A compact legend: ``(colour, text, dashed)`` items as inline HTML."""
    parts = []
    for color, text, dashed in items:
        style = "dashed" if dashed else "solid"
        parts.append(
            f'<span style="display:inline-flex;align-items:center;margin-right:10px;white-space:nowrap">'
            f'<span style="display:inline-block;width:18px;border-top:3px {style} {color};margin-right:4px"></span>'
            f"{text}</span>"
        )
    return ('<div class="maglev-legend" style="font-size:0.78em;line-height:1.5;padding:0 4px">' + "".join(parts)
            + "</div>")


# -- Study A -----------------------------------------------------------------

def nearest_point(curve: Any, value: float) -> int:
    """Index of the curve point nearest to ``value`` of its parameter, preferring stable points."""
    values = np.asarray(curve.values, dtype=float)
    if values.size == 0:
        raise ValueError("the curve has no points")
    dist = np.abs(values - value)
    st = stable_or_none(curve)
    if st is not None and st.any():
        best_stable = int(np.argmin(np.where(st, dist, np.inf)))
        # a stable point is preferred unless it is much farther than the nearest one
        if dist[best_stable] <= dist.min() + 0.02 * max(np.ptp(values), 1e-9):
            return best_stable
    return int(np.argmin(dist))


def period_trace(solution: Any, n: int = 200, periods: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Time (s) over ``periods`` periods and the (3, n) displacements (m) of a periodic solution."""
    T = 2.0 * np.pi / float(solution.omega)
    t = np.linspace(0.0, periods * T, n)
    return t, np.asarray(solution.displacement(t), dtype=float)


def spectrum(solution: Any, dof: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Harmonic orders 0..H and amplitudes (m) of one DOF (order 0 is ``|a0|``)."""
    amp = np.asarray(solution.amplitude, dtype=float)[dof]
    k = np.arange(0, amp.size + 1, dtype=float)
    return k, np.concatenate([[abs(float(np.asarray(solution.a0)[dof]))], amp])


# -- Study B -----------------------------------------------------------------


def pole_layers(poles: np.ndarray, zeros: np.ndarray, *, open_poles: np.ndarray | None = None) -> list[Layer]:
    """Pole map: closed-loop poles (filled; red in the right half-plane), zeros (hollow), the imaginary axis."""
    poles = np.asarray(poles, dtype=complex)
    zeros = np.asarray(zeros, dtype=complex)
    layers = []
    allpts = np.concatenate([poles, zeros] + ([np.asarray(open_poles, complex)] if open_poles is not None else []))
    ymax = max(float(np.max(np.abs(allpts.imag))) if allpts.size else 1.0, 1.0) * 1.15
    layers.append(Layer(np.array([0.0, 0.0]), np.array([-ymax, ymax]), color=GREY, width=1.0, label="Re = 0"))
    if open_poles is not None and len(open_poles):
        op = np.asarray(open_poles, dtype=complex)
        layers.append(Layer(op.real, op.imag, color=GREY, markers=True, marker_size=6.0, label="open-loop poles"))
    if zeros.size:  # hollow rings first, so a pole sitting on a zero shows as a dot inside its ring
        layers.append(Layer(zeros.real, zeros.imag, color=GREEN, markers=True, marker_size=13.0, hollow=True,
                            label="zeros"))
    lhp = poles.real < 0
    if lhp.any():
        layers.append(Layer(poles.real[lhp], poles.imag[lhp], color=BLUE, markers=True, marker_size=7.0, label="poles"))
    if (~lhp).any():
        layers.append(Layer(poles.real[~lhp], poles.imag[~lhp], color=RED, markers=True, marker_size=10.0,
                            label="unstable poles"))
    return layers


# -- periodic orbits: which method made each point ------------------------------

SHOOTING_MARK = "&#9632; shooting"  #: the legend entry of :func:`shooting_layer`
