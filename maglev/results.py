"""Plain result helpers shared by every study.

Results are dataclasses with ``success`` and ``message`` (like
``scipy.integrate.solve_ivp``) and SI units documented on each field. This
module only holds what all of them share: conversion to JSON-ready data (numpy
arrays to lists, complex numbers to ``[re, im]``) and CSV writing.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np


def to_jsonable(obj: Any) -> Any:
    """Recursively turn results into JSON-ready Python data.

    Complex numbers become ``[re, im]``; numpy arrays become (nested) lists;
    non-finite floats become ``None`` so the output is strict JSON; dataclasses
    use their ``to_dict()`` if they have one, else their fields.
    """
    if hasattr(obj, "to_dict") and callable(obj.to_dict) and not isinstance(obj, type):
        return to_jsonable(obj.to_dict())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (complex, np.complexfloating)):
        return [to_jsonable(float(obj.real)), to_jsonable(float(obj.imag))]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return f if math.isfinite(f) else None
    return obj


def dumps(obj: Any) -> str:
    """Strict JSON text of a result (see :func:`to_jsonable`)."""
    return json.dumps(to_jsonable(obj), indent=2, allow_nan=False)


def write_json(obj: Any, path: str | Path) -> None:
    """Write a result as JSON; ``path == "-"`` writes to standard output."""
    text = dumps(obj)
    if str(path) == "-":
        print(text)
    else:
        Path(path).write_text(text + "\n", encoding="utf-8")


def csv_text(header: Sequence[str], columns: Iterable[Sequence[float]]) -> str:
    """CSV text of equally long columns; ``header`` should carry units, e.g. ``"f [Hz]"``."""
    cols = [list(np.asarray(c, dtype=float)) for c in columns]
    n = {len(c) for c in cols}
    if len(n) > 1:
        raise ValueError("csv columns must have equal length")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for row in zip(*cols):
        w.writerow([f"{v:.10g}" for v in row])
    return buf.getvalue()


def write_csv(path: str | Path, header: Sequence[str], columns: Iterable[Sequence[float]]) -> None:
    text = csv_text(header, columns)
    if str(path) == "-":
        print(text, end="")
    else:
        Path(path).write_text(text, encoding="utf-8")


@dataclasses.dataclass(frozen=True)
class Column:
    """One column of a result table: a name, its SI unit ("" for none) and the values."""

    name: str
    unit: str
    values: np.ndarray

    @property
    def header(self) -> str:
        return f"{self.name} [{self.unit}]" if self.unit else self.name


@dataclasses.dataclass(frozen=True)
class Table:
    """The one tabular form of a result, shared by the CLI's ``--csv`` and the dashboard's CSV.

    Every result type that has rows (curves, time runs, sweeps) provides
    ``table() -> Table``; the CSV text is :meth:`csv`, so both front ends write
    byte-for-byte the same columns.
    """

    columns: tuple[Column, ...]

    @property
    def header(self) -> list[str]:
        return [c.header for c in self.columns]

    def column(self, name: str) -> np.ndarray:
        for c in self.columns:
            if c.name == name:
                return c.values
        raise KeyError(name)

    def csv(self) -> str:
        return csv_text(self.header, [c.values for c in self.columns])

    def write(self, path: str | Path) -> None:
        write_csv(path, self.header, [c.values for c in self.columns])
