"""Figures of the library's results, the charts the dashboard draws: curves, runs, sweeps and maps.

Each builder takes a result object and returns a :class:`~maglev.figures.chart.Figure` (plain data; render
it with :func:`maglev.figures.render` or :func:`maglev.figures.save`); :func:`figure_of` picks the builder
for a result by its class (:mod:`.dispatch`). The lines come from :mod:`.layers`, the one drawing the
dashboard's charts share: lengths in mm, index integrals in mm·s, frequencies in Hz (rad/s for Duffing);
stable branches solid, unstable ones dashed red, folds as rings.
"""

from __future__ import annotations

import numpy as np

from ..status import good_cells
from .chart import Chart, Figure, Heatmap, Line
from .layers import (
    duffing_lines,
    gain_sweep_lines,
    not_complete_lines,
    orbit_curve_lines,
)
from .style import BLUE, GREEN, GREY, MM, ORANGE, PURPLE, RED
from .style import status_line as _status
from .units import display_unit, number, with_unit

#: Study C's curve charts: title (the line's label), quantity, DOF and colour (red is kept for unstable runs)
STUDY_C_CURVES = (("Car body z_c", "amplitude1", 0, BLUE), ("Magnet z_e", "amplitude1", 2, PURPLE),
                  ("Gap change s = z_e - z_g", "gap_amplitude1", 0, GREEN),
                  ("Beam z_g at the magnet", "amplitude1", 3, ORANGE))


def orbit_figure(sol, *, title: str = "") -> Figure:
    """One period of a periodic solution: every DOF's displacement [mm] against t / T, and the gap change."""
    tau = np.linspace(0.0, 1.0, 241)
    q = sol.displacement(tau * sol.period) * MM
    names = list(sol.dofs) or [f"q{k}" for k in range(q.shape[0])]
    colours = (BLUE, GREEN, ORANGE, PURPLE, GREY, RED)
    lines = [Line(tau, row, color=colours[k % len(colours)], label=str(name))
             for k, (name, row) in enumerate(zip(names, q, strict=True))]
    where = f"f = {number(sol.f)} Hz, {sol.method}, H = {sol.harmonics}"
    return Figure([Chart(f"Periodic orbit ({where})", "t / T", "displacement [mm]", lines, note=_status(sol))],
                  title=title)


def curve_figure(curve, *, title: str = "") -> Figure:
    """A Study A or Study C curve: first-harmonic amplitudes and offsets against f (log axis) or a parameter.

    Study A: the magnet's amplitude and offset (the dashboard's two charts). Study C: car body, magnet, gap
    and beam amplitudes (its four).
    """
    freq = curve.parameter == "f"
    x_label = "f [Hz]" if freq else with_unit(curve.parameter, display_unit(curve.unit)[1])
    charts = []
    if len(curve.dofs) == 3:  # Study A: z_c, z_f, z_s (the magnet, the dashboard's default)
        for quantity, name in (("amplitude1", "First-harmonic amplitude of the magnet s"),
                               ("a0", "Vibration-centre offset a0 of s")):
            lines = orbit_curve_lines(curve, quantity, 2, color=BLUE, label="magnet s")
            charts.append(Chart(name, x_label, "amplitude [mm]" if quantity == "amplitude1" else "a0 [mm]", lines,
                                log_x=freq))
    else:  # Study C: z_c, z_f, z_e, z_g and the gap (the dashboard's four charts)
        for name, quantity, dof, color in STUDY_C_CURVES:
            lines = orbit_curve_lines(curve, quantity, dof, color=color, label=name)
            charts.append(Chart(name, x_label, "amplitude [mm]", lines, log_x=freq))
    charts[-1].note = _status(curve)
    return Figure(charts, title=title, columns=2)


def lift_run_figure(sim, *, title: str = "") -> Figure:
    """Study A's time integration: car body, frame and magnet against time [mm]."""
    t = np.asarray(sim.t, dtype=float)
    lines = [Line(t, np.asarray(sim.q[j]) * MM, color=c, label=n)
             for j, (n, c) in enumerate((("car body z_c", ORANGE), ("frame z_f", PURPLE), ("magnet s", BLUE)))]
    return Figure([Chart(f"Time integration at f = {number(sim.f)} Hz", "t [s]", "displacement [mm]", lines,
                         note=_status(sim))], title=title)


def coupled_run_figure(sim, *, title: str = "") -> Figure:
    """Study C's time integration: every DOF and the gap against time [mm]."""
    t = np.asarray(sim.t, dtype=float)
    colors = (BLUE, PURPLE, RED, ORANGE)
    lines = [Line(t, np.asarray(sim.q[j]) * MM, color=colors[j % 4], label=d) for j, d in enumerate(sim.dofs)]
    gap = Chart("Gap change s = z_e - z_g", "t [s]", "s [mm]", [Line(t, np.asarray(sim.gap) * MM, color=GREEN,
                                                                       label="gap s")], note=_status(sim))
    return Figure([Chart(f"Time integration at f = {number(sim.f)} Hz", "t [s]", "displacement [mm]", lines), gap],
                  title=title)


def guideway_run_figure(sim, *, title: str = "") -> Figure:
    """Study B's closed-loop run: the gap with its reference, the magnet and the beam against time [mm]."""
    t = np.asarray(sim.t, dtype=float)
    gap = [Line(t, np.asarray(sim.gap) * MM, color=RED, label="gap z"),
           Line([t[0], t[-1]], [sim.reference * MM] * 2, color=GREY, dash=(4.0, 3.0), label="reference")]
    bodies = [Line(t, np.asarray(sim.z_e) * MM, color=BLUE, label="magnet z_e"),
              Line(t, np.asarray(sim.z_g) * MM, color=ORANGE, label="beam z_g")]
    return Figure([Chart(f"Gap ({sim.scenario})", "t [s]", "gap [mm]", gap),
                   Chart("Magnet and beam", "t [s]", "[mm]", bodies, note=_status(sim))], title=title)


def gain_sweep_figure(sw, *, title: str = "") -> Figure:
    """Study B's gain sweep: alpha, beta, gamma [mm·s] against the swept gain (unstable gains left out)."""
    lines = gain_sweep_lines(sw)
    return Figure([Chart(f"Indices against {sw.name}", sw.name, "index [mm·s]", lines, note=_status(sw))],
                  title=title)


def travel_figure(run, *, title: str = "") -> Figure:
    """Study C's travel run: the gap change and the beam under the vehicle along the guideway [mm]."""
    x = np.asarray(run.x, dtype=float)
    lines = [Line(x, np.asarray(run.gap) * MM, color=RED, label="gap s"),
             Line(x, np.asarray(run.deflection) * MM, color=ORANGE, label="beam w under the vehicle")]
    name = f"Travel at {number(run.v * 3.6)} km/h: gap change and beam under the vehicle"
    return Figure([Chart(name, "x [m]", "[mm]", lines, note=_status(run))], title=title)


def speed_sweep_figure(sw, *, title: str = "") -> Figure:
    """Study C's speed sweep: largest gap change and beam deflections against the speed [mm]."""
    v = np.asarray(sw.v_kmh, dtype=float)
    lines, marks = [], []
    for y, color, name in ((sw.max_gap, RED, "max |s|"), (sw.max_deflection, ORANGE, "max |w| under the vehicle"),
                           (sw.max_midspan, BLUE, "max midspan")):
        y = np.asarray(y, dtype=float) * MM
        lines.append(Line(v, y, color=color, label=name))
        marks += not_complete_lines(v, y, sw.statuses)  # every speed that is not a plain success, by its status
    lines += marks
    return Figure([Chart("Travel runs against speed", "v [km/h]", "[mm]", lines, note=_status(sw))], title=title)


def duffing_figure(curve, sweeps=(), *, title: str = "") -> Figure:
    """The Duffing curve (stable solid, unstable dashed red, folds) and any up/down sweeps as markers."""
    lines = duffing_lines(curve, sweeps)
    return Figure([Chart("Duffing: first-harmonic amplitude", "w [rad/s]", "amplitude [m]", lines,
                         note=_status(curve))], title=title)


def map_figure(ds, metric: str | None = None, *, title: str = "") -> Figure:
    """A two-axis design map (:func:`maglev.maps.open_map`'s Dataset) as a heatmap of ``metric``.

    Values in the displayed unit (mm, mm·s, Hz), cells whose status is not good hatched grey.
    """
    names = [n for n in ds.data_vars if n != "status"]
    metric = metric or names[0]
    dims = list(ds["status"].dims)
    if len(dims) != 2:
        raise ValueError(f"a heatmap needs a map over two axes, not {len(dims)}")
    x, y = dims
    factor, unit = display_unit(ds[metric].attrs.get("units", ""))
    values = ds[metric].transpose(x, y).values.astype(float) * factor
    status = ds["status"].transpose(x, y).values.astype(str)
    bad = ~good_cells(status) | ~np.isfinite(values)
    labels = [with_unit(n, display_unit(ds[n].attrs.get("units", ""))[1]) for n in (x, y)]
    hm = Heatmap(ds[x].values, ds[y].values, values, bad, with_unit(metric, unit))
    long = ds[metric].attrs.get("long_name", "")
    note = (f"{int((status != '').sum())} of {status.size} cells; hatched: not complete (failed, outside the "
            "model's range, or changed by more harmonics)")
    return Figure([Chart(long or metric, labels[0], labels[1], heatmap=hm, note=note)], title=title)
