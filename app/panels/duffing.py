"""Duffing panel (teaching): the jump phenomenon of a forced nonlinear oscillator.

The amplitude-frequency curve by harmonic balance and continuation (stable
branches solid, unstable dashed red, folds as rings), and on request a slow
sweep by time integration up and down in frequency
(:func:`maglev.studies.duffing.time_sweep`) drawn over it: swept up, the
response stays on the upper branch until its fold, then jumps down; swept
down it jumps up at the other fold. Between the folds the two sweeps differ:
hysteresis.
"""

from __future__ import annotations

import threading

import numpy as np

from maglev.figures.layers import DOWN, UP, duffing_lines
from maglev.models.duffing import DuffingParams
from maglev.studies import duffing as study

from .. import plots
from ..jobs import LatestWorker
from .common import DelayedProgress, PlotWidget, esc, help_box, status_html, succeeded

SWEEP_POINTS = 41
HELP = (
    "The oscillator `m x'' + c x' + k x + k3 x^3 = F cos(w t)`. With `k3 > 0` (hardening) the "
    "resonance leans to the right, with `k3 < 0` (softening, like the magnet's cubic term at large kp) "
    "to the left. Where the curve folds over there are three orbits at one frequency: the middle one "
    "(dashed red) is unstable and never seen in practice.\n\n"
    "**Sweep up and down** integrates the equation slowly through the frequencies: each frequency "
    "starts where the last one ended. Going up, the response clings to the upper branch until the "
    "fold and then *jumps* down; going down it jumps up at the other fold. The two sweeps differ "
    "between the folds: that is hysteresis."
)


class DuffingPanel:
    """Widgets, plot and workers of the Duffing panel for one client."""

    def __init__(self, gui, plot_area, *, visible: bool = False) -> None:
        self._lock = threading.Lock()
        self.curve: study.DuffingCurve | None = None
        self.sweeps: list[study.DuffingSweep] = []
        self.defaults = DuffingParams()
        self.folder = gui.add_folder("Duffing oscillator (teaching)", expand_by_default=True, visible=visible)
        with self.folder:
            help_box(gui, HELP)
            d = self.defaults
            self.c = gui.add_slider("c [N·s/m]", min=0.01, max=0.3, step=0.01, initial_value=float(d.c), hint="damping")
            self.k3 = gui.add_slider(
                "k3 [N/m^3]",
                min=-0.3,
                max=2.0,
                step=0.01,
                initial_value=float(d.k3),
                hint="cubic stiffness: > 0 hardening, < 0 softening",
            )
            self.F = gui.add_slider(
                "F [N]", min=0.01, max=0.3, step=0.01, initial_value=float(d.F), hint="forcing amplitude"
            )
            self.wrange = gui.add_multi_slider("w range [rad/s]", min=0.2, max=4.0, step=0.05, initial_value=(0.5, 3.0))
            self.sweep_button = gui.add_button(
                "Sweep up and down", hint="slow sweeps drawn over the curve (a few seconds)"
            )
            self.status = gui.add_html(status_html("Tracing the curve ..."))
            self.sweep_progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self._sweep_bar = DelayedProgress(self.sweep_progress, delay=0.25)
            self.sweep_info = gui.add_html(
                status_html("Press <b>Sweep up and down</b> to integrate slowly through the frequencies "
                            "and see the jump.", "info")
            )
        with plot_area:
            self.plot = PlotWidget(
                gui,
                "Duffing: first-harmonic amplitude",
                "w [rad/s]",
                "amplitude [m]",
                aspect=1.5,
                legend=[
                    (plots.BLUE, "stable", False),
                    (plots.RED, "unstable", True),
                    (UP, "&#9675; sweep up", False),
                    (DOWN, "&#8226; sweep down", False),
                ],
            )
        self.worker = LatestWorker("duffing-curve", self._done, self._failed)
        self.sweep_worker = LatestWorker("duffing-sweep", self._sweep_done, self._sweep_failed,
                                         self._sweep_progressed, self._sweep_bar.busy)
        for h in (self.c, self.k3, self.F, self.wrange):
            h.on_update(lambda _e: self.request())
        self.sweep_button.on_click(lambda _e: self.request_sweep())

    def params(self) -> DuffingParams:
        return self.defaults.replace(c=float(self.c.value), k3=float(self.k3.value), F=float(self.F.value))

    def request(self) -> None:
        """Trace the curve of the current sliders (non-blocking); old sweeps are dropped."""
        try:
            p = self.params()
        except ValueError as exc:
            self._failed(str(exc))
            return
        lo, hi = (float(v) for v in self.wrange.value)
        with self._lock:
            self.sweeps = []
        self.worker.submit(lambda t: study.frequency_response(p, lo, hi, harmonics=1, callback=t.callback))

    def request_sweep(self) -> None:
        """Sweep the current range up and down by time integration (non-blocking)."""
        try:
            p = self.params()
        except ValueError as exc:
            self._sweep_failed(str(exc))
            return
        lo, hi = (float(v) for v in self.wrange.value)
        w = np.linspace(lo, hi, SWEEP_POINTS)
        self.sweep_info.content = status_html(f"Integrating {2 * SWEEP_POINTS} frequencies, up then down ...")

        def job(ticket):
            out = []
            for k, d in enumerate(("up", "down")):  # progress over both sweeps: up is the first half
                out.append(study.time_sweep(p, w, direction=d, settle_periods=30,
                                            callback=lambda _pt, f, k=k: ticket.callback(None, (k + f) / 2)))
            return out

        self.sweep_worker.submit(job)

    def _sweep_progressed(self, fraction: float) -> None:
        self._sweep_bar.progress(fraction)
        n = int(round(fraction * 2 * SWEEP_POINTS))
        direction = "up" if fraction < 0.5 else "down"
        self.sweep_info.content = status_html(f"Integrating {2 * SWEEP_POINTS} frequencies: {n} done "
                                              f"(sweeping {direction}, {100 * fraction:.0f} %) ...")

    def _done(self, curve: study.DuffingCurve, seconds: float) -> None:
        with self._lock:
            self.curve = curve
        n, folds = len(curve.points), len(curve.folds)
        text = f"{n} points, {folds} fold{'s' if folds != 1 else ''} in {seconds * 1e3:.0f} ms."
        ok = succeeded(curve)
        self.status.content = status_html(
            ("<b>Complete.</b> " if ok else f"<b>{esc(curve.status.value)}:</b> {esc(curve.message)} ") + text,
            "ok" if ok else "warn",
        )
        self.redraw()

    def _failed(self, message: str) -> None:
        self.status.content = status_html(f"<b>Cannot trace this curve:</b> {esc(message)}", "error")

    def _sweep_done(self, sweeps, seconds: float) -> None:
        with self._lock:
            self.sweeps = list(sweeps)
        bad = [s for s in sweeps if not succeeded(s)]
        text = f"Swept up and down in {seconds:.1f} s (30 periods per frequency)."
        if bad:
            text += " " + " ".join(f"{esc(s.direction)}: {esc(s.message)}." for s in bad)
        self.sweep_info.content = status_html(text, "warn" if bad else "ok")
        self.redraw()

    def _sweep_failed(self, message: str) -> None:
        self.sweep_info.content = status_html(f"<b>Sweep failed:</b> {esc(message)}", "error")

    def redraw(self) -> None:
        with self._lock:
            curve, sweeps = self.curve, list(self.sweeps)
        if curve is None or not curve.points:
            return
        layers = duffing_lines(curve, sweeps)  # as the figure draws it (maglev.figures.layers)
        lo, hi = (float(v) for v in self.wrange.value)
        self.plot.show(plots.compose(layers, x_label="w [rad/s]", x_range=(lo, hi), include_zero=True))

    def close(self) -> None:
        self.worker.close()
        self.sweep_worker.close()
