"""Study B panel: one levitation point under an elastic guideway beam, full-state feedback.

The gain vector ``K = [f1 f2 f3 f4]`` (``u' = -K x``, states
``z_g, z_g', z_e, z_e'``) comes from the sliders, the paper's presets, the
pole-zero cancellation or the LQR designer. Each change runs on the panel's
worker: the closed-loop poles first; an unstable loop is shown as such (pole
map with right-half-plane poles and a warning, no simulation); a stable one
is simulated for the lift-off scenario and its indices are shown. An unstable
loop can be run anyway on request ("Run anyway (unstable)", with a red
warning): it runs until the gap closes and is drawn on the time plots and in
the 3D scene, its status in words and never as a success.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from maglev.errors import MaglevError
from maglev.figures.layers import gain_sweep_lines
from maglev.models.guideway import COIL_MODELS, PRESETS, GuidewayParams
from maglev.status import is_good
from maglev.studies import guideway as study

from .. import plots
from ..animation import Track
from ..jobs import LatestWorker, Throttle
from ..quiet import Quiet
from ..rerun_session import NO_LOG
from . import guideway_view as view
from . import help as help_text
from .common import DelayedProgress, PlotWidget, assign, esc, help_box, send_export, status_html, table_html
from .guideway_run import SCENARIO_LABELS, GuidewayRequest, GuidewayResult, export_file, run_request, unstable_text
from .guideway_view import GAIN_UNITS
from .loop_analysis import LoopAnalysisView, guideway_source
from .state import DashboardState

GAINS = study.GAIN_NAMES
# slider ranges: the paper's one-at-a-time sweeps (Sec. 4.3), f3 widened so that K3 lies inside;
# a designed gain outside a range widens that slider (never clipped)
GAIN_RANGES = study.GAIN_RANGES
GAIN_STEP = 0.1  # every slider: the applied gain is the designed one rounded to 0.1
CANCEL = "Pole-zero cancel"
COMPARE_COLORS = ("#17a2b8", "#8c564b", "#e377c2", "#7f7f00", "#c9a227")
PRESET_BUTTONS = ("K", "K1", "K2", "K3", CANCEL)
DISPLAY_POINTS = 700  # samples per time plot after min-max decimation (the plots are ~450 px wide)
#: [s] least time between two runs handed to the 3D scene: a slider stepping through values redraws the
#: charts at each step, the scene (each update costs the browser a WebGL frame) at most 5 times a second
TRACK_PERIOD = 0.2
GAIN_STATES = tuple(study.GAIN_STATES[n] for n in GAINS)  # the state each gain multiplies
PRESET_HINT = "the paper's gain vectors; pole-zero cancellation moves the two poles nearest the zeros onto them"


@dataclass
class GuidewayState:
    result: GuidewayResult | None = None  #: last stable, simulated result
    last_loop: GuidewayResult | None = None  #: last analysis (may be unstable)
    shown: GuidewayResult | None = None  #: the run on the time plots: the last stable one or an unstable one on request
    sweep: tuple[str, study.GainSweep] | None = None  #: (gain name, sweep)
    compare: list[tuple[str, str, study.GuidewaySim]] = field(default_factory=list)  #: (label, colour, run)


class GuidewayPanel:
    """Widgets, state and workers of Study B for one client."""

    session_log = NO_LOG  #: the browser session's rerun log (app.rerun_session); logs each finished run

    def __init__(self, gui, plot_area, *, on_track: Callable[[Track | None], None] | None = None,
                 send_file: Callable[[str, bytes], None] | None = None,
                 exaggeration: Callable[[], float] | None = None, visible: bool = True,
                 flush: Callable[[], None] | None = None) -> None:
        """``flush`` sends the messages queued so far at once (the client's ``flush``): the time plots
        of a new run go out before its pole map, table and 3D track."""
        self._lock = threading.Lock()
        self.state = GuidewayState()
        self._on_track = on_track
        self._flush = flush or (lambda: None)
        self._track_later = Throttle(TRACK_PERIOD, self.send_track)
        self._drawn: dict = {}  # each time plot's last curve (guideway_view.show_series)
        self._send_file = send_file
        self._exaggeration = exaggeration or (lambda: 100.0)
        self.defaults = GuidewayParams()
        self._suspend = Quiet()  # per thread: the values being set are the panel's own
        self.folder = gui.add_folder("Study B - elastic guideway", expand_by_default=True, visible=visible)
        with self.folder:
            self._build_controls(gui)
        with plot_area:
            self._build_plots(gui)
        with self.folder:  # last in the folder and the plot area; follows the gain sliders and the current source
            self.loop = LoopAnalysisView(gui, plot_area, guideway_source(self))
        self.loop.request()
        self.sim_worker = LatestWorker("guideway-sim", self._sim_done, self._sim_failed, None, self._progress.busy)
        self.sweep_worker = LatestWorker("guideway-sweep", self._sweep_done, self._sweep_failed)
        self.compare_worker = LatestWorker("guideway-compare", self._compare_done, self._sim_failed)
        for h in list(self.gains.values()) + [self.initial_gap, self.t_end, self.current, self.coil, self.scenario]:
            h.on_update(lambda _e: self.request_simulation())
        self.preset.on_click(lambda e: self.apply_preset(e.target.value))
        self.run_anyway.on_click(lambda _e: self.request_simulation(allow_unstable=True))
        self.lqr_button.on_click(lambda _e: self.design_lqr())
        self.sweep_button.on_click(lambda _e: self.request_sweep())
        self.sweep_gain.on_update(lambda _e: self._sweep_gain_changed())
        self.export.on_click(lambda e: self.export_as(e.target.value))

    @property
    def result(self) -> GuidewayResult | None:
        """The last stable, simulated result."""
        with self._lock:
            return self.state.result

    @property
    def last_loop(self) -> GuidewayResult | None:
        """The last analysis (its loop may be unstable, then ``sim`` is ``None``)."""
        with self._lock:
            return self.state.last_loop

    @property
    def sweep(self) -> tuple[str, study.GainSweep] | None:
        with self._lock:
            return self.state.sweep

    def _build_controls(self, gui) -> None:
        gui.add_markdown(
            "One magnet under a simply supported beam (first mode), full-state feedback "
            "`u' = -K x` with `x = (z_g, z_g', z_e, z_e')` and precompensation for the 10 mm gap."
        )
        self.help = help_box(gui, help_text.GUIDEWAY)
        with gui.add_folder("Gain vector K"):
            self.preset = gui.add_button_group("preset", PRESET_BUTTONS, hint=PRESET_HINT)
            K = PRESETS["K"]
            self.gains = {}
            for j, name in enumerate(GAINS):
                lo, hi, _ = GAIN_RANGES[name]
                self.gains[name] = gui.add_slider(f"{name} [{GAIN_UNITS[name]}]", min=lo, max=hi, step=GAIN_STEP,
                                                  initial_value=float(round(K[j], 1)),
                                                  hint=f"gain on {GAIN_STATES[j]} [{GAIN_UNITS[name]}]; "
                                                  "a designed value outside the range widens it")
            self.gain_info = gui.add_html("")
        with gui.add_folder("LQR designer", expand_by_default=False):
            self.q_diag = gui.add_vector3("Q diag z_g, z_g', z_e", (1e5, 1.0, 1e5),
                                          hint="state weights of z_g, z_g', z_e")
            self.q4 = gui.add_number("Q diag z_e'", 1.0, hint="Q must be positive semidefinite (every entry >= 0)")
            self.r = gui.add_number("R", 1e-2, hint="R must be positive (R <= 0 is refused)")
            self.lqr_button = gui.add_button("Design LQR and set the gains")
            self.lqr_info = gui.add_html("")
        with gui.add_folder("Scenario"):
            self.scenario = gui.add_dropdown("scenario", study.SCENARIOS, initial_value="liftoff",
                                             hint="; ".join(f"{k}: {v}" for k, v in SCENARIO_LABELS.items()))
            self.initial_gap = gui.add_slider("initial gap [mm]", min=10.5, max=20.0, step=0.5,
                                              initial_value=study.DEFAULT_INITIAL_GAP * 1e3,  # the library's
                                              hint="lift-off: the magnet starts at rest at this gap, the beam unloaded")
            self.t_end = gui.add_slider("duration [s]", min=0.5, max=6.0, step=0.5, initial_value=3.0)
            self.current = gui.add_dropdown("current", study.CURRENT_SOURCES, initial_value="ideal",
                                            hint="ideal: the current follows the command; "
                                            "coil: inner current loop on the coil equation")
            self.coil = gui.add_dropdown("coil equation", COIL_MODELS, initial_value="paper",
                                         hint="paper: as printed; complete: with the motional term")
        self.progress = gui.add_progress_bar(50.0, visible=False, animated=True)
        self._progress = DelayedProgress(self.progress, delay=0.25)
        self.status = gui.add_html(status_html("Simulating preset K ..."))
        self.warning = gui.add_html("", visible=False)
        self.run_anyway = gui.add_button(
            "Run anyway (unstable)", color="red", visible=False,
            hint="integrate the unstable loop until the gap closes (the magnet strikes the rail) or it falls away",
        )
        self.indices = gui.add_html("")
        with gui.add_folder("Index sweep against one gain", expand_by_default=False):
            self.sweep_gain = gui.add_dropdown("gain", GAINS, initial_value="f1")
            self.sweep_range = gui.add_vector2("start, stop", GAIN_RANGES["f1"][:2])
            self.sweep_n = gui.add_slider("points", min=5, max=80, step=1, initial_value=30)
            self.sweep_button = gui.add_button("Sweep")
            self.sweep_info = gui.add_html("")
        with gui.add_folder("Export", expand_by_default=False):
            self.export = gui.add_button_group("export", ("CSV", "JSON", "Recording (.rrd)"),
                                               hint="download the simulated series (units in the headers) or a rerun "
                                               "recording")
            self.export_info = gui.add_html("")

    def _build_plots(self, gui) -> None:
        self.gap_plot = PlotWidget(gui, "Air gap z = z_e - z_g", "t [s]", "gap [mm]", aspect=2.3)
        self.pole_plot = PlotWidget(
            gui, "Closed-loop poles and zeros", "Re [1/s]", "Im [rad/s]", aspect=1.5,
            legend=[(plots.BLUE, "poles", False), (plots.RED, "unstable poles", False),
                    (plots.GREEN, "zeros (hollow)", False), (plots.GREY, "open loop", False)],
        )
        self.ze_plot = PlotWidget(gui, "Magnet displacement z_e", "t [s]", "z_e [mm]", aspect=2.3)
        self.zg_plot = PlotWidget(gui, "Beam displacement z_g at the magnet", "t [s]", "z_g [mm]", aspect=2.3)
        self.i_plot = PlotWidget(gui, "Coil current", "t [s]", "i [A]", aspect=2.3)
        with gui.add_folder("Index sweep (stable gains only)", expand_by_default=True):
            self.sweep_plot = PlotWidget(
                gui, "Indices against the gain (stable gains only)", "f1", "index [mm·s]", aspect=1.6,
                placeholder="open <i>Index sweep against one gain</i>, choose a gain and press <b>Sweep</b>.",
                legend=[(plots.BLUE, "alpha (gap)", False), (plots.PURPLE, "beta (magnet)", False),
                        (plots.ORANGE, "gamma (beam)", False)],
            )

    # -- gains ---------------------------------------------------------------------
    def params(self) -> GuidewayParams:
        return self.defaults.replace(coil_model=str(self.coil.value))

    @property
    def K(self) -> np.ndarray:
        return np.array([float(self.gains[n].value) for n in GAINS])

    def set_gains(self, K: np.ndarray, *, source: str = "") -> None:
        """Set all four sliders to ``K`` (rounded to 0.1), then run one simulation (not four).

        A gain outside its slider's range widens that slider: the run always
        uses the gains the sliders show, and nothing is clipped.
        """
        designed = np.asarray(K, dtype=float)
        applied = np.round(designed, 1)
        widened = []
        with self._suspend():
            for j, name in enumerate(GAINS):
                h = self.gains[name]
                v = float(applied[j])
                if v < h.min or v > h.max:
                    pad = 0.05 * float(h.max - h.min)  # a little room beyond the designed value, in whole hundreds
                    h.min = min(float(h.min), 100.0 * np.floor((v - pad) / 100.0))
                    h.max = max(float(h.max), 100.0 * np.ceil((v + pad) / 100.0))
                    widened.append(name)
                h.value = v
        self.gain_info.content = view.gains_html(designed, applied, source, widened)
        self.request_simulation()

    def state_file(self) -> DashboardState:
        """The panel's state for a state file (parameters, gains, scenario)."""
        return DashboardState("B", self.params(), {
            "K": [float(k) for k in self.K], "scenario": str(self.scenario.value), "current": str(self.current.value),
            "initial_gap_mm": float(self.initial_gap.value), "t_end": float(self.t_end.value)})

    def apply_state(self, st: DashboardState) -> None:
        """Open on a state file's Study B parameters, gains and scenario (one run)."""
        s = st.settings
        with self._suspend():
            self.defaults = st.params
            self.coil.value = st.params.coil_model
            for name, handle in (("scenario", self.scenario), ("current", self.current)):
                if name in s:
                    handle.value = str(s[name])
            if "initial_gap_mm" in s:
                self.initial_gap.value = float(s["initial_gap_mm"])
            if "t_end" in s:
                self.t_end.value = float(s["t_end"])
        K = s.get("K")
        self.set_gains(np.asarray(K if K is not None else self.K, dtype=float), source="state file")

    def apply_preset(self, name: str) -> None:
        if name == CANCEL:
            try:
                design = study.cancel_zeros(self.params(), self.K)
            except ValueError as exc:
                self._sim_failed(str(exc))
                return
            self.set_gains(np.asarray(design.K, dtype=float), source="pole-zero cancellation from the current K")
            return
        self.lqr_info.content = ""
        self.set_gains(PRESETS[name], source=f"preset {name}")

    def design_lqr(self) -> None:
        """LQR with the designer's weights; R <= 0 or an indefinite Q is refused in words (as the CLI does)."""
        q = [float(v) for v in self.q_diag.value] + [float(self.q4.value)]
        try:
            r = float(self.r.value)
            design = study.lqr_design(self.params(), np.diag(q), r)
        except (MaglevError, ValueError) as exc:
            self.lqr_info.content = status_html(f"<b>LQR design refused:</b> {esc(exc)}", "error")
            return
        K = np.asarray(design.K, dtype=float)
        self.lqr_info.content = status_html("designed K = [" + ", ".join(f"{k:.1f}" for k in K) + "]", "ok")
        self.set_gains(K, source=f"LQR (R = {r:g})")

    # -- requests ----------------------------------------------------------------
    def request_simulation(self, *, allow_unstable: bool = False) -> None:
        """Analyse (and, if stable or ``allow_unstable``, simulate) the gains the sliders show."""
        if self._suspend:
            return
        try:
            req = GuidewayRequest(self.params(), self.K, float(self.initial_gap.value) * 1e-3, float(self.t_end.value),
                                  str(self.current.value), str(self.scenario.value), allow_unstable)
        except ValueError as exc:
            self._sim_failed(str(exc))
            return

        self.sim_worker.submit(lambda _ticket: run_request(req))

    def request_sweep(self) -> None:
        name = str(self.sweep_gain.value)
        index = GAINS.index(name)
        start, stop = (float(v) for v in self.sweep_range.value)
        n = int(self.sweep_n.value)
        try:
            params, K = self.params(), self.K
        except ValueError as exc:
            self.sweep_info.content = status_html(esc(exc), "error")
            return
        self.sweep_info.content = status_html(f"Sweeping {name} over [{start:g}, {stop:g}] ({n} runs) ...")
        self.sweep_worker.submit(lambda _t: (name, study.gain_sweep(params, K, index, start, stop, n)))

    def request_comparison(self, runs: list[tuple[str, np.ndarray]]) -> None:
        """Simulate each labelled gain vector in the current scenario and pin their gaps on the gap plot."""
        try:
            reqs = [(label, GuidewayRequest(self.params(), np.asarray(K, float), float(self.initial_gap.value) * 1e-3,
                                            float(self.t_end.value), str(self.current.value), str(self.scenario.value)))
                    for label, K in runs]
        except ValueError as exc:
            self._sim_failed(str(exc))
            return
        self.compare_worker.submit(lambda _t: [(label, run_request(r)) for label, r in reqs])

    def clear_comparison(self) -> None:
        with self._lock:
            self.state.compare = []
        res = self.shown
        if res is not None:
            self._draw_sim(res)

    def _compare_done(self, out, _seconds: float) -> None:
        pinned = [(label, COMPARE_COLORS[k % len(COMPARE_COLORS)], r.sim)
                  for k, (label, r) in enumerate(out) if r.sim is not None]
        with self._lock:
            self.state.compare = pinned
        self.gap_plot.set_legend([(plots.BLUE, "gap (the sliders' K)", False)]
                                 + [(c, esc(label), False) for label, c, _ in pinned])
        res = self.shown
        if res is not None:
            self._draw_sim(res)

    # -- worker callbacks ----------------------------------------------------------
    @property
    def shown(self) -> GuidewayResult | None:
        """The run on the time plots and in the scene: the last stable one, or an unstable one run on request."""
        with self._lock:
            return self.state.shown

    def _sim_done(self, res: GuidewayResult, seconds: float) -> None:
        res.seconds = seconds
        forced = res.sim is not None and not res.loop.stable
        with self._lock:
            self.state.last_loop = res
            if res.sim is not None:
                self.state.shown = res
                if not forced:
                    self.state.result = res
        self.session_log.log("guideway-run", res)
        if res.sim is None:
            self._show_unstable(res)
            return
        if forced:
            self._forced_done(res)
            return
        assign(self.warning, visible=False)  # only sent when it changes
        assign(self.run_anyway, visible=False)
        sim = res.sim
        ok = is_good(res.status)
        text = (f"{view.scenario_text(res.request)} simulated in {seconds * 1e3:.0f} ms "
                f"({res.request.t_end:g} s of motion).")
        if not ok:
            text += f" {esc(sim.message)}"
        self.status.content = status_html(text, "ok" if ok else "warn")
        self._draw_run(res)

    def _show_unstable(self, res: GuidewayResult) -> None:
        """An unstable loop, not simulated: its poles, a red warning and the "Run anyway (unstable)" button."""
        self._draw_poles(res)
        self.warning.content = status_html(view.unstable_loop_text(res), "error")
        self.warning.visible = True
        self.run_anyway.visible = True
        self.status.content = status_html("Closed loop unstable - the time plots show the last stable run.", "warn")

    def _forced_done(self, res: GuidewayResult) -> None:
        """An unstable loop run on request: its ending in words (red, never green), on the plots and in the scene."""
        self.warning.content = status_html(unstable_text(res), "error")
        self.warning.visible = True
        self.run_anyway.visible = True
        self.status.content = status_html(
            f"{view.scenario_text(res.request)} with an unstable gain vector, run on request: {esc(res.sim.message)}.",
            "error")
        self._draw_run(res)

    def _draw_run(self, res: GuidewayResult) -> None:
        """A new run: its time plots first (sent at once), then its pole map and the 3D track (at most every
        :data:`TRACK_PERIOD`)."""
        self._draw_sim(res)
        self._flush()
        self._draw_poles(res)
        if self._on_track is not None:
            self._track_later()

    def send_track(self) -> None:
        """Hand the shown run to the 3D scene now."""
        if self._on_track is not None:
            self._on_track(self.track())

    def _sim_failed(self, message: str) -> None:
        keep = " The previous run is still shown." if self.result is not None else ""
        self.status.content = status_html(f"<b>Cannot simulate:</b> {esc(message)}{keep}", "error")

    def _sweep_done(self, out, seconds: float) -> None:
        name, sw = out
        with self._lock:
            self.state.sweep = (name, sw)
        self.session_log.log("guideway-sweep", sw)
        x = np.asarray(sw.values, dtype=float)
        ok = np.asarray(sw.stable, dtype=bool)
        layers = gain_sweep_lines(sw)  # as the figure draws it (maglev.figures.layers)
        self.sweep_plot.set_x_label(name)
        self.sweep_plot.show(plots.compose(layers, x_label=name, x_range=(float(x.min()), float(x.max())),
                                           include_zero=True))
        self.sweep_info.content = status_html(f"{int(ok.sum())} of {ok.size} gains stable; {seconds:.1f} s.", "ok")

    def _sweep_failed(self, message: str) -> None:
        self.sweep_info.content = status_html(f"<b>Sweep failed:</b> {esc(message)}", "error")

    def _sweep_gain_changed(self) -> None:
        self.sweep_range.value = GAIN_RANGES[str(self.sweep_gain.value)][:2]

    # -- drawing -------------------------------------------------------------------
    def _draw_poles(self, res: GuidewayResult) -> None:
        view.draw_poles(self.pole_plot, res)

    def _draw_sim(self, res: GuidewayResult) -> None:
        sim = res.sim
        t = np.asarray(sim.t, dtype=float)
        xr = (float(t[0]), float(t[-1]))
        z0 = res.request.params.z0
        g0 = res.request.params.derived().static_deflection

        def series(y, scale, color, label, ref=None):
            tx, ty = plots.decimate(t, np.asarray(y, dtype=float) * scale, DISPLAY_POINTS)
            layers = [plots.Layer(tx, ty, color=color, label=label)]
            if ref is not None:  # a constant reference on the same abscissae (cheap for uPlot)
                layers.append(plots.Layer(tx, np.full(tx.size, ref * scale), color=plots.GREY, dash=(4.0, 4.0),
                                          width=1.0, label="reference"))
            return plots.compose(layers, x_label="t [s]", x_range=xr)

        gap = series(sim.gap, plots.MM, plots.BLUE, "gap", ref=z0)
        with self._lock:
            compare = list(self.state.compare)
        if compare:
            layers = list(gap.layers)
            for label, color, other in compare:
                tx, ty = plots.decimate(np.asarray(other.t, float), np.asarray(other.gap, float) * plots.MM,
                                        DISPLAY_POINTS)
                layers.insert(0, plots.Layer(tx, ty, color=color, width=1.5, label=label))
            gap = plots.compose(layers, x_label="t [s]", x_range=xr)
        self.gap_plot.show(gap)  # the chart a gain step is watched on: always redrawn
        # the others only when they change visibly (a small step moves them by less than a pixel)
        for widget, y, scale, color, label, ref in ((self.ze_plot, sim.z_e, plots.MM, plots.PURPLE, "z_e", None),
                                                    (self.zg_plot, sim.z_g, plots.MM, plots.ORANGE, "z_g", g0),
                                                    (self.i_plot, sim.current, 1.0, plots.GREEN, "i", None)):
            view.show_series(widget, series(y, scale, color, label, ref), t, np.asarray(y, float) * scale, self._drawn)
        assign(self.indices, content=table_html(view.indices_rows(res)))

    def show_time(self, t: float | None) -> None:
        """The animation's instant ``t`` [s] as a cursor on the gap plot (one plot: it redraws a few times a second)."""
        self.gap_plot.set_cursor(t)

    # -- animation ---------------------------------------------------------------------
    def track(self) -> Track | None:
        """The shown run for the 3D scene (an unstable run's gap goes to zero: the scene shows the contact)."""
        res = self.shown
        return None if res is None else view.run_track(res)

    # -- export ------------------------------------------------------------------------
    def export_as(self, kind: str) -> tuple[str, bytes] | None:
        """Build the download for ``kind`` ("CSV", "JSON", "Recording (.rrd)") and send it."""
        return send_export(lambda: self._export_bytes(kind), self.export_info, self._send_file,
                           "Nothing to export yet: wait for a stable run.")

    def _export_bytes(self, kind: str) -> tuple[str, bytes] | None:
        res = self.result
        if res is None:
            return None
        if kind in ("CSV", "JSON"):
            return export_file(res, kind)
        from maglev.recording import guideway_recording

        return ("guideway.rrd", guideway_recording(res.sim, res.request.params, exaggeration=self._exaggeration()))

    def close(self) -> None:
        self._track_later.close()
        self.sim_worker.close()
        self.sweep_worker.close()
        self.compare_worker.close()
        self.loop.close()
