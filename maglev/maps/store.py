"""The map as an ``xarray.Dataset`` and its Zarr store.

Layout (Zarr format 2, readable by zarr-python 2 and 3, xarray, and pandas
through xarray)::

    STORE/
      <axis>      one coordinate per grid axis (units, origin, long_name)
      <metric>    float64 over the grid axes, NaN until the cell is computed
      status      string code per cell ("" = not computed yet; else a maglev Status value)
      seconds     compute time of each cell [s] (diagnostic; not a metric)
      attrs       maglev_map (JSON: study, axes, parameters, settings, metrics),
                  parameter provenance (JSON), title, format version

Finished cells are written in place, ``FLUSH_SECONDS`` after they finish, or
later when a write is costly (the store takes at most ``FLUSH_SHARE`` of the
client's time), and at once when the run ends or is stopped, metrics first and
``status`` last, each Zarr chunk by an atomic file replace: a cell counts as
done once its status is written, so an interrupted run leaves a store whose
finished cells are complete and whose other cells are empty.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import MaglevError
from ..status import Status, good_cells
from .grid import block_shape
from .spec import MapSpec

FORMAT = "maglev-map/1"


class StoreError(MaglevError, ValueError):
    """A map store that cannot be used: missing, not a map store, or holding a different map."""


STATUS_DTYPE = "<U16"
#: Cells per Zarr chunk (the write unit; a task writes a part of one chunk).
STORE_CHUNK_CELLS = 4096


def _status_meanings() -> str:
    return " ".join(s.value for s in Status)


def empty_buffers(spec: MapSpec) -> dict[str, np.ndarray]:
    """In-memory arrays of a map with no cell computed."""
    shape = spec.grid.shape
    out = {m: np.full(shape, math.nan) for m in spec.metrics}
    out["seconds"] = np.full(shape, math.nan)
    out["status"] = np.full(shape, "", dtype=STATUS_DTYPE)
    return out


def to_dataset(spec: MapSpec, buffers: dict[str, np.ndarray]):
    """The labelled map: dims = grid axes, one variable per metric, ``status`` per cell."""
    import xarray as xr

    study = spec.definition
    dims = spec.grid.names
    coords = {a.name: (a.name, np.asarray(a.values, float), study.axis_attrs(a.name)) for a in spec.grid.axes}
    units = {m.name: m for m in study.metrics}
    data = {}
    for m in spec.metrics:
        data[m] = (dims, buffers[m], {"units": units[m].unit, "long_name": units[m].long_name})
    data["status"] = (dims, buffers["status"], {
        "long_name": "cell status code; empty = not computed yet",
        "flag_meanings": _status_meanings()})
    data["seconds"] = (dims, buffers["seconds"], {"units": "s", "long_name": "compute time of the cell"})
    info = spec.params.info()
    provenance = {n: {"value": getattr(spec.params, n), "unit": i.unit, "origin": i.origin, "source": i.source}
                  for n, i in info.items()}
    attrs = {
        "title": study.title,
        "format": FORMAT,
        "study": spec.study,
        "maglev_map": json.dumps(spec.identity()),
        "parameters": json.dumps(provenance),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def read_identity(path: str | Path, advice: str = "choose another --out or remove it") -> dict | None:
    """The map identity stored at ``path``; None if nothing is there.

    Raises :class:`StoreError` if ``path`` exists but is not a map store (``advice`` ends the message: what
    to do instead, which depends on whether a map is to be written or read).
    """
    p = Path(path)
    if not p.exists():
        return None
    try:
        import zarr

        attrs = dict(zarr.open_group(str(p), mode="r").attrs)
        return json.loads(attrs["maglev_map"])
    except Exception:  # noqa: BLE001 - anything unreadable is "not a map store"
        raise StoreError(f"{str(p)!r} exists and is not a maglev map store; {advice}") from None


def identity_difference(stored: dict, wanted: dict) -> str | None:
    """None when a stored map is the same map; else what differs (one phrase)."""
    for key in ("study", "axes", "parameters", "settings", "metrics"):
        if json.loads(json.dumps(stored.get(key))) != json.loads(json.dumps(wanted.get(key))):
            if key == "parameters":
                diff = [k for k in wanted[key] if stored[key].get(k) != wanted[key][k]]
                return f"fixed parameters differ ({', '.join(diff) or 'names'})"
            return f"its {key} differ" if key.endswith("s") else f"its {key} differs"
    return None


def create_store(spec: MapSpec, path: str | Path, buffers: dict[str, np.ndarray]) -> None:
    """Write a new store (replacing a map store already at ``path``)."""
    ds = to_dataset(spec, buffers)
    chunks = block_shape(spec.grid.shape, STORE_CHUNK_CELLS)
    enc = {v: {"chunks": chunks} for v in ds.data_vars}
    ds.to_zarr(str(path), mode="w", zarr_format=2, encoding=enc, consolidated=True)


def load_buffers(spec: MapSpec, path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of an existing store of this map (for resuming)."""
    import zarr

    g = zarr.open_group(str(path), mode="r")
    out = empty_buffers(spec)
    for name in out:
        out[name][...] = g[name][...]
    return out


class StoreWriter:
    """Writes finished cells of the in-memory buffers into an open store, a whole Zarr chunk at a time.

    :meth:`mark` records the cells that finished; :meth:`flush` writes every
    chunk holding one of them (metrics first, ``status`` last), each a full
    chunk (no read-modify-write), each by an atomic file replace.
    """

    def __init__(self, path: str | Path, names: tuple[str, ...]):
        import zarr

        group = zarr.open_group(str(path), mode="r+")
        order = tuple(n for n in names if n != "status") + ("status",)  # status last
        self.arrays = [(n, group[n]) for n in order]
        self.chunks = tuple(self.arrays[0][1].chunks)
        self.dirty: set[tuple[int, ...]] = set()

    def mark(self, index: tuple[int, ...]) -> None:
        self.dirty.add(tuple(int(i) // c for i, c in zip(index, self.chunks, strict=True)))

    def flush(self, buffers: dict[str, np.ndarray]) -> None:
        regions = [tuple(slice(k * c, (k + 1) * c) for k, c in zip(ck, self.chunks, strict=True))
                   for ck in sorted(self.dirty)]
        for name, arr in self.arrays:
            for region in regions:
                arr[region] = buffers[name][region]
        self.dirty.clear()


def open_map(path: str | Path):
    """The map stored at ``path`` as a loaded ``xarray.Dataset``."""
    import xarray as xr

    if read_identity(path, advice="give the folder a map run wrote (its --out)") is None:
        raise StoreError(f"no map store at {str(path)!r}")
    with xr.open_zarr(str(path)) as ds:
        return ds.load()


def flat_csv(ds) -> str:
    """One row per cell: the axis values, every metric, ``status`` and ``seconds`` (headers carry units)."""
    import csv
    import io

    dims = list(ds.status.dims)
    names = [n for n in ds.data_vars if n != "status"] + ["status"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")

    def head(name: str) -> str:
        unit = ds[name].attrs.get("units", "")
        return f"{name} [{unit}]" if unit and unit != "-" else name

    w.writerow([head(d) for d in dims] + [head(n) for n in names])
    arrays = [ds[n].values for n in names]
    for index in np.ndindex(*ds.status.shape):
        row = [f"{float(ds[d].values[i]):.10g}" for d, i in zip(dims, index, strict=True)]
        for n, a in zip(names, arrays, strict=True):
            row.append(str(a[index]) if n == "status" else f"{float(a[index]):.10g}")
        w.writerow(row)
    return buf.getvalue()


def summarise(ds) -> dict:
    """Axes, cell counts by status, and each metric's range over the good cells (plain data)."""
    status = ds.status.values
    codes, counts = np.unique(status, return_counts=True)
    good = good_cells(status)
    metrics = {}
    for n in ds.data_vars:
        if n in ("status", "seconds"):
            continue
        v = ds[n].values[good]
        v = v[np.isfinite(v)]
        metrics[n] = {"units": ds[n].attrs.get("units", ""), "min": float(v.min()) if v.size else None,
                      "max": float(v.max()) if v.size else None}
    return {
        "study": ds.attrs.get("study"),
        "title": ds.attrs.get("title"),
        "axes": [{"name": d, "size": int(ds.sizes[d]), "min": float(ds[d].min()), "max": float(ds[d].max()),
                  "units": ds[d].attrs.get("units", "")} for d in ds.status.dims],
        "cells_total": int(status.size),
        "cells_done": int(np.count_nonzero(status != "")),
        "status_counts": {(str(c) or "not computed"): int(k) for c, k in zip(codes, counts, strict=True)},
        "metrics": metrics,
    }
