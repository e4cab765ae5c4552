"""Study A panel: amplitude-frequency curves of the two-stage suspension under aerodynamic lift.

Every control change traces a new curve on the panel's worker (the latest
request wins; a stale continuation is cancelled through the engine's
callback). Picking a frequency shows the periodic solution nearest to it
(time trace over one period, harmonic spectrum, validity in words) and hands
it to the 3D animation; "Check by time integration" integrates from that
state and overlays the result.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from maglev.models.lift import FORCE_MODELS, LiftParams
from maglev.results import csv_text, dumps
from maglev.studies import lift as study

from .. import plots
from ..animation import Track
from ..jobs import LatestWorker
from .common import DelayedProgress, PlotWidget, assign, esc, fmt, send_export, status_html, table_html

DOFS = ("z_c", "z_f", "s")  # order of the engine's DOF axis
S, ZF, ZC = 2, 1, 0
DOF_COLORS = {S: plots.BLUE, ZF: plots.PURPLE, ZC: plots.ORANGE}
DOF_NAMES = {S: "magnet s", ZF: "frame z_f", ZC: "car body z_c"}
MAX_PINS = 6
SWEEP_RANGES = {"C_L": (-1.6, 1.6), "kp": (700.0, 7000.0), "kd": (10.0, 100.0), "A0": (0.0, 50000.0)}
SWEEP_UNITS = {"C_L": "-", "kp": "A/m", "kd": "A·s/m", "A0": "N"}


@dataclass
class LiftRequest:
    """What one curve trace needs (read from the widgets on the GUI thread)."""

    params: LiftParams
    fmin: float
    fmax: float
    force: str
    harmonics: int
    linear_overlay: bool


@dataclass
class LiftResult:
    request: LiftRequest
    curve: Any
    linear: Any | None
    seconds: float = 0.0


@dataclass
class LiftState:
    result: LiftResult | None = None
    pins: list[tuple[str, Any]] = field(default_factory=list)
    selected: Any | None = None  # PeriodicSolution
    selected_index: int | None = None
    check: Any | None = None  # LiftSimResult of "check by time integration"
    sweep: Any | None = None
    sweep_name: str = "C_L"
    error: str | None = None


class LiftPanel:
    """Widgets, state and workers of Study A for one client."""

    def __init__(self, gui, plot_area, *, on_track: Callable[[Track | None], None] | None = None, send_file: Callable[[str, bytes], None] | None = None, exaggeration: Callable[[], float] | None = None, flush: Callable[[], None] | None = None) -> None:
        self._lock = threading.Lock()
        self.state = LiftState()
        self._on_track = on_track
        self._flush = flush or (lambda: None)
        self._send_file = send_file
        self._exaggeration = exaggeration or (lambda: 100.0)
        defaults = LiftParams()
        self.defaults = defaults
        self.folder = gui.add_folder("Study A - aerodynamic lift", expand_by_default=True)
        with self.folder:
            gui.add_markdown(
                "Car body, magnet frame and electromagnet under periodic lift "
                "`F_L0 + A0 sin(2 pi f t)`, PD-controlled magnet current. Curves by incremental "
                "harmonic balance with arc-length continuation."
            )
            with gui.add_folder("Controller and load"):
                self.kp = gui.add_slider("kp [A/m]", min=100.0, max=8000.0, step=50.0, initial_value=float(defaults.kp), hint="proportional gain of the current controller (paper: 700-7000)")
                self.kd = gui.add_slider("kd [A·s/m]", min=0.0, max=120.0, step=1.0, initial_value=float(defaults.kd), hint="derivative gain (paper: 10-70, 70 best)")
                self.C_L = gui.add_slider("C_L", min=-1.6, max=1.6, step=0.05, initial_value=float(defaults.C_L), hint="lift coefficient, > 0 is upward lift")
                self.A0 = gui.add_slider("A0 [N]", min=0.0, max=50000.0, step=500.0, initial_value=float(defaults.A0), hint="amplitude of the periodic lift")
            with gui.add_folder("Numerics", expand_by_default=False):
                self.frange = gui.add_multi_slider("f range [Hz]", min=0.2, max=30.0, step=0.1, initial_value=(0.2, 30.0), hint="frequency range of the curve")
                self.harmonics = gui.add_slider("harmonics H", min=1, max=9, step=1, initial_value=5)
                self.force = gui.add_dropdown("force model", FORCE_MODELS, initial_value="taylor3", hint="linear: mu1, mu2 only; taylor3: the paper's cubic expansion; exact: rational magnet force")
            with gui.add_folder("Display"):
                self.linear_overlay = gui.add_checkbox("overlay linear model", False, hint="trace the linearised model too (no offset, no harmonics)")
                self.show_bodies = gui.add_checkbox("show frame and car body", False)
                self.pin = gui.add_button_group("reference curves", ("Pin curve", "Clear pins"), hint="keep the current curve as a grey reference")
            self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self._progress = DelayedProgress(self.progress, delay=0.4)
            self.status = gui.add_html(status_html("Tracing the first curve ..."))
            self.warnings = gui.add_html("", visible=False)
            with gui.add_folder("Selected periodic solution"):
                self.f_pick = gui.add_slider("f [Hz]", min=0.2, max=30.0, step=0.01, initial_value=1.0, hint="pick a frequency on the curve")
                self.pick_info = gui.add_html("")
                self.check_button = gui.add_button("Check by time integration", hint="integrate the equations of motion from this state and overlay the result")
                self.check_info = gui.add_html("")
            with gui.add_folder("Parameter curves at fixed f", expand_by_default=False):
                self.sweep_name = gui.add_dropdown("parameter", ("C_L", "kp", "kd", "A0"), initial_value="C_L")
                self.sweep_range = gui.add_vector2("start, stop", SWEEP_RANGES["C_L"], hint="range of the swept parameter")
                self.sweep_f = gui.add_number("at f [Hz]", 2.0, min=0.05, max=60.0, step=0.01)
                self.sweep_button = gui.add_button("Trace parameter curve")
                self.sweep_info = gui.add_html("")
            with gui.add_folder("Export", expand_by_default=False):
                self.export = gui.add_button_group("export", ("CSV", "JSON", "Recording (.rrd)"), hint="download the plotted curves (units in the headers) or a rerun recording")
                self.export_info = gui.add_html("")
        with plot_area:
            self.amp_plot = PlotWidget(gui, "First-harmonic amplitude", "f [Hz] (log)", "amplitude [mm]", legend=self._legend(), log_x=True)
            self.offset_plot = PlotWidget(gui, "Vibration-centre offset a0", "f [Hz] (log)", "a0 [mm]", log_x=True)
            self.trace_plot = PlotWidget(gui, "One period", "t [s]", "displacement [mm]", aspect=2.0)
            self.spectrum_plot = PlotWidget(gui, "Harmonic spectrum of s", "harmonic k", "amplitude [mm]", aspect=2.4)
            with gui.add_folder("Parameter curves (Figs. 11-14)", expand_by_default=True):
                self.sweep_offset_plot = PlotWidget(gui, "Offset a0 against the parameter", "C_L", "a0 [mm]")
                self.sweep_amp_plot = PlotWidget(gui, "Amplitude against the parameter", "C_L", "amplitude [mm]")

        self.curve_worker = LatestWorker("lift-curve", self._curve_done, self._curve_failed, self._curve_progress, self._curve_busy)
        self.check_worker = LatestWorker("lift-check", self._check_done, self._check_failed)
        self.sweep_worker = LatestWorker("lift-sweep", self._sweep_done, self._sweep_failed, self._sweep_progress)

        for h in (self.kp, self.kd, self.C_L, self.A0, self.frange, self.harmonics, self.force, self.linear_overlay):
            h.on_update(lambda _e: self.request_curve())
        self.show_bodies.on_update(lambda _e: (self._redraw_curves(), self._draw_selected()))
        self.f_pick.on_update(lambda _e: self._select(float(self.f_pick.value)))
        self.pin.on_click(lambda e: self._pin(e.target.value))
        self.check_button.on_click(lambda _e: self.request_check())
        self.sweep_button.on_click(lambda _e: self.request_sweep())
        self.sweep_name.on_update(lambda _e: self._sweep_name_changed())
        self.export.on_click(lambda e: self.export_as(e.target.value))

    # -- requests ----------------------------------------------------------------
    def params(self) -> LiftParams:
        """Current parameters from the sliders (raises ``ParameterError`` for bad values)."""
        return self.defaults.replace(kp=float(self.kp.value), kd=float(self.kd.value), C_L=float(self.C_L.value), A0=float(self.A0.value))

    def _request(self) -> LiftRequest:
        lo, hi = (float(v) for v in self.frange.value)
        return LiftRequest(
            params=self.params(),
            fmin=lo,
            fmax=hi,
            force=str(self.force.value),
            harmonics=int(self.harmonics.value),
            linear_overlay=bool(self.linear_overlay.value),
        )

    def request_curve(self) -> None:
        """Trace a new amplitude-frequency curve for the current controls (non-blocking)."""
        try:
            req = self._request()
        except ValueError as exc:  # a bad parameter: say so, keep the old curve
            self._curve_failed(str(exc))
            return
        if req.fmax - req.fmin < 0.05:
            self._curve_failed("the frequency range is empty: make f max larger than f min")
            return

        def job(ticket):
            curve = study.frequency_response(req.params, req.fmin, req.fmax, force=req.force, harmonics=req.harmonics, stability=True, callback=ticket.callback)
            linear = None
            if req.linear_overlay and not ticket.cancelled and req.force != "linear":
                linear = study.frequency_response(req.params, req.fmin, req.fmax, force="linear", harmonics=1, stability=False, callback=ticket.callback)
            return LiftResult(req, curve, linear)

        self.curve_worker.submit(job)

    def request_check(self) -> None:
        with self._lock:
            res, sol = self.state.result, self.state.selected
        if res is None or sol is None:
            self.check_info.content = status_html("Trace a curve and pick a frequency first.", "warn")
            return
        req = res.request
        self.check_info.content = status_html(f"Integrating from the periodic state at f = {sol.f:.3f} Hz ...")

        def job(_ticket):
            periods = 30
            sim = study.time_simulation(req.params, float(sol.f), periods=periods, force=req.force, initial=sol, harmonics=req.harmonics)
            return (sol, sim, periods)

        self.check_worker.submit(job)

    def request_sweep(self) -> None:
        try:
            params = self.params()
        except ValueError as exc:
            self.sweep_info.content = status_html(esc(exc), "error")
            return
        name = str(self.sweep_name.value)
        start, stop = (float(v) for v in self.sweep_range.value)
        f = float(self.sweep_f.value)
        force, H = str(self.force.value), int(self.harmonics.value)
        self.sweep_info.content = status_html(f"Tracing offset and amplitude against {esc(name)} at f = {f:g} Hz ...")

        def job(ticket):
            return study.parameter_sweep(params, name, start, stop, f=f, force=force, harmonics=H, stability=True, callback=ticket.callback)

        self.sweep_worker.submit(job)

    # -- worker callbacks (worker threads) -----------------------------------------
    def _curve_busy(self, busy: bool) -> None:
        self._progress.busy(busy)

    def _curve_progress(self, fraction: float) -> None:
        self._progress.progress(fraction)

    def _curve_done(self, result: LiftResult, seconds: float) -> None:
        result.seconds = seconds
        with self._lock:
            self.state.result = result
            self.state.error = None
        curve = result.curve
        n = len(curve.values)
        folds = len(getattr(curve, "folds", []))
        nst = int(np.sum([bool(s) for s in curve.stable if s is not None])) if n else 0
        text = f"{n} points in {seconds * 1e3:.0f} ms, {folds} fold{'s' if folds != 1 else ''}, {nst} stable / {n - nst} unstable."
        kind = "ok"
        two = _two_branches(curve)
        if not getattr(curve, "complete", True) or not getattr(curve, "success", True):
            lead = " Traced from both ends (two branches):" if two else " The continuation stopped early:"
            text += f"{lead} {esc(curve.message)}"
            kind = "warn"
        elif two:
            text += f" Traced from both ends (two branches): {esc(curve.message)}"
        self.status.content = status_html(text, kind)
        self._redraw_curves()
        self._flush()  # the curves go out first; the selected solution's details follow
        self._select(float(self.f_pick.value))

    def _curve_failed(self, message: str) -> None:
        with self._lock:
            self.state.error = message
            have = self.state.result is not None
        tail = " The previous curve is still shown." if have else ""
        self.status.content = status_html(f"<b>Cannot trace this curve:</b> {esc(message)}{tail}", "error")

    def _check_done(self, out, seconds: float) -> None:
        sol, sim, periods = out
        with self._lock:
            if self.state.selected is not sol:
                return  # the selection moved on meanwhile
            self.state.check = sim
        self._draw_selected()
        if not getattr(sim, "success", True) or getattr(sim, "gap_closed", False):
            self.check_info.content = status_html(f"Time integration: {esc(sim.message)}", "warn")
            return
        dev = self._check_deviation(sol, sim)
        kind = "ok" if dev is not None and dev < 0.05 else "warn"
        verdict = "agrees with" if kind == "ok" else "differs from"
        self.check_info.content = status_html(
            f"Integration over {periods} periods ({seconds:.2f} s) {verdict} the harmonic-balance orbit: "
            f"last period of s off by {fmt(100 * dev if dev is not None else None, 3)} % of its peak.",
            kind,
        )

    def _check_failed(self, message: str) -> None:
        self.check_info.content = status_html(f"<b>Time integration failed:</b> {esc(message)}", "error")

    def _sweep_progress(self, fraction: float) -> None:
        self.sweep_info.content = status_html(f"Tracing the parameter curve ... {100 * fraction:.0f} %")

    def _sweep_done(self, curve, seconds: float) -> None:
        with self._lock:
            self.state.sweep = curve
        name = curve.parameter
        unit = SWEEP_UNITS.get(name, getattr(curve, "unit", ""))
        xl = f"{name} [{unit}]" if unit and unit != "-" else name
        self.sweep_offset_plot.x_label = self.sweep_amp_plot.x_label = xl
        self.sweep_offset_plot.handle.axes = self.sweep_offset_plot._axes()
        self.sweep_amp_plot.handle.axes = self.sweep_amp_plot._axes()
        off, amp = [], []
        for dof in (S, ZF):
            off += plots.curve_layers(curve, "a0", dof, color=DOF_COLORS[dof], label=DOF_NAMES[dof])
            amp += plots.curve_layers(curve, "amplitude1", dof, color=DOF_COLORS[dof], label=DOF_NAMES[dof])
        self.sweep_offset_plot.show(plots.compose(off, x_label=xl, include_zero=True))
        self.sweep_amp_plot.show(plots.compose(amp, x_label=xl, include_zero=True))
        self.sweep_offset_plot.set_legend([(DOF_COLORS[S], "magnet s", False), (DOF_COLORS[ZF], "frame z_f", False), (plots.RED, "unstable", True)])
        msg = f"{len(curve.values)} points in {seconds:.2f} s."
        if not getattr(curve, "complete", True):
            lead = "Traced from both ends (two branches):" if _two_branches(curve) else "Stopped early:"
            msg += f" {lead} {esc(curve.message)}"
        self.sweep_info.content = status_html(msg, "ok" if getattr(curve, "complete", True) else "warn")

    def _sweep_failed(self, message: str) -> None:
        self.sweep_info.content = status_html(f"<b>Cannot trace the parameter curve:</b> {esc(message)}", "error")

    def _sweep_name_changed(self) -> None:
        self.sweep_range.value = SWEEP_RANGES[str(self.sweep_name.value)]

    # -- drawing -------------------------------------------------------------------
    def _legend(self) -> list[tuple[str, str, bool]]:
        items = [(plots.BLUE, "magnet s", False)]
        if getattr(self, "show_bodies", None) is not None and self.show_bodies.value:
            items += [(plots.PURPLE, "frame z_f", False), (plots.ORANGE, "car body z_c", False)]
        items.append((plots.RED, "unstable", True))
        if getattr(self, "linear_overlay", None) is not None and self.linear_overlay.value:
            items.append((plots.GREEN, "linear model", True))
        with self._lock:
            res = self.state.result
            if res is not None and len(getattr(res.curve, "folds", [])):
                items.append((plots.DARK, "o fold", False))
            if self.state.pins:
                items.append((plots.GREY, f"pinned ({len(self.state.pins)})", False))
        return items

    def _redraw_curves(self) -> None:
        with self._lock:
            res = self.state.result
            pins = list(self.state.pins)
        if res is None:
            return
        curve = res.curve
        dofs = [S] + ([ZF, ZC] if self.show_bodies.value else [])
        x_range = (res.request.fmin, res.request.fmax)
        for quantity, widget in (("amplitude1", self.amp_plot), ("a0", self.offset_plot)):
            layers: list[plots.Layer] = []
            for _label, pc in pins:
                layers += plots.curve_layers(pc, quantity, S, color=plots.GREY, label="pinned", grey=True)
            if res.linear is not None:
                lin = res.linear
                y = np.asarray(getattr(lin, quantity), dtype=float)[:, S] * plots.MM
                layers.append(plots.Layer(lin.values, y, color=plots.GREEN, dash=(4.0, 3.0), label="linear"))
            for dof in reversed(dofs):
                layers += plots.curve_layers(curve, quantity, dof, color=DOF_COLORS[dof], label=DOF_NAMES[dof])
            if len(getattr(curve, "folds", [])):
                layers.append(plots.fold_layer(curve, quantity, S))
            widget.show(plots.compose(layers, x_label="f [Hz]", x_range=x_range, include_zero=(quantity == "a0")))
        self.amp_plot.set_legend(self._legend())
        assign(self.f_pick, min=float(x_range[0]), max=float(x_range[1]))

    def _pin(self, which: str) -> None:
        with self._lock:
            if which == "Clear pins":
                self.state.pins.clear()
            elif self.state.result is not None:
                r = self.state.result.request
                label = f"kp={r.params.kp:g}, kd={r.params.kd:g}, C_L={r.params.C_L:g}"
                self.state.pins.append((label, self.state.result.curve))
                del self.state.pins[:-MAX_PINS]
        self._redraw_curves()

    def _select(self, f: float) -> None:
        with self._lock:
            res = self.state.result
        if res is None or len(res.curve.values) == 0:
            return
        idx = plots.nearest_point(res.curve, f)
        sol = res.curve.points[idx]
        with self._lock:
            changed = sol is not self.state.selected
            self.state.selected = sol
            self.state.selected_index = idx
            if changed:
                self.state.check = None
        if changed:
            assign(self.check_info, content="")
        self._draw_selected()
        if self._on_track is not None:
            self._on_track(self.track())

    def _draw_selected(self) -> None:
        with self._lock:
            sol, sim, res = self.state.selected, self.state.check, self.state.result
        if sol is None or res is None:
            return
        t, q = plots.period_trace(sol, n=240)
        layers = [plots.Layer(t, q[S] * plots.MM, color=plots.BLUE, width=2.5, label="magnet s")]
        legend = [(plots.BLUE, "magnet s", False)]
        if self.show_bodies.value:  # the car body moves far more than the magnet: only on request
            layers = [
                plots.Layer(t, q[ZC] * plots.MM, color=plots.ORANGE, label="car body z_c"),
                plots.Layer(t, q[ZF] * plots.MM, color=plots.PURPLE, label="frame z_f"),
            ] + layers
            legend += [(plots.PURPLE, "frame z_f", False), (plots.ORANGE, "car z_c", False)]
        if sim is not None:
            tt, qq = _last_period(sim, sol)
            if tt.size:
                layers.append(plots.Layer(tt, qq[S] * plots.MM, color=plots.DARK, dash=(3.0, 3.0), width=1.5, label="time integration s"))
                legend.append((plots.DARK, "time integration", True))
        self.trace_plot.show(plots.compose(layers, x_label="t [s]", x_range=(0.0, float(t[-1]))), title=f"One period at f = {sol.f:.3f} Hz")
        self.trace_plot.set_legend(legend)
        k, amp = plots.spectrum(sol, S)
        self.spectrum_plot.show(plots.compose(plots.stem_layers(k, amp * plots.MM), x_label="k", x_range=(-0.5, k[-1] + 0.5), include_zero=True))
        assign(self.pick_info, content=self._solution_html(sol, res))
        v = sol.validity
        if v is not None and not v.ok:
            items = "".join(f"<li>{esc(w)}</li>" for w in v.warnings)
            assign(self.warnings, content=status_html(f"<b>Outside the model's range:</b><ul style='margin:2px 0 0 16px;padding:0'>{items}</ul>", "warn"), visible=True)
        else:
            assign(self.warnings, visible=False)

    def _solution_html(self, sol, res: LiftResult) -> str:
        v = sol.validity
        stable = {True: "stable", False: "unstable", None: "not computed"}[sol.stable if sol.stable is None else bool(sol.stable)]
        rows = [
            ("f (nearest point)", fmt(sol.f, 5, "Hz")),
            ("stability (Floquet)", stable),
            ("magnet amplitude (k=1)", fmt(sol.amplitude[S][0] * plots.MM, 4, "mm")),
            ("magnet offset a0", fmt(sol.a0[S] * plots.MM, 4, "mm")),
            ("frame offset a0", fmt(sol.a0[ZF] * plots.MM, 4, "mm")),
            ("peak |s| / delta0", fmt(v.peak_gap_ratio, 3) if v else "-"),
            ("peak |i| / I0", fmt(v.peak_current_ratio, 3) if v else "-"),
            ("current reverses", ("yes" if v.current_reverses else "no") if v else "-"),
            ("Taylor vs exact force", (fmt(100 * v.taylor_error, 3, "%") if v and v.taylor_error is not None else "-")),
            ("HB residual", fmt(sol.residual, 3)),
        ]
        return table_html(rows)

    @staticmethod
    def _check_deviation(sol, sim) -> float | None:
        tt, qq = _last_period(sim, sol)
        if tt.size == 0:
            return None
        ref = np.asarray(sol.displacement(tt), dtype=float)[S]
        peak = float(np.max(np.abs(ref - np.mean(ref)))) or 1.0
        return float(np.max(np.abs(qq[S] - ref)) / peak)

    # -- animation ---------------------------------------------------------------------
    def track(self) -> Track | None:
        with self._lock:
            sol = self.state.selected
        if sol is None:
            return None
        t, q = plots.period_trace(sol, n=121)
        return Track(t=t, z_c=q[ZC], z_f=q[ZF], z_e=q[S], z_g=np.zeros_like(t), periodic=True, title=f"Study A, f = {sol.f:.3f} Hz")

    # -- export ------------------------------------------------------------------------
    def export_as(self, kind: str) -> tuple[str, bytes] | None:
        """Build the download for ``kind`` ("CSV", "JSON", "Recording (.rrd)") and send it."""
        return send_export(lambda: self._export_bytes(kind), self.export_info, self._send_file,
                           "Nothing to export yet: wait for the first curve.")

    def _export_bytes(self, kind: str) -> tuple[str, bytes] | None:
        with self._lock:
            res, sol, sim = self.state.result, self.state.selected, self.state.check
        if res is None:
            return None
        curve = res.curve
        if kind == "CSV":
            return ("lift_curve.csv", curve_csv(curve).encode())
        if kind == "JSON":
            return ("lift_curve.json", dumps(curve_json(res, sol)).encode())
        from maglev.recording import lift_recording

        if sol is None:
            return None
        return ("lift.rrd", lift_recording(sol, res.request.params, curve=curve, sim=sim, exaggeration=self._exaggeration()))

    def close(self) -> None:
        for w in (self.curve_worker, self.check_worker, self.sweep_worker):
            w.close()


def _last_period(sim, sol) -> tuple[np.ndarray, np.ndarray]:
    """The last full period of a simulation, time shifted to start at 0 (phase-aligned with ``sol``)."""
    t = np.asarray(sim.t, dtype=float)
    q = np.asarray(sim.q, dtype=float)
    if t.size < 2:
        return np.zeros(0), np.zeros((3, 0))
    T = 2 * np.pi / float(sol.omega)
    n_full = np.floor((t[-1] - t[0]) / T + 1e-9)
    if n_full < 1:
        return np.zeros(0), np.zeros((3, 0))
    t0 = t[0] + (n_full - 1) * T
    m = (t >= t0 - 1e-12) & (t <= t0 + T + 1e-9)
    return t[m] - t0, q[:, m]


def curve_csv(curve) -> str:
    """The curve as CSV with units in the header."""
    p = curve.parameter
    unit = getattr(curve, "unit", "")
    amp = np.asarray(curve.amplitude1, dtype=float)
    a0 = np.asarray(curve.a0, dtype=float)
    stable = np.asarray([np.nan if s is None else float(bool(s)) for s in curve.stable])
    header = [f"{p} [{unit}]", "stable [1/0]"]
    cols = [np.asarray(curve.values, dtype=float), stable]
    for j, d in enumerate(DOFS):
        header.append(f"amplitude1_{d} [m]")
        cols.append(amp[:, j])
    for j, d in enumerate(DOFS):
        header.append(f"a0_{d} [m]")
        cols.append(a0[:, j])
    return csv_text(header, cols)


def curve_json(res: LiftResult, sol) -> dict:
    c = res.curve
    r = res.request
    out = {
        "study": "A (aerodynamic lift)",
        "parameters": r.params.as_dict(),
        "units": {"f": "Hz", "amplitude1": "m", "a0": "m"},
        "force": r.force,
        "harmonics": r.harmonics,
        "curve": {
            "parameter": c.parameter,
            "unit": getattr(c, "unit", ""),
            "dofs": list(DOFS),
            "values": np.asarray(c.values, float),
            "amplitude1": np.asarray(c.amplitude1, float),
            "a0": np.asarray(c.a0, float),
            "stable": [None if s is None else bool(s) for s in c.stable],
            "folds": [{"index": int(fd.index), "value": float(fd.value), "kind": str(fd.kind)} for fd in getattr(c, "folds", [])],
            "complete": bool(getattr(c, "complete", True)),
            "message": str(getattr(c, "message", "")),
        },
    }
    if sol is not None:
        out["selected"] = sol.to_dict() if hasattr(sol, "to_dict") else None
    return out


def _two_branches(curve) -> bool:
    """Whether a curve was traced from both ends of its range (``Curve.segments()``)."""
    seg = getattr(curve, "segments", None)
    return callable(seg) and len(seg()) > 1
