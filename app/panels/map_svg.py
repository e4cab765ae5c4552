"""The design map's heatmap as SVG: drawn here with numpy (fast, crisp at any size, no plotting library in
the browser), sized in pixels for the plot panel so its text is the panel's text size, not scaled down.

Values are shown in the unit a user thinks in (mm, mm·s, Hz: :func:`maglev.figures.display_unit`), ticks
plain or SI-prefixed (:func:`maglev.figures.number`: "1850", "30 k"), a labelled colour bar with its own
ticks, cells that failed or are invalid hatched grey, and every cell says its parameters, value and status
on hover.
"""

from __future__ import annotations

import numpy as np

from maglev.figures.units import number

from ..axes import linear_ticks, log_ticks
from .common import esc

WIDTH = 660  # px: the SVG's own width (the map's plot panel is about this wide)
FONT, LABEL_FONT = 14, 15  # px
LEFT, RIGHT, TOP, BOTTOM = 86, 128, 12, 62  # px around the cells: ticks and labels, the colour bar
MAX_TICKS = 8
_VIRIDIS = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float)


def colour(t: float) -> str:
    """Viridis at ``t`` in [0, 1] as ``#rrggbb`` (linear between five stops)."""
    x = min(max(float(t), 0.0), 1.0) * (len(_VIRIDIS) - 1)
    k = min(int(x), len(_VIRIDIS) - 2)
    rgb = _VIRIDIS[k] + (x - k) * (_VIRIDIS[k + 1] - _VIRIDIS[k])
    return "#" + "".join(f"{int(round(c)):02x}" for c in rgb)


def _tick_indices(n: int) -> range:
    return range(0, n, max(1, -(-n // MAX_TICKS)))


def _cells(xs, ys, values, status, good, labels, units, geometry, lo: float, span: float) -> list[str]:
    left, top, cw, ch, ny = geometry
    out = []
    (xn, yn, metric), (xu, yu, mu) = labels, units
    for i in range(len(xs)):
        for j in range(len(ys)):
            x0, y0 = left + i * cw, top + (ny - 1 - j) * ch
            st = str(status[i, j])
            if st == "":
                fill, tip = "#f1f3f5", "not computed yet"
            elif good[i, j]:
                fill, tip = colour((values[i, j] - lo) / span), f"{metric} = {number(values[i, j], 4)} {mu} ({st})"
            else:
                fill, tip = "url(#hatch)", f"{metric}: no value ({st})"
            where = f"{xn} = {number(xs[i], 4)} {xu}, {yn} = {number(ys[j], 4)} {yu}"
            out.append(f'<rect class="cell" data-i="{i}" data-j="{j}" x="{x0:.1f}" y="{y0:.1f}" width="{cw:.1f}" '
                       f'height="{ch:.1f}" fill="{fill}"><title>{esc(where)}&#10;{esc(tip)}</title></rect>')
    return out


def grid_ticks(values) -> list[tuple[float, str]]:
    """Rounded ticks of a map axis as ``(position in cells, label)``: position 0 is the first cell's centre.

    An evenly spaced grid gets 1-2-5 ticks between its first and last value (2000, 4000, 6000, not 1845,
    2991), a geometric one ticks of a log axis; any other grid is labelled at its cells.
    """
    v = np.asarray(values, dtype=float)
    if v.size >= 2 and np.all(np.diff(v) > 0):
        d = np.diff(v)
        if np.allclose(d, d[0], rtol=1e-6):
            splits, texts = linear_ticks(float(v[0]), float(v[-1]))
            return [((t - v[0]) / d[0], number(t)) for t, lab in zip(splits, texts, strict=True) if lab]
        r = np.diff(np.log(v)) if v[0] > 0 else np.array([np.nan])
        if np.allclose(r, r[0], rtol=1e-6):
            splits, texts = log_ticks(float(v[0]), float(v[-1]))
            return [(np.log(t / v[0]) / r[0], number(t)) for t, lab in zip(splits, texts, strict=True) if lab]
    return [(float(i), number(v[i])) for i in _tick_indices(v.size)]


def _axes_text(xs, ys, labels, units, geometry) -> list[str]:
    left, top, cw, ch, ny = geometry
    nx, bottom = len(xs), top + ny * ch
    out = []
    for pos, text in grid_ticks(xs):
        out.append(f'<text x="{left + (pos + 0.5) * cw:.1f}" y="{bottom + FONT + 6}" text-anchor="middle">'
                   f"{esc(text)}</text>")
    for pos, text in grid_ticks(ys):
        out.append(f'<text x="{left - 6}" y="{top + (ny - 1 - pos + 0.5) * ch + FONT / 3:.1f}" '
                   f'text-anchor="end">{esc(text)}</text>')
    for k, (name, unit) in enumerate(zip(labels[:2], units[:2], strict=True)):
        text = esc(f"{name} [{unit}]" if unit else name)
        if k == 0:
            out.append(f'<text class="label" x="{left + nx * cw / 2:.1f}" y="{bottom + 2 * FONT + 20}" '
                       f'text-anchor="middle">{text}</text>')
        else:
            cy = top + ny * ch / 2
            out.append(f'<text class="label" x="{LABEL_FONT + 2}" y="{cy:.1f}" transform="rotate(-90 '
                       f'{LABEL_FONT + 2} {cy:.1f})" text-anchor="middle">{text}</text>')
    return out


def _colour_bar(x0: float, top: float, height: float, lo: float, hi: float, label: str) -> list[str]:
    out = [f'<rect x="{x0}" y="{top + k * height / 40:.1f}" width="18" height="{height / 40 + 0.6:.1f}" '
           f'fill="{colour(1 - k / 39)}"/>' for k in range(40)]
    splits, texts = linear_ticks(lo, hi) if hi > lo else ([lo], [number(lo)])
    for v, text in zip(splits, texts, strict=True):  # rounded ticks, high at the top
        y = top + (hi - v) / ((hi - lo) or 1.0) * height
        out.append(f'<line x1="{x0 + 18}" x2="{x0 + 23}" y1="{y:.1f}" y2="{y:.1f}" stroke="#444"/>'
                   f'<text x="{x0 + 26}" y="{y + FONT / 3:.1f}">{esc(number(float(text)))}</text>')
    cx = x0 + 26 + 4 * FONT
    out.append(f'<text class="label" x="{cx}" y="{top + height / 2:.1f}" transform="rotate(-90 {cx} '
               f'{top + height / 2:.1f})" text-anchor="middle">{esc(label)}</text>')
    return out


def heatmap_svg(xs, ys, values: np.ndarray, status: np.ndarray, labels: tuple[str, str, str],
                units: tuple[str, str, str] = ("", "", ""), pick=None, good_status=("complete",),
                overlay=()) -> str:
    """The heatmap of ``values``/``status`` (shape (len(xs), len(ys))), already in the displayed units.

    ``labels``: the x and y axis names and the metric's; ``units``: their displayed units; ``pick``:
    the chosen cell ``(i, j)`` (outlined red); ``good_status``: statuses drawn in colour; ``overlay``:
    polylines ``(px, py, colour)`` in fractional cell coordinates (a boundary traced over the map).
    """
    nx, ny = len(xs), len(ys)
    values = np.asarray(values, dtype=float)
    good = np.isin(np.asarray(status).astype(str), list(good_status)) & np.isfinite(values)
    lo, hi = (float(values[good].min()), float(values[good].max())) if good.any() else (0.0, 1.0)
    span = (hi - lo) or 1.0
    cw = (WIDTH - LEFT - RIGHT) / nx
    ch = float(np.clip(cw, 440.0 / ny, 560.0 / ny))  # the map about as tall as wide: it fills its panel
    height = TOP + ny * ch + BOTTOM
    geometry = (LEFT, TOP, cw, ch, ny)
    metric = f"{labels[2]} [{units[2]}]" if units[2] else labels[2]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="maglev-heatmap" width="100%" '
           f'viewBox="0 0 {WIDTH} {height:.0f}" font-size="{FONT}" font-family="system-ui, sans-serif">',
           f"<style>.label {{font-size: {LABEL_FONT}px; font-weight: 600}} .cell {{stroke: #fff; stroke-width: 1}} "
           ".cell:hover {stroke: #111; stroke-width: 3}</style>",
           '<defs><pattern id="hatch" width="8" height="8" patternUnits="userSpaceOnUse" '
           'patternTransform="rotate(45)"><rect width="8" height="8" fill="#d4d4d4"/>'
           '<line x1="0" y1="0" x2="0" y2="8" stroke="#8a8a8a" stroke-width="3"/></pattern></defs>']
    out += _cells(xs, ys, values, status, good, labels, units, geometry, lo, span)
    if pick is not None:
        i, j = pick
        out.append(f'<rect x="{LEFT + i * cw:.1f}" y="{TOP + (ny - 1 - j) * ch:.1f}" width="{cw:.1f}" '
                   f'height="{ch:.1f}" fill="none" stroke="#e0241b" stroke-width="3" pointer-events="none"/>')
    for px, py, col in overlay:
        pts = [f"{LEFT + (a + 0.5) * cw:.1f},{TOP + (ny - 0.5 - b) * ch:.1f}" for a, b in zip(px, py, strict=True)
               if np.isfinite(a) and np.isfinite(b)]
        if pts:
            out.append(f'<polyline class="boundary" points="{" ".join(pts)}" fill="none" stroke="{col}" '
                       'stroke-width="3" pointer-events="none"/>')
    out += _axes_text(xs, ys, labels, units, geometry)
    out += _colour_bar(LEFT + nx * cw + 14, TOP, ny * ch, lo, hi, metric)
    out.append("</svg>")
    return "".join(out)
