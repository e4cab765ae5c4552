"""Figures for slides: the library's results drawn as PNG or SVG with matplotlib (Agg, no pyplot).

::

    from maglev import figures
    from maglev.studies import lift

    curve = lift.frequency_response(LiftParams(), 0.2, 30.0)
    figures.save(figures.figure_of(curve), "curve.svg")      # or .png
    data = figures.render(figures.curve_figure(curve), "png")  # bytes, e.g. for a download

The lines of each result are drawn in one place (:mod:`.layers`), which the
dashboard's charts share; :func:`figure_of` picks the builder by the result's
class (:mod:`.dispatch`). The builders (:mod:`.studies`) take results — curves, runs, sweeps, map
Datasets — and return plain data (:class:`Figure` of :class:`Chart`);
:func:`render`/:func:`save` import matplotlib only when called, so importing
this package costs nothing (``maglev --help`` stays fast). The CLI's ``--plot
FILE.png|FILE.svg`` and the dashboard's PNG/SVG buttons both end here.
:mod:`.units` holds the displayed units (mm, mm·s) and the tick format
("1850", "30 k", never "1.85e+03").
"""

from __future__ import annotations

from .chart import FORMATS, Chart, Figure, Heatmap, Line, figure_format, render, save
from .dispatch import builder_of, figure_of
from .layers import branch_lines
from .ride import ride_run_figure, ride_speed_figure
from .studies import (
    coupled_run_figure,
    curve_figure,
    duffing_figure,
    gain_sweep_figure,
    guideway_run_figure,
    lift_run_figure,
    map_figure,
    orbit_figure,
    speed_sweep_figure,
    travel_figure,
)
from .units import display_unit, number, with_unit

__all__ = [
    "FORMATS", "Chart", "Figure", "Heatmap", "Line", "figure_format", "render", "save", "branch_lines",
    "coupled_run_figure", "curve_figure", "orbit_figure", "duffing_figure", "figure_of", "builder_of",
    "gain_sweep_figure",
    "guideway_run_figure",
    "lift_run_figure", "map_figure", "ride_run_figure", "ride_speed_figure", "speed_sweep_figure", "travel_figure",
    "display_unit", "number", "with_unit",
]
