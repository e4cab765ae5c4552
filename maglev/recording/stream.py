"""The stream helper: where a writer logs, and the bytes of a finished recording.

A writer never creates its own stream: it is handed a :class:`Stream`, a
rerun :class:`~rerun.RecordingStream` plus an entity path prefix, and logs
every entity below that prefix. :class:`MemoryRecording` is one private
recording held in memory (a file, a download); a live session can hand the
same writers ``Stream(session_rec, "runs/3")`` to log one run among many.

Every entity is logged with explicit time columns (``send_columns``) or as
static data, never through the global stream, so recordings built in
several threads at once do not mix.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr

from ..errors import ParameterError

#: the magic bytes every rerun recording starts with
RRD_MAGIC = b"RRF2"


def time_column(t: np.ndarray, name: str = "t") -> rr.TimeColumn:
    """A duration timeline in seconds."""
    return rr.TimeColumn(name, duration=np.asarray(t, dtype=float))


def root_path(prefix: str) -> str:
    """The absolute entity path of a prefix, for blueprint origins: ``"runs/3"`` -> ``"/runs/3"``, ``""`` -> ``""``."""
    prefix = prefix.strip("/")
    return f"/{prefix}" if prefix else ""


@dataclass(frozen=True)
class Stream:
    """A recording stream and the entity path prefix a writer logs under (``""``: the root).

    ``droppable=True`` logs what a writer calls static (styles, boxes at rest,
    parameters, notes) at the stream's current time instead (a live session
    sets ``t = 0`` and ``run = n``): rerun never drops static data, so in a
    long session only temporal data lets the server's memory limit drop the
    oldest runs whole.
    """

    rec: rr.RecordingStream
    prefix: str = ""
    droppable: bool = False

    def path(self, entity: str) -> str:
        """The full entity path of ``entity`` below :attr:`prefix`."""
        entity = entity.strip("/")
        return f"{self.prefix.strip('/')}/{entity}" if self.prefix.strip("/") else entity

    def at(self, prefix: str) -> Stream:
        """The same stream with ``prefix`` appended to the entity path prefix."""
        return Stream(self.rec, self.path(prefix), self.droppable)

    def static(self, entity: str, *archetypes) -> None:
        self.rec.log(self.path(entity), *archetypes, static=not self.droppable)

    def columns(self, entity: str, indexes: list, columns) -> None:
        self.rec.send_columns(self.path(entity), indexes=indexes, columns=columns)

    def series(self, entity: str, t: np.ndarray, y: np.ndarray, label: str,
               color: tuple[int, int, int] | None = None) -> None:
        """A scalar time series on the timeline ``t`` with a named (and coloured) line style."""
        y = np.asarray(y, dtype=float)
        if y.shape != np.shape(t):
            raise ParameterError(f"{entity}: {y.size} values for {np.size(t)} time samples")
        self.columns(entity, [time_column(t)], rr.Scalars.columns(scalars=y))
        style = rr.SeriesLines(names=label, colors=[color]) if color else rr.SeriesLines(names=label)
        self.static(entity, style)

    def text(self, entity: str, text: str, *, markdown: bool = True) -> None:
        media = rr.MediaType.MARKDOWN if markdown else rr.MediaType.TEXT
        self.static(entity, rr.TextDocument(text, media_type=media))


class MemoryRecording:
    """One private :class:`rerun.RecordingStream` whose bytes are kept in memory.

    ``stream`` is the root :class:`Stream` to hand to the writers;
    :meth:`bytes` flushes and returns the ``.rrd`` bytes (for a file or a
    download).
    """

    def __init__(self, app_id: str, name: str) -> None:
        self.rec = rr.RecordingStream(app_id, recording_id=uuid.uuid4(), send_properties=False)
        self._binary = self.rec.binary_stream()
        self.rec.send_recording_name(name)
        self.stream = Stream(self.rec)

    def blueprint(self, blueprint) -> None:
        """Make ``blueprint`` the recording's active and default layout."""
        self.rec.send_blueprint(blueprint, make_active=True, make_default=True)

    def bytes(self) -> bytes:
        data = self._binary.read(flush=True)
        return b"" if data is None else bytes(data)


def save_recording(data: bytes, path: str | Path) -> Path:
    """Write ``.rrd`` bytes to ``path`` (parent folders must exist); returns the path."""
    if not isinstance(data, (bytes, bytearray)) or bytes(data[:4]) != RRD_MAGIC:
        raise ParameterError("save_recording expects the bytes of a rerun recording (starting with RRF2)")
    p = Path(path)
    if p.is_dir():
        raise ParameterError(f"{str(p)!r} is a folder, not a file name")
    if not p.parent.exists():
        raise ParameterError(f"folder {str(p.parent)!r} does not exist")
    p.write_bytes(bytes(data))
    return p
