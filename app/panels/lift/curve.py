"""Study A curve: the amplitude-frequency curve of the current controls, and reference pins.

Every control change traces a new curve on this sub-panel's worker (the
latest request wins; a stale continuation is cancelled through the engine's
callback). Listeners (``on_curve``) hear of each new curve after it is drawn.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from maglev.studies import lift as study

from ... import plots
from ...jobs import LatestWorker
from ..common import DelayedProgress, PlotWidget, esc, status_html, succeeded
from .controls import DOF_COLORS, DOF_NAMES, LiftControls, LiftRequest, S

MAX_PINS = 6


@dataclass
class LiftResult:
    """One traced curve (and the linear model's, when overlaid) with the request that made it."""

    request: LiftRequest
    curve: study.Curve
    linear: study.Curve | None
    seconds: float = 0.0


@dataclass
class CurveState:
    result: LiftResult | None = None
    pins: list[tuple[str, study.Curve]] = field(default_factory=list)
    error: str | None = None


class CurvePanel:
    """The curve's status line, plots, pins and worker."""

    def __init__(self, gui, plot_area, controls: LiftControls, *, flush: Callable[[], None] | None = None) -> None:
        self._lock = threading.Lock()
        self.state = CurveState()
        self.controls = controls
        self._flush = flush or (lambda: None)
        self._listeners: list[Callable[[LiftResult], None]] = []
        with controls.display_folder:
            self.pin = gui.add_button_group("reference curves", ("Pin curve", "Clear pins"), hint="keep the current curve as a grey reference")
        self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
        self._progress = DelayedProgress(self.progress, delay=0.4)
        self.status = gui.add_html(status_html("Tracing the first curve ..."))
        with plot_area:
            self.amp_plot = PlotWidget(gui, "First-harmonic amplitude", "f [Hz] (log)", "amplitude [mm]", legend=self._legend(), log_x=True)
            self.offset_plot = PlotWidget(gui, "Vibration-centre offset a0", "f [Hz] (log)", "a0 [mm]", log_x=True)
        self.worker = LatestWorker("lift-curve", self._done, self._failed, self._progress.progress, self._progress.busy)
        controls.on_change(self.request)
        controls.on_display(self.redraw)
        self.pin.on_click(lambda e: self.pin_curve(e.target.value))

    @property
    def result(self) -> LiftResult | None:
        with self._lock:
            return self.state.result

    def on_curve(self, callback: Callable[[LiftResult], None]) -> None:
        """Call ``callback(result)`` after each new curve is drawn (on the worker thread)."""
        self._listeners.append(callback)

    # -- request -------------------------------------------------------------------
    def request(self) -> None:
        """Trace a new amplitude-frequency curve for the current controls (non-blocking)."""
        try:
            req = self.controls.request()
        except ValueError as exc:  # a bad parameter: say so, keep the old curve
            self._failed(str(exc))
            return
        if req.fmax - req.fmin < 0.05:
            self._failed("the frequency range is empty: make f max larger than f min")
            return

        def job(ticket):
            curve = study.frequency_response(req.params, req.fmin, req.fmax, force=req.force, harmonics=req.harmonics, stability=True, callback=ticket.callback)
            linear = None
            if req.linear_overlay and not ticket.cancelled and req.force != "linear":
                linear = study.frequency_response(req.params, req.fmin, req.fmax, force="linear", harmonics=1, stability=False, callback=ticket.callback)
            return LiftResult(req, curve, linear)

        self.worker.submit(job)

    # -- worker callbacks (worker thread) --------------------------------------------
    def _done(self, result: LiftResult, seconds: float) -> None:
        result.seconds = seconds
        with self._lock:
            self.state.result = result
            self.state.error = None
        self.status.content = status_html(*summary(result.curve, seconds))
        self.redraw()
        self._flush()  # the curves go out first; the listeners' details follow
        for cb in self._listeners:
            cb(result)

    def _failed(self, message: str) -> None:
        with self._lock:
            self.state.error = message
            have = self.state.result is not None
        tail = " The previous curve is still shown." if have else ""
        self.status.content = status_html(f"<b>Cannot trace this curve:</b> {esc(message)}{tail}", "error")

    # -- pins ----------------------------------------------------------------------
    def pin_curve(self, which: str) -> None:
        """``"Pin curve"`` keeps the current curve as a grey reference; ``"Clear pins"`` drops them all."""
        with self._lock:
            if which == "Clear pins":
                self.state.pins.clear()
            elif self.state.result is not None:
                r = self.state.result.request
                label = f"kp={r.params.kp:g}, kd={r.params.kd:g}, C_L={r.params.C_L:g}"
                self.state.pins.append((label, self.state.result.curve))
                del self.state.pins[:-MAX_PINS]
        self.redraw()

    # -- drawing -------------------------------------------------------------------
    def _legend(self) -> list[tuple[str, str, bool]]:
        items = [(plots.BLUE, "magnet s", False)]
        if self.controls.bodies:
            items += [(plots.PURPLE, "frame z_f", False), (plots.ORANGE, "car body z_c", False)]
        items.append((plots.RED, "unstable", True))
        if self.controls.linear:
            items.append((plots.GREEN, "linear model", True))
        with self._lock:
            res = self.state.result
            if res is not None and len(res.curve.folds):
                items.append((plots.DARK, "o fold", False))
            if self.state.pins:
                items.append((plots.GREY, f"pinned ({len(self.state.pins)})", False))
        return items

    def redraw(self) -> None:
        with self._lock:
            res = self.state.result
            pins = list(self.state.pins)
        if res is None:
            return
        x_range = (res.request.fmin, res.request.fmax)
        for quantity, widget in (("amplitude1", self.amp_plot), ("a0", self.offset_plot)):
            layers = _curve_layers(res, pins, quantity, self.controls.dofs())
            widget.show(plots.compose(layers, x_label="f [Hz]", x_range=x_range, include_zero=(quantity == "a0")))
        self.amp_plot.set_legend(self._legend())

    def close(self) -> None:
        self.worker.close()


def _curve_layers(res: LiftResult, pins, quantity: str, dofs: list[int]) -> list[plots.Layer]:
    """Pins (grey), the linear model (dashed), the curve per DOF and its folds, back to front."""
    layers: list[plots.Layer] = []
    for _label, pc in pins:
        layers += plots.curve_layers(pc, quantity, S, color=plots.GREY, label="pinned", grey=True)
    if res.linear is not None:
        lin = res.linear
        y = np.asarray(getattr(lin, quantity), dtype=float)[:, S] * plots.MM
        layers.append(plots.Layer(lin.values, y, color=plots.GREEN, dash=(4.0, 3.0), label="linear"))
    curve = res.curve
    for dof in reversed(dofs):
        layers += plots.curve_layers(curve, quantity, dof, color=DOF_COLORS[dof], label=DOF_NAMES[dof])
    if len(curve.folds):
        layers.append(plots.fold_layer(curve, quantity, S))
    return layers


def two_branches(curve: study.Curve) -> bool:
    """Whether a curve was traced from both ends of its range (``Curve.segments()``)."""
    return len(curve.segments()) > 1


def summary(curve: study.Curve, seconds: float) -> tuple[str, str]:
    """The status line of a traced curve and its kind (``ok`` or ``warn``)."""
    n = len(curve.values)
    folds = len(curve.folds)
    nst = int(np.sum([bool(s) for s in curve.stable if s is not None])) if n else 0
    text = f"{n} points in {seconds * 1e3:.0f} ms, {folds} fold{'s' if folds != 1 else ''}, {nst} stable / {n - nst} unstable."
    two = two_branches(curve)
    if not succeeded(curve):
        lead = " Traced from both ends (two branches):" if two else " The continuation stopped early:"
        return text + f"{lead} {esc(curve.message)}", "warn"
    if two:
        text += f" Traced from both ends (two branches): {esc(curve.message)}"
    return text, "ok"
