"""Figures of the loop analysis (:mod:`maglev.loop`): Bode with the margins marked, Nyquist with -1 and the Ms
circle, the Gang of Four, the root locus with the design's poles, the step responses and the robustness
samples. Plain data (:class:`~.chart.Figure`), as the other builders; the dashboard draws the same data."""

from __future__ import annotations

import numpy as np

from .chart import Chart, Figure, Line

BLUE, RED, GREEN, ORANGE, PURPLE, DARK, GREY = ("#1f6fd1", "#d1352b", "#2e9d5b", "#e08a1e", "#7d4cc2", "#2b3138",
                                                "#9aa3ad")
BRANCH_COLORS = (BLUE, ORANGE, GREEN, PURPLE, RED, DARK, "#17a2b8", "#8c564b")


def _note(result) -> str:
    return f"[{result.status.value}] {result.message}"


def bode_charts(a) -> list[Chart]:
    """Magnitude [dB] and phase [deg] of L against f [Hz], the crossovers and the gain-margin points marked."""
    r = a.response
    f = r.f_hz
    with np.errstate(divide="ignore"):
        mag = 20 * np.log10(np.abs(r.L))
    phase = np.degrees(np.unwrap(np.angle(r.L)))
    m_lines = [Line(f, mag, color=BLUE, label="|L|"), Line([f[0], f[-1]], [0.0, 0.0], color=GREY, dash=(4, 3))]
    p_lines = [Line(f, phase, color=BLUE, label="arg L")]
    if a.crossover_hz is not None:
        m_lines.append(Line([a.crossover_hz], [0.0], color=RED, markers=True, label="gain crossover"))
        pc = float(np.interp(np.log(a.crossover_hz), np.log(f), phase))
        p_lines.append(Line([a.crossover_hz, a.crossover_hz], [pc, pc - a.phase_margin_deg], color=RED,
                            label=f"phase margin {a.phase_margin_deg:.1f} deg"))
    for key in ("upper", "lower"):
        hz = a.gain_margin_hz.get(key)
        if hz is not None and hz > 0:
            m_lines.append(Line([hz], [-20 * np.log10(a.gain_margin[key])], color=ORANGE, markers=True,
                                label=f"gain margin ({key})"))
    return [Chart("Bode: |L(jw)|", "f [Hz]", "[dB]", m_lines, log_x=True),
            Chart("Bode: arg L(jw)", "f [Hz]", "[deg]", p_lines, log_x=True)]


def nyquist_chart(a) -> Chart:
    """L(jw) for w > 0 and its mirror, the critical point -1 and the circle of radius 1/Ms around it."""
    L = a.response.L
    th = np.linspace(0.0, 2 * np.pi, 181)
    rad = 1.0 / a.sensitivity_peak
    lines = [Line(L.real, L.imag, color=BLUE, label="L(jw), w > 0"),
             Line(L.real, -L.imag, color=BLUE, dash=(4, 3), label="w < 0"),
             Line(-1.0 + rad * np.cos(th), rad * np.sin(th), color=ORANGE, label=f"1/Ms = {rad:.3g}"),
             Line([-1.0], [0.0], color=RED, markers=True, label="-1")]
    return Chart("Nyquist", "Re L", "Im L", lines, x_range=(-4.0, 2.0), y_range=(-3.0, 3.0))


def gang_of_four_chart(a) -> Chart:
    r = a.response
    with np.errstate(divide="ignore"):
        lines = [Line(r.f_hz, 20 * np.log10(np.abs(y)), color=c, label=n)
                 for y, c, n in ((r.S, BLUE, "|S|"), (r.T, ORANGE, "|T|"), (r.PS, GREEN, "|PS| [dB re 1 m/A]"),
                                 (r.CS, PURPLE, "|CS| [dB re 1 A/m]"))]
    return Chart("Gang of Four", "f [Hz]", "[dB]", lines, log_x=True, note=_note(a))


def loop_figure(a, *, title: str = "") -> Figure:
    """Bode (margins marked), Nyquist (-1 and the Ms circle) and the Gang of Four of a loop analysis."""
    return Figure([*bode_charts(a), nyquist_chart(a), gang_of_four_chart(a)], title=title, columns=2)


def locus_chart(lq) -> Chart:
    lines = [Line(lq.poles[:, j].real, lq.poles[:, j].imag, color=BRANCH_COLORS[j % len(BRANCH_COLORS)],
                  label=f"branch {j + 1}") for j in range(lq.poles.shape[1])]
    lines.append(Line(lq.design_poles.real, lq.design_poles.imag, color=RED, markers=True, hollow=True,
                      marker_size=9.0, label=f"design {lq.parameter} = {lq.design_value:.4g}"))
    return Chart(f"Root locus over {lq.parameter}", "Re [1/s]", "Im [1/s]", lines, note=_note(lq))


def locus_figure(lq, *, title: str = "") -> Figure:
    return Figure([locus_chart(lq)], title=title)


def step_figure(rep, *, title: str = "") -> Figure:
    ref = Chart("Reference step (gap per unit step)", "t [s]", "[-]",
                [Line(rep.t, rep.reference_response, color=BLUE, label="gap / r")])
    dist = Chart(f"Disturbance step ({rep.disturbance:.4g} N on the magnet)", "t [s]", "gap [mm]",
                 [Line(rep.t, rep.disturbance_response * 1e3, color=ORANGE, label="gap deviation")], note=_note(rep))
    return Figure([ref, dist], title=title)


def robust_figure(rob, *, title: str = "") -> Figure:
    """The disk margin of every corner and sample against the box's first parameter; unstable ones in red."""
    name, unit = rob.box.names[0], rob.box.units[0]
    charts = []
    pts = np.vstack([rob.corners, rob.samples])
    rec = np.vstack([rob.corner_records, rob.sample_records])
    ok = rec[:, 0] == 1.0
    dm = rec[:, 5]
    lines = [Line(pts[ok, 0], dm[ok], color=BLUE, markers=True, marker_size=5.0, label="stable"),
             Line(pts[~ok, 0], np.zeros(int((~ok).sum())), color=RED, markers=True, marker_size=5.0,
                  label="unstable (drawn at 0)")]
    charts.append(Chart("Disk margin over the box", f"{name} [{unit}]", "disk margin", lines, note=_note(rob)))
    return Figure(charts, title=title)
