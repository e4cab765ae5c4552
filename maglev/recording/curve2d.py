"""A curve drawn as 2D geometry, visible the moment a recording opens.

Rerun timelines are integers and a view cannot choose its timeline, so a
curve logged as scalars over ``f_mHz`` stays empty until the user picks that
timeline. :func:`log_curve_2d` draws the same curve as static 2D geometry
instead, for a 2D view: the first-harmonic amplitude of each DOF against
``log10(f / Hz)`` (or against the swept parameter itself), stable and
unstable stretches as separate line strips, folds as labelled points, and
two labelled axes with ticks carrying the real values. The numbers stay as
columns (``curve/...``) for scripts; this is the picture.

The picture's y coordinate is the amplitude in mm scaled so the plot is
about :data:`ASPECT` times as high as it is wide, and negated (a 2D view
points y down); the tick labels give the amplitude in mm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import rerun as rr

from .stream import Stream

if TYPE_CHECKING:
    from ..studies.lift import Curve

#: height / width of the drawn plot
ASPECT = 0.6
#: the curve's DOFs in column order
CURVE_DOFS = ("z_c", "z_f", "s")
#: the DOFs drawn (those the paper's curves show; the car body's much larger amplitude would flatten them)
DRAWN_DOFS = {"z_f": (70, 110, 190), "s": (200, 60, 50)}
AXIS_COLOR = (60, 60, 60)
LINE = rr.Radius.ui_points(1.5)
THIN = rr.Radius.ui_points(0.75)
DOT = rr.Radius.ui_points(4.0)
#: stability groups: entity name, value of ``point.stable``
GROUPS = (("stable", True), ("unstable", False), ("unknown", None))


def tint(color: tuple[int, int, int], amount: float) -> tuple[int, int, int]:
    """``color`` blended towards white by ``amount`` (0: unchanged; unstable stretches are pale)."""
    r, g, b = (int(round(c + (255 - c) * amount)) for c in color)
    return r, g, b


def curve_x(curve: Curve) -> tuple[np.ndarray, str]:
    """The drawn x of every point and the axis title: ``log10(f / Hz)`` or the parameter itself."""
    v = np.asarray(curve.values, dtype=float).reshape(-1)
    if curve.parameter == "f":
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(v > 0, np.log10(np.where(v > 0, v, 1.0)), np.nan), "log10(f / Hz)"
    unit = f" [{curve.unit}]" if curve.unit and curve.unit != "-" else ""
    return v, f"{curve.parameter}{unit}"


def stretches(stable: np.ndarray, indices: np.ndarray, want: bool | None) -> list[np.ndarray]:
    """The runs of ``indices`` (one branch in continuation order) whose stability is ``want``.

    Each run is extended by one point into the next run so the drawn strips
    meet; a lone point is kept (a strip of one point draws nothing, so it is
    doubled).
    """
    flags = [stable[i] if stable[i] is None else bool(stable[i]) for i in indices]
    runs, cur = [], []
    for k, flag in enumerate(flags):
        if flag is want:
            cur.append(indices[k])
            continue
        if cur:
            cur.append(indices[k])  # join the next stretch
            runs.append(np.array(cur))
            cur = []
    if cur:
        runs.append(np.array(cur))
    return [r if r.size > 1 else np.repeat(r, 2) for r in runs]


def branches(curve: Curve, n: int) -> list[np.ndarray]:
    """The index arrays of the curve's branches (one branch when the curve does not say)."""
    segments = getattr(curve, "segments", None)
    return list(segments()) if callable(segments) else [np.arange(n)]


def _scale(amp_mm: np.ndarray, x: np.ndarray) -> float:
    """Drawn units per mm so that the plot is :data:`ASPECT` times as high as wide."""
    finite = amp_mm[np.isfinite(amp_mm)]
    top = float(finite.max()) if finite.size and finite.max() > 0 else 1.0
    fx = x[np.isfinite(x)]
    width = float(fx.max() - fx.min()) if fx.size > 1 and fx.max() > fx.min() else 1.0
    return ASPECT * width / top


def nice_ticks(lo: float, hi: float, count: int = 5) -> np.ndarray:
    """Round tick values covering ``lo..hi`` (about ``count`` of them)."""
    if not np.isfinite(lo) or not np.isfinite(hi) or hi <= lo:
        return np.array([lo]) if np.isfinite(lo) else np.array([0.0])
    raw = (hi - lo) / max(count - 1, 1)
    mag = 10.0 ** np.floor(np.log10(raw))
    step = next(m * mag for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * mag >= raw)
    return np.arange(np.ceil(lo / step) * step, hi + 0.5 * step, step)


def log_ticks(lo: float, hi: float) -> np.ndarray:
    """Ticks of a log10 axis at 1, 2, 5 x 10^k (only the decades when the range spans more than two)."""
    if not np.isfinite(lo) or not np.isfinite(hi) or hi <= lo:
        return nice_ticks(lo, hi)
    mantissas = (1.0,) if hi - lo > 2.0 else (1.0, 2.0, 5.0)
    ticks = [np.log10(m) + e for e in range(int(np.floor(lo)), int(np.ceil(hi)) + 1) for m in mantissas]
    ticks = np.array([t for t in ticks if lo - 1e-9 <= t <= hi + 1e-9])
    return ticks if ticks.size >= 2 else nice_ticks(lo, hi)


def log_curve_2d(out: Stream, curve: Curve, entity: str = "curve2d") -> None:
    """Draw ``curve`` below ``out`` at ``entity`` (static geometry for a 2D view)."""
    x, x_title = curve_x(curve)
    n = x.size
    if n == 0:
        return
    amp_mm = np.asarray(curve.amplitude1, dtype=float).reshape(n, -1) * 1e3
    drawn = [CURVE_DOFS.index(name) for name in DRAWN_DOFS]
    amp_mm = amp_mm[:, drawn]
    k = _scale(amp_mm, x)
    stable = np.asarray(curve.stable, dtype=object).reshape(-1)
    for col, name in enumerate(DRAWN_DOFS):
        y = -k * amp_mm[:, col]
        for group, want in GROUPS:
            strips = [np.column_stack([x[r], y[r]]) for seg in branches(curve, n) for r in stretches(stable, seg, want)]
            strips = [s for s in strips if np.isfinite(s).all()]
            color = tint(DRAWN_DOFS[name], {"stable": 0.0, "unstable": 0.6, "unknown": 0.35}[group])
            # logged even when empty, so every curve has the same entities
            out.static(f"{entity}/{name}/{group}", rr.LineStrips2D(strips, colors=[color], radii=[LINE],
                                                                   labels=[f"{name} {group}"], show_labels=False))
    _log_folds(out, curve, x, -k * amp_mm, entity)
    _log_axes(out, x, amp_mm, k, x_title, entity)


def _log_folds(out: Stream, curve: Curve, x: np.ndarray, y: np.ndarray, entity: str) -> None:
    idx = [int(fd.index) for fd in curve.folds if 0 <= int(fd.index) < x.size]
    unit = "Hz" if curve.parameter == "f" else curve.unit
    cols = range(y.shape[1])
    pos = np.array([(x[i], y[i, col]) for i in idx for col in cols], dtype=float).reshape(-1, 2)
    labels = [f"fold {fd.direction} at {fd.value:.4g} {unit}".rstrip() for fd in curve.folds
              if 0 <= int(fd.index) < x.size for _ in cols]
    out.static(f"{entity}/folds", rr.Points2D(pos, radii=[DOT], colors=[(20, 20, 20)], labels=labels,
                                              show_labels=False))


def _log_axes(out: Stream, x: np.ndarray, amp_mm: np.ndarray, k: float, x_title: str, entity: str) -> None:
    fx = x[np.isfinite(x)]
    x0, x1 = (float(fx.min()), float(fx.max())) if fx.size else (0.0, 1.0)
    finite = amp_mm[np.isfinite(amp_mm)]
    top = float(finite.max()) if finite.size and finite.max() > 0 else 1.0
    log_f = x_title.startswith("log10")
    xt = log_ticks(x0, x1) if log_f else nice_ticks(x0, x1)
    yt = nice_ticks(0.0, top)
    tick = 0.015 * max(x1 - x0, 1e-9)
    strips = [[(x0, 0.0), (x1, 0.0)], [(x0, 0.0), (x0, -k * float(yt[-1]))]]
    strips += [[(v, 0.0), (v, tick)] for v in xt if x0 <= v <= x1]
    strips += [[(x0, -k * v), (x0 - tick, -k * v)] for v in yt]
    out.static(f"{entity}/axes/lines", rr.LineStrips2D(strips, colors=[AXIS_COLOR], radii=[THIN]))
    xl = [f"{10 ** v:.3g} Hz" if log_f else f"{v:g}" for v in xt if x0 <= v <= x1]
    xs = [(v, 3 * tick) for v in xt if x0 <= v <= x1]
    out.static(f"{entity}/axes/x_ticks", rr.Points2D(xs, radii=[THIN], colors=[AXIS_COLOR], labels=xl,
                                                      show_labels=True))
    ys = [(x0 - 2 * tick, -k * v) for v in yt]
    out.static(f"{entity}/axes/y_ticks", rr.Points2D(ys, radii=[THIN], colors=[AXIS_COLOR],
                                                      labels=[f"{v:g}" for v in yt], show_labels=True))
    titles = [((x0 + x1) / 2, 8 * tick), (x0, -k * float(yt[-1]) - 3 * tick)]
    out.static(f"{entity}/axes/titles", rr.Points2D(titles, radii=[THIN], colors=[AXIS_COLOR], show_labels=True,
                                                     labels=[x_title, "first-harmonic amplitude [mm]"]))
