"""Study A selection: the periodic solution at the picked frequency, and its check.

Picking a frequency shows the nearest curve point at once, then solves the
orbit at exactly that frequency on this sub-panel's "pick" worker
(``lift.solutions_at``, else ``periodic_solution`` continued from the
nearest point) and marks it on the amplitude and offset
charts. Its time trace, harmonic spectrum and validity (in words) follow,
and it goes to the 3D animation; "Check by time integration" integrates from
that state on the "check" worker and overlays the result.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from maglev.status import is_good
from maglev.studies import lift as study

from ... import plots
from ...animation import Track
from ...jobs import LatestWorker
from ...rerun_session import NO_LOG
from ..common import SHARE_WORDS, PlotWidget, assign, esc, fmt, status_html, table_html
from .controls import DOF_WIDTHS, ZC, ZF, LiftControls, S
from .curve import CurvePanel, LiftResult, status_words

CHECK_PERIODS = 30


@dataclass
class SelectionState:
    selected: study.PeriodicSolution | None = None
    exact: bool = False  # solved at exactly the picked frequency (else: the nearest curve point)
    others: tuple = ()  # further orbits at the picked frequency (several branches), with their stability
    missing: float | None = None  # a picked frequency [Hz] where no orbit was found (the nearest point is shown)
    check: study.LiftSimResult | None = None  # the run of "check by time integration"
    agreement: study.Agreement | None = None


def solve_at(res: LiftResult, f: float, near: study.PeriodicSolution) -> list[study.PeriodicSolution]:
    """The orbits at exactly ``f``, the one continuing the nearest curve point first (stable ones before).

    Uses the library's ``solutions_at(params, curve, f)`` (every branch crossing ``f``); when it finds
    none, Newton from the nearest point (``periodic_solution(..., initial=near)``).
    """
    req = res.request
    found = [s for s in study.solutions_at(req.params, res.curve, f) if s.converged]
    if not found:
        sol = study.periodic_solution(req.params, f, force=req.force, harmonics=req.harmonics, initial=near,
                                      method=near.method)  # a contact orbit by shooting, not a high-H homotopy
        found = [sol] if sol.converged else []
    a = float(near.amplitude[S][0])
    return sorted(found, key=lambda s: (s.stable is False, abs(float(s.amplitude[S][0]) - a)))


class SelectionPanel:
    """The picked solution's widgets, plots, time-integration check and worker."""

    session_log = NO_LOG  #: the browser session's rerun log (app.rerun_session); logs each finished run

    def __init__(
        self,
        gui,
        plot_area,
        controls: LiftControls,
        curve: CurvePanel,
        *,
        on_track: Callable[[Track | None], None] | None = None,
    ) -> None:
        self._lock = threading.Lock()
        self.state = SelectionState()
        self.controls = controls
        self.curve = curve
        self._on_track = on_track
        self.warnings = gui.add_html("", visible=False)
        with gui.add_folder("Selected periodic solution"):
            self.f_pick = gui.add_slider(
                "f [Hz]", min=0.2, max=30.0, step=0.01, initial_value=1.0, hint="pick a frequency on the curve"
            )
            self.pick_info = gui.add_html("")
            self.check_button = gui.add_button(
                "Check by time integration",
                hint="integrate the equations of motion from this state and overlay the result",
            )
            self.check_info = gui.add_html("")
        with plot_area:
            self.trace_plot = PlotWidget(gui, "One period", "t [s]", "displacement [mm]", aspect=2.0)
            self.spectrum_plot = PlotWidget(gui, "Harmonic spectrum of s", "harmonic k", "amplitude [mm]", aspect=2.4)
        self.worker = LatestWorker("lift-check", self._check_done, self._check_failed)
        self.pick_worker = LatestWorker("lift-pick", self._pick_done, lambda _m: None)
        self._pick_f: float | None = None  # the frequency of the latest pick
        curve.on_curve(self._curve_changed)
        curve.marker_source(self._nearest_marker)
        controls.on_display(self.redraw)
        self.f_pick.on_update(lambda _e: self.select(float(self.f_pick.value)))
        self.check_button.on_click(lambda _e: self.request_check())

    @property
    def selected(self) -> study.PeriodicSolution | None:
        with self._lock:
            return self.state.selected

    def picked(self) -> tuple[study.PeriodicSolution | None, study.LiftSimResult | None]:
        """The selected solution and its time-integration check (either may be ``None``)."""
        with self._lock:
            return self.state.selected, self.state.check

    # -- selection -----------------------------------------------------------------
    def _curve_changed(self, result: LiftResult) -> None:
        assign(self.f_pick, min=float(result.request.fmin), max=float(result.request.fmax))
        self.select(float(self.f_pick.value))

    def _nearest_marker(self, result: LiftResult) -> tuple[float, float, float] | None:
        """The marker of the new curve's point nearest to the picked frequency (before it is solved exactly)."""
        if len(result.curve.values) == 0:
            return None
        f = min(max(float(self.f_pick.value), result.request.fmin), result.request.fmax)
        near = result.curve.points[plots.nearest_point(result.curve, f)]
        return (float(near.f), float(near.amplitude[S][0]), float(near.a0[S]))

    def select(self, f: float) -> None:
        """Show the curve point nearest to ``f`` [Hz] now, then the orbit solved at exactly ``f``."""
        res = self.curve.result
        if res is None or len(res.curve.values) == 0:
            return
        near = res.curve.points[plots.nearest_point(res.curve, f)]
        exact = abs(float(near.f) - f) <= 1e-9 * max(f, 1.0)
        self._pick_f = f
        self._show(near, exact=exact, track=exact)  # the 3D view waits for the exact orbit (one update, not two)
        if not exact:
            self.pick_worker.submit(lambda _t: (res, f, near, solve_at(res, f, near)))

    def _pick_done(self, out, _seconds: float) -> None:
        res, f, near, sols = out
        if not sols:  # no orbit at exactly f (e.g. in the curve's gap): the nearest point, said in words
            if self._show(near, exact=False, of=(res, f)):
                with self._lock:
                    self.state.missing = f
                self.redraw()
            return
        self._show(sols[0], exact=True, others=tuple(sols[1:]), of=(res, f))

    def _show(self, sol: study.PeriodicSolution, *, exact: bool, others: tuple = (), of=None,
              track: bool = True) -> bool:
        """Select ``sol``; ``of = (curve result, picked f)`` drops a pick made for an older curve or pick.

        The check and the selection are one step under the lock: a new curve's nearest point, shown after
        the curve's result changed, always replaces a late pick of the old curve (never the reverse), so the
        3D view cannot end on an orbit of the previous setting. Returns whether ``sol`` was shown.
        """
        with self._lock:
            if of is not None and (self.curve.result is not of[0] or of[1] != self._pick_f):
                return False  # a newer curve or a newer pick
            changed = sol is not self.state.selected
            self.state.selected, self.state.exact, self.state.others = sol, exact, others
            self.state.missing = None
            if changed:
                self.state.check = self.state.agreement = None
        if changed:
            assign(self.check_info, content="")
        self.curve.set_marker((float(sol.f), float(sol.amplitude[S][0]), float(sol.a0[S])))
        self.redraw()
        if track and self._on_track is not None:
            self._on_track(self.track())
        return True

    # -- check by time integration ---------------------------------------------------
    def request_check(self) -> None:
        res, sol = self.curve.result, self.selected
        if res is None or sol is None:
            self.check_info.content = status_html("Trace a curve and pick a frequency first.", "warn")
            return
        req = res.request
        self.check_info.content = status_html(f"Integrating from the periodic state at f = {sol.f:.3f} Hz ...")

        def job(_ticket):
            sim = study.time_simulation(
                req.params, float(sol.f), periods=CHECK_PERIODS, force=req.force, initial=sol, harmonics=req.harmonics
            )
            return sol, sim, study.compare_with_time_integration(sol, sim)

        self.worker.submit(job)

    def _check_done(self, out, seconds: float) -> None:
        sol, sim, agreement = out
        with self._lock:
            if self.state.selected is not sol:
                return  # the selection moved on meanwhile
            self.state.check, self.state.agreement = sim, agreement
        self.redraw()
        self.session_log.log("lift-check", sol, sim)
        simulated = float(sim.t[-1] - sim.t[0]) if len(sim.t) else 0.0
        text = (
            f"Integration over {CHECK_PERIODS} periods ({simulated:.3g} s simulated, computed in {seconds:.2f} s): "
            f"{esc(agreement.message)}."
        )
        self.check_info.content = status_html(text, "ok" if is_good(agreement.status) else "warn")

    def _check_failed(self, message: str) -> None:
        self.check_info.content = status_html(f"<b>Time integration failed:</b> {esc(message)}", "error")

    # -- drawing -------------------------------------------------------------------
    def redraw(self) -> None:
        res = self.curve.result
        with self._lock:
            sol, sim = self.state.selected, self.state.check
        if sol is None or res is None:
            return
        self._draw_trace(sol, sim)
        k, amp = plots.spectrum(sol, S)
        self.spectrum_plot.show(
            plots.compose(
                plots.stem_layers(k, amp * plots.MM), x_label="k", x_range=(-0.5, k[-1] + 0.5), include_zero=True
            )
        )
        with self._lock:
            exact, others, missing = self.state.exact, self.state.others, self.state.missing
        info = solution_html(sol, exact=exact, others=others)
        if missing is not None:
            info = (
                status_html(
                    f"No periodic orbit at exactly f = {missing:.4g} Hz (the curve has no point there): "
                    "the nearest curve point is shown.",
                    "warn",
                )
                + info
            )
        assign(self.pick_info, content=info)
        v = sol.validity
        if v is not None and not v.ok:
            items = "".join(f"<li>{esc(w)}</li>" for w in v.warnings)
            assign(
                self.warnings,
                content=status_html(
                    '<b>Outside the model\'s range</b> at this frequency (see "How to read this").'
                    "<details><summary style='cursor:pointer'>details</summary>"
                    f"<ul style='margin:2px 0 0 16px;padding:0'>{items}</ul></details>",
                    "warn",
                ),
                visible=True,
            )
        else:
            assign(self.warnings, visible=False)

    def _draw_trace(self, sol: study.PeriodicSolution, sim: study.LiftSimResult | None) -> None:
        t, q = plots.period_trace(sol, n=240)
        layers = [plots.Layer(t, q[S] * plots.MM, color=plots.BLUE, width=2.5, label="magnet s")]
        legend = [(plots.BLUE, "magnet s", False)]
        if self.controls.bodies:  # the car body moves far more than the magnet: only on request
            layers = [  # nested widths: a body whose motion is the magnet's shows around it (DOF_WIDTHS)
                plots.Layer(t, q[ZC] * plots.MM, color=plots.ORANGE, width=DOF_WIDTHS[ZC], label="car body z_c"),
                plots.Layer(t, q[ZF] * plots.MM, color=plots.PURPLE, width=DOF_WIDTHS[ZF], label="frame z_f"),
            ] + [dataclasses.replace(layers[0], width=DOF_WIDTHS[S])]
            legend += [(plots.PURPLE, "frame z_f", False), (plots.ORANGE, "car z_c", False)]
        if sim is not None:
            tt, qq = study.last_period(sim, sol)
            if tt.size:
                layers.append(
                    plots.Layer(
                        tt, qq[S] * plots.MM, color=plots.DARK, dash=(3.0, 3.0), width=1.5, label="time integration s"
                    )
                )
                legend.append((plots.DARK, "time integration", True))
        self.trace_plot.show(
            plots.compose(layers, x_label="t [s]", x_range=(0.0, float(t[-1]))),
            title=f"One period at f = {sol.f:.3f} Hz",
        )
        self.trace_plot.set_legend(legend)

    def show_time(self, t: float | None) -> None:
        """The animation's instant ``t`` [s] (within one period) as a cursor on the one-period plot."""
        self.trace_plot.set_cursor(t)

    # -- animation ---------------------------------------------------------------------
    def track(self) -> Track | None:
        sol = self.selected
        if sol is None:
            return None
        t, q = plots.period_trace(sol, n=121)
        res = self.curve.result
        setting = "" if res is None else f"A0 = {res.request.params.A0 / 1e3:g} kN, {res.request.force}, "
        return Track(
            t=t,
            z_c=q[ZC],
            z_f=q[ZF],
            z_e=q[S],
            z_g=np.zeros_like(t),
            periodic=True,
            title=f"Study A, {setting}f = {sol.f:.3f} Hz",  # the setting: a picture of an older one says so
        )

    def close(self) -> None:
        self.worker.close()
        self.pick_worker.close()


STABLE_WORDS = {True: "stable", False: "unstable", None: "not computed"}


def solution_html(sol: study.PeriodicSolution, *, exact: bool = False, others: tuple = ()) -> str:
    """The picked solution's numbers as a small table (status in words, never green when doubtful)."""
    v = sol.validity
    stable = STABLE_WORDS[sol.stable if sol.stable is None else bool(sol.stable)]
    status = "complete" if is_good(sol.status) else status_words(sol.status)
    rows = [
        ("f (solved exactly)" if exact else "f (nearest point)", fmt(sol.f, 5, "Hz")),
        ("status", esc(status)),
        ("stability (Floquet)", stable),
        ("magnet amplitude (k=1)", fmt(sol.amplitude[S][0] * plots.MM, 4, "mm")),
        ("magnet offset a0", fmt(sol.a0[S] * plots.MM, 4, "mm")),
        ("frame offset a0", fmt(sol.a0[ZF] * plots.MM, 4, "mm")),
        ("peak |s| / delta0", fmt(v.peak_gap_ratio, 3) if v else "-"),
        ("peak |i| / I0", fmt(v.peak_current_ratio, 3) if v else "-"),
        ("current reverses", ("yes" if v.current_reverses else "no") if v else "-"),
        ("Taylor vs exact force", (fmt(100 * v.taylor_error, 3, "%") if v and v.taylor_error is not None else "-")),
        ("secondary stroke |z_c - z_f|", (fmt(v.peak_stroke * plots.MM, 3, "mm")
                                          + (" - beyond stroke_max" if v.stroke_exceeded else "")) if v else "-"),
        ("method", "shooting" if sol.method == "shooting" else f"harmonic balance, H = {sol.harmonics}"),
        (f"residual [{esc(sol.residual_unit)}]", fmt(sol.residual, 3)),
    ]
    for k, share in (v.fractions.items() if v else ()):
        if share > 0:
            rows.append((f"share: {SHARE_WORDS.get(k, k)}", fmt(100 * share, 3, "%")))
    for k, o in enumerate(others, start=2):
        rows.append(
            (
                f"orbit {k} at this f",
                f"{fmt(o.amplitude[S][0] * plots.MM, 4, 'mm')}, "
                f"{STABLE_WORDS[o.stable if o.stable is None else bool(o.stable)]}",
            )
        )
    return table_html(rows)
