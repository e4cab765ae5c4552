"""A session recording: many runs in one rerun recording, streamed live and kept in a file.

:class:`SessionRecording` is one recording (one recording id) holding every
run of an exploration below ``/runs/{n}/...``: each run is logged with the
study writers (:func:`~maglev.recording.lift.write_lift`,
:func:`~maglev.recording.guideway.write_guideway`,
:func:`~maglev.recording.coupled.write_coupled`) below its own prefix, on
its own ``t`` timeline, and what the writers would log as static is logged
at ``t = 0`` on the ``run`` sequence timeline (``run = n``), so that a
server's memory limit can drop the oldest runs whole. ``/session/runs`` is a
text log with one line per run on the ``run`` timeline. :meth:`SessionRecording.send_layout`
sends the layout again after new runs (at most every :data:`LAYOUT_INTERVAL`
seconds): its first tab shows the latest run, the second overlays the runs'
time series to compare them.

The recording streams to a live viewer (:func:`~maglev.recording.live.serve_viewer`)
when given one, and always to a file (:class:`~maglev.recording.session_io.SessionFile`);
:meth:`SessionRecording.export` returns the session as one ``.rrd`` with rerun's
footer (the session download). Every method takes the recording's lock, so a
run being written, a layout and an export never interleave.

**Memory.** What a session costs stays bounded however long it runs: the live
viewer's server keeps at most its memory limit of all sessions' runs together
(oldest dropped first; static data, which rerun never drops, is not logged);
the session's own recording keeps no index of its chunks and one reused
layout stream (:mod:`~maglev.recording.session_io`), and its file on disk keeps
the newest two segments of :data:`~maglev.recording.session_io.SEGMENT_BYTES`.
When the server's limit or the file's pushes runs out, the session says which
in its run log (``/session/runs``, level WARN), so the viewer shows what was
dropped (:attr:`SessionRecording.dropped_live`, :attr:`SessionRecording.dropped_file`).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .coupled import coupled_blueprint, write_coupled
from .guideway import guideway_blueprint, write_guideway
from .lift import curve_timeline, lift_blueprint, write_lift
from .params import fmt, log_parameters
from .session_io import SEGMENT_BYTES, LayoutStream, SessionFile, export_with_footer
from .stream import Stream

if TYPE_CHECKING:
    from .live import LiveViewer

#: runs overlaid in the layout's "compare" tab (the newest ones)
COMPARE_RUNS = 12
#: least seconds between two layouts sent (runs finishing faster share one)
LAYOUT_INTERVAL = 2.0
#: encoded bytes of the layouts one session sends at most: rerun's server keeps every layout for good (its
#: memory limit drops only logged data), at about 2.3 times its encoded size; a layout here is ~40 kB, so
#: this is about 300 layouts (ten minutes of runs without a pause) and ~28 MiB of the server per browser
LAYOUT_BUDGET = 12 * 2**20


@dataclass(frozen=True)
class RunEntry:
    """One logged run: its number, study (``"A"``, ``"B"``, ``"C"``), kind, title and layout."""

    n: int
    study: str
    kind: str
    title: str
    layout: Callable[[str], rrb.Blueprint | rrb.Container]
    compared: tuple[str, ...] = ()  #: the names logged below ``/runs/{n}/compare``

    @property
    def root(self) -> str:
        return f"runs/{self.n}"


class SessionRecording:
    """One exploration as one recording: ``/runs/0``, ``/runs/1``, ... (see the module docstring)."""

    def __init__(self, name: str, recording_id: str, *, viewer: LiveViewer | None = None,
                 folder: str | Path | None = None) -> None:
        self.name = name
        self.recording_id = recording_id
        self.viewer = viewer
        self.folder = folder
        self.runs: list[RunEntry] = []
        self.dropped_live: list[int] = []  #: runs the live viewer's server no longer holds (estimated)
        self.dropped_file: list[int] = []  #: runs no longer in the session file (nor in its export)
        self._layout_due = False
        self._layout_time = -float("inf")
        self._lock = threading.RLock()
        self._written = 0  # bytes the file had at the last run reported to the viewer's ledger
        self.file = SessionFile(recording_id, name, viewer.grpc_url if viewer is not None else None, folder)
        self._layouts = LayoutStream(recording_id)
        self.layout_bytes = 0  #: bytes of the layouts sent so far (rerun keeps every one: see LAYOUT_BUDGET)

    @property
    def rec(self) -> rr.RecordingStream:
        """The recording stream of the current file segment."""
        return self.file.rec

    @property
    def path(self) -> Path:
        """The session file being written (a segment of :attr:`file`)."""
        return self.file.path

    @property
    def layouts_sent(self) -> int:
        return self._layouts.sent

    # -- runs ----------------------------------------------------------------------
    def _run(self, study: str, kind: str, title: str, layout, write: Callable[[Stream], None],
             notes: str, compared: dict[str, tuple[np.ndarray, np.ndarray]] | None = None) -> RunEntry:
        """Log one run below ``/runs/{n}`` with ``write(stream)``, its compared series, its notes and its
        line in the run log."""
        with self._lock:
            n = len(self.runs)
            self.file.go_live()  # the viewer sees this session from its first run on (SessionFile)
            self.rec.set_time("t", duration=0.0)
            self.rec.set_time("run", sequence=n)
            out = Stream(self.rec, f"runs/{n}", droppable=True)
            try:
                write(out)
                entry = RunEntry(n, study, kind, title, layout, log_compared(out, n, compared or {}))
                out.text("info/run", f"# Run {entry.n}: {entry.title}\n\n{notes}")
                self.rec.send_columns("session/runs", indexes=[rr.TimeColumn("run", sequence=[entry.n])],
                                      columns=rr.TextLog.columns(text=[f"run {entry.n}: {entry.title}"]))
            finally:
                self.rec.reset_time()
            self.runs.append(entry)
            self._layout_due = True
            self._account(entry.n)
            return entry

    def _flushed_bytes(self) -> int:
        self.rec.flush(timeout_sec=5.0)
        return self.file.written()

    def _account(self, n: int) -> None:
        """Report run ``n``'s bytes to the viewer's ledger; start a new file segment when one is full."""
        written = self._flushed_bytes()
        if self.viewer is not None:
            self.viewer.ledger.add(self.recording_id, n, max(written - self._written, 0))
        self._written = written
        first = self.file.rotate(n + 1)
        if first is not None:
            self.dropped_file = list(range(first))
            self._note(f"runs {_ranges(self.dropped_file)} are no longer in this session's file nor in its "
                       f"export: it keeps its newest two segments (at most {2 * SEGMENT_BYTES / 2**20:.0f} MiB)", n)
        self._written = self.file.written()

    def note_dropped(self) -> None:
        """Say in the run log which runs the live viewer's server has dropped since the last call."""
        with self._lock:
            if self.viewer is None or not self.runs:
                return
            new = self.viewer.ledger.take_dropped(self.recording_id)
            if not new:
                return
            self.dropped_live += new
            self._note(f"runs {_ranges(self.dropped_live)} were dropped from the live viewer: its server keeps "
                       f"the newest {self.viewer.memory_limit} of all browsers' runs"
                       + ("" if self.dropped_file else "; the session export (.rrd) still has them"),
                       self.runs[-1].n)

    def _note(self, text: str, n: int) -> None:
        self.rec.send_columns("session/runs", indexes=[rr.TimeColumn("run", sequence=[n])],
                              columns=rr.TextLog.columns(text=[text], level=["WARN"]))

    def send_layout(self, *, now: bool = False) -> bool:
        """Send the layout on the latest run, if a run came since the last one; returns whether it was sent.

        Sent at most every :data:`LAYOUT_INTERVAL` seconds (``now=True``: at
        once), through the session's one reused layout stream, until the
        session's layouts reach :data:`LAYOUT_BUDGET` bytes; the viewer then
        keeps the last layout, and the run log says so.
        """
        with self._lock:
            if not self._layout_due or self.layout_bytes >= LAYOUT_BUDGET:
                return False
            if not now and time.monotonic() - self._layout_time < LAYOUT_INTERVAL:
                return False
            before = self._flushed_bytes()
            self._layouts.send(self.blueprint(), self.rec)
            self.layout_bytes += self._flushed_bytes() - before
            self._written = self.file.written()
            if self.layout_bytes >= LAYOUT_BUDGET:
                self._note(f"the layout no longer follows new runs: this browser's layouts reached their "
                           f"{LAYOUT_BUDGET / 2**20:.0f} MiB (rerun keeps every layout it is sent); every run is "
                           f"still logged below /runs and listed in the all-runs tab", self.runs[-1].n)
            self._layout_due = False
            self._layout_time = time.monotonic()
            return True

    def log_lift(self, kind: str, title: str, solution, params, *, curve=None, sim=None, notes: str = "") -> RunEntry:
        """A Study A run: a curve (with the solution it shows in 3D) or a solution and its time integration."""
        timeline = curve_timeline(curve.parameter) if curve is not None and len(curve.values) else None
        t = np.linspace(0.0, 2.0 * float(solution.period), 2 * 100)
        compared = {"periodic_s": (t, solution.displacement(t)[2])}
        if sim is not None:
            compared["simulation_s"] = (sim.t, sim.q[2])
        return self._run("A", kind, title, lambda root: lift_blueprint(timeline, root=root),
                         lambda out: write_lift(out, solution, params, curve=curve if timeline else None, sim=sim),
                         notes, compared)

    def log_guideway(self, kind: str, title: str, sim, params, *, notes: str = "") -> RunEntry:
        """A Study B nonlinear closed-loop run."""
        return self._run("B", kind, title, lambda root: guideway_blueprint(root=root),
                         lambda out: write_guideway(out, sim, params), notes,
                         {"gap": (sim.t, sim.gap), "current": (sim.t, sim.current)})

    def log_coupled(self, kind: str, title: str, params, *, travel=None, sim=None, notes: str = "") -> RunEntry:
        """A Study C run: a vehicle travelling over the spans, or a time integration at one point."""
        run = travel if travel is not None else sim
        return self._run("C", kind, title, lambda root: coupled_blueprint(root=root),
                         lambda out: write_coupled(out, params, travel=travel, sim=sim), notes,
                         {"gap_s": (run.t, run.gap)} if run is not None else None)

    def log_ride(self, kind: str, title: str, params, result, *, notes: str = "") -> RunEntry:
        """A ride-quality run: its indices, PSDs and (Monte Carlo) its first sample's time histories."""
        from .ride import ride_blueprint, write_ride

        s = result.series
        return self._run("R", kind, title, lambda root: ride_blueprint(root=root),
                         lambda out: write_ride(out, params, result), notes,
                         {"acc_car": (s.t, s.acc)} if s is not None else None)

    def log_table(self, study: str, kind: str, title: str, params, columns: dict[str, np.ndarray],
                  *, index: str, notes: str = "") -> RunEntry:
        """A run that is a table (a gain sweep, an unstable loop): its columns over the sequence ``index``.

        ``columns`` maps ``"name [unit]"`` to one value per row; each becomes
        ``/runs/{n}/table/{name}`` over the timeline ``index``, and the whole
        table is also a Markdown document (``/runs/{n}/info/table``).
        """
        def write(out: Stream) -> None:
            rows = max((np.size(v) for v in columns.values()), default=0)
            idx = [rr.TimeColumn(index, sequence=np.arange(rows, dtype=np.int64))]
            for label, values in columns.items():
                name = label.split(" [", 1)[0]
                out.columns(f"table/{name}", idx, rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
                out.static(f"table/{name}", rr.SeriesPoints(names=label, marker_sizes=[3.0]))
            out.text("info/table", markdown_table(columns))
            if params is not None:
                log_parameters(out, params)

        return self._run(study, kind, title, _table_layout, write, notes)

    # -- layout --------------------------------------------------------------------
    def blueprint(self) -> rrb.Blueprint:
        """Tab 1: the latest run; tab 2: the newest runs' series overlaid; tab 3: the run list."""
        if not self.runs:
            return rrb.Blueprint(rrb.TextLogView(origin="/session/runs", name="runs"), collapse_panels=False)
        last = self.runs[-1]
        latest = last.layout(last.root)
        latest = latest.root_container if isinstance(latest, rrb.Blueprint) else latest
        gone = set(self.dropped_live) | set(self.dropped_file)
        kept = [r for r in self.runs if r.n not in gone]
        tabs = rrb.Tabs(rrb.Vertical(latest, name=f"latest: run {last.n}"), compare_view(kept),
                        rrb.TextLogView(origin="/session/runs", name="all runs"), active_tab=0)
        return rrb.Blueprint(tabs, rrb.TimePanel(timeline="t"), collapse_panels=False)

    # -- the file ------------------------------------------------------------------
    def export(self) -> bytes:
        """The session so far (the runs still in its file) as one ``.rrd`` with rerun's footer."""
        with self._lock:
            self.send_layout(now=True)
            self.rec.flush(timeout_sec=30.0)
            return export_with_footer([p for p, _ in self.file.segments], self.recording_id, self.recording_id,
                                      self.blueprint(), self.folder)

    def close(self) -> None:
        """Stop streaming, end the layout stream and delete the session file."""
        with self._lock:
            try:
                self._layouts.close()
            finally:
                self.file.close()
                if self.viewer is not None:
                    self.viewer.ledger.take_dropped(self.recording_id)  # nobody left to tell


def _table_layout(root: str) -> rrb.Container:
    return rrb.Horizontal(
        rrb.TimeSeriesView(origin=f"/{root}/table", name="table columns (select the table's timeline)"),
        rrb.Tabs(rrb.TextDocumentView(origin=f"/{root}/info/table", name="table"),
                 rrb.TextDocumentView(origin=f"/{root}/info/run", name="run"),
                 rrb.TextDocumentView(origin=f"/{root}/info/parameters", name="parameters")),
    )


#: the series each study's runs are compared on: (name below ``/runs/{n}/compare``, view title)
COMPARED = {
    "A": (("periodic_s", "Study A: magnet s, periodic solutions [m]"),
          ("simulation_s", "Study A: magnet s, time integrations [m]")),
    "B": (("gap", "Study B: air gap [m]"), ("current", "Study B: coil current [A]")),
    "C": (("gap_s", "Study C: gap change s [m]"),),
    "R": (("acc_car", "Ride: car-body acceleration [m/s^2]"),),
}
#: samples of a compared series (min-max decimated)
COMPARE_POINTS = 400


#: line colours of the compared runs (the newest last), cycled
PALETTE = ((31, 111, 209), (200, 60, 50), (40, 150, 80), (235, 160, 40), (120, 60, 160), (20, 160, 170),
           (190, 90, 150), (110, 110, 110))


def compare_view(runs: list[RunEntry]) -> rrb.Container:
    """The newest :data:`COMPARE_RUNS` runs' series overlaid, one view per compared series.

    Each run logs its compared series once more below ``/runs/{n}/compare``
    (decimated, its line named ``run n`` in its own colour, see
    :func:`log_compared`), so the view needs no per-run overrides: a layout
    with them was four times as large, and rerun keeps every layout sent.
    """
    views = []
    for study, series in COMPARED.items():
        mine = [r for r in runs if r.study == study][-COMPARE_RUNS:]
        for name, title in series:
            paths = [f"/runs/{r.n}/compare/{name}" for r in mine if name in r.compared]
            if paths:
                views.append(rrb.TimeSeriesView(origin="/runs", name=title, contents=[f"+ {p}" for p in paths]))
    return rrb.Vertical(*views, name="compare runs") if views else rrb.Vertical(
        rrb.TextLogView(origin="/session/runs", name="runs"), name="compare runs")


def log_compared(out: Stream, n: int, series: dict[str, tuple[np.ndarray, np.ndarray]]) -> tuple[str, ...]:
    """Log ``series`` (name: ``(t, y)``) below ``compare/`` of run ``n``'s stream; returns the names logged."""
    color = PALETTE[n % len(PALETTE)]
    for name, (t, y) in series.items():
        t, y = _decimate(np.asarray(t, dtype=float), np.asarray(y, dtype=float), COMPARE_POINTS)
        out.series(f"compare/{name}", t, y, f"run {n}", color)
    return tuple(series)


def _decimate(t: np.ndarray, y: np.ndarray, points: int) -> tuple[np.ndarray, np.ndarray]:
    """At most ``points`` samples, each bucket's minimum and maximum kept in time order."""
    if t.size <= points:
        return t, y
    edges = np.linspace(0, t.size, points // 2 + 1).astype(int)
    idx = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if b > a:
            lo, hi = a + int(np.argmin(y[a:b])), a + int(np.argmax(y[a:b]))
            idx += sorted({lo, hi})
    return t[idx], y[idx]


def markdown_table(columns: dict[str, np.ndarray]) -> str:
    """``columns`` as a Markdown table (one row per value)."""
    names = list(columns)
    rows = max((np.size(v) for v in columns.values()), default=0)
    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    for i in range(rows):
        lines.append("| " + " | ".join(fmt(np.asarray(columns[n], dtype=float).reshape(-1)[i]) for n in names) + " |")
    return "\n".join(lines) + "\n"


def _ranges(runs: list[int]) -> str:
    """``[0, 1, 2, 5]`` as ``"0-2, 5"``."""
    out, start = [], None
    for i, n in enumerate(runs):
        if start is None:
            start = n
        if i + 1 == len(runs) or runs[i + 1] != n + 1:
            out.append(f"{start}" if start == n else f"{start}-{n}")
            start = None
    return ", ".join(out)
