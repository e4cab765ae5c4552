"""Where a session recording goes: its layout stream, its bounded file and its export with a footer.

Three pieces :class:`~maglev.recording.session.SessionRecording` is built on,
each working around a cost of rerun-sdk 0.47 that a long session would pay:

- :class:`LayoutStream`: ``rr.send_blueprint`` makes a new blueprint stream for
  every layout sent, and each one keeps two native threads and about 0.5 MiB
  for the life of the process (a session sending a layout every two seconds
  grew by 2 MiB per layout). One blueprint stream per session, reused for each
  new layout (a newer ``blueprint`` time wins) and renewed every
  :data:`LAYOUTS_PER_STREAM` layouts, keeps that flat; the web viewer follows
  each new layout (checked in a browser).
- :class:`SessionFile`: the session's recording stream and its file, written
  without rerun's footer (a footer-writing sink keeps an index of every chunk
  in memory, about 0.35 MiB per Study A run) in segments of at most
  :data:`SEGMENT_BYTES` or :data:`RUNS_PER_SEGMENT` runs, of which the newest
  two are kept: the file of one browser never exceeds twice that on disk,
  dropping its oldest runs whole. Each segment has its own recording stream
  (same recording id): a stream keeps about 1 KiB for every entity path it
  ever logged (a run has about twenty), which a new stream lets go.
- :func:`export_with_footer`: the download, a new ``.rrd`` with the segments'
  chunks, the layout and rerun's footer (``rerun rrd verify`` accepts it).
"""

from __future__ import annotations

import os
import tempfile
import warnings
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb
from rerun import bindings
from rerun.recording_stream import RecordingStream

#: layouts sent through one blueprint stream before it is renewed (a viewer connecting late
#: then still finds the stream's start in the server's buffer)
LAYOUTS_PER_STREAM = 50
#: bytes of one segment of a session file; the newest two segments are kept
SEGMENT_BYTES = 128 * 2**20
#: runs of one segment (and of one recording stream)
RUNS_PER_SEGMENT = 400


class LayoutStream:
    """One blueprint stream for one application id, reused for every layout (see the module docstring).

    Uses rerun's blueprint bindings directly (``rr.send_blueprint`` minus the
    new stream per call); :meth:`close` disconnects it, which ends its threads.
    """

    def __init__(self, application_id: str) -> None:
        self.application_id = application_id
        self.sent = 0  #: layouts sent through this object (all streams)
        self._stream: RecordingStream | None = None
        self._memory = None
        self._version = 0

    def send(self, blueprint: rrb.Blueprint, recording: rr.RecordingStream, *, make_active: bool = True,
             make_default: bool = True) -> None:
        """Send ``blueprint`` to ``recording`` as its active and default layout."""
        if self._stream is None or self._version >= LAYOUTS_PER_STREAM:
            self.close()
            self._stream = RecordingStream._from_native(bindings.new_blueprint(
                application_id=self.application_id, make_default=False, make_thread_default=False,
                default_enabled=True))
            self._memory = self._stream.memory_recording()
            self._version = 0
        self._stream.set_time("blueprint", sequence=self._version)
        blueprint.to_blueprint()._log_to_stream(self._stream)
        bindings.send_blueprint(self._memory.storage, make_active, make_default, recording=recording.to_native())
        self._version += 1
        self.sent += 1

    def close(self) -> None:
        """Disconnect the blueprint stream (its threads end); a later :meth:`send` starts a new one."""
        if self._stream is not None:
            self._stream.disconnect()
            self._stream = self._memory = None
            bindings.flush_and_cleanup_orphaned_recordings()


class SessionFile:
    """A session's recording stream and file: footer-less segments, the newest two kept.

    :attr:`rec` is the stream to log to (it streams to the current segment,
    and to the live viewer at ``grpc_url`` once :meth:`go_live` was called);
    :meth:`rotate` starts a new segment, with a new stream, when the current
    one is full and returns the first run no longer in the file (or ``None``).

    The live viewer gets nothing of a session before its first run: rerun's
    web viewer shows the newest recording it knows, so a recording holding
    only its name (every browser that connects has one at once, and has no
    run for as long as its first computation takes) would take the viewer's
    screen, "empty, no timeline", from the sessions that have runs.
    """

    def __init__(self, recording_id: str, name: str, grpc_url: str | None, folder: str | Path | None) -> None:
        self.recording_id = recording_id
        self.name = name
        self.grpc_url = grpc_url
        self.folder = folder
        self.live = False  #: streaming to the viewer (from the first run on, :meth:`go_live`)
        self.segments: list[tuple[Path, int]] = []  # (path, first run in it)
        self.first_run = 0  #: the oldest run still in the file
        self.rec: rr.RecordingStream | None = None
        self._closed_bytes = 0  # bytes of the segments finished so far (kept or deleted)
        self._open(0)

    def go_live(self) -> None:
        """Stream to the viewer from now on (call before the first run is logged): the segment written so
        far holds the recording's name only, and a new one, streamed to the viewer too, replaces it."""
        if self.live or self.grpc_url is None:
            return
        self.live = True
        empty, _ = self.segments[-1]
        self._open(self.segments[-1][1])
        self.segments = [seg for seg in self.segments if seg[0] != empty]
        self._closed_bytes -= empty.stat().st_size if empty.exists() else 0
        empty.unlink(missing_ok=True)

    def _open(self, first_run: int) -> None:
        fd, path = tempfile.mkstemp(prefix="maglev-session-", suffix=".rrd", dir=self.folder)
        os.close(fd)
        old = self.rec
        if old is not None:
            old.flush(timeout_sec=5.0)
            self._closed_bytes += self.path.stat().st_size
        # its own application id too: a rerun viewer keeps one layout per application,
        # so two sessions sharing one would switch each other's layout
        rec = rr.RecordingStream(self.recording_id, recording_id=self.recording_id, send_properties=False)
        sinks = [rr.FileSink(path, write_footer=False)]  # rerun's warning about it: maglev/recording/__init__.py
        if self.grpc_url is not None and self.live:
            sinks.insert(0, rr.GrpcSink(self.grpc_url))
        rec.set_sinks(*sinks)
        rec.set_log_tick_enabled(False)
        rec.set_log_time_enabled(False)
        rec.send_recording_name(self.name)  # each segment has its own copy
        self.rec = rec
        self.segments.append((Path(path), first_run))
        if old is not None:
            old.disconnect()
            bindings.flush_and_cleanup_orphaned_recordings()

    @property
    def path(self) -> Path:
        """The segment being written."""
        return self.segments[-1][0]

    def size(self) -> int:
        """Bytes in the kept segments."""
        return sum(p.stat().st_size for p, _ in self.segments if p.exists())

    def written(self) -> int:
        """Bytes written since the session began (all segments, the deleted ones too)."""
        return self._closed_bytes + self.path.stat().st_size

    def rotate(self, next_run: int) -> int | None:
        """Start a new segment at ``next_run`` if the current one holds :data:`SEGMENT_BYTES` or
        :data:`RUNS_PER_SEGMENT` runs; returns the first run still in the file when older ones left it."""
        if self.path.stat().st_size < SEGMENT_BYTES and next_run - self.segments[-1][1] < RUNS_PER_SEGMENT:
            return None
        self._open(next_run)
        if len(self.segments) <= 2:
            return None
        oldest, _ = self.segments.pop(0)
        oldest.unlink(missing_ok=True)
        self.first_run = self.segments[0][1]
        return self.first_run

    def close(self) -> None:
        """Stop streaming and delete the segments."""
        try:
            self.rec.flush(timeout_sec=5.0)
            self.rec.disconnect()
        finally:
            for p, _ in self.segments:
                p.unlink(missing_ok=True)


def export_with_footer(segments: list[Path], application_id: str, recording_id: str,
                       blueprint: rrb.Blueprint | None, folder: str | Path | None = None) -> bytes:
    """One ``.rrd`` with the chunks of ``segments`` (in order), ``blueprint`` and rerun's footer."""
    from rerun.chunk import RrdReader

    fd, path = tempfile.mkstemp(prefix="maglev-export-", suffix=".rrd", dir=folder)
    os.close(fd)
    out = rr.RecordingStream(application_id, recording_id=recording_id, send_properties=False)
    layout = LayoutStream(application_id)
    try:
        out.save(path)
        with warnings.catch_warnings():  # the segments have no footer: rerun scans them whole, and says so
            warnings.simplefilter("ignore")
            for seg in segments:
                if seg.exists() and seg.stat().st_size:
                    out.send_chunks(RrdReader(str(seg)).stream())
        if blueprint is not None:
            layout.send(blueprint, out)
        out.flush(timeout_sec=30.0)
        out.disconnect()  # closes the file sink, which writes the footer
        return Path(path).read_bytes()
    finally:
        layout.close()
        Path(path).unlink(missing_ok=True)
