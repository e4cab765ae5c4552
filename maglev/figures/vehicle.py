"""Figures of the whole car's results: the lift response, the travel run, the ride and the ride against speed,
each at the body's front, centre and rear (the same colours throughout)."""

from __future__ import annotations

import numpy as np

from .chart import Chart, Figure, Line
from .units import number

MM = 1e3
COLOURS = {"front": "#d1352b", "centre": "#1f6fd1", "rear": "#2e9d5b"}


def _status(result) -> str:
    return f"[{result.status.value}] {result.message}"


def lift_response_figure(r, *, title: str = "") -> Figure:
    """The body's amplitude at its front, centre and rear against the lift's frequency [mm]."""
    lines = [Line(r.f, np.asarray(r.body[k]) * MM, color=c, label=k, markers=r.f.size == 1)
             for k, c in COLOURS.items()]
    lines.append(Line(r.f, r.max_gap * MM, color="#7d4cc2", label="largest gap", dash=(4.0, 2.0),
                      markers=r.f.size == 1))
    return Figure([Chart("Whole car under periodic lift", "f [Hz]", "amplitude [mm]", lines, log_x=r.f.size > 1,
                         note=_status(r))], title=title)


def vehicle_travel_figure(run, *, title: str = "") -> Figure:
    """The front and rear magnets' gap changes and every span's midspan deflection along the way [mm]."""
    x = np.asarray(run.x, dtype=float)
    gaps = [Line(x, run.gap[0] * MM, color=COLOURS["front"], label="front magnet s"),
            Line(x, run.gap[-1] * MM, color=COLOURS["rear"], label="rear magnet s")]
    spans = [Line(x, m * MM, color="#e08a1e", width=1.2) for m in run.midspan]
    name = f"Whole car at {number(run.v * 3.6)} km/h"
    return Figure([Chart(f"{name}: gap changes", "x [m]", "[mm]", gaps, note=_status(run)),
                   Chart("midspan deflection of every span", "x [m]", "[mm]", spans)], title=title)


def vehicle_ride_figure(r, *, title: str = "") -> Figure:
    """The body's acceleration PSD at its front, centre and rear (spectral method)."""
    if r.f.size == 0:
        raise TypeError("a Monte Carlo ride has no spectrum to draw: use the spectral method for --plot")
    lines = [Line(r.f, r.acc_psd[k], color=c, label=k) for k, c in COLOURS.items()]
    return Figure([Chart(f"Body acceleration at {number(r.v_kmh)} km/h", "f [Hz]", "PSD [(m/s^2)^2/Hz]", lines,
                         log_x=True, log_y=True, note=_status(r))], title=title)


def vehicle_speeds_figure(c, *, title: str = "") -> Figure:
    """The Wk-weighted RMS acceleration at the front, centre and rear against speed."""
    lines = [Line(c.v_kmh, c.values(k, "acc_wk_rms"), color=col, label=k) for k, col in COLOURS.items()]
    return Figure([Chart("Whole car: ride against speed", "v [km/h]", "Wk-weighted RMS [m/s^2]", lines,
                         note=_status(c))], title=title)


__all__ = ["lift_response_figure", "vehicle_travel_figure", "vehicle_ride_figure",
           "vehicle_speeds_figure"]
