"""The "Loop analysis" folder of Studies A, B and C: margins, Bode, Nyquist, the root locus and the step table.

The owning panel hands a :class:`LoopSource`: the handles whose changes redo the analysis (its gain sliders,
the current source, the controller) and ``compute(over, points) -> LoopViews`` (the study's adapter in
``maglev.studies.*.loop``). The analysis runs on the view's own :class:`~app.jobs.LatestWorker`; the charts
are the library's figure data (:mod:`maglev.figures.control`) drawn through :func:`app.plots.compose`. The
root-locus slider moves a marker along the branches already computed: dragging it redraws, never recomputes.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from maglev.figures import control as figs

from .. import plots
from ..jobs import SUPERSEDED, LatestWorker
from .common import PlotWidget, esc, status_html, table_html

LOCUS_POINTS = 200
REST = 0.25  # [s] the loop analysis waits this long for a slider to rest before it computes


@dataclass
class LoopViews:
    """One analysis: the margins, the root locus and (Study B) the step specification report."""

    analysis: object  #: maglev.loop.LoopAnalysis
    locus: object  #: maglev.loop.RootLocus
    step: object | None = None  #: maglev.loop.StepReport


@dataclass
class LoopSource:
    watch: Sequence  #: GUI handles whose change redoes the analysis
    read: Callable[[], Any]  #: the panel's settings, read on the GUI thread (parameters, gains, ...)
    compute: Callable[[Any, str, int], LoopViews]  #: (settings, locus over, points) -> views, on the worker
    locus_over: Callable[[Any], Sequence[str]]  #: the scalars the root locus may run over, for these settings


def guideway_source(panel) -> LoopSource:
    """Study B: the sliders' K, the current source; the LQR root locus with the designer's Q and R."""
    from maglev.studies.guideway import loop as gl

    def read():
        q = np.diag([float(v) for v in panel.q_diag.value] + [float(panel.q4.value)])
        return panel.params(), panel.K, str(panel.current.value), q, float(panel.r.value)

    def compute(s, over: str, points: int) -> LoopViews:
        p, K, cur, Q, R = s
        lq = gl.locus(p, K, over, current=cur, points=points, Q=Q, R=R)
        return LoopViews(gl.margins(p, K, cur), lq, gl.step_info(p, K, current=cur))

    watch = [*panel.gains.values(), panel.current, panel.coil]
    return LoopSource(watch, read, compute, lambda _s: gl.LOCUS_OVER)


def lift_source(controls) -> LoopSource:
    """Study A: the PD gains (and the load through C_L) of the controls."""
    from maglev.studies.lift import loop as ll

    def compute(p, over: str, points: int) -> LoopViews:
        return LoopViews(ll.margins(p), ll.locus(p, over, points=points))

    return LoopSource([controls.kp, controls.kd, controls.C_L], controls.params, compute, lambda _p: ll.LOCUS_OVER)


def coupled_source(panel) -> LoopSource:
    """Study C: PD or state feedback, as the panel's controller says."""
    from maglev.studies.coupled import loop as cl

    def compute(p, over: str, points: int) -> LoopViews:
        return LoopViews(cl.margins(p), cl.locus(p, over, points=points))

    watch = [panel.controller, panel.kp, panel.kd, panel.C_L, *panel.gains.values()]
    return LoopSource(watch, panel.params, compute, cl.locus_over)


def margin_rows(a) -> list[tuple[str, str]]:
    """The margins table: every number with its unit, unbounded ones in words."""
    if not a.stable:
        return [("closed loop", "<b style='color:#d1352b'>unstable</b>: no margins")]
    gm = a.gain_margin

    def factor(v, word):
        return word if v is None else f"{v:.4g}"

    pm = "no crossover" if a.phase_margin_deg is None else f"{a.phase_margin_deg:.2f}° at {a.crossover_hz:.4g} Hz"
    dm = "unbounded" if a.delay_margin_s is None else f"{a.delay_margin_s * 1e3:.4g} ms"
    return [("gain margin up", factor(gm["upper"], "unbounded")), ("gain margin down", factor(gm["lower"], "to 0")),
            ("phase margin", pm), ("delay margin", dm), ("disk margin", f"{a.disk_margin:.4g}"),
            ("Ms, Mt", f"{a.sensitivity_peak:.4g}, {a.complementary_peak:.4g}"),
            ("broken at", esc(a.where))]


def step_rows(rep) -> list[tuple[str, str]]:
    rows = []
    for r in rep.rows:
        v = "n/a" if r.value is None else ("not settled" if r.value == float("inf") else f"{r.value:.4g}")
        mark = "<b style='color:#2e9d5b'>pass</b>" if r.passed else "<b style='color:#d1352b'>fail</b>"
        rows.append((r.name, f"{mark} {v} ≤ {r.limit:g} {esc(r.unit)}"))
    return rows


class LoopAnalysisView:
    """Widgets and worker of one study's loop analysis (one client)."""

    def __init__(self, gui, plot_area, source: LoopSource, *, default_over: str = "gain") -> None:
        self._lock = threading.Lock()
        self.source = source
        self.views: LoopViews | None = None
        first = source.read()
        with gui.add_folder("Loop analysis", expand_by_default=False):
            self.summary = gui.add_html(status_html("Loop analysis follows the gains."))
            self.over = gui.add_dropdown("root locus over", tuple(source.locus_over(first)), initial_value=default_over,
                                         hint="the scalar the root locus runs over (gain: the loop gain factor k)")
            self.point = gui.add_slider("locus point", min=0, max=LOCUS_POINTS, step=1, initial_value=0,
                                        hint="drag to move the marked poles along the locus")
            self.point_info = gui.add_html("")
            self.table = gui.add_html("")
            self.steps = gui.add_html("")
        with plot_area, gui.add_folder("Loop analysis", expand_by_default=False):
            self.bode_mag = PlotWidget(gui, "Bode: |L(jw)| at the plant input", "f [Hz]", "[dB]", log_x=True,
                                       aspect=2.0)
            self.bode_phase = PlotWidget(gui, "Bode: arg L(jw)", "f [Hz]", "[deg]", log_x=True, aspect=2.0)
            self.nyquist = PlotWidget(gui, "Nyquist: -1 and the 1/Ms circle", "Re L", "Im L", aspect=1.3)
            self.locus_plot = PlotWidget(gui, "Root locus", "Re [1/s]", "Im [1/s]", aspect=1.3)
        self.worker = LatestWorker("loop-analysis", self._done, self._failed)
        for h in source.watch:
            h.on_update(lambda _e: self.request())
        self.over.on_update(lambda _e: self.request())
        self.point.on_update(lambda _e: self._draw_locus())

    def request(self) -> None:
        """Analyse the panel's current settings on the worker (the newest request wins)."""
        try:
            settings = self.source.read()
        except ValueError as exc:
            self._failed(str(exc))
            return
        choices = tuple(self.source.locus_over(settings))
        if tuple(self.over.options) != choices:
            self.over.options = choices  # e.g. Study C's controller changed (resets the value)
        over = str(self.over.value)

        def job(ticket):
            if not ticket.rest(REST):  # a slider still moving: the curve first, the loop once it rests
                return SUPERSEDED
            return self.source.compute(settings, over, LOCUS_POINTS)

        self.worker.submit(job)

    def _failed(self, message: str) -> None:
        self.summary.content = status_html(f"<b>Loop analysis:</b> {esc(message)}", "error")

    def _done(self, views: LoopViews, seconds: float) -> None:
        with self._lock:
            self.views = views
        a = views.analysis
        kind = "ok" if a.stable else "error"
        self.summary.content = status_html(f"{esc(a.message)} ({seconds * 1e3:.0f} ms)", kind)
        self.table.content = table_html(margin_rows(a))
        self.steps.content = "" if views.step is None else (
            status_html(esc(views.step.message), "ok" if views.step.passed else "warn")
            + table_html(step_rows(views.step)))
        for widget, chart in zip((self.bode_mag, self.bode_phase), figs.bode_charts(a), strict=True):
            widget.show(plots.compose(chart.lines, x_label="f [Hz]"))
        ny = figs.nyquist_chart(a)
        self.nyquist.show(plots.compose(ny.lines, x_label="Re L", x_range=ny.x_range, y_range=ny.y_range))
        lq = views.locus
        self.point.max = int(lq.values.size - 1)
        self.point.value = int(lq.design_index)  # redraws the locus (its callback)
        self._draw_locus()

    def _draw_locus(self) -> None:
        with self._lock:
            views = self.views
        if views is None:
            return
        lq = views.locus
        i = int(np.clip(int(self.point.value), 0, lq.values.size - 1))
        chart = figs.locus_chart(lq)
        here = lq.poles[i]
        lines = [*chart.lines, plots.Layer(here.real, here.imag, color=plots.DARK, markers=True, marker_size=8.0,
                                           label=f"{lq.parameter} = {lq.values[i]:.4g}")]
        span = max(float(np.max(np.abs(lq.design_poles))) * 1.3, 1.0)
        self.locus_plot.show(plots.compose(lines, x_label="Re [1/s]", x_range=(-span, 0.3 * span),
                                           y_range=(-span, span)))
        state = "stable" if lq.stable[i] else "<b style='color:#d1352b'>unstable</b>"
        self.point_info.content = table_html([(esc(lq.parameter), f"{lq.values[i]:.5g} {esc(lq.unit)} ({state})")])

    def close(self) -> None:
        self.worker.close()
