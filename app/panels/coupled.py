"""Study C panel: Study A's vehicle on Study B's elastic guideway.

Controls: the controller (PD with ``kp, kd``, or full-state feedback with the
four gains ``f1..f4`` and an LQR designer), the lift coefficient ``C_L``, the
lift amplitude ``A0``, the frequency range and the travel speed. Every change
re-traces the amplitude-frequency curves of car body, magnet, gap and beam on
the panel's curve worker (latest request wins; an unstable loop is reported
in words, nothing is traced); "Travel" runs the vehicle over the multi-span
guideway on its own worker. The 3D scene gets a :class:`~app.animation.Track`:
one period of the periodic solution nearest the chosen frequency (car body,
frame, magnet and beam moving together), or the travel run (the vehicle's
position ``x`` and every span's midspan deflection).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from maglev.figures.layers import orbit_curve_lines
from maglev.figures.studies import STUDY_C_CURVES
from maglev.models.coupled import CONTROLLERS, CoupledParams
from maglev.models.magnet_force import FORCE_MODELS
from maglev.results import dumps
from maglev.status import Status
from maglev.studies import coupled as study

from .. import plots
from ..animation import Track
from ..jobs import SUPERSEDED, LatestWorker
from ..quiet import Quiet
from ..rerun_session import NO_LOG
from .boundary import BoundaryPanel, BoundarySource
from .common import (
    DelayedProgress,
    PlotWidget,
    esc,
    fmt,
    method_words,
    notes_html,
    send_export,
    shares_words,
    status_html,
    succeeded,
    table_html,
)
from .lift.controls import ORBIT_METHODS
from .lift.curve import FOLLOW
from .loop_analysis import LoopAnalysisView, coupled_source

GAINS = ("f1", "f2", "f3", "f4")
GAIN_RANGES = {"f1": (-10000.0, 10000.0, 10.0), "f2": (-300.0, 300.0, 1.0), "f3": (-10000.0, 10000.0, 10.0),
               "f4": (-300.0, 300.0, 1.0)}
# the curves: (title, DOF index into the curve's amplitudes or "gap", colour)
#: the four curve charts (title, DOF or "gap", colour): the figure's (maglev.figures.studies.STUDY_C_CURVES)
CURVES = tuple((title, "gap" if quantity == "gap_amplitude1" else dof, color)
               for title, quantity, dof, color in STUDY_C_CURVES)
TRACK_SAMPLES = 120  # samples of one period for the 3D animation
TRAVEL_FRAMES = 600  # most samples of a travel run handed to the 3D animation
EXPORTS = ("Curve CSV", "Curve JSON", "Travel CSV", "Travel JSON", "Recording (.rrd)")
#: Two static sags under the magnet's static force F0, of two models, named apart: the curves' beam is
#: one mode at the levitation point (F0 / k_b); the travel run's span has n_modes modes (its midspan sag)
SAG_ONE_MODE = "static sag, first beam mode (F0 / k_b)"


def sag_all_modes(n_modes: float) -> str:
    """The travel run's static sag, named by its model (``n_modes`` bending modes of one span)."""
    return f"static midspan sag of a span, {int(n_modes)} modes:"


@dataclass(frozen=True)
class CurveRequest:
    params: CoupledParams
    fmin: float
    fmax: float
    harmonics: int
    f_show: float  # the frequency whose periodic solution the 3D scene shows [Hz]
    force: str = "taylor3"  #: the magnet force model (maglev.models.magnet_force.FORCE_MODELS)
    method: str = "auto"  #: periodic orbits by "hb", "shooting" or "auto" (maglev.periodic)


@dataclass
class CurveResult:
    request: CurveRequest
    modes: study.CoupledModes
    curve: study.Curve | None  # None when the loop is unstable (nothing traced)
    draft: bool = False  #: the traced curve before its checks: drawn at once, never called complete


def trace_curves(req: CurveRequest, callback=None, draft=None) -> CurveResult:
    """The linear modes first; a stable loop's amplitude-frequency curve (taylor3, Floquet stability).

    ``draft(result)``, if given, is handed the traced curve before its checks (``CurveResult.draft``); it
    returns whether the checks are still wanted (see :func:`maglev.periodic.frequency_response`)."""
    modes = study.linear_modes(req.params)
    if not modes.stable:
        return CurveResult(req, modes, None)
    hook = None if draft is None else (lambda c: draft(CurveResult(req, modes, c, draft=True)))
    curve = study.frequency_response(req.params, req.fmin, req.fmax, harmonics=req.harmonics, callback=callback,
                                     force=req.force, method=req.method, draft=hook)
    return CurveResult(req, modes, curve)


def curve_legend(*, shooting: bool, folds: bool = False) -> list[tuple[str, str, bool]]:
    """The curves' legend; the shooting marker only when some point was solved by shooting, the fold ring
    only when the curve has folds."""
    items = [(plots.BLUE, "stable (each plot in its own colour)", False), (plots.RED, "unstable", True)]
    items += [(plots.DARK, plots.SHOOTING_MARK + " (else harmonic balance)", False)] if shooting else []
    return items + ([(plots.DARK, "o fold", False)] if folds else [])


def curve_chart_lines(curve, dof, color: str, title: str) -> list[plots.Layer]:
    """One of the four curve charts (:data:`CURVES`: a DOF or ``"gap"``), drawn as the figure draws it."""
    quantity = "gap_amplitude1" if dof == "gap" else "amplitude1"
    return orbit_curve_lines(curve, quantity, 0 if dof == "gap" else dof, color=color, label=title)


def status_kind(result) -> str:
    """``ok`` only for a plain success, ``warn`` for a doubtful or partial result, ``error`` for a failure."""
    if succeeded(result):
        return "ok"
    return "warn" if result.status in (Status.INVALID, Status.H_NOT_CONVERGED, Status.METHODS_DISAGREE,
                                       Status.GAP, Status.LEFT_GAP,
                                       Status.POINT_LIMIT, Status.STEP_COLLAPSE) else "error"


WORDS = {Status.GAP: "gap in the curve", Status.LEFT_GAP: "part of the range not covered",
         Status.INVALID: "outside the model's validity", Status.H_NOT_CONVERGED: "harmonics not converged",
         Status.METHODS_DISAGREE: "harmonic balance and shooting disagree",
         Status.POINT_LIMIT: "point limit reached", Status.STEP_COLLAPSE: "step size collapsed"}


def status_text(result, what: str) -> str:
    """``what``, the status in words (with its code) and the result's message."""
    code = result.status.value
    words = WORDS.get(result.status, code.replace("_", " "))
    return f"<b>{esc(what)}: {esc(words)}</b> [{esc(code)}]. {esc(result.message)}"


class CoupledPanel:
    """Widgets, state and workers of Study C for one client."""

    session_log = NO_LOG  #: the browser session's rerun log (app.rerun_session); logs each finished travel run

    def __init__(self, gui, plot_area, *, on_track: Callable[[Track | None], None] | None = None,
                 send_file: Callable[[str, bytes], None] | None = None,
                 exaggeration: Callable[[], float] | None = None, visible: bool = True) -> None:
        self._lock = threading.Lock()
        self._result: CurveResult | None = None
        self._travel: study.TravelResult | None = None
        self._on_track = on_track
        self._send_file = send_file
        self._exaggeration = exaggeration or (lambda: 100.0)
        self._suspend = Quiet()  # per thread: the values being set are the panel's own
        self._requested = False
        self._drawn: CurveResult | None = None  # the draft on the plots while its checks run (worker thread)
        self.defaults = CoupledParams()
        self.folder = gui.add_folder("Study C - vehicle on the elastic guideway", expand_by_default=True,
                                     visible=visible)
        with self.folder:
            self._build_controls(gui)
        with plot_area:
            self._build_plots(gui)
        self.curve_worker = LatestWorker("coupled-curve", self._curve_done, self._curve_failed,
                                         self._progress.progress, self._progress.busy, follow=FOLLOW,
                                         on_partial=lambda r: self._curve_done(r, 0.0))
        self.travel_worker = LatestWorker("coupled-travel", self._travel_done, self._travel_failed)
        for h in [self.controller, self.kp, self.kd, self.C_L, self.A0, self.f_range, self.harmonics, self.force,
                  self.method,
                  *self.gains.values()]:
            h.on_update(lambda _e: self.request_curve())
        self.f_show.on_update(lambda _e: self._show_point())
        self.lqr_button.on_click(lambda _e: self.design_lqr())
        self.travel_button.on_click(lambda _e: self.request_travel())
        self.export.on_click(lambda e: self.export_as(e.target.value))
        with self.folder:
            self.boundaries = BoundaryPanel(gui, plot_area, self._boundary_source())
        with self.folder:  # last in the folder and the plot area; follows the controller and its gains
            self.loop = LoopAnalysisView(gui, plot_area, coupled_source(self))
        self.loop.request()

    def _boundary_source(self) -> BoundarySource:
        """The Stability boundaries view's handle on this panel (its model, sliders and picked frequency)."""

        def model():
            try:
                return study.CoupledModel(self.params(), str(self.force.value)), int(self.harmonics.value)
            except ValueError as exc:
                self.boundaries.info.content = status_html(esc(exc), "error")
                return None

        def on_change(callback) -> None:
            for h in (self.controller, self.kp, self.kd, self.C_L, self.A0, *self.gains.values()):
                h.on_update(lambda _e: callback())

        return BoundarySource("coupled", model, lambda name: self.gains.get(name) or getattr(self, name),
                              self.set_values, on_change, self.f_show)

    def _build_controls(self, gui) -> None:
        d = self.defaults
        gui.add_markdown("Study A's car body, frame and magnet on Study B's beam (first mode at the levitation "
                         "point); the gap is `s = z_e - z_g`. Curves by harmonic balance (shooting where the "
                         "orbit clips the current or strikes the rail) with Floquet stability.")
        self.controller = gui.add_dropdown("controller", CONTROLLERS, initial_value=d.controller,
                                           hint="pd: i = kp s + kd s'; state_feedback: i = -K (z_g, z_g', z_e, z_e')")
        with gui.add_folder("PD gains"):
            self.kp = gui.add_slider("kp [A/m]", min=600.0, max=6000.0, step=10.0, initial_value=float(d.kp))
            self.kd = gui.add_slider("kd [A s/m]", min=0.0, max=200.0, step=1.0, initial_value=float(d.kd))
        with gui.add_folder("State-feedback gains", expand_by_default=False):
            self.gains = {}
            for name in GAINS:
                lo, hi, step = GAIN_RANGES[name]
                self.gains[name] = gui.add_slider(name, min=lo, max=hi, step=step,
                                                  initial_value=float(getattr(d, name)))
            self.lqr_button = gui.add_button("Design LQR and set the gains")
            self.lqr_info = gui.add_html("")
        with gui.add_folder("Lift and range"):
            self.C_L = gui.add_slider("C_L", min=0.0, max=1.5, step=0.01, initial_value=float(d.C_L))
            self.A0 = gui.add_slider("A0 [N]", min=500.0, max=40000.0, step=100.0, initial_value=float(d.A0))
            self.f_range = gui.add_vector2("f range [Hz]", (0.2, 30.0), min=(0.05, 0.1), max=(100.0, 200.0))
            self.harmonics = gui.add_slider("harmonics", min=1, max=9, step=1, initial_value=5)
            self.force = gui.add_dropdown("force model", FORCE_MODELS, initial_value="taylor3",
                                          hint="taylor3: the paper's cubic expansion; exact: rational magnet force; "
                                          "bounded: the physical magnet (current clipped, rail contact)")
            self.method = gui.add_dropdown("orbit method", ORBIT_METHODS, initial_value="auto",
                                           hint="auto: harmonic balance while it converges in H, shooting where "
                                           "the orbit switches or more harmonics move it")
            self.f_show = gui.add_slider("3D at f [Hz]", min=0.1, max=30.0, step=0.01, initial_value=1.0,
                                         hint="the periodic solution nearest this frequency is animated")
        self.progress = gui.add_progress_bar(50.0, visible=False, animated=True)
        self._progress = DelayedProgress(self.progress, delay=0.25)
        self.status = gui.add_html(status_html("Tracing the coupled curves ..."))
        self.modes_info = gui.add_html("")
        with gui.add_folder("Travel over the guideway"):
            self.speed = gui.add_slider("speed [km/h]", min=10.0, max=600.0, step=5.0, initial_value=300.0)
            self.n_spans = gui.add_slider("spans", min=1, max=30, step=1, initial_value=int(d.n_spans))
            self.travel_button = gui.add_button("Travel")
            self.travel_info = gui.add_html("")
        with gui.add_folder("Export", expand_by_default=False):
            self.export = gui.add_button_group("export", EXPORTS, hint="the curve or the travel run (units in the "
                                               "headers) or a rerun recording of the travel run")
            self.export_info = gui.add_html("")

    def _build_plots(self, gui) -> None:
        legend = curve_legend(shooting=False)
        self.curve_plots = [PlotWidget(gui, title, "f [Hz]", "amplitude [mm]", aspect=2.0, log_x=True,
                                       legend=legend if j == 0 else ())
                            for j, (title, _, _) in enumerate(CURVES)]
        self.travel_plot = PlotWidget(gui, "Travel: gap change and beam under the vehicle", "x [m]", "[mm]",
                                      aspect=2.0, legend=[(plots.RED, "gap s", False),
                                                          (plots.ORANGE, "beam w under the vehicle", False)])

    # -- parameters ----------------------------------------------------------------
    def params(self) -> CoupledParams:
        p = self.defaults.replace(controller=str(self.controller.value), kp=float(self.kp.value),
                                  kd=float(self.kd.value), C_L=float(self.C_L.value), A0=float(self.A0.value),
                                  n_spans=float(int(self.n_spans.value)))
        return p.replace(**{n: float(self.gains[n].value) for n in GAINS})

    def set_values(self, **values) -> None:
        """Set several controls (names of the handles: ``kp``, ``C_L``, ``f1``, ...) and trace one curve."""
        with self._suspend():
            for name, v in values.items():
                handle = self.gains[name] if name in self.gains else getattr(self, name)
                handle.value = v
        self.request_curve()

    def design_lqr(self) -> None:
        """The LQR gain on this plant (default weights), set into the sliders; the controller becomes state feedback."""
        try:
            design = study.lqr_design(self.params())
        except ValueError as exc:
            self.lqr_info.content = status_html(f"<b>LQR design failed:</b> {esc(exc)}", "error")
            return
        K = np.asarray(design.K, dtype=float)
        clipped = [n for n, k in zip(GAINS, K, strict=True) if not GAIN_RANGES[n][0] <= k <= GAIN_RANGES[n][1]]
        text = f"[{design.status.value}] K = [" + ", ".join(f"{k:.1f}" for k in K) + "]"
        if clipped:
            text += f"; {', '.join(clipped)} outside the slider range: clipped"
        kind = "ok" if succeeded(design) and not clipped else "warn"
        self.lqr_info.content = status_html(esc(text), kind)
        values = {n: float(np.clip(round(k, 1), *GAIN_RANGES[n][:2])) for n, k in zip(GAINS, K, strict=True)}
        self.set_values(controller="state_feedback", **values)

    # -- requests ------------------------------------------------------------------
    def ensure_curve(self) -> None:
        """Trace the curves unless that was asked for already (the dashboard traces them on first opening)."""
        if not self._requested:
            self.request_curve()

    def request_curve(self) -> None:
        if self._suspend:
            return
        self._requested = True
        try:
            fmin, fmax = (float(v) for v in self.f_range.value)
            req = CurveRequest(self.params(), fmin, fmax, int(self.harmonics.value), float(self.f_show.value),
                               str(self.force.value), str(self.method.value))
        except ValueError as exc:
            self._curve_failed(str(exc))
            return
        self.status.content = status_html("Tracing the coupled curves ...")

        def job(ticket):
            res = trace_curves(req, ticket.callback, lambda d: ticket.partial(d) and not ticket.superseded)
            skipped = res.curve is not None and res.curve.status is Status.CANCELLED and ticket.superseded
            return SUPERSEDED if skipped else res

        self.curve_worker.submit(job)

    def request_travel(self) -> None:
        try:
            p, v = self.params(), float(self.speed.value)
        except ValueError as exc:
            self._travel_failed(str(exc))
            return
        self.travel_info.content = status_html(f"Travelling {int(p.n_spans)} spans at {v:g} km/h ...")
        self.travel_worker.submit(lambda _t: (p, study.travel(p, v)))

    # -- results -------------------------------------------------------------------
    @property
    def result(self) -> CurveResult | None:
        with self._lock:
            return self._result

    @property
    def travel(self) -> study.TravelResult | None:
        with self._lock:
            return self._travel

    def _curve_done(self, res: CurveResult, seconds: float) -> None:
        m = res.modes
        rows = [(f"mode {j + 1} ({esc(lab)})", f"{fmt(f, 4, 'Hz')}, damping {fmt(z, 3)}")
                for j, (f, z, lab) in enumerate(zip(m.frequencies_hz, m.damping_ratios, m.labels, strict=True))
                if j < 6]
        rows.append((SAG_ONE_MODE, fmt(1e3 * m.static_sag, 4, "mm")))
        self.modes_info.content = table_html(rows)
        if res.curve is None:
            self.status.content = status_html(status_text(m, "Linear loop") + " Nothing is traced; the last "
                                              "stable curves stay on the plots.", "error")
            return
        with self._lock:
            self._result = res
        drawn, self._drawn = self._drawn, (res if res.draft else None)
        c = res.curve
        extra = " ".join(w for w in (method_words(c), shares_words(c)) if w)
        if res.draft:  # the curves first; their checks, the 3D orbit and the status follow for the final one
            self.status.content = status_html(f"{len(c.points)} points traced; checking them (validity, more "
                                              "harmonics, shooting) ...")
        else:
            self.status.content = status_html(status_text(c, "Curve") + f" ({len(c.points)} points, {seconds:.1f} "
                                              "s)" + (f"<br>{extra}" if extra else "") + notes_html(c),
                                              status_kind(c))
        self.curve_plots[0].set_legend(curve_legend(shooting="shooting" in set(c.methods), folds=bool(len(c.folds))))
        if drawn is None or drawn.curve.points is not c.points:  # else the draft on screen is this curve
            self._draw_curves(res)
        if not res.draft:
            self._show_point()

    def _draw_curves(self, res: CurveResult) -> None:
        c = res.curve
        for widget, (title, dof, color) in zip(self.curve_plots, CURVES, strict=True):
            layers = curve_chart_lines(c, dof, color, title)
            widget.show(plots.compose(layers, x_label="f [Hz]", x_range=(res.request.fmin, res.request.fmax),
                                      include_zero=True))

    def _curve_failed(self, message: str) -> None:
        keep = " The previous curves are still shown." if self.result is not None else ""
        self.status.content = status_html(f"<b>Cannot trace:</b> {esc(message)}{keep}", "error")

    def _travel_done(self, out: tuple[CoupledParams, study.TravelResult], seconds: float) -> None:
        params, run = out
        with self._lock:
            self._travel = run
        self.session_log.log("coupled-run", params, run, None)
        text = status_text(run, "Travel") + (f". Largest gap change {fmt(1e3 * run.max_gap, 3, 'mm')}, beam under "
                                             f"the vehicle {fmt(1e3 * run.max_deflection, 3, 'mm')} "
                                             f"({sag_all_modes(params.n_modes)} {fmt(1e3 * run.static_sag, 3, 'mm')})"
                                             f"; {seconds:.2f} s.")
        self.travel_info.content = status_html(text, status_kind(run))
        x = np.asarray(run.x, dtype=float)
        layers = []
        for y, color, label in ((run.gap, plots.RED, "gap s"), (run.deflection, plots.ORANGE, "beam w")):
            xx, yy = plots.decimate(x, np.asarray(y, dtype=float) * plots.MM, 800)
            layers.append(plots.Layer(xx, yy, color=color, label=label))
        self.travel_plot.show(plots.compose(layers, x_label="x [m]", x_range=(float(x[0]), float(x[-1])),
                                            include_zero=True))
        if self._on_track is not None:
            self._on_track(travel_track(run))

    def _travel_failed(self, message: str) -> None:
        self.travel_info.content = status_html(f"<b>Cannot travel:</b> {esc(message)}", "error")

    # -- 3D ------------------------------------------------------------------------
    def selected(self) -> study.PeriodicSolution | None:
        """The curve's periodic solution nearest the "3D at f" slider."""
        res = self.result
        if res is None or not res.curve.points:
            return None
        return res.curve.points[plots.nearest_point(res.curve, float(self.f_show.value))]

    def _show_point(self) -> None:
        sol = self.selected()
        if sol is not None and self._on_track is not None:
            self._on_track(periodic_track(sol))

    # -- export --------------------------------------------------------------------
    def export_as(self, kind: str) -> tuple[str, bytes] | None:
        """Build the download ``kind`` (one of :data:`EXPORTS`) and send it."""
        return send_export(lambda: self._export_bytes(kind), self.export_info, self._send_file,
                           "Nothing to export yet: trace a curve or run a travel first.")

    def _export_bytes(self, kind: str) -> tuple[str, bytes] | None:
        if kind.startswith("Curve"):
            res = self.result
            if res is None:
                return None
            if kind == "Curve CSV":
                return "coupled_curve.csv", res.curve.table().csv().encode()
            return "coupled_curve.json", dumps(res.curve.to_dict()).encode()
        run = self.travel
        if run is None:
            return None
        if kind == "Travel CSV":
            return "coupled_travel.csv", run.table().csv().encode()
        if kind == "Travel JSON":
            return "coupled_travel.json", dumps(run.to_dict()).encode()
        from maglev.recording import coupled_recording

        p = self.params().replace(v=run.v)
        return "coupled_travel.rrd", coupled_recording(p, travel=run, exaggeration=self._exaggeration())

    def close(self) -> None:
        self.curve_worker.close()
        self.travel_worker.close()
        self.loop.close()
        self.boundaries.close()


def periodic_track(sol: study.PeriodicSolution) -> Track:
    """One period of ``sol``: car body, frame, magnet (absolute) and the beam at the magnet, looping,
    with the unit at mid-span (``x = L/2``)."""
    t = np.linspace(0.0, 2 * math.pi / sol.omega, TRACK_SAMPLES)
    q = sol.displacement(t)
    z_g = q[3] if q.shape[0] > 3 else np.zeros_like(t)
    words = sol.status.value.replace("_", " ")
    return Track(t=t, z_c=q[0], z_f=q[1], z_e=q[2], z_g=z_g, periodic=True,
                 title=f"Study C, f = {sol.f:.3f} Hz ({words})", x=np.full(t.size, sol.params.span / 2))


def travel_track(run: study.TravelResult) -> Track:
    """The travel run in real time: the vehicle moves along ``x`` and every span deflects."""
    idx = np.unique(np.linspace(0, run.t.size - 1, min(run.t.size, TRAVEL_FRAMES)).round().astype(int))
    return Track(t=run.t[idx], z_c=run.q[0][idx], z_f=run.q[1][idx], z_e=run.q[2][idx], z_g=run.deflection[idx],
                 periodic=False, title=f"Study C travel at {run.v * 3.6:.0f} km/h ({run.status.value})",
                 x=run.x[idx], spans=np.atleast_2d(run.midspan)[:, idx])
