"""Reading a recording back: one :class:`EntityData` per entity, as numpy arrays.

Uses rerun's own reader (:class:`rerun.chunk.RrdReader`); only the recording
store is read (the blueprint is a separate store in the same file).
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError


@dataclasses.dataclass
class EntityData:
    """What one entity holds in a recording, read back as numpy arrays.

    ``times`` maps each timeline name to its values (seconds for duration
    timelines, integers for sequences); ``components`` maps a component
    column name such as ``"Scalars:scalars"`` to one entry per row (a float
    array of shape (rows,) for single scalars, else a list of per-row arrays).
    ``static`` holds the static components the same way, with their last value
    (in a session recording, also what a run logged once at ``t = 0``).
    """

    path: str
    times: dict[str, np.ndarray]
    components: dict[str, Any]
    static: dict[str, Any]

    @property
    def rows(self) -> int:
        return max((len(v) for v in self.components.values()), default=0)

    def scalars(self) -> np.ndarray:
        """The logged scalar values (``Scalars:scalars``) as a float array."""
        return np.asarray(self.components["Scalars:scalars"], dtype=float)


def read_recording(source: str | Path | bytes) -> dict[str, EntityData]:
    """Read a recording (a path or ``.rrd`` bytes) back with :class:`rerun.chunk.RrdReader`.

    Returns one :class:`EntityData` per entity path (``"/series/gap/gap"``,
    ...), rows sorted by the timeline ``t`` (or ``point``, else the first by
    name). Only the recording store is read (the blueprint is a separate store
    in the same file).
    """
    temporal: dict[str, list] = {}
    static: dict[str, dict[str, Any]] = {}
    for ch in _chunks(source):
        rb = ch.to_record_batch()
        names = [n for n in rb.schema.names if n != "rerun.controls.RowId"]
        timelines = [n for n in names if ":" not in n]
        comps = [n for n in names if ":" in n]
        ent = str(ch.entity_path)
        if timelines and not _logged_as_static(rb, timelines):
            temporal.setdefault(ent, []).append(
                ({tl: _arrow_times(rb.column(tl)) for tl in timelines}, {c: _arrow_rows(rb.column(c)) for c in comps})
            )
        else:
            static.setdefault(ent, {}).update({c: _arrow_rows(rb.column(c))[-1] for c in comps})
    return {ent: _entity(ent, temporal.get(ent, []), static.get(ent, {}))
            for ent in sorted(set(temporal) | set(static))}


def _logged_as_static(rb, timelines: list[str]) -> bool:
    """A session run's would-be static data: one row at ``t = 0`` on the ``run`` timeline
    (see :class:`~maglev.recording.stream.Stream` ``droppable``); read back as static."""
    return set(timelines) == {"t", "run"} and rb.num_rows == 1 and _arrow_times(rb.column("t"))[0] == 0.0


def _chunks(source: str | Path | bytes) -> list:
    """The chunks of a recording file or of ``.rrd`` bytes (through a temporary file)."""
    from rerun.chunk import RrdReader

    tmp = None
    if isinstance(source, (bytes, bytearray)):
        fd, tmp = tempfile.mkstemp(suffix=".rrd")
        with os.fdopen(fd, "wb") as fh:
            fh.write(bytes(source))
        path = tmp
    else:
        path = str(source)
        if not Path(path).is_file():
            raise ParameterError(f"recording {path!r} does not exist")
    try:
        return list(RrdReader(path).stream().to_chunks())
    except Exception as exc:  # rerun raises its own error types
        raise ParameterError(f"cannot read recording {str(source)[:80]!r}: {exc}") from None
    finally:
        if tmp is not None:
            os.unlink(tmp)


def _entity(ent: str, parts: list, static: dict[str, Any]) -> EntityData:
    """One entity from its temporal chunks (timelines, components), rows in time order."""
    times: dict[str, list] = {}
    comps: dict[str, list] = {}
    for tl_map, comp_map in parts:
        for k, v in tl_map.items():
            times.setdefault(k, []).append(v)
        for k, v in comp_map.items():
            comps.setdefault(k, []).append(v)
    tarr = {k: np.concatenate(v) for k, v in times.items()}
    carr: dict[str, Any] = {k: [x for part in v for x in part] for k, v in comps.items()}
    if tarr:
        first = next((k for k in ("t", "point") if k in tarr), sorted(tarr)[0])
        order = np.argsort(tarr[first], kind="stable")
        tarr = {k: v[order] for k, v in tarr.items()}
        carr = {k: [v[i] for i in order] if len(v) == len(order) else v for k, v in carr.items()}
    for k, v in list(carr.items()):
        if v and all(isinstance(x, np.ndarray) and x.shape == (1,) for x in v):
            carr[k] = np.array([x[0] for x in v])
    return EntityData(ent, tarr, carr, static)


def _arrow_times(col) -> np.ndarray:
    import pyarrow as pa

    if pa.types.is_duration(col.type) or pa.types.is_timestamp(col.type):
        unit = col.type.unit
        scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[unit]
        return col.cast(pa.int64()).to_numpy(zero_copy_only=False).astype(float) * scale
    return col.to_numpy(zero_copy_only=False)


def _arrow_rows(col) -> list:
    rows = []
    for v in col.to_pylist():
        if v is None:
            rows.append(None)
            continue
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            arr = np.asarray(v, dtype=object)
        rows.append(arr)
    return rows
