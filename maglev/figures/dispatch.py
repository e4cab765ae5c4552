"""The builder of a figure for a result: :func:`figure_of` picks it by the result's type.

This module stands above every builder module (:mod:`~maglev.figures.studies`, ``boundary``, ``control``,
``ride``, ``vehicle``), so none of them imports another to reach the dispatcher.
"""

from __future__ import annotations

from .boundary import boundary_figure
from .chart import Figure
from .control import locus_figure, loop_figure, robust_figure, step_figure
from .ride import ride_run_figure, ride_speed_figure
from .studies import (
    coupled_run_figure,
    curve_figure,
    duffing_figure,
    gain_sweep_figure,
    guideway_run_figure,
    lift_run_figure,
    map_figure,
    speed_sweep_figure,
    travel_figure,
)
from .vehicle import BUILDERS as VEHICLE  # the whole car's results


def figure_of(result, **kwargs) -> Figure:
    """The builder for ``result``'s type (a curve, run, sweep or map Dataset)."""
    kind = type(result).__name__
    builders = {"Boundary": boundary_figure, "LoopAnalysis": loop_figure, "RootLocus": locus_figure,
                "StepReport": step_figure, "Robustness": robust_figure, "Curve": curve_figure,
                "LiftSimResult": lift_run_figure,
                "CoupledSimResult": coupled_run_figure, "RideResult": ride_run_figure, "RideCurve": ride_speed_figure,
                "GuidewaySim": guideway_run_figure, "GainSweep": gain_sweep_figure, "TravelResult": travel_figure,
                "SpeedSweep": speed_sweep_figure, "DuffingCurve": duffing_figure, "Dataset": map_figure}
    builders.update(VEHICLE)
    if kind not in builders:
        raise TypeError(f"no figure for a {kind}")
    return builders[kind](result, **kwargs)
