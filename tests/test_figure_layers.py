"""One drawing of each result: the dashboard's chart and the figure (PNG/SVG, the CLI's --plot) of the same
result list the same series, and draw the result's own numbers.

The panels run on a real viser server (no browser): the series labels are read from what the panel sent to
its uPlot chart (``PlotWidget.last``), the figure's from the legend matplotlib draws
(:func:`maglev.figures.chart.legend_labels`), and the drawn points are compared with the orbits, runs and
sweep points read from the result itself.
"""

from __future__ import annotations

import types

import numpy as np
import pytest

from app.panels.coupled import CURVES, CoupledPanel
from app.panels.duffing import DuffingPanel
from app.panels.guideway import GuidewayPanel
from app.panels.lift import LiftPanel
from maglev import figures
from maglev.figures.chart import legend_labels
from maglev.figures.layers import unstable_label


def shown(chart) -> set[str]:
    """What the figure names: its legend, or the one line's label when a single line needs no legend."""
    return set(legend_labels(chart)) or {ln.label for ln in chart.lines if ln.label}


def sent(widget) -> set[str]:
    """The labels of the series the panel sent to its uPlot chart."""
    return {s["label"] for s in widget.last.series[1:]}


def points(x, y) -> set[tuple[float, float]]:
    return {(round(float(a), 9), round(float(b), 9)) for a, b in zip(x, y, strict=True)
            if np.isfinite(a) and np.isfinite(b)}


def figure_points(chart, label: str) -> set[tuple[float, float]]:
    return set().union(*[points(ln.x, ln.y) for ln in chart.lines if ln.label == label])


def chart_points(widget, label: str) -> set[tuple[float, float]]:
    """The (x, y) the panel sent in the series labelled ``label`` (before the browser-side bridging)."""
    pd = widget.last
    return set().union(*[points(pd.data[0], pd.data[k + 1]) for k, s in enumerate(pd.series[1:])
                         if s["label"] == label])


def agree(widget, chart, *, extra: set[str] = frozenset()) -> None:
    """Same labels (the panel's own extras aside) and, per label, the same points."""
    assert sent(widget) - set(extra) == shown(chart), (sent(widget), shown(chart))
    for label in shown(chart):
        assert chart_points(widget, label) == figure_points(chart, label), label


# ----------------------------------------------------------------------------- Study A

@pytest.fixture
def lift(server):
    panel = LiftPanel(server.gui, server.gui.add_folder("A"))
    panel.request_curve()
    assert panel.curve.worker.wait_idle(60)
    yield panel
    panel.close()
    panel.folder.remove()


def test_study_A_chart_and_figure_are_one_drawing(lift):
    curve = lift.curve.result.curve
    amp, off = figures.figure_of(curve).charts
    agree(lift.curve.amp_plot, amp, extra={"picked"})
    agree(lift.curve.offset_plot, off, extra={"picked"})


def test_study_A_folds_and_unstable_runs_are_drawn_alike_from_the_orbits(fold_curve_25kN):
    from app.panels.lift.curve import _curve_layers
    from app.plots import compose

    curve = fold_curve_25kN
    assert len(curve.folds) and any(p.stable is False for p in curve.points)
    res = types.SimpleNamespace(curve=curve, linear=None, request=None)  # the panel's drawing, no pins
    amp, off = figures.figure_of(curve).charts
    for quantity, chart in (("amplitude1", amp), ("a0", off)):
        widget = types.SimpleNamespace(last=compose(_curve_layers(res, [], quantity, [2]), x_label="f [Hz]"))
        agree(widget, chart)
    assert shown(amp) == {"magnet s", unstable_label("magnet s"), "fold"}
    # the drawn curve is every orbit's first-harmonic amplitude of s, split at its stability
    stable = np.array([p.stable is not False for p in curve.points])
    for label, which in (("magnet s", stable), (unstable_label("magnet s"), ~stable)):
        want = points([p.f for p, w in zip(curve.points, which, strict=True) if w],
                      [p.amplitude[2, 0] * 1e3 for p, w in zip(curve.points, which, strict=True) if w])
        drawn = figure_points(amp, label)
        assert want <= drawn  # a run also holds the end point it shares with the next run, nothing else
        assert drawn - want <= points([p.f for p in curve.points], [p.amplitude[2, 0] * 1e3 for p in curve.points])
    assert figure_points(amp, "fold") == points([curve.points[f.index].f for f in curve.folds],
                                               [curve.points[f.index].amplitude[2, 0] * 1e3 for f in curve.folds])


# ----------------------------------------------------------------------------- Study C

@pytest.fixture
def coupled(server):
    p = CoupledPanel(server.gui, server.gui.add_folder("C"), send_file=lambda n, d: None, on_track=lambda t: None,
                     exaggeration=lambda: 10.0)
    p.set_values(f_range=(0.5, 3.0), A0=5000.0)
    assert p.curve_worker.wait_idle(120)
    yield p
    p.close()


def test_study_C_four_charts_and_the_figure_are_one_drawing(coupled):
    curve = coupled.result.curve
    charts = figures.figure_of(curve).charts
    assert [c.title for c in charts] == [title for title, _, _ in CURVES]
    for widget, chart in zip(coupled.curve_plots, charts, strict=True):
        agree(widget, chart)
    gap = charts[2]
    ok = [p for p in curve.points if p.stable is not False]
    assert points([p.f for p in ok], [curve.gap_amplitude1[curve.points.index(p)] * 1e3 for p in ok]) <= \
        figure_points(gap, gap.title)


# ----------------------------------------------------------------------------- Duffing

def test_the_duffing_chart_and_figure_draw_the_curve_and_both_sweeps_alike(server):
    p = DuffingPanel(server.gui, server.gui.add_folder("D"))
    try:
        p.request()
        assert p.worker.wait_idle(60)
        p.request_sweep()
        assert p.sweep_worker.wait_idle(120)
        assert p.plot.last is not None and len(p.sweeps) == 2
        (chart,) = figures.duffing_figure(p.curve, p.sweeps).charts
        agree(p.plot, chart)
        assert {"sweep up", "sweep down", "fold", "harmonic balance"} <= shown(chart)
        for s in p.sweeps:  # the sweep's own samples, nothing else
            assert figure_points(chart, f"sweep {s.direction}") == points(s.omega, s.amplitude1)
    finally:
        p.close()
        p.folder.remove()


# ----------------------------------------------------------------------------- Study B's gain sweep

def test_the_gain_sweep_chart_and_figure_leave_out_the_same_unstable_gains(server):
    p = GuidewayPanel(server.gui, server.gui.add_folder("B"))
    try:
        p.request_sweep()
        assert p.sweep_worker.wait_idle(120)
        _, sw = p.state.sweep
        (chart,) = figures.figure_of(sw).charts
        agree(p.sweep_plot, chart)
        ok = np.asarray(sw.stable, dtype=bool)
        for name in ("alpha", "beta", "gamma"):
            y = np.ma.filled(np.ma.asarray(getattr(sw, name), dtype=float), np.nan) * 1e3
            assert figure_points(chart, name) == points(np.asarray(sw.values)[ok], y[ok])
    finally:
        p.close()
        p.folder.remove()


# ----------------------------------------------------------------------------- the ride's speed chart

class _Log:
    enabled = True

    def log(self, *_args):
        pass


def test_the_ride_speed_chart_and_figure_mark_the_same_speeds_and_bands(server):
    from app.panels.ride import RidePanel

    p = RidePanel(server.gui, server.gui.add_folder("ride"), send_file=lambda n, d: None, on_track=lambda t: None)
    p.session_log = _Log()
    try:
        p.ensure_live()
        assert p.live_worker.wait_idle(60)
        curve = p.live_result.curve
        acc, _ = figures.figure_of(curve).charts
        assert sent(p.curve_plot) - {"this speed"} == shown(acc)  # the bands too: one rule for their top
        drawn = f"a_w ({curve.method}, {curve.guideway})"
        ok = np.array([p.success for p in curve.points])  # the complete speeds, read from each run
        want = points(np.asarray(curve.v_kmh)[ok], curve.values("acc_wk_rms")[ok])
        assert figure_points(acc, drawn) == want == chart_points(p.curve_plot, drawn)
        marked = set().union(*[figure_points(acc, label) for label in shown(acc) if label.startswith("not complete")])
        assert marked == points(np.asarray(curve.v_kmh)[~ok], curve.values("acc_wk_rms")[~ok])
    finally:
        p.close()
        p.folder.remove()


# ----------------------------------------------------------------------------- dispatch by type

def test_figures_are_dispatched_by_the_result_class_and_its_bases():
    from maglev.figures.dispatch import builder_of
    from maglev.periodic.results import Curve

    class Renamed(Curve):  # a subclass with another name still gets the curve's figure
        pass

    assert builder_of(Renamed.__new__(Renamed)) is figures.curve_figure

    class Curve:  # noqa: F811 - the same name, another class: no figure
        pass

    with pytest.raises(TypeError, match="no figure for a Curve"):
        figures.figure_of(Curve())
