"""Study A parameter curves: offset and amplitude against one parameter at a fixed frequency."""

from __future__ import annotations

import threading

from maglev.studies import lift as study

from ... import plots
from ...jobs import LatestWorker
from ...rerun_session import NO_LOG
from ..common import PlotWidget, esc, status_html, succeeded
from .controls import DOF_COLORS, DOF_NAMES, PARAMETERS, ZF, LiftControls, S
from .curve import two_branches

# the paper's ranges (Figs. 11-14)
SWEEP_RANGES = {"C_L": (-1.6, 1.6), "kp": (700.0, 7000.0), "kd": (10.0, 100.0), "A0": (0.0, 50000.0)}


class SweepPanel:
    """The parameter-curve widgets, plots and worker."""

    session_log = NO_LOG  #: the browser session's rerun log (app.rerun_session); logs each finished run

    def __init__(self, gui, plot_area, controls: LiftControls) -> None:
        self._lock = threading.Lock()
        self.controls = controls
        self.curve: study.Curve | None = None
        with gui.add_folder("Parameter curves at fixed f", expand_by_default=False):
            self.name = gui.add_dropdown("parameter", PARAMETERS, initial_value="C_L")
            self.range = gui.add_vector2("start, stop", SWEEP_RANGES["C_L"], hint="range of the swept parameter")
            self.f = gui.add_number("at f [Hz]", 2.0, min=0.05, max=60.0, step=0.01)
            self.button = gui.add_button("Trace parameter curve")
            self.info = gui.add_html("")
        with plot_area, gui.add_folder("Parameter curves (Figs. 11-14)", expand_by_default=True):
            hint = "choose a parameter under <i>Parameter curves at fixed f</i> and press <b>Trace parameter curve</b>."
            self.offset_plot = PlotWidget(gui, "Offset a0 against the parameter", "C_L", "a0 [mm]", placeholder=hint)
            self.amp_plot = PlotWidget(
                gui, "Amplitude against the parameter", "C_L", "amplitude [mm]", placeholder=hint
            )
        self.worker = LatestWorker("lift-sweep", self._done, self._failed, self._progress)
        self.button.on_click(lambda _e: self.request())
        self.name.on_update(lambda _e: self._name_changed())

    def request(self) -> None:
        """Trace offset and amplitude against the chosen parameter (non-blocking)."""
        req = self.controls.request_or_say(self.info)
        if req is None:
            return
        name = str(self.name.value)
        start, stop = (float(v) for v in self.range.value)
        f = float(self.f.value)
        self.info.content = status_html(f"Tracing offset and amplitude against {esc(name)} at f = {f:g} Hz ...")

        def job(ticket):
            return study.parameter_sweep(
                req.params,
                name,
                start,
                stop,
                f=f,
                force=req.force,
                harmonics=req.harmonics,
                stability=True,
                callback=ticket.callback,
            )

        self.worker.submit(job)

    def clear(self) -> None:
        """Drop the parameter curves (a running one too): its charts show their hint again."""
        self.worker.submit(lambda _t: None)  # overtakes a running sweep, whose result is then dropped
        with self._lock:
            self.curve = None
        for widget in (self.offset_plot, self.amp_plot):
            widget.clear()
        self.offset_plot.set_legend([])
        self.info.content = ""

    def _progress(self, fraction: float) -> None:
        self.info.content = status_html(f"Tracing the parameter curve ... {100 * fraction:.0f} %")

    def _done(self, curve: study.Curve | None, seconds: float) -> None:
        if curve is None:  # cleared (clear())
            return
        with self._lock:
            self.curve = curve
        xl = f"{curve.parameter} [{curve.unit}]" if curve.unit and curve.unit != "-" else curve.parameter
        off, amp = [], []
        for dof in (S, ZF):
            off += plots.curve_layers(curve, "a0", dof, color=DOF_COLORS[dof], label=DOF_NAMES[dof])
            amp += plots.curve_layers(curve, "amplitude1", dof, color=DOF_COLORS[dof], label=DOF_NAMES[dof])
        for widget, layers in ((self.offset_plot, off), (self.amp_plot, amp)):
            widget.set_x_label(xl)
            widget.show(plots.compose(layers, x_label=xl, include_zero=True))
        self.offset_plot.set_legend(
            [
                (DOF_COLORS[S], DOF_NAMES[S], False),
                (DOF_COLORS[ZF], DOF_NAMES[ZF], False),
                (plots.RED, "unstable", True),
            ]
        )
        msg = f"{len(curve.values)} points in {seconds:.2f} s."
        ok = succeeded(curve)
        if not ok:
            lead = "Traced from both ends (two branches):" if two_branches(curve) else "Stopped early:"
            msg += f" {lead} {esc(curve.message)}"
        self.info.content = status_html(msg, "ok" if ok else "warn")
        self.session_log.log("lift-sweep", curve)

    def _failed(self, message: str) -> None:
        self.info.content = status_html(f"<b>Cannot trace the parameter curve:</b> {esc(message)}", "error")

    def _name_changed(self) -> None:
        self.range.value = SWEEP_RANGES[str(self.name.value)]

    def close(self) -> None:
        self.worker.close()
