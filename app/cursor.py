"""The time cursor of a time chart: the last data with a vertical "now" line, on the same scales."""

from __future__ import annotations

from .plots import DARK, Layer, PlotData, compose


def with_cursor(base: PlotData, x: float | None) -> PlotData:
    """``base`` with a vertical time cursor at ``x`` (``None`` or outside the x range: none), same scales, so the
    chart is not rebuilt."""
    layers = list(base.layers)
    if x is not None and base.x_range[0] <= x <= base.x_range[1]:
        layers.append(Layer([x, x], list(base.y_range), color=DARK, width=1.5, dash=(3.0, 3.0), label="now"))
    pd = compose(layers, x_label=str(base.series[0].get("label", "x")))
    pd.x_range, pd.y_range = base.x_range, base.y_range
    return pd
