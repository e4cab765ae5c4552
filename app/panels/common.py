"""Small widget helpers shared by the panels."""

from __future__ import annotations

import html
from typing import Any, Sequence

import numpy as np

from .. import plots


class PlotWidget:
    """A uPlot widget that redraws from :class:`app.plots.PlotData`.

    ``version`` counts redraws (tests and the benchmark read it).
    """

    def __init__(self, gui, title: str, x_label: str, y_label: str, *, aspect: float = 1.7, legend: Sequence[tuple[str, str, bool]] = (), log_x: bool = False) -> None:
        self.log_x = log_x
        self.title = title
        self.x_label = x_label
        self.y_label = y_label
        self.version = 0
        self.last: plots.PlotData | None = None
        self.legend = gui.add_html(plots.legend_html(legend), visible=bool(legend))
        empty = plots.compose([], x_label=x_label, x_range=(0.2, 30.0) if log_x else None)
        self.handle = gui.add_uplot(
            empty.data,
            empty.series,
            title=title,
            aspect=aspect,
            scales=self._scales(empty),
            axes=self._axes(),
            legend={"show": False},
            cursor={"drag": {"x": False, "y": False}},
        )

    def _axes(self) -> tuple[dict[str, Any], ...]:
        return (
            {"label": self.x_label, "labelSize": 20, "size": 36},
            {"label": self.y_label, "labelSize": 20, "size": 56},
        )

    def _scales(self, pd: plots.PlotData) -> dict[str, Any]:
        x: dict[str, Any] = {"time": False, "auto": False, "range": pd.x_range}
        if self.log_x and pd.x_range[0] > 0:
            x.update(distr=3, log=10)
        return {"x": x, "y": {"auto": False, "range": pd.y_range}}

    def show(self, pd: plots.PlotData, *, title: str | None = None) -> None:
        h = self.handle
        h.series = pd.series
        h.scales = self._scales(pd)
        h.data = pd.data
        if title is not None and title != h.title:
            h.title = title
        self.last = pd
        self.version += 1

    def set_legend(self, items: Sequence[tuple[str, str, bool]]) -> None:
        self.legend.content = plots.legend_html(items)
        self.legend.visible = bool(items)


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
        f'<tr><td style="padding:1px 8px 1px 0;color:#5b6570">{esc(k)}</td><td style="padding:1px 0;font-variant-numeric:tabular-nums">{v}</td></tr>'
        for k, v in rows
    )
    return f'<table style="font-size:0.82em;border-collapse:collapse;margin:2px 4px">{cells}</table>'
