"""Study A curve: the amplitude-frequency curve of the current controls, and reference pins.

Every control change traces a new curve on this sub-panel's worker (the
latest request wins; a stale continuation is cancelled through the engine's
callback). Listeners (``on_curve``) hear of each new curve after it is drawn.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from maglev.figures.layers import orbit_curve_lines
from maglev.status import Status
from maglev.studies import lift as study

from ... import plots
from ...jobs import SUPERSEDED, LatestWorker
from ..common import (
    DelayedProgress,
    PlotWidget,
    esc,
    method_words,
    notes_html,
    shares_words,
    status_html,
    succeeded,
)
from .controls import DOF_COLORS, DOF_NAMES, DOF_WIDTHS, LiftControls, LiftRequest, S

MAX_PINS = 6
FOLLOW = 0.5  # [s] a curve traced for this long still finishes and is drawn when the slider moves on (a drag)
#: distinct colours of the pinned curves, none of them a DOF's colour or the unstable red
PIN_COLORS = ("#17a2b8", "#8c564b", "#e377c2", "#7f7f00", "#5b6b7d", "#c9a227")
CURRENT_PIN_DASH = (7.0, 5.0)  #: a pin of the current setting, dashed over the live curve
#: the values "pin and vary" steps through by default for each slider
FAMILY_VALUES = {
    "kp": (1000.0, 2000.0, 4000.0, 7000.0),
    "kd": (10.0, 40.0, 70.0),
    "C_L": (-1.6, -0.8, 0.0, 0.8, 1.6),
    "A0": (2500.0, 5000.0, 10000.0),
}


@dataclass
class LiftResult:
    """One traced curve (and the linear model's, when overlaid) with the request that made it."""

    request: LiftRequest
    curve: study.Curve
    linear: study.Curve | None
    seconds: float = 0.0
    #: the traced curve before its checks (H, methods, validity): drawn at once, never called complete
    draft: bool = False


@dataclass
class Pin:
    """A reference curve: its request, and a fixed label (or ``""``: label it by what differs from now)."""

    request: LiftRequest
    curve: study.Curve
    label: str = ""
    color: str = PIN_COLORS[0]


@dataclass
class CurveState:
    result: LiftResult | None = None
    pins: list[Pin] = field(default_factory=list)
    error: str | None = None
    marker: tuple[float, float, float] | None = None  #: picked (f, amplitude of s, a0 of s) [Hz, m, m]


def differs(pinned: LiftRequest, now: LiftRequest | None) -> str:
    """What differs between a pinned request and the current one, e.g. ``"kp = 1500"``."""
    if now is None:
        return ""
    a, b = pinned.params.as_dict(), now.params.as_dict()
    parts = [f"{name} = {a[name]:g}" for name in a if a[name] != b.get(name)]
    if pinned.force != now.force:
        parts.append(f"force {pinned.force}")
    if pinned.harmonics != now.harmonics:
        parts.append(f"H = {pinned.harmonics}")
    return ", ".join(parts) or "as now"


class CurvePanel:
    """The curve's status line, plots, pins and worker."""

    def __init__(self, gui, plot_area, controls: LiftControls, *, flush: Callable[[], None] | None = None) -> None:
        self._lock = threading.Lock()
        self.state = CurveState()
        self.controls = controls
        self._flush = flush or (lambda: None)
        self._listeners: list[Callable[[LiftResult], None]] = []
        self._marker_source: Callable[[LiftResult], tuple[float, float, float] | None] | None = None
        with controls.display_folder:
            self.pin = gui.add_button_group(
                "reference curves",
                ("Pin curve", "Clear pins"),
                hint="keep the current curve as a labelled reference (labelled by what differs)",
            )
            self.vary = gui.add_dropdown(
                "pin and vary",
                tuple(FAMILY_VALUES),
                initial_value="kp",
                hint="pin a family: the current curve with this slider stepped through the values below",
            )
            self.vary_values = gui.add_text("values", ", ".join(f"{v:g}" for v in FAMILY_VALUES["kp"]))
            self.vary_button = gui.add_button("Pin family", hint="trace one curve per value and pin each, labelled")
        self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
        self._progress = DelayedProgress(self.progress, delay=0.4)
        self.status = gui.add_html(status_html("Tracing the first curve ..."))
        with plot_area:
            self.amp_plot = PlotWidget(
                gui, "First-harmonic amplitude", "f [Hz] (log)", "amplitude [mm]", legend=self._legend(), log_x=True
            )
            self.offset_plot = PlotWidget(gui, "Vibration-centre offset a0", "f [Hz] (log)", "a0 [mm]", log_x=True)
        self.worker = LatestWorker("lift-curve", self._done, self._failed, self._progress.progress, self._progress.busy,
                                   follow=FOLLOW, on_partial=self._draft)
        self._drawn: LiftResult | None = None  # the draft on the charts, if the final answer is still to come
        self.family_worker = LatestWorker("lift-family", self._family_done, self._failed)
        controls.on_change(self.request)
        controls.on_display(self.redraw)
        self.pin.on_click(lambda e: self.pin_curve(e.target.value))
        self.vary.on_update(
            lambda _e: setattr(
                self.vary_values, "value", ", ".join(f"{v:g}" for v in FAMILY_VALUES[str(self.vary.value)])
            )
        )
        self.vary_button.on_click(
            lambda _e: self.request_family(str(self.vary.value), parse_values(str(self.vary_values.value)))
        )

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
            linear = None  # first: the cheap linear overlay goes out with the draft
            if req.linear_overlay and req.force != "linear":
                linear = study.frequency_response(req.params, req.fmin, req.fmax, force="linear", harmonics=1,
                                                  stability=False, callback=ticket.callback)

            def draft(curve):  # the traced curve with its stability, drawn before its checks (progressive)
                ticket.partial(LiftResult(req, curve, linear, draft=True))
                return not ticket.superseded  # a dragged slider moved on: no checks for this value

            curve = study.frequency_response(req.params, req.fmin, req.fmax, force=req.force,
                                             harmonics=req.harmonics, stability=True, callback=ticket.callback,
                                             method=req.method, draft=draft)
            if curve.status is Status.CANCELLED and ticket.superseded:
                return SUPERSEDED
            return LiftResult(req, curve, linear)

        self.worker.submit(job)

    # -- worker callbacks (worker thread) --------------------------------------------
    def _draft(self, result: LiftResult) -> None:
        """A curve before its checks: drawn at once (the 3D view and the picked orbit wait for the final one)."""
        marker = self._marker_source(result) if self._marker_source is not None else None
        with self._lock:
            self.state.result = result
            self.state.error = None
            if marker is not None:
                self.state.marker = marker
        n = len(result.curve.values)
        self.status.content = status_html(f"{n} points traced; checking them (validity, more harmonics, shooting) "
                                          "...")
        self.redraw()
        self._drawn = result
        self._flush()

    def _done(self, result: LiftResult, seconds: float) -> None:
        result.seconds = seconds
        marker = self._marker_source(result) if self._marker_source is not None else None
        drawn, self._drawn = self._drawn, None
        with self._lock:
            same = (drawn is not None and drawn.request is result.request and drawn.curve.points is result.curve.points
                    and drawn.linear is result.linear and marker in (None, self.state.marker))
            self.state.result = result
            self.state.error = None
            if marker is not None:  # drawn with the new curve: no second redraw for it
                self.state.marker = marker
        self.status.content = status_html(*summary(result.curve, seconds))
        if same:  # the draft on screen is this curve: only what the checks add (its legend) is sent
            self.amp_plot.set_legend(self._legend())
        else:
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
    def pin_curve(self, which: str, label: str = "") -> None:
        """``"Pin curve"`` keeps the current curve as a reference; ``"Clear pins"`` drops them all.

        ``label`` names the pin; without one it is labelled by what differs from the current curve.
        """
        with self._lock:
            if which == "Clear pins":
                self.state.pins.clear()
            elif self.state.result is not None:
                self._add_pin(Pin(self.state.result.request, self.state.result.curve, label))
        self.redraw()

    def _add_pin(self, pin: Pin) -> None:
        """Append a pin with the first colour no other pin uses (caller holds the lock)."""
        used = {p.color for p in self.state.pins[-(MAX_PINS - 1) :]}
        pin.color = next((c for c in PIN_COLORS if c not in used), PIN_COLORS[len(self.state.pins) % len(PIN_COLORS)])
        self.state.pins.append(pin)
        del self.state.pins[:-MAX_PINS]

    def request_family(
        self, name: str, values: list[float], *, labels: list[str] | None = None, clear: bool = True
    ) -> None:
        """Trace the current request with ``name`` stepped through ``values`` and pin each curve (non-blocking)."""
        try:
            base = self.controls.request()
            reqs = [
                dataclasses.replace(base, params=base.params.replace(**{name: float(v)}), linear_overlay=False)
                for v in values
            ]
        except (ValueError, TypeError) as exc:
            self._failed(str(exc))
            return
        names = labels or [f"{name} = {v:g}" for v in values]
        self.status.content = status_html(f"Tracing {len(reqs)} curves for the family of {esc(name)} ...")

        def job(ticket):
            out = []
            for k, (r, lab) in enumerate(zip(reqs, names, strict=True)):
                if ticket.cancelled:
                    break
                self.status.content = status_html(f"Tracing curve {k + 1} of {len(reqs)} ({esc(lab)}) ...")
                c = study.frequency_response(
                    r.params,
                    r.fmin,
                    r.fmax,
                    force=r.force,
                    harmonics=r.harmonics,
                    stability=True,
                    callback=ticket.callback,
                    method=r.method,
                )
                out.append(Pin(r, c, lab))
            return clear, out

        self.family_worker.submit(job)

    def _family_done(self, out, seconds: float) -> None:
        clear, pins = out
        with self._lock:
            if clear:
                self.state.pins.clear()
            for pin in pins:
                self._add_pin(pin)
            res = self.state.result
        if res is not None:
            text, kind = summary(res.curve, res.seconds)
            done = f"Pinned {len(pins)} curves in {seconds:.1f} s. "
            self.status.content = status_html(text.replace("<details>", done + "<details>", 1), kind)
        self.redraw()

    def marker_source(self, source: Callable[[LiftResult], tuple[float, float, float] | None]) -> None:
        """``source(result)`` gives the marker to draw with each new curve (the selection's nearest point)."""
        self._marker_source = source

    def set_marker(self, marker: tuple[float, float, float] | None) -> None:
        """Mark the picked solution ``(f, amplitude of s, a0 of s)`` on both charts (``None``: no marker)."""
        with self._lock:
            same = marker == self.state.marker
            self.state.marker = marker
        if not same:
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
            if res is not None and "shooting" in set(res.curve.methods):
                items.append((plots.DARK, plots.SHOOTING_MARK + " (line: harmonic balance)"
                              if "hb" in set(res.curve.methods) else plots.SHOOTING_MARK, False))
            if self.state.marker is not None:
                items.append((plots.DARK, "&#9670; picked", False))
            now = res.request if res is not None else None
            items += [(p.color, esc(p.label or differs(p.request, now) or "pinned: the current setting"),
                       now is not None and not differs(p.request, now)) for p in self.state.pins]
        return items

    def redraw(self) -> None:
        with self._lock:
            res = self.state.result
            pins = list(self.state.pins)
            marker = self.state.marker
        if res is None:
            return
        x_range = (res.request.fmin, res.request.fmax)
        self.amp_plot.set_log_y(self.controls.log_amplitude)  # a log axis: decades in mm
        self.offset_plot.set_y_scale("symlog" if self.controls.log_amplitude else "linear")  # signed decades
        for quantity, widget in (("amplitude1", self.amp_plot), ("a0", self.offset_plot)):
            layers = _curve_layers(res, pins, quantity, self.controls.dofs())
            if marker is not None:
                y = marker[1] if quantity == "amplitude1" else marker[2]
                layers.append(
                    plots.Layer(
                        [marker[0]], [y * plots.MM], color=plots.DARK, markers=True, marker_size=12.0, label="picked"
                    )
                )
            widget.show(plots.compose(layers, x_label="f [Hz]", x_range=x_range, include_zero=(quantity == "a0")))
        self.amp_plot.set_legend(self._legend())

    def close(self) -> None:
        self.worker.close()
        self.family_worker.close()


def parse_values(text: str) -> list[float]:
    """``"700, 2000, 7000"`` as numbers (a bad entry raises ``ValueError`` naming it)."""
    out = []
    for item in text.replace(";", ",").split(","):
        item = item.strip()
        if item:
            try:
                out.append(float(item))
            except ValueError:
                raise ValueError(f"not a number in the family values: {item!r}") from None
    if not out:
        raise ValueError("give the family values, e.g. 1000, 2000, 4000")
    return out


def _curve_layers(res: LiftResult, pins: list[Pin], quantity: str, dofs: list[int]) -> list[plots.Layer]:
    """Pins (each its colour), the linear model (dashed), the curve per DOF and its folds, back to front.

    A pin of the current setting (nothing differs) would lie exactly under the live curve: it is drawn
    dashed over it instead, so both show.
    """
    layers: list[plots.Layer] = []
    on_top: list[plots.Layer] = []
    for pin in pins:
        same = not differs(pin.request, res.request)
        pin_layers = plots.curve_layers(pin.curve, quantity, S, color=pin.color, label=pin.label or "pinned",
                                        grey=True)
        if same:
            on_top += [dataclasses.replace(lay, dash=CURRENT_PIN_DASH, width=2.0) for lay in pin_layers]
        else:
            layers += pin_layers
    if res.linear is not None:
        lin = res.linear
        y = np.asarray(getattr(lin, quantity), dtype=float)[:, S] * plots.MM
        layers.append(plots.Layer(lin.values, y, color=plots.GREEN, dash=(4.0, 3.0), label="linear"))
    curve = res.curve
    wide = len(dofs) > 1  # several bodies: nested widths (DOF_WIDTHS)
    for dof in reversed(dofs):  # each body as the figures draw it (maglev.figures.layers): split, shot, folds
        layers += orbit_curve_lines(curve, quantity, dof, color=DOF_COLORS[dof], label=DOF_NAMES[dof],
                                    width=DOF_WIDTHS[dof] if wide else None)
    return layers + on_top


def two_branches(curve: study.Curve) -> bool:
    """Whether a curve was traced from both ends of its range (``Curve.segments()``)."""
    return len(curve.segments()) > 1


STATUS_WORDS = {
    Status.GAP: "the curve has a gap: no periodic orbit of the model was found in part of the range",
    Status.LEFT_GAP: "the run from f min could not reach f max",
    Status.TURNED_BACK: "a branch turned back at a fold and stopped",
    Status.STEP_COLLAPSE: "the continuation step collapsed",
    Status.POINT_LIMIT: "the point limit was reached before the end of the range",
    Status.START_FAILED: "no solution at the start of the range",
    Status.STOPPED: "a physical check stopped the run",
    Status.NOT_CONVERGED: "a harmonic-balance solve did not converge",
    Status.H_NOT_CONVERGED: "H not converged: more harmonics change the answer",
    Status.SPURIOUS: "spurious branches: the continuation wandered through many folds while invalid and unstable",
    Status.INVALID: "outside the model's range",
    Status.METHODS_DISAGREE: "harmonic balance and shooting disagree where both apply",
    Status.CANCELLED: "cancelled",
}


def status_words(status) -> str:
    """A status code in a few plain words (never the engine's long message)."""
    try:
        return STATUS_WORDS.get(Status(status), str(status))
    except ValueError:
        return str(status)


def summary(curve: study.Curve, seconds: float) -> tuple[str, str]:
    """The one-line status of a traced curve and its kind (``ok`` or ``warn``); the engine's
    message is in a collapsed "details" line, on demand."""
    n = len(curve.values)
    folds = len(curve.folds)
    nst = int(np.sum([bool(s) for s in curve.stable if s is not None])) if n else 0
    text = (f"{n} points in {seconds * 1e3:.0f} ms, {folds} fold{'s' if folds != 1 else ''}, "
            f"{nst} stable / {n - nst} unstable.")
    extra = " ".join(w for w in (method_words(curve), shares_words(curve)) if w)
    text += (f"<br>{extra}" if extra else "") + notes_html(curve)
    details = f"<details><summary style='cursor:pointer'>details</summary>{esc(curve.message)}</details>"
    if not succeeded(curve):
        return f"<b>{esc(status_words(curve.status)).capitalize()}.</b> {text}{details}", "warn"
    return f"<b>Complete.</b> {text}{details}", "ok"
