"""A map's full description (:class:`MapSpec`), its checks, and the task a worker runs.

:func:`make_spec` checks everything a map needs before any work starts
(unknown study, axis, setting or metric names; non-physical axis values; the
grid size limit) and raises :class:`~maglev.errors.ParameterError` with one
line. :func:`compute_chunk` is the function sent to the Dask workers: it is
module-level (workers import it), takes plain data and computes a list of
neighbouring cells one after the other.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import MaglevError, ParameterError
from ..parameters import ParameterSet, with_overrides
from ..status import Status
from .grid import DEFAULT_MAX_CELLS, Grid, make_grid, parse_axis
from .registry import get_study
from .studies import MapStudy, status_of_error


@dataclass(frozen=True)
class MapSpec:
    """Study, grid, fixed parameters, run settings and the metrics kept per cell."""

    study: str
    grid: Grid
    params: ParameterSet
    settings: dict
    metrics: tuple[str, ...]

    @property
    def definition(self) -> MapStudy:
        return get_study(self.study)

    def identity(self) -> dict[str, Any]:
        """What a store must hold to be resumed by this map (plain JSON data)."""
        return {
            "study": self.study,
            "axes": [{"name": a.name, "values": list(a.values)} for a in self.grid.axes],
            "parameters": self.params.as_dict(),
            "settings": self.settings,
            "metrics": list(self.metrics),
        }


def _check_axes(study: MapStudy, grid: Grid, base: ParameterSet) -> None:
    known = study.axis_names()
    pnames = set(base.names())
    for axis in grid.axes:
        if axis.name not in known:
            raise ParameterError(f"unknown grid axis {axis.name!r} for the {study.name} study "
                                 f"(known: {', '.join(known)})")
        check = study.axis_checks.get(axis.name)
        if check is None and axis.name not in pnames:
            continue
        for v in axis.values:
            try:
                check(v) if check is not None else base.replace(**{axis.name: v})
            except ParameterError as exc:
                raise ParameterError(f"grid axis {axis.name}: {exc}") from None


def _settings(study: MapStudy, overrides: dict | None) -> dict:
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - set(study.settings))
    if unknown:
        raise ParameterError(f"unknown setting {unknown[0]!r} for the {study.name} study "
                             f"(known: {', '.join(study.settings)})")
    return study.check_settings({**study.settings, **overrides})


def _metrics(study: MapStudy, names) -> tuple[str, ...]:
    if names is None:
        return study.metric_names
    names = tuple(dict.fromkeys(n.strip() for n in names if n.strip()))
    if not names:
        raise ParameterError("--metrics is empty (give metric names separated by commas)")
    for n in names:
        if n not in study.metric_names:
            raise ParameterError(f"unknown metric {n!r} for the {study.name} study "
                                 f"(known: {', '.join(study.metric_names)})")
    return names


def make_spec(study: str, grid: Grid | list[str], *, params: ParameterSet | dict | None = None,
              settings: dict | None = None, metrics=None, max_cells: int = DEFAULT_MAX_CELLS,
              confirm: bool = False) -> MapSpec:
    """A checked :class:`MapSpec`.

    ``grid``: a :class:`Grid` or specs such as ``["kp=700:7000:10", "kd=10,40,70"]``;
    ``params``: the fixed parameters (a parameter set, or overrides of the
    study's defaults); ``settings``: overrides of the study's run settings;
    ``metrics``: names to keep (default all).
    """
    definition = get_study(study)
    if not isinstance(grid, Grid):
        grid = make_grid([parse_axis(s) for s in grid], max_cells=max_cells, confirm=confirm)
    elif grid.size > max_cells and not confirm:
        grid = make_grid(grid.axes, max_cells=max_cells, confirm=confirm)
    if params is None or isinstance(params, dict):
        params = with_overrides(definition.params(), params or {})
    elif not isinstance(params, definition.params):
        raise ParameterError(f"the {study} study takes {definition.params.__name__}, "
                             f"not {type(params).__name__}")
    _check_axes(definition, grid, params)
    return MapSpec(study=study, grid=grid, params=params, settings=_settings(definition, settings),
                   metrics=_metrics(definition, metrics))


def compute_cell(study: MapStudy, base: ParameterSet, point: dict[str, float], settings: dict,
                 metrics: tuple[str, ...]) -> tuple[list[float], Status]:
    """One cell: metric values in ``metrics`` order (NaN where the status says why) and its status."""
    pnames = set(base.names())
    extra = {k: v for k, v in point.items() if k not in pnames}
    try:
        params = base.replace(**{k: v for k, v in point.items() if k in pnames})
        values, status = study.cell(params, extra, settings, metrics)
    except ParameterError:
        values, status = {}, Status.INVALID
    except MaglevError as exc:
        values, status = {}, status_of_error(exc)
    except (ArithmeticError, np.linalg.LinAlgError, ValueError, RuntimeError):
        # a numerical failure inside scipy/numpy (not a typed maglev error): this cell failed, the map goes on
        values, status = {}, Status.FAILED
    return [float(values.get(m, math.nan)) for m in metrics], status


def compute_chunk(study: str, params: dict, settings: dict, metrics: tuple[str, ...],
                  cells: list[tuple[int, dict[str, float]]]) -> list[tuple[int, list[float], str, float]]:
    """The Dask task: ``cells`` = ``[(flat index, axis values), ...]`` computed in order.

    Returns ``[(flat index, metric values, status code, seconds), ...]``.
    """
    definition = get_study(study)
    base = definition.params(**params)
    out = []
    for flat, point in cells:
        t0 = time.perf_counter()
        values, status = compute_cell(definition, base, point, settings, tuple(metrics))
        out.append((flat, values, status.value, time.perf_counter() - t0))
    return out


def serial_map(spec: MapSpec) -> dict[str, np.ndarray]:
    """Every cell of ``spec`` computed one by one in this process (the reference for tests and benchmarks).

    Returns ``{metric: array of the grid's shape, ..., "status": array of codes}``.
    """
    definition = spec.definition
    shape = spec.grid.shape
    out = {m: np.full(shape, math.nan) for m in spec.metrics}
    status = np.full(shape, "", dtype=object)
    for index in np.ndindex(*shape):
        values, st = compute_cell(definition, spec.params, spec.grid.point(index), spec.settings, spec.metrics)
        for m, v in zip(spec.metrics, values, strict=True):
            out[m][index] = v
        status[index] = st.value
    out["status"] = status.astype(str)
    return out
