"""Small widget helpers shared by the panels."""

from __future__ import annotations

import contextlib
import html
import logging
import re
import threading
import weakref
from collections.abc import Sequence
from typing import Any

import numpy as np

from maglev.status import is_good

from .. import plots
from ..axes import Y_SCALES, YAxis, decade_ticks, linear_ticks, log_range, log_ticks  # noqa: F401 - decade_ticks: re-exported
from ..connection import connection_open
from ..cursor import with_cursor
from .progress import DelayedProgress  # noqa: F401 - re-exported for the panels

log = logging.getLogger(__name__)

#: every chart of every browser, so presentation mode can enlarge one browser's chart text at once
_WIDGETS: weakref.WeakSet[PlotWidget] = weakref.WeakSet()
AXIS_FONT, LABEL_FONT = 12.0, 13.0  # px: uPlot's tick and axis-label text at scale 1
TICK_CHAR = 7.0  # px: about the widest character of a tick label at AXIS_FONT (digits, "-", ".")
MAX_ASPECT = 1.5  # widest chart (width / height): flatter ones leave no height for 3 y ticks and the y title
PRESENTATION_SCALE = 1.45  # chart text in presentation mode (readable from the back of a lecture hall)
FIGURE_FORMATS = ("PNG", "SVG")


def succeeded(result: Any) -> bool:
    """Whether a panel shows ``result`` as a plain success (green): the one place that decides it.

    Decided from the result's ``status`` code (:func:`maglev.status.is_good`),
    never from its message; a result without a status is never green.
    """
    status = getattr(result, "status", None)
    return status is not None and is_good(status)


class PlotWidget:
    """A uPlot widget that redraws from :class:`app.plots.PlotData`, with PNG/SVG export and log axes.

    ``log_x`` is uPlot's logarithmic scale (``distr: 3``). ``y_scale="log"`` is a logarithmic amplitude
    axis with decade ticks in the axis' unit (0.001, 0.01, 0.1, 1 mm; 2 and 5 between), ``"symlog"`` a
    signed one (0, ±0.001, ±0.01, ... mm: offsets of either sign and of very different sizes on one chart):
    the values are drawn transformed (``log10(y)``, ``sign(y) log10(1 + |y|/t)``) on a linear scale whose
    ticks are placed and labelled at the decades. uPlot's own ``distr: 3`` cannot be used for y here: the
    aligned data hold NaN wherever a layer has no point, and on a log scale this uPlot build draws every
    NaN as a line to the bottom of the chart (a linear scale bridges it). ``x_ticks = (positions,
    labels)`` labels a categorical x axis. Under the chart, "PNG" and "SVG" send the chart as drawn
    (without the time cursor) as a figure for slides (:mod:`maglev.figures`, rendered off the GUI
    callback). ``version`` counts redraws (tests and the benchmark read it).
    """

    def __init__(
        self,
        gui,
        title: str,
        x_label: str,
        y_label: str,
        *,
        aspect: float = 1.7,
        legend: Sequence[tuple[str, str, bool]] = (),
        log_x: bool = False,
        y_scale: str = "linear",
        x_ticks: tuple[list[float], list[str]] | None = None,
        placeholder: str | None = None,
        export: bool = True,
    ) -> None:
        """``placeholder`` (HTML) says what to press; it stands in for the chart until the first data arrive."""
        self.gui = gui
        self.log_x, self.y_scale, self.x_ticks = log_x, y_scale, x_ticks
        self.title = title
        self.x_label = x_label
        self.y_label = y_label
        self.scale = 1.0
        self.aspect = min(aspect, MAX_ASPECT)
        self.version = 0
        # one sender at a time: a worker's new curve and the animator's time cursor (another thread) each send
        # series, scales and data, and the browser must never get one's series with the other's data
        self._send_lock = threading.RLock()
        self.exports = 0  # figures sent (tests read it)
        self.last: plots.PlotData | None = None
        self._base: plots.PlotData | None = None  # the last data shown without the time cursor
        self.legend = gui.add_html(plots.legend_html(legend), visible=bool(legend))
        empty = plots.compose([], x_label=x_label, x_range=(0.2, 30.0) if log_x else None)
        self._sent_series = empty.series
        self._sent_scales = self._scales(empty)
        self._sent_axes = self._axes()
        self.handle = gui.add_uplot(
            empty.data,
            empty.series,
            title=title,
            aspect=self.aspect,
            scales=self._scales(empty),
            axes=self._axes(),
            legend={"show": False},
            cursor={"drag": {"x": False, "y": False}},
            padding=(12, 24, 0, 0),  # room for the top tick label
            visible=placeholder is None,
        )
        self.placeholder = gui.add_html(status_html(f"<b>{esc(title)}</b>: {placeholder}")) if placeholder else None
        self._hint = self.placeholder  # kept: clear() shows it again
        self.figure = None
        if export:
            self.figure = gui.add_button_group("figure", FIGURE_FORMATS, visible=placeholder is None,
                                               hint="this chart as a PNG or SVG figure for slides")
            self.figure.on_click(lambda e: self._export_clicked(e))
        _WIDGETS.add(self)

    def set_x_label(self, label: str) -> None:
        """Change the x-axis label (sent only when it changed)."""
        with self._send_lock:
            if label != self.x_label:
                self.x_label = label
                self.handle.axes = self._sent_axes = self._axes()

    def set_y_label(self, label: str) -> None:
        """Change the y-axis label (sent only when it changed)."""
        with self._send_lock:
            if label != self.y_label:
                self.y_label = label
                self.handle.axes = self._sent_axes = self._axes()

    @property
    def log_y(self) -> bool:
        return self.y_scale == "log"

    def set_log_y(self, log_y: bool) -> None:
        """A logarithmic y axis (decades, in the axis' unit) or a linear one; redrawn with the last data."""
        self.set_y_scale("log" if log_y else "linear")

    def set_y_scale(self, scale: str) -> None:
        """``"linear"``, ``"log"`` or ``"symlog"`` (see the class docstring); redrawn with the last data."""
        if scale not in Y_SCALES:
            raise ValueError(f"y scale must be one of {', '.join(Y_SCALES)}, not {scale!r}")
        with self._send_lock:  # the scale, its axes and the data change together
            if scale != self.y_scale:
                self.y_scale = scale
                self._sent_axes = None
                if self._base is not None:
                    self._send(self._base, None)

    def clear(self) -> None:
        """Back to the placeholder (or an empty chart): nothing of an earlier result stays on screen."""
        with self._send_lock:
            self._base = self.last = None
            if self._hint is not None:
                self.handle.visible = False
                self._hint.visible = True
                self.placeholder = self._hint
                if self.figure is not None:
                    self.figure.visible = False
            else:  # an empty chart: its series go with its data (see _push)
                empty = plots.compose([], x_label=self.x_label)
                connection = getattr(self.gui, "_websock_interface", None)
                with connection.atomic() if connection is not None else contextlib.nullcontext():
                    self._push(empty.series, empty.data)

    def set_text_scale(self, scale: float) -> None:
        """Enlarge the chart's text (presentation mode), and flatten the chart for the wide plot panel."""
        with self._send_lock:
            if float(scale) != self.scale:
                self.scale = float(scale)
                self.handle.aspect = self.aspect if self.scale == 1.0 else min(max(self.aspect, 1.0) * 1.35, 2.0)
                self.handle.axes = self._sent_axes = self._axes()

    def _axes(self) -> tuple[dict[str, Any], ...]:
        k = self.scale
        font = f"{AXIS_FONT * k:.0f}px system-ui, sans-serif"
        label = f"bold {LABEL_FONT * k:.0f}px system-ui, sans-serif"
        x = {"label": self.x_label, "labelSize": 20 * k, "size": 36 * k, "font": font, "labelFont": label}
        y = {"label": self.y_label, "labelSize": 20 * k, "size": (56 if self.y_scale == "linear" else 64) * k,
             "font": font, "labelFont": label}
        pd = self._base
        if self.x_ticks is not None:
            x["splits"], x["values"] = list(self.x_ticks[0]), list(self.x_ticks[1])
        elif pd is not None:  # our own ticks: at least three, rounded, whatever the chart's height
            log_x = self.log_x and pd.x_range[0] > 0
            x["splits"], x["values"] = (log_ticks if log_x else linear_ticks)(*pd.x_range)
        if self.y_scale != "linear" and pd is not None:
            y["splits"], y["values"] = YAxis.of(self.y_scale, pd).ticks()
        elif pd is not None:
            y["splits"], y["values"] = linear_ticks(*pd.y_range)
        widest = max((len(v) for v in y.get("values", ())), default=0)
        y["size"] = max(y["size"], (TICK_CHAR * widest + 18) * k)  # room for "-0.0005"
        return (x, y)

    def _scales(self, pd: plots.PlotData) -> dict[str, Any]:
        x: dict[str, Any] = {"time": False, "auto": False, "range": pd.x_range}
        if self.log_x and pd.x_range[0] > 0:
            x.update(distr=3, log=10)
        y: dict[str, Any] = {"auto": False, "range": pd.y_range}
        if self.y_scale != "linear":  # transformed values on a linear scale (see the class docstring)
            y["range"] = YAxis.of(self.y_scale, pd).range()
        return {"x": x, "y": y}

    def show(self, pd: plots.PlotData, *, title: str | None = None) -> None:
        """Send new data; series and scales only when they changed (a change rebuilds the chart)."""
        with self._send_lock:
            self._base = pd
            self._send(pd, title)

    def set_cursor(self, x: float | None) -> None:
        """Draw a vertical time cursor at ``x`` over the last data (``None``: none), keeping the axes."""
        with self._send_lock:
            base = self._base
            if base is not None:
                self._send(with_cursor(base, x), None)

    def _send(self, pd: plots.PlotData, title: str | None) -> None:
        # one batch the browser applies at once: new series with old data can leave a chart undrawn
        connection = getattr(self.gui, "_websock_interface", None)
        with self._send_lock, connection.atomic() if connection is not None else contextlib.nullcontext():
            if connection_open(self.gui):  # a browser that left is sent nothing (it would never arrive)
                self._send_now(pd, title)

    def _send_now(self, pd: plots.PlotData, title: str | None) -> None:
        h = self.handle
        scales = self._scales(pd)
        if scales != self._sent_scales:
            h.scales = scales
            self._sent_scales = scales
        ys = list(pd.data[1:])
        if self.y_scale != "linear":  # transformed values on a linear scale (see the class docstring)
            axis = YAxis.of(self.y_scale, pd)
            ys = [axis.transform(y) for y in ys]
        log_x = self.log_x and pd.x_range[0] > 0
        # every line drawn whole at any pixel density (see plots.bridge)
        self._push(pd.series, (pd.data[0], *[plots.bridge(pd.data[0], y, log_x=log_x) if plots.is_line(s) else y
                                             for y, s in zip(ys, pd.series[1:], strict=True)]))
        axes = self._axes()
        if axes != self._sent_axes:  # the decade ticks follow the data's range
            h.axes = axes
            self._sent_axes = axes
        if self.placeholder is not None:  # the first data replace the hint
            self.placeholder.visible = False
            self.placeholder = None
            h.visible = True
            if self.figure is not None:
                self.figure.visible = True
        if title is not None and title != h.title:
            h.title = title
            self.title = title
        self.last = pd
        self.version += 1

    def _push(self, series: tuple[dict[str, Any], ...], data: tuple[np.ndarray, ...]) -> None:
        """Send new series (when they changed) and data so that the browser never holds fewer data arrays
        than series, whatever renders viser's client splits them into.

        uPlot (through uplot-react) rebuilds a chart whose series changed with the data it holds at that
        moment; if those are fewer arrays than series, the new chart's first commit reads a missing array
        and throws, and uPlot's commit flag stays set, so that chart never draws again: no ticks on any
        axis, its y scale never set, whatever data follow. So more series go out after their data, fewer
        series before, and an empty chart (``clear``) gets the empty chart's one series with its data.
        """
        h = self.handle
        changed = series != self._sent_series
        more = len(series) > len(self._sent_series)
        if changed and not more:
            h.series = self._sent_series = series
        h.data = data
        if changed and more:
            h.series = self._sent_series = series

    def set_legend(self, items: Sequence[tuple[str, str, bool]]) -> None:
        assign(self.legend, content=plots.legend_html(items), visible=bool(items))

    # -- figures for slides -------------------------------------------------------------
    def chart(self):
        """The chart as shown (without the time cursor) as a :class:`maglev.figures.Chart`, or ``None``."""
        from maglev.figures import Chart

        pd = self._base
        if pd is None:
            return None
        lines = list(pd.layers)  # the plot's layers are the figure's lines (app.plots.Layer)
        axis = YAxis.of(self.y_scale, pd)
        y_range = log_range(pd) if self.log_y else axis.value_range() if self.y_scale == "symlog" else pd.y_range
        return Chart(self.title, self.x_label, self.y_label, lines, log_x=self.log_x and pd.x_range[0] > 0,
                     log_y=self.log_y, symlog_y=axis.t if self.y_scale == "symlog" else None,
                     x_range=pd.x_range, y_range=y_range, x_ticks=self.x_ticks)

    def figure_bytes(self, fmt: str) -> tuple[str, bytes] | None:
        """``(file name, bytes)`` of the chart as ``"png"`` or ``"svg"`` (``None`` before the first data)."""
        from maglev.figures import render

        chart = self.chart()
        if chart is None:
            return None
        name = re.sub(r"[^a-z0-9]+", "_", self.title.lower()).strip("_") or "chart"
        return f"{name}.{fmt}", render(chart, fmt, scale=self.scale)

    def _export_clicked(self, event) -> None:
        fmt = str(event.target.value).lower()
        client = event.client
        threading.Thread(target=self._export, args=(fmt, client), name="maglev-figure", daemon=True).start()

    def _export(self, fmt: str, client) -> None:
        """Render off the GUI callback (matplotlib takes a few hundred ms) and send the download."""
        try:
            out = self.figure_bytes(fmt)
            if out is not None and client is not None:
                client.send_file_download(out[0], out[1], save_immediately=True)
                self.exports += 1
        except Exception:  # noqa: BLE001 - logged where a maintainer sees it; the chart stays usable
            log.exception("exporting the chart %r as %s failed", self.title, fmt)


def set_chart_scale(gui, scale: float) -> None:
    """Presentation mode: every chart of this browser's GUI with its text ``scale`` times larger."""
    for widget in list(_WIDGETS):
        if widget.gui is gui:
            widget.set_text_scale(scale)


def assign(handle, **props) -> None:
    """Set handle properties that differ from their current value (each assignment is a message
    and re-renders the widget in every browser of this client)."""
    for name, value in props.items():
        if getattr(handle, name) != value:
            setattr(handle, name, value)


def widen_to_value(handle) -> bool:
    """Widen a slider's range to include a typed value outside it (the box and the slider then agree,
    and the run uses what both show); returns whether it widened."""
    v = float(handle.value)
    if handle.min <= v <= handle.max:
        return False
    if v < handle.min:
        handle.min = v
    else:
        handle.max = v
    return True


def status_html(text: str, kind: str = "info") -> str:
    """A coloured one-paragraph status box (``info``, ``ok``, ``warn``, ``error``)."""
    colors = {
        "info": ("#eef4fb", "#1f6fd1"),
        "ok": ("#edf7f0", "#2e9d5b"),
        "warn": ("#fdf5e8", "#c27513"),
        "error": ("#fbeceb", "#c0392b"),
    }
    bg, fg = colors.get(kind, colors["info"])
    return (
        f'<div class="maglev-status maglev-{kind}" style="background:{bg};border-left:4px solid {fg};'
        f'padding:6px 8px;margin:2px 0;font-size:0.82em;line-height:1.4;border-radius:3px">{text}</div>'
    )


def esc(text: Any) -> str:
    return html.escape(str(text))


def fmt(value: Any, digits: int = 4, unit: str = "") -> str:
    """A number for a table cell, ``-`` when missing or not finite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return "-"
    if not np.isfinite(v):
        return "-"
    s = f"{v:.{digits}g}"
    return f"{s} {unit}".strip()


def table_html(rows: Sequence[tuple[str, str]]) -> str:
    cells = "".join(
        f'<tr><td style="padding:1px 8px 1px 0;color:#5b6570">{esc(k)}</td>'
        f'<td style="padding:1px 0;font-variant-numeric:tabular-nums">{v}</td></tr>'
        for k, v in rows
    )
    return f'<table style="font-size:0.82em;border-collapse:collapse;margin:2px 4px">{cells}</table>'


def send_export(produce, info, send_file, empty_message: str) -> tuple[str, bytes] | None:
    """Run a panel's export: ``produce()`` gives ``(file name, bytes)`` or ``None``.

    The outcome is written in words into the ``info`` HTML handle (sent, nothing
    to export yet, or why it failed) and the bytes go to ``send_file`` (the
    client's download); returns what was sent.
    """
    try:
        out = produce()
    except Exception as exc:  # noqa: BLE001 - reported in words
        info.content = status_html(f"<b>Export failed:</b> {esc(exc)}", "error")
        return None
    if out is None:
        info.content = status_html(empty_message, "warn")
        return None
    name, data = out
    if send_file is not None:
        send_file(name, data)
    info.content = status_html(f"Sent {esc(name)} ({len(data) / 1024:.1f} KiB).", "ok")
    return out


def help_box(gui, markdown: str, *, title: str = "How to read this"):
    """A collapsed "How to read this" folder with plain-words markdown; returns the folder handle."""
    folder = gui.add_folder(title, expand_by_default=False)
    with folder:
        gui.add_markdown(markdown)
    return folder


def method_words(curve: Any) -> str:
    """Which method made the points of a periodic curve and, where both apply, how well they agree, in words.

    ``""`` for a curve without points.
    """
    methods = [str(m) for m in getattr(curve, "methods", ())]
    if not methods:
        return ""
    n_shot = methods.count("shooting")
    n_hb = len(methods) - n_shot
    h = getattr(curve, "harmonics", 0)
    if n_shot == 0:
        made = f"all {n_hb} points by harmonic balance (H = {h})"
    elif n_hb == 0:
        made = f"all {n_shot} points by shooting"
    else:
        made = f"{n_hb} points by harmonic balance (H = {h}), {n_shot} by shooting (&#9632;)"
    agreement = getattr(curve, "method_agreement", None)
    if agreement is None:
        return f"Method: {made}."
    applies = [p for p in agreement.points if p.get("applies")]
    where = sorted({str(p.get("kind")) for p in applies})
    if not applies:
        check = ("the two methods were not compared: where shooting ran, the orbit switches (clipped current "
                 "or contact), which harmonic balance cannot represent")
    elif agreement.agrees:
        check = (f"harmonic balance and shooting agree to {100 * agreement.max_difference:.2g} % "
                 f"({', '.join(where)})")
    else:
        check = (f"<b>harmonic balance and shooting disagree by {100 * agreement.max_difference:.2g} %</b> "
                 f"({', '.join(where)}; tolerance {100 * agreement.tolerance:.2g} %)")
    return f"Method: {made}; {check}."


def notes_html(result: Any) -> str:
    """A result's notes (flags beside its status, e.g. a stroke beyond the suspension's travel) in orange."""
    notes = list(getattr(result, "notes", ()) or ())
    return "".join(f'<br><span style="color:#b35c00">&#9888; {esc(n)}</span>' for n in notes)


#: the bounded magnet's switching phases in a few words each (``Validity.fractions`` keys)
SHARE_WORDS = {"current_zero": "current at zero", "saturated": "current saturated", "rail_contact": "rail contact",
               "set_down": "set down on the skids"}


def shares_words(curve: Any) -> str:
    """The largest shares of the period in each switching phase along a curve (bounded magnet), in words."""
    peak: dict[str, tuple[float, float]] = {}
    values = np.asarray(getattr(curve, "values", ()), dtype=float)
    for p, v in zip(getattr(curve, "points", ()), values, strict=False):
        for k, share in p.validity.fractions.items():
            if share > peak.get(k, (0.0, 0.0))[0]:
                peak[k] = (float(share), float(v))
    parts = [f"{SHARE_WORDS.get(k, k)} up to {100 * s:.3g} % of the period (at {v:.3g} {curve.unit})"
             for k, (s, v) in peak.items() if s > 0]
    return ("Along the curve: " + "; ".join(parts) + ".") if parts else ""
