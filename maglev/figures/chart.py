"""A chart as plain data (:class:`Chart`, :class:`Line`, :class:`Heatmap`) and its rendering to PNG or SVG.

matplotlib is imported inside :func:`render` only, with the Agg canvas and
never ``pyplot`` (no GUI backend, no global figure state, and ``maglev
--help`` does not pay for it). Rendering holds one lock: matplotlib's text
and font caches are not thread-safe, and the dashboard renders from several
browsers' threads.
"""

from __future__ import annotations

import io
import textwrap
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .units import number

FORMATS = ("png", "svg")
DPI = 150  # PNG: sharp on a projector, a slide-width image at 10 x 6 inches
_RENDER_LOCK = threading.Lock()


@dataclass
class Line:
    """One polyline (or, with ``markers``, a set of points) in display units."""

    x: np.ndarray
    y: np.ndarray
    color: str = "#1f6fd1"
    label: str = ""
    width: float = 2.0
    dash: tuple[float, ...] | None = None
    markers: bool = False
    marker_size: float = 7.0
    hollow: bool = False

    def __post_init__(self) -> None:
        self.x = np.asarray(self.x, dtype=float).ravel()
        self.y = np.asarray(self.y, dtype=float).ravel()
        if self.x.shape != self.y.shape:
            raise ValueError(f"line {self.label!r}: x and y differ in length ({self.x.size} vs {self.y.size})")


@dataclass
class Heatmap:
    """A map of ``values`` (len(x), len(y)) in display units; ``bad`` cells (True) are hatched grey."""

    x: np.ndarray
    y: np.ndarray
    values: np.ndarray
    bad: np.ndarray
    label: str  #: the colour bar's label, with its unit


@dataclass
class Chart:
    """One set of axes: title, axis labels (with units), log axes, lines or a heatmap."""

    title: str
    x_label: str
    y_label: str
    lines: list[Line] = field(default_factory=list)
    log_x: bool = False
    log_y: bool = False
    symlog_y: float | None = None  #: a signed log axis, linear within this distance of zero
    x_ticks: tuple[list[float], list[str]] | None = None  #: a categorical x axis: positions and labels
    x_range: tuple[float, float] | None = None
    y_range: tuple[float, float] | None = None
    heatmap: Heatmap | None = None
    note: str = ""  #: a line of small text under the axes (status, parameters)


@dataclass
class Figure:
    """One or more charts, stacked in ``columns`` columns, under an optional title."""

    charts: list[Chart]
    title: str = ""
    columns: int = 1


def figure_format(path: str | Path) -> str:
    """``"png"`` or ``"svg"`` from a file name; anything else is a :class:`ParameterError`."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ParameterError(f"a figure file must end in .png or .svg, not {str(path)!r}")
    return suffix


def render(figure: Figure | Chart, fmt: str = "png", *, scale: float = 1.0) -> bytes:
    """The figure as PNG or SVG bytes (``scale`` enlarges every text, for a projector)."""
    if fmt not in FORMATS:
        raise ParameterError(f"figure format must be one of {', '.join(FORMATS)}, not {fmt!r}")
    with _RENDER_LOCK:
        mpl = drawn(figure, scale=scale)
        out = io.BytesIO()
        mpl.savefig(out, format=fmt, dpi=DPI, metadata={"Software": None} if fmt == "png" else {"Date": None})
        return out.getvalue()


def drawn(figure: Figure | Chart, *, scale: float = 1.0):
    """The figure drawn on a matplotlib ``Figure`` (Agg canvas), one axes per chart in the charts' order:
    what :func:`render` saves (tests read its axes and tick labels). Hold :data:`_RENDER_LOCK` when
    other threads may render."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MplFigure

    fig = figure if isinstance(figure, Figure) else Figure([figure])
    n = len(fig.charts)
    cols = max(1, min(fig.columns, n))
    rows = -(-n // cols)
    size = (6.4 * cols, 3.6 * rows + (0.4 if fig.title else 0.0))
    mpl = MplFigure(figsize=size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(mpl)
    base = 10.0 * scale
    for k, chart in enumerate(fig.charts):
        _draw(mpl.add_subplot(rows, cols, k + 1), chart, base, width=size[0] / cols)
    if fig.title:
        mpl.suptitle(fig.title, fontsize=base * 1.3)
    return mpl


def save(figure: Figure | Chart, path: str | Path, *, scale: float = 1.0) -> Path:
    """Write the figure to ``path`` (its suffix, .png or .svg, is the format); returns the path."""
    path = Path(path)
    data = render(figure, figure_format(path), scale=scale)
    path.write_bytes(data)
    return path


def _ticks(ax, axis: str, log: bool) -> None:
    """Plain or SI-prefixed tick labels; a log axis gets decades and their 2 and 5 (``0.2 0.5 1 2 5 10``)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    where = ax.xaxis if axis == "x" else ax.yaxis
    if log:  # 2 and 5 between the decades while they fit; over many decades the decades alone, every labelled
        lo, hi = sorted(ax.get_xlim() if axis == "x" else ax.get_ylim())
        decades = np.log10(hi / lo) if lo > 0 else np.inf
        where.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)) if decades <= 3 else
                                LogLocator(base=10.0, subs=(1.0,), numticks=12))
        where.set_minor_formatter(NullFormatter())
    where.set_major_formatter(FuncFormatter(lambda v, _pos: number(v)))


def note_columns(width: float, fontsize: float) -> int:
    """How many characters of a note at ``fontsize`` [pt] fit a chart ``width`` [in] wide: the column less
    an inch for the y axis's labels (the note starts at the axes' left edge), at a generous 0.62 em per
    character (DejaVu Sans averages about 0.55)."""
    return max(20, int((width - 1.0) * 72.0 / (0.62 * fontsize)))


def _draw(ax, chart: Chart, base: float, width: float = 6.4) -> None:
    ax.set_title(chart.title, fontsize=base * 1.2)
    ax.set_xlabel(chart.x_label, fontsize=base * 1.1)
    ax.set_ylabel(chart.y_label, fontsize=base * 1.1)
    ax.tick_params(labelsize=base)
    if chart.heatmap is not None:
        _draw_heatmap(ax, chart.heatmap, base)
        _draw_overlay(ax, chart.lines)
    else:
        _draw_lines(ax, chart)
    if chart.note:
        note = "\n".join(textwrap.wrap(chart.note, note_columns(width, base * 0.8)))
        ax.annotate(note, (0, 0), xycoords="axes fraction", xytext=(0, -3.2 * base), textcoords="offset points",
                    fontsize=base * 0.8, color="#555", va="top")


def legend_labels(chart: Chart) -> list[str]:
    """The entries of the chart's drawn legend, in order: each line's label once; none when fewer than two
    labels (other than the title) would be listed (one line needs no legend)."""
    labels = list(dict.fromkeys(ln.label for ln in chart.lines if ln.label))
    return labels if len(set(labels) - {chart.title}) > 1 else []


def _draw_lines(ax, chart: Chart) -> None:
    labelled = set()
    for ln in chart.lines:
        label = ln.label if ln.label and ln.label not in labelled else None
        labelled.add(ln.label)
        if ln.markers:
            ax.plot(ln.x, ln.y, linestyle="none", marker="o", markersize=ln.marker_size * 0.8,
                    markerfacecolor="white" if ln.hollow else ln.color, markeredgecolor=ln.color,
                    markeredgewidth=1.5, label=label, zorder=3)
        else:
            style = {"dashes": ln.dash} if ln.dash else {}
            ax.plot(ln.x, ln.y, color=ln.color, linewidth=ln.width * 0.8, label=label, **style)
    if chart.log_x:
        ax.set_xscale("log")
    if chart.log_y:
        ax.set_yscale("log")
    if chart.symlog_y:
        ax.set_yscale("symlog", linthresh=chart.symlog_y)
    if chart.x_range is not None:
        ax.set_xlim(*chart.x_range)
    if chart.y_range is not None:
        ax.set_ylim(*chart.y_range)
    for axis, log in (("x", chart.log_x), ("y", chart.log_y)):
        if not (axis == "y" and chart.symlog_y):
            _ticks(ax, axis, log)
    if chart.x_ticks is not None:
        ax.set_xticks(list(chart.x_ticks[0]), list(chart.x_ticks[1]))
    ax.grid(True, which="major", color="#dde2e8", linewidth=0.8)
    if legend_labels(chart):
        ax.legend(fontsize="small", frameon=False)


def _draw_overlay(ax, lines: list) -> None:
    """Lines over a heatmap, in its cells' index coordinates (a stability boundary over a design map)."""
    if not lines:
        return
    for ln in lines:
        if ln.markers:
            ax.plot(ln.x, ln.y, linestyle="none", marker="o", markersize=ln.marker_size * 0.8, color=ln.color,
                    markeredgecolor="white", label=ln.label or None, zorder=4)
        else:
            ax.plot(ln.x, ln.y, color=ln.color, linewidth=ln.width, label=ln.label or None, zorder=3)
    ax.legend(fontsize="small", frameon=True, loc="upper left")


def _draw_heatmap(ax, hm: Heatmap, base: float) -> None:
    import matplotlib.colors as mcolors
    from matplotlib.patches import Rectangle
    from matplotlib.ticker import FuncFormatter

    vals = np.ma.masked_array(np.asarray(hm.values, dtype=float).T, mask=np.asarray(hm.bad, dtype=bool).T)
    nx, ny = len(hm.x), len(hm.y)
    ax.set_facecolor("#d0d0d0")
    im = ax.imshow(vals, origin="lower", aspect="auto", cmap="viridis", interpolation="nearest",
                   extent=(-0.5, nx - 0.5, -0.5, ny - 0.5), norm=mcolors.Normalize())
    for axis, centres, n in (("x", hm.x, nx), ("y", hm.y, ny)):
        step = max(1, n // 8)
        idx = list(range(0, n, step))
        labels = [number(centres[i]) for i in idx]
        if axis == "x":
            ax.set_xticks(idx, labels)
        else:
            ax.set_yticks(idx, labels)
    bar = ax.figure.colorbar(im, ax=ax)
    bar.set_label(hm.label, fontsize=base * 1.1)
    bar.ax.tick_params(labelsize=base)
    bar.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: number(v)))
    for i, j in np.argwhere(np.asarray(hm.bad, dtype=bool)):
        ax.add_patch(Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False, hatch="//", edgecolor="#888", linewidth=0))
