"""The figure of a stability boundary: its curves in the (P1, P2) plane, one colour per kind, and the
codimension-two points marked (the dashboard's "Stability boundaries" chart)."""

from __future__ import annotations

import numpy as np

from ..boundaries.results import QUIET
from .chart import Chart, Figure, Line
from .units import with_unit

COLORS = {"fold": "#1f6fd1", "pd": "#d1352b", "ns": "#7d4cc2", "equilibrium": "#2b3138", "period2": "#2e9d5b"}
WORDS = {"fold": "fold", "pd": "period doubling", "ns": "Neimark-Sacker", "equilibrium": "equilibrium",
         "period2": "period-2 orbit (at its P2)"}
MARKED = "#e08a1e"


def boundary_figure(b, *, title: str = "") -> Figure:
    """Every curve of ``b`` (a :class:`maglev.boundaries.Boundary`) and its special points."""
    lines, seen = [], set()
    for c in b.curves:
        label = "" if c.kind in seen else WORDS[c.kind]
        seen.add(c.kind)
        lines.append(Line(np.asarray(c.p1) * b.scale1, c.p2, color=COLORS[c.kind], label=label))
    special = [p for p in b.codim2 if p.kind not in QUIET]
    if special:
        lines.append(Line([p.p1 * b.scale1 for p in special], [p.p2 for p in special], color=MARKED, markers=True,
                          marker_size=9.0, label=", ".join(sorted({p.kind.replace("_", " ") for p in special}))))
    note = f"[{b.status.value}] {b.message}"
    xlabel = with_unit(b.key1, "rad/s" if b.scale1 != 1.0 else b.units[0])
    chart = Chart("Stability boundaries", xlabel, with_unit(b.param2, b.units[1]), lines, log_x=b.param1 == "f",
                  note=note[:300])
    charts = [chart] + ([period2_chart(b, xlabel)] if b.of_kind("period2") else [])
    return Figure(charts, title=title)


def period2_chart(b, xlabel: str) -> Chart:
    """The period-2 orbits' content at half the forcing frequency against P1 (largest DOF), solid where the
    orbit is stable, dashed where it is not."""
    lines = []
    for k, c in enumerate(b.of_kind("period2")):
        amp = np.array([np.max(a) for a in c.extra["amplitude_half"]])
        stable = np.array([bool(s) for s in c.extra["stable"]])
        for want, dash in ((True, None), (False, (4.0, 4.0))):
            label = "" if k else ("stable" if want else "unstable")
            lines.append(Line(np.asarray(c.p1) * b.scale1, np.where(stable == want, amp, np.nan),
                              color=COLORS["period2"], label=label, dash=dash))
    return Chart("Period-2 orbits: amplitude at half the forcing frequency", xlabel, "amplitude [m]", lines,
                 log_x=b.param1 == "f", note=f"from the period doublings at {b.param2} = "
                 + ", ".join(f"{c.seed:.5g}" for c in b.of_kind("period2")))


def _cell_coordinate(values, centres) -> np.ndarray:
    """Values of an axis as fractional cell indices of a heatmap (cell ``i`` spans ``i -+ 0.5``; NaN outside the
    cells), interpolated linearly or, on a logarithmically spaced axis, in the logarithm."""
    v, c = np.asarray(values, dtype=float), np.asarray(centres, dtype=float)
    if c.size < 2:
        return np.where(np.isclose(v, c[0]), 0.0, np.nan)
    steps = np.diff(c)
    if np.all(c > 0) and not np.allclose(steps, steps[0]) and np.allclose(np.diff(np.log(c)), np.log(c[1] / c[0])):
        with np.errstate(invalid="ignore", divide="ignore"):
            v, c = np.log(v), np.log(c)
    ext = np.concatenate([[c[0] - 0.5 * (c[1] - c[0])], c, [c[-1] + 0.5 * (c[-1] - c[-2])]])
    idx = np.concatenate([[-0.5], np.arange(c.size, dtype=float), [c.size - 0.5]])
    return np.interp(v, ext, idx, left=np.nan, right=np.nan)


def boundary_in_cells(boundary: dict, xs, ys, x: str, y: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """A boundary's curves (``(kind, px, py)``) and special points (kind ``"special"``) in the fractional cell
    coordinates of a heatmap over ``xs`` (axis ``x``) and ``ys`` (axis ``y``)."""
    out = []
    for c in boundary.get("curves", []):
        pts = c.get("points", [])
        out.append((c.get("kind", "fold"), _cell_coordinate([p[x] for p in pts], xs),
                    _cell_coordinate([p[y] for p in pts], ys)))
    special = [q for q in boundary.get("codim2", []) if q.get("kind") not in QUIET and x in q and y in q]
    if special:
        out.append(("special", _cell_coordinate([q[x] for q in special], xs),
                    _cell_coordinate([q[y] for q in special], ys)))
    return out


def map_with_boundary(ds, boundary: dict, metric: str | None = None, *, title: str = "") -> Figure:
    """A design map (:func:`maglev.figures.studies.map_figure`) with a boundary's curves and special points
    (``boundary``: the JSON of ``maglev ... boundary``) drawn over it; the boundary must be in the map's plane."""
    from ..errors import ParameterError
    from .studies import map_figure

    fig = map_figure(ds, metric, title=title)
    x, y = list(ds["status"].dims)
    keys = (boundary.get("param"), boundary.get("vary"))
    if set(keys) != {x, y}:
        raise ParameterError(f"the boundary is in the plane ({keys[0]}, {keys[1]}), the map in ({x}, {y})")
    lines, seen = [], set()
    for c in boundary.get("curves", []):
        pts = c.get("points", [])
        px = _cell_coordinate([p[x] for p in pts], ds[x].values)
        py = _cell_coordinate([p[y] for p in pts], ds[y].values)
        kind = c.get("kind", "fold")
        lines.append(Line(px, py, color=COLORS.get(kind, MARKED), label="" if kind in seen else WORDS.get(kind, kind)))
        seen.add(kind)
    special = [q for q in boundary.get("codim2", []) if q.get("kind") not in QUIET]
    if special:
        lines.append(Line(_cell_coordinate([q[x] for q in special], ds[x].values),
                          _cell_coordinate([q[y] for q in special], ds[y].values), color=MARKED, markers=True,
                          label=", ".join(sorted({q["kind"].replace("_", " ") for q in special}))))
    fig.charts[0].lines = lines
    fig.charts[0].note += f"; lines: the boundary ({boundary.get('status')})"
    return fig


__all__ = ["boundary_figure", "map_with_boundary"]
