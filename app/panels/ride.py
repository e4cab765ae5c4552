"""The "Ride quality" view: Study C's vehicle on a rough guideway, comfort and margins against speed.

Controls: the irregularity (spectrum, an uploaded PSD table, level, band), the
speed, the controller and its gains. Every change re-runs the fast path on
the live worker: the spectral method on the rigid guideway at that speed and
over a speed range, and the linearised response to one seeded sample (its
rail profile and car-body acceleration charts, and the 3D run). "Monte Carlo
run" integrates seeded samples through the nonlinear model on the chosen
guideway and force model (its own worker), "Speed curve (Monte Carlo)" does
so over a speed range with progress. Each finished run is logged to the
browser session's rerun recording. The 3D scene shows the vehicle running
over the rough rail: the vehicle stands mid-span and the guideway moves
under it, the rails drawn with their roughness at the beam's factor (labelled).
"""

from __future__ import annotations

import math
import tempfile
import threading
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from maglev.figures.layers import band_top
from maglev.models.coupled import CoupledParams
from maglev.models.irregularity import Irregularity, irregularity
from maglev.results import dumps
from maglev.status import Status
from maglev.studies import ride as study

from .. import plots
from ..jobs import LatestWorker
from ..quiet import Quiet
from ..rerun_session import NO_LOG
from . import ride_view as view
from .common import PlotWidget, esc, send_export, status_html, succeeded

LIVE_SPEEDS = (20.0, 600.0, 30)  # the spectral speed curve of the live view [km/h]
MC_SPEEDS = (50.0, 600.0, 12)  # the Monte Carlo speed curve
UPLOADED = "uploaded table"
EXPORTS = ("Result CSV", "Result JSON", "Curve CSV", "Recording (.rrd)")


@dataclass(frozen=True)
class RideRequest:
    """Everything one computation of the view needs."""

    params: CoupledParams  # the guideway as chosen for Monte Carlo runs
    spectrum: str  # german-low, german-high or a table's file
    level: float
    band: tuple[float, float]  # (lambda_min, lambda_max) [m]
    v_kmh: float
    force: str
    seeds: int
    length: float  # [m] per Monte Carlo sample

    def irregularity(self) -> Irregularity:
        return irregularity(self.spectrum, level=self.level, lambda_min=self.band[0], lambda_max=self.band[1])

    @property
    def rigid(self) -> CoupledParams:
        return self.params.replace(guideway="rigid")

    @property
    def irregularity_key(self) -> tuple:
        """What the rail profile of the live view depends on."""
        return self.spectrum, self.level, self.band


@dataclass
class LiveResult:
    request: RideRequest
    point: study.RideResult  # spectral, rigid guideway, at the speed
    curve: study.RideCurve  # spectral, rigid guideway, over LIVE_SPEEDS
    series: study.RideSeries  # the linearised response to one sample


def live(req: RideRequest, previous: LiveResult | None = None) -> LiveResult:
    """The fast path: spectral indices at the speed and over a range, and one sample's linear response (the
    speed curve of ``previous`` is kept when only the speed changed: it does not depend on it)."""
    irr = req.irregularity()
    point = study.spectral_ride(req.rigid, irr, req.v_kmh)
    if previous is not None and replace(previous.request, v_kmh=req.v_kmh) == req:
        curve = previous.curve
    else:
        curve = study.speed_curve(req.rigid, irr, *LIVE_SPEEDS, method="spectral")
    series = study.linear_series(req.rigid, irr, req.v_kmh, length=max(view.TRACK_LENGTH, view.SAMPLE_VIEW))
    return LiveResult(req, point, curve, series)


def status_kind(result) -> str:
    """``ok`` only for a plain success, ``warn`` for a result outside the model's range, ``error`` otherwise."""
    if succeeded(result):
        return "ok"
    return "warn" if result.status in (Status.INVALID, Status.CANCELLED) else "error"


class RidePanel:
    """Widgets, state and workers of the ride view for one client."""

    session_log = NO_LOG  #: the browser session's rerun log (app.rerun_session); logs each finished run

    def __init__(self, gui, plot_area, *, on_track: Callable | None = None,
                 send_file: Callable[[str, bytes], None] | None = None, visible: bool = True) -> None:
        self._lock = threading.Lock()  # the results below: written and read by three workers and the GUI
        self._draw_lock = threading.Lock()  # one chart drawn at a time, from the newest results
        self._on_track = on_track
        self._send_file = send_file
        self._track = None
        self._suspend = Quiet()  # per thread: the values being set are the panel's own
        self._requested = False
        self._table_path: str | None = None
        self._rail_key: tuple | None = None  # the irregularity whose sample the rail chart shows
        self.live_result: LiveResult | None = None
        self.run_result: study.RideResult | None = None
        self._run_text = ""  # the last Monte Carlo run's status and indices (html)
        self.mc_curve: study.RideCurve | None = None
        self.defaults = CoupledParams()
        self.folder = gui.add_folder("Ride quality - rough guideway", expand_by_default=True, visible=visible)
        with self.folder:
            self._build_controls(gui)
        with plot_area:
            self._build_plots(gui)
        self.live_worker = LatestWorker("ride-live", self._live_done, self._failed)
        self.run_worker = LatestWorker("ride-run", self._run_done, self._run_failed)
        self.curve_worker = LatestWorker("ride-curve", self._curve_done, self._run_failed, self._progress.progress,
                                         self._progress.busy)
        for h in (self.spectrum, self.level, self.band, self.speed, self.controller, self.kp, self.kd,
                  *self.gains.values()):
            h.on_update(lambda _e: self.request_live())
        self.run_button.on_click(lambda _e: self.request_run())
        self.like_button.on_click(lambda _e: self.compare_like_with_like())
        self.curve_button.on_click(lambda _e: self.request_mc_curve())
        self.upload.on_upload(lambda e: self.use_table(e.target.value.name, e.target.value.content))
        self.export.on_click(lambda e: self.export_as(e.target.value))

    def _build_controls(self, gui) -> None:
        from . import ride_controls

        ride_controls.build(self, gui)

    def _build_plots(self, gui) -> None:
        self.sample_plot = PlotWidget(gui, "Rail profile under the magnet (one sample)", "x [m]", "z_r [mm]",
                                      aspect=2.4)
        self.acc_plot = PlotWidget(gui, "Car-body vertical acceleration", "t [s]", "[m/s^2]", aspect=2.4)
        self.psd_plot = PlotWidget(gui, "Car-body acceleration PSD [(m/s^2)^2/Hz]", "f [Hz]", "log10 PSD",
                                   aspect=2.0, log_x=True,
                                   legend=[(plots.BLUE, "PSD", False), (plots.PURPLE, "Wk-weighted", False),
                                           (plots.ORANGE, "Wk^2 (shape)", True), (plots.GREY, "spectral", True)])
        self.curve_plot = PlotWidget(gui, "Wk-weighted acceleration against speed", "v [km/h]", "a_w [m/s^2]",
                                     aspect=2.0, legend=view.band_legend(1.0))

    # -- parameters ----------------------------------------------------------------
    def params(self) -> CoupledParams:
        p = self.defaults.replace(controller=str(self.controller.value), kp=float(self.kp.value),
                                  kd=float(self.kd.value), guideway=str(self.guideway.value))
        return p.replace(**{n: float(h.value) for n, h in self.gains.items()})

    def request(self) -> RideRequest:
        spectrum = str(self.spectrum.value)
        if spectrum == UPLOADED:
            if self._table_path is None:
                raise ValueError("upload a PSD table first (CSV: wavelength [m] or Omega [rad/m], S)")
            spectrum = self._table_path
        lo, hi = (float(v) for v in self.band.value)
        return RideRequest(self.params(), spectrum, float(self.level.value), (lo, hi), float(self.speed.value),
                           str(self.force.value), int(self.seeds.value), float(self.length.value))

    def set_values(self, **values) -> None:
        """Set several controls (``kp``, ``speed``, ``spectrum``, ``f1``, ...) and run the live view once."""
        with self._suspend():
            for name, v in values.items():
                handle = self.gains[name] if name in self.gains else getattr(self, name)
                handle.value = v
        self.request_live()

    def use_table(self, name: str, content: bytes) -> None:
        """An uploaded PSD table: checked at once, then the spectrum of the view."""
        folder = Path(tempfile.mkdtemp(prefix="maglev-ride-"))
        path = folder / (Path(name).name or "table.csv")
        path.write_bytes(content)
        try:
            irregularity(str(path))
        except (ValueError, OSError) as exc:
            self.status.content = status_html(f"<b>Cannot use {esc(name)}:</b> {esc(exc)}", "error")
            return
        self._table_path = str(path)
        self.spectrum.value = UPLOADED  # runs the live view

    # -- requests ------------------------------------------------------------------
    def ensure_live(self) -> None:
        """Run the live view unless that was asked for already (the dashboard runs it on first opening)."""
        if not self._requested:
            self.request_live()

    def request_live(self) -> None:
        if self._suspend:
            return
        self._requested = True
        try:
            req = self.request()
        except ValueError as exc:
            self._failed(str(exc))
            return
        self.live_worker.submit(lambda _t: live(req, self._results()[0]))

    def request_run(self) -> None:
        try:
            req = self.request()
        except ValueError as exc:
            self._run_failed(str(exc))
            return
        where = f"{req.params.guideway} guideway, {req.force}"
        self.run_info.content = status_html(f"Monte Carlo: {req.seeds} samples of {req.length:g} m at "
                                            f"{req.v_kmh:g} km/h ({esc(where)}) ...")
        self.run_worker.submit(lambda _t: (req, study.montecarlo_ride(req.params, req.irregularity(), req.v_kmh,
                                                                      seeds=req.seeds, length=req.length,
                                                                      force=req.force)))

    def compare_like_with_like(self) -> None:
        """Monte Carlo on the rigid guideway, the spectral method's model (the force model as chosen)."""
        self.guideway.value = "rigid"  # no callback: the guideway concerns the Monte Carlo runs only
        self.request_run()

    def request_mc_curve(self) -> None:
        try:
            req = self.request()
        except ValueError as exc:
            self._run_failed(str(exc))
            return
        self.run_info.content = status_html(f"Monte Carlo speed curve on the {esc(req.params.guideway)} guideway "
                                            f"({MC_SPEEDS[2]} speeds, 1 sample each) ...")

        def job(ticket):
            return req, study.speed_curve(req.params, req.irregularity(), *MC_SPEEDS, method="montecarlo", seeds=1,
                                          length=min(req.length, 600.0), force=req.force,
                                          callback=ticket.callback)

        self.curve_worker.submit(job)

    # -- results -------------------------------------------------------------------
    def _live_done(self, res: LiveResult, seconds: float) -> None:
        with self._lock:
            self.live_result = res
        pt = res.point
        self.status.content = status_html(
            f"<b>Spectral method (rigid guideway, linearised): {esc(pt.status.value.replace('_', ' '))}</b>. "
            f"{esc(pt.message)} ({seconds * 1e3:.0f} ms)", status_kind(pt))
        self.indices.content = view.indices_html(pt)
        self.session_log.log("ride-run", res.request.rigid, pt)
        key = res.request.irregularity_key
        self._draw_series(res.series, "linearised response to one sample", rail=self._rail_key != key)
        self._rail_key = key
        self._draw_psd()
        self._draw_curve()
        self._show_run()  # the comparison follows the spectral result at the new setting
        self._show_track(res.series, f"Ride at {pt.v_kmh:.0f} km/h, rigid guideway (linearised)", res.request)

    def _failed(self, message: str) -> None:
        keep = " The previous results are still shown." if self._results()[0] is not None else ""
        self.status.content = status_html(f"<b>Cannot compute:</b> {esc(message)}{keep}", "error")

    def _run_failed(self, message: str) -> None:
        self.run_info.content = status_html(f"<b>Cannot run:</b> {esc(message)}", "error")

    def _run_done(self, out, seconds: float) -> None:
        req, r = out
        with self._lock:
            self.run_result = r
            self._run_text = status_html(
                f"<b>{esc(view.method_words(r))}: {esc(r.status.value.replace('_', ' '))}</b> [{esc(r.status.value)}]. "
                f"{esc(r.message)} ({seconds:.1f} s)", status_kind(r)) + view.indices_html(r)
        self.session_log.log("ride-run", req.params.replace(v=r.v), r)
        self._show_run()
        if r.series is not None:
            self._draw_series(r.series, f"Monte Carlo, sample {r.series.seed}")
            self._rail_key = None  # the chart shows this run's sample: the next live result redraws its own
            self._show_track(r.series, f"Ride at {r.v_kmh:.0f} km/h, {r.guideway} guideway ({r.status.value})", req)
        self._draw_psd()

    def _show_run(self) -> None:
        """The last Monte Carlo run, and beside it what it and the spectral result are and whether they agree."""
        with self._lock:
            text, run, live_res = self._run_text, self.run_result, self.live_result
        if run is None:
            return
        spectral = live_res.point if live_res is not None else None
        span = live_res.request.params.span if live_res is not None else self.defaults.span
        self.run_info.content = text + view.comparison_html(spectral, run, span)

    def _curve_done(self, out, seconds: float) -> None:
        req, c = out
        with self._lock:
            self.mc_curve = c
        for pt in c.points:
            self.session_log.log("ride-run", req.params.replace(v=pt.v), pt)
        self.run_info.content = status_html(f"<b>Speed curve: {esc(c.status.value.replace('_', ' '))}</b>. "
                                            f"{esc(c.message)} ({seconds:.1f} s)", status_kind(c))
        self._draw_curve()

    # -- drawing -------------------------------------------------------------------
    def _draw_series(self, series: study.RideSeries, label: str, *, rail: bool = True) -> None:
        if rail:  # the rail profile depends on the irregularity only, not on the speed or the gains
            self.sample_plot.show(plots.compose(view.sample_layers(series), x_label="x [m]", include_zero=True))
        self.acc_plot.show(plots.compose(view.acceleration_layers(series, label), x_label="t [s]",
                                         include_zero=True), title=f"Car-body vertical acceleration ({label})")

    def _results(self) -> tuple[LiveResult | None, study.RideResult | None, study.RideCurve | None]:
        """The live result, the Monte Carlo run and speed curve, read together."""
        with self._lock:
            return self.live_result, self.run_result, self.mc_curve

    def _draw_psd(self) -> None:
        with self._draw_lock:
            self._draw_psd_of(*self._results()[:2])

    def _draw_psd_of(self, live_res: LiveResult | None, run: study.RideResult | None) -> None:
        if live_res is None and run is None:
            return
        spectral = live_res.point if live_res is not None else None
        main = run if run is not None and run.f.size and self._run_matches(live_res, run) else spectral
        ref = spectral if spectral is not None else main
        f = ref.f[ref.f > 0]  # the band's frequencies at this speed (a Monte Carlo PSD reaches far beyond)
        x_range = (float(f.min()), float(f.max())) if f.size else None
        layers = view.psd_layers(main, spectral=spectral, f_range=x_range)
        self.psd_plot.show(plots.compose(layers, x_label="f [Hz]", x_range=x_range))

    @staticmethod
    def _run_matches(live_res: LiveResult | None, run: study.RideResult | None) -> bool:
        """Whether the Monte Carlo run was at the speed the live view shows."""
        return live_res is not None and run is not None and math.isclose(run.v_kmh, live_res.request.v_kmh)

    def _draw_curve(self) -> None:
        with self._draw_lock:
            live_res, _, mc_curve = self._results()
            if live_res is not None:
                self._draw_curve_of(live_res, mc_curve)

    def _draw_curve_of(self, live_res: LiveResult, mc_curve: study.RideCurve | None) -> None:
        layers = view.speed_layers(live_res.curve, live_res.request.v_kmh)
        tops = [float(np.nanmax(live_res.curve.values("acc_wk_rms")))]
        if mc_curve is not None:
            layers += view.speed_layers(mc_curve, None, color=plots.GREEN)
            tops.append(float(np.nanmax(mc_curve.values("acc_wk_rms"))))
        top = band_top(max(tops))  # the figure's rule (maglev.figures.layers)
        layers += view.band_layers(LIVE_SPEEDS[:2], top)
        self.curve_plot.set_legend(view.band_legend(top, monte_carlo=mc_curve is not None))
        self.curve_plot.show(plots.compose(layers, x_label="v [km/h]", x_range=LIVE_SPEEDS[:2], include_zero=True))

    def _show_track(self, series: study.RideSeries, title: str, req: RideRequest) -> None:
        track = view.ride_track(series, title, req.params.delta0)
        with self._lock:
            self._track = track
        if self._on_track is not None:
            self._on_track(track)

    # -- export --------------------------------------------------------------------
    def export_as(self, kind: str) -> tuple[str, bytes] | None:
        return send_export(lambda: self._export_bytes(kind), self.export_info, self._send_file,
                           "Nothing to export yet: wait for the first result.")

    def _export_bytes(self, kind: str) -> tuple[str, bytes] | None:
        live_res, run, mc_curve = self._results()
        r = run if run is not None else (live_res.point if live_res is not None else None)
        if r is None:
            return None
        if kind == "Result CSV":
            return "ride_psd.csv", r.table().csv().encode()
        if kind == "Result JSON":
            return "ride.json", dumps(r.to_dict()).encode()
        if kind == "Curve CSV":
            curve = mc_curve or (live_res.curve if live_res is not None else None)
            return None if curve is None else ("ride_speeds.csv", curve.table().csv().encode())
        from maglev.recording import ride_recording

        return "ride.rrd", ride_recording(self.params().replace(v=r.v), r)

    def close(self) -> None:
        for w in (self.live_worker, self.run_worker, self.curve_worker):
            w.close()


__all__ = ["RideRequest", "LiveResult", "live", "status_kind", "RidePanel", "UPLOADED"]
