"""The lab notebook of one browser session: every finished run, logged to its own rerun recording.

A :class:`SessionLog` is created when a browser connects (the dashboard logs
by default; ``--no-rerun`` turns it off) and closed when it disconnects. Its recording id is
named after the session's start (``maglev-session-YYYYmmdd-HHMMSS-<client>``),
so two browsers never write into the same recording. The panels call
``session_log.log(kind, *payload)`` from their workers when a run finishes;
the log only queues the run, and one thread per session writes it with
:class:`maglev.recording.session.SessionRecording` (``/runs/{n}/...``, a
``run`` timeline, parameters with units and origins, the run's own time
series and 3D bodies), so logging never delays the charts. A Study C panel logs its runs the same
way: ``session_log.log("coupled-run", params, travel, sim)``.

With ``--no-rerun`` (or when its ports are taken) the panels hold
:data:`NO_LOG`, which does nothing.

Memory: the bound of the whole session log is stated in
:mod:`maglev.recording.session` (the server's limit for all browsers together,
a small fixed cost per browser, at most two file segments on disk per
browser); when runs are dropped, the run log in the viewer says which.
"""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable
from datetime import UTC, datetime
from typing import Any

import numpy as np

from maglev.recording.live import LiveViewer
from maglev.recording.params import fmt
from maglev.recording.session import LAYOUT_INTERVAL, SessionRecording
from maglev.recording.session_io import SEGMENT_BYTES

log = logging.getLogger(__name__)

#: runs waiting to be written before a panel's worker waits for the log (back-pressure, bounded memory)
QUEUE_LENGTH = 8


class NullLog:
    """The session log when rerun logging is off: every call does nothing."""

    enabled = False
    recording_id = None

    def log(self, kind: str, *payload: Any) -> None:
        pass

    def close(self) -> None:
        pass


NO_LOG = NullLog()


def session_id(started: datetime, client_id: int) -> str:
    """The recording id of a session: its start (UTC, to the second) and the browser's client id."""
    return f"maglev-session-{started:%Y%m%d-%H%M%S}-{client_id}"


class SessionLog:
    """One browser's recording, written on its own thread (see the module docstring)."""

    enabled = True

    def __init__(self, viewer: LiveViewer | None, client_id: int, *, started: datetime | None = None,
                 folder: str | None = None) -> None:
        self.started = started or datetime.now(UTC)
        self.recording_id = session_id(self.started, client_id)
        name = f"Maglev Studio session {self.started:%Y-%m-%d %H:%M:%S} UTC (browser {client_id})"
        self.recording = SessionRecording(name, self.recording_id, viewer=viewer, folder=folder)
        self.viewer = viewer
        self.failures = 0
        self._closed = False
        self._closing = threading.Lock()  # the closed check and the put are one step: nothing queued after the stop
        self._queue: queue.Queue = queue.Queue(maxsize=QUEUE_LENGTH)
        self._thread = threading.Thread(target=self._work, name=f"rerun-session-{client_id}", daemon=True)
        self._thread.start()

    @property
    def runs(self) -> int:
        """Runs written so far."""
        return len(self.recording.runs)

    def log(self, kind: str, *payload: Any) -> None:
        """Queue one finished run of ``kind`` (a key of :data:`WRITERS`) for writing."""
        if kind not in WRITERS:
            raise KeyError(f"unknown run kind {kind!r}")
        with self._closing:  # a put may wait for room (back-pressure); close() waits for it, then stops the thread
            if not self._closed:
                self._queue.put((kind, payload))

    def _work(self) -> None:
        while True:
            try:
                item = self._queue.get(timeout=LAYOUT_INTERVAL)
            except queue.Empty:
                self._quiet()
                continue
            try:
                if item is None:
                    return
                kind, payload = item
                WRITERS[kind](self.recording, *payload)
                if self._queue.empty():
                    self._quiet()
            except Exception:  # noqa: BLE001 - a run that cannot be logged must not stop the session
                self.failures += 1
                log.exception("could not log a %s run to the session recording", item[0] if item else "?")
            finally:
                self._queue.task_done()

    def _quiet(self) -> None:
        """Between runs: say what the viewer's server dropped, send the layout on the latest runs."""
        try:
            self.recording.note_dropped()
            self.recording.send_layout()
        except Exception:  # noqa: BLE001 - the next run tries again
            self.failures += 1
            log.exception("could not update the session recording's layout")

    def wait(self) -> None:
        """Block until every queued run is written."""
        self._queue.join()

    def export(self) -> bytes:
        """The ``.rrd`` bytes of the whole session (after the queued runs are written)."""
        self.wait()
        return self.recording.export()

    def export_name(self) -> str:
        return f"maglev-session-{self.started:%Y%m%d-%H%M%S}.rrd"

    def close(self) -> None:
        """Write what is queued, stop the thread, stop streaming and delete the session file."""
        with self._closing:
            if self._closed:
                return
            self._closed = True
            self._queue.put(None)  # after every queued run: each is written and marked done before the thread ends
        self._thread.join(timeout=30.0)
        self.recording.close()


# --------------------------------------------------------------------------- the runs


def _status(result: Any) -> str:
    status = getattr(result, "status", None)
    if status is not None:
        return str(getattr(status, "value", status))
    return "ok" if getattr(result, "success", True) else "failed"


def _gains(params) -> str:
    return f"kp = {fmt(params.kp)}, kd = {fmt(params.kd)}, C_L = {fmt(params.C_L)}, A0 = {fmt(params.A0)}"


def log_lift_curve(rec: SessionRecording, result, selected=None) -> None:
    """A traced amplitude-frequency curve (``app.panels.lift.LiftResult``); 3D: the picked solution."""
    curve, req = result.curve, result.request
    title = (f"Study A curve {fmt(req.fmin)}..{fmt(req.fmax)} Hz, {_gains(req.params)}: "
             f"{len(curve.points)} points, {_status(curve)}")
    notes = f"- force model `{req.force}`, {req.harmonics} harmonics\n- {curve.message}\n"
    if not curve.points:
        rec.log_table("A", "lift-curve", title, req.params, {}, index="point", notes=notes)
        return
    sol = selected if any(selected is p for p in curve.points) else curve.points[len(curve.points) // 2]
    notes += f"- the 3D view and time series show the solution at f = {fmt(sol.f)} Hz\n"
    rec.log_lift("lift-curve", title, sol, req.params, curve=curve, notes=notes)


def log_lift_check(rec: SessionRecording, solution, sim) -> None:
    """A periodic solution and its check by time integration."""
    periods = round(float(sim.t[-1]) * float(solution.f)) if np.size(sim.t) else 0
    title = (f"Study A solution at f = {fmt(solution.f)} Hz and its time integration "
             f"({periods} periods), {_gains(solution.params)}: {_status(sim)}")
    rec.log_lift("lift-check", title, solution, solution.params, sim=sim, notes=f"- {sim.message}\n")


def log_lift_sweep(rec: SessionRecording, curve) -> None:
    """A parameter curve at a fixed frequency; 3D: its middle solution."""
    if not curve.points:
        return
    sol = curve.points[len(curve.points) // 2]
    v = np.asarray(curve.values, dtype=float)
    title = (f"Study A parameter curve: {curve.parameter} {fmt(v.min())}..{fmt(v.max())} at f = {fmt(sol.f)} Hz: "
             f"{len(curve.points)} points, {_status(curve)}")
    notes = f"- {curve.message}\n- 3D and time series: the solution at {curve.parameter} = {fmt(v[len(v) // 2])}\n"
    rec.log_lift("lift-sweep", title, sol, sol.params, curve=curve, notes=notes)


def log_guideway_run(rec: SessionRecording, result) -> None:
    """A Study B analysis: the nonlinear run when the loop is stable, else its closed-loop poles."""
    params = getattr(result, "params", None) or result.request.params
    sim, loop = result.sim, result.loop
    K = np.asarray(getattr(getattr(result, "request", None), "K", None) if sim is None else sim.K, dtype=object)
    if sim is not None:
        title = f"Study B run {sim.scenario}, K = {fmt(sim.K)}: {_status(sim)}"
        rec.log_guideway("guideway-run", title, sim, params, notes=f"- {sim.message}\n")
        return
    poles = np.asarray(loop.poles, dtype=complex)
    title = f"Study B loop K = {fmt(K)}: unstable, not simulated"
    rec.log_table("B", "guideway-loop", title, params, {"Re [1/s]": poles.real, "Im [1/s]": poles.imag},
                  index="pole", notes="- the closed loop has a pole in the right half-plane; no run\n")


def log_guideway_sweep(rec: SessionRecording, sweep) -> None:
    """A gain sweep: the indices against the swept gain, as a table."""
    def filled(a):
        return np.ma.filled(np.ma.asarray(a, dtype=float), np.nan)

    cols = {f"{sweep.name} [-]": np.asarray(sweep.values, dtype=float), "alpha [m·s]": filled(sweep.alpha),
            "beta [m·s]": filled(sweep.beta), "gamma [m·s]": filled(sweep.gamma),
            "stable [1/0]": np.asarray(sweep.stable, dtype=float),
            "levitated [1/0]": np.asarray(sweep.levitated, dtype=float),
            "stability_margin [1/s]": np.asarray(sweep.stability_margin, dtype=float)}
    title = f"Study B gain sweep {sweep.name} over {len(sweep.values)} values, K = {fmt(sweep.K)}: {_status(sweep)}"
    rec.log_table("B", "guideway-sweep", title, getattr(sweep, "params", None), cols, index="sweep_point",
                  notes=f"- {sweep.message}\n- NaN: run not valid (unstable or levitation lost)\n")


def log_coupled_run(rec: SessionRecording, params, travel=None, sim=None) -> None:
    """A Study C run: ``travel`` (the vehicle crossing the spans) or ``sim`` (a time integration)."""
    result = travel if travel is not None else sim
    what = f"travel at {travel.v * 3.6:.4g} km/h" if travel is not None else "time integration"
    title = f"Study C {what} over {fmt(params.n_spans)} spans: {_status(result)}"
    rec.log_coupled("coupled-run", title, params, travel=travel, sim=sim,
                    notes=f"- {getattr(result, 'message', '')}\n")


def log_ride_run(rec: SessionRecording, params, result) -> None:
    """A ride-quality run (``maglev.studies.ride.RideResult``) at one speed."""
    title = (f"Ride at {result.v_kmh:.4g} km/h on {result.spectrum}, {result.method}, {result.guideway} guideway: "
             f"{_status(result)}")
    rec.log_ride("ride-run", title, params, result, notes=f"- {getattr(result, 'message', '')}\n")


#: the run kinds the panels log, and how each is written
WRITERS: dict[str, Callable[..., None]] = {
    "lift-curve": log_lift_curve,
    "lift-check": log_lift_check,
    "lift-sweep": log_lift_sweep,
    "guideway-run": log_guideway_run,
    "guideway-sweep": log_guideway_sweep,
    "coupled-run": log_coupled_run,
    "ride-run": log_ride_run,
}


# --------------------------------------------------------------------------- the dashboard side


def open_session_log(viewer: LiveViewer | None, client_id: int) -> SessionLog | NullLog:
    """A new session log streaming to ``viewer``, or :data:`NO_LOG` when rerun logging is off."""
    return SessionLog(viewer, client_id) if viewer is not None else NO_LOG


def wire_panels(session_log: SessionLog | NullLog, lift, guideway, coupled=None) -> None:
    """Hand the session log to the panels that log their finished runs, and listen for curves."""
    for panel in (lift.selection, lift.sweep, guideway, *(() if coupled is None else (coupled,))):
        panel.session_log = session_log
    if session_log.enabled:
        lift.curve.on_curve(lambda res: session_log.log("lift-curve", res, lift.selection.selected))


def add_controls(gui, session_log: SessionLog | NullLog, viewer: LiveViewer | None, send_file,
                 note: str | None) -> None:
    """The "Lab notebook (rerun)" folder: the viewer link and the session export, or why it is off."""
    with gui.add_folder("Lab notebook (rerun)", expand_by_default=False):
        if not session_log.enabled or viewer is None:
            why = note or "the dashboard was started with `--no-rerun`"
            gui.add_markdown(f"Rerun logging is **off**: {why}.")
            return
        gui.add_html(f'<a href="{viewer.web_url}" target="_blank" rel="noopener">Open the rerun viewer</a>'
                     f"<br><small>Every finished run is logged to this browser's recording "
                     f"<code>{session_log.recording_id}</code> (one recording per browser). The viewer keeps "
                     f"the newest {viewer.memory_limit} of all browsers' runs; older ones are dropped from it (its "
                     f"run log says which) and stay in the export, which keeps this browser's newest "
                     f"{2 * SEGMENT_BYTES // 2**20} MiB.</small>")
        button = gui.add_button("Export session (.rrd)",
                                hint="download every run of this session as one rerun recording")

        @button.on_click
        def _(_event) -> None:
            if send_file is not None:
                send_file(session_log.export_name(), session_log.export())
