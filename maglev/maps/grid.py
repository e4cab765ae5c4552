"""Grid axes of a design map: ``NAME=SPEC`` parsing, size limits, blocks of cells.

An axis spec is one of::

    kp=700:7000:10        10 values spaced linearly from 700 to 7000 (both included)
    A0=1e3:3e4:8:log      8 values spaced logarithmically (both ends > 0)
    kd=10,40,70           a list (kept in the order given, no duplicates)
    C_L=0                 a single value

Names are checked against the study (:mod:`maglev.maps.studies`) by the
caller; this module knows only numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

#: Largest number of values on one axis (a typo such as ``kp=1:2:1e6`` stops here).
MAX_AXIS_VALUES = 100_000
#: Largest grid a map computes without ``--yes`` / ``confirm=True``.
DEFAULT_MAX_CELLS = 10_000


@dataclass(frozen=True)
class Axis:
    """One grid axis: a parameter name and its values (in the order they were given)."""

    name: str
    values: tuple[float, ...]
    spec: str = ""

    @property
    def size(self) -> int:
        return len(self.values)

    def to_dict(self) -> dict:
        return {"name": self.name, "values": list(self.values), "spec": self.spec}


def _number(text: str, what: str) -> float:
    try:
        x = float(text.strip())
    except ValueError:
        raise ParameterError(f"{what}: {text.strip()!r} is not a number") from None
    if not math.isfinite(x):
        raise ParameterError(f"{what}: {text.strip()!r} is not a finite number")
    return x


def _range_values(name: str, parts: list[str]) -> np.ndarray:
    what = f"grid axis {name}"
    if len(parts) not in (3, 4):
        raise ParameterError(f"{what}: a range is START:STOP:N or START:STOP:N:log, not {':'.join(parts)!r}")
    start, stop = _number(parts[0], what), _number(parts[1], what)
    n = _number(parts[2], what)
    if n != int(n) or n < 1:
        raise ParameterError(f"{what}: the number of values must be a positive integer, not {parts[2].strip()!r}")
    n = int(n)
    if n > MAX_AXIS_VALUES:
        raise ParameterError(f"{what}: {n} values is more than the limit of {MAX_AXIS_VALUES}")
    if n > 1 and start == stop:
        raise ParameterError(f"{what}: {n} values between equal ends {start:g} and {stop:g}")
    spacing = parts[3].strip().lower() if len(parts) == 4 else "lin"
    if spacing == "lin":
        return np.linspace(start, stop, n)
    if spacing == "log":
        if start <= 0 or stop <= 0:
            raise ParameterError(f"{what}: a log range needs both ends > 0, not {start:g}:{stop:g}")
        return np.geomspace(start, stop, n)
    raise ParameterError(f"{what}: spacing must be 'lin' or 'log', not {parts[3].strip()!r}")


def parse_axis(text: str) -> Axis:
    """``"kp=700:7000:10"`` -> :class:`Axis`; :class:`ParameterError` (one line) for anything else."""
    if "=" not in text:
        raise ParameterError(f"--grid expects NAME=SPEC (e.g. kp=700:7000:10), got {text!r}")
    name, spec = (s.strip() for s in text.split("=", 1))
    if not name:
        raise ParameterError(f"--grid expects NAME=SPEC, got {text!r} (no name)")
    if not spec:
        raise ParameterError(f"grid axis {name} is empty (give START:STOP:N or a list v1,v2,...)")
    if ":" in spec:
        values = _range_values(name, spec.split(":"))
    else:
        items = [s for s in spec.split(",")]
        if any(not s.strip() for s in items):
            raise ParameterError(f"grid axis {name}: empty entry in the list {spec!r}")
        values = np.array([_number(s, f"grid axis {name}") for s in items])
        if len(set(values.tolist())) != values.size:
            raise ParameterError(f"grid axis {name}: the list {spec!r} repeats a value")
    return Axis(name, tuple(float(v) for v in values), spec)


@dataclass(frozen=True)
class Grid:
    """The axes of a map, in order (the first axis varies slowest)."""

    axes: tuple[Axis, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.axes)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def point(self, index: tuple[int, ...]) -> dict[str, float]:
        """The axis values of the cell at ``index``."""
        return {a.name: a.values[i] for a, i in zip(self.axes, index, strict=True)}

    def to_list(self) -> list[dict]:
        return [a.to_dict() for a in self.axes]


def make_grid(axes: list[Axis] | tuple[Axis, ...], *, max_cells: int = DEFAULT_MAX_CELLS,
              confirm: bool = False) -> Grid:
    """A :class:`Grid` from parsed axes: at least one axis, no name twice, size within the limit."""
    axes = tuple(axes)
    if not axes:
        raise ParameterError("a map needs at least one --grid NAME=SPEC axis")
    seen: set[str] = set()
    for a in axes:
        if a.name in seen:
            raise ParameterError(f"grid axis {a.name} is given twice")
        seen.add(a.name)
    grid = Grid(axes)
    if grid.size > max_cells and not confirm:
        shape = " x ".join(str(n) for n in grid.shape)
        raise ParameterError(f"the grid has {grid.size} cells ({shape}), more than {max_cells}: "
                             "pass --yes to compute it anyway")
    return grid


def parse_grid(specs: list[str], *, max_cells: int = DEFAULT_MAX_CELLS, confirm: bool = False) -> Grid:
    """Parse ``["kp=700:7000:10", "kd=10,40,70"]`` into a checked :class:`Grid`."""
    return make_grid([parse_axis(s) for s in specs], max_cells=max_cells, confirm=confirm)


def block_shape(shape: tuple[int, ...], cells: int) -> tuple[int, ...]:
    """A block of about ``cells`` neighbouring cells, filled from the last (fastest) axis."""
    out = [1] * len(shape)
    room = max(1, int(cells))
    for i in range(len(shape) - 1, -1, -1):
        out[i] = max(1, min(shape[i], room))
        room = max(1, room // out[i])
        if out[i] < shape[i]:
            break
    return tuple(out)


def blocks(shape: tuple[int, ...], block: tuple[int, ...]) -> list[tuple[slice, ...]]:
    """Every block of the grid as a tuple of slices, in C order."""
    starts = [range(0, n, b) for n, b in zip(shape, block, strict=True)]
    out = []
    for corner in np.ndindex(*[len(r) for r in starts]):
        out.append(tuple(slice(starts[d][k], min(starts[d][k] + block[d], shape[d]))
                         for d, k in enumerate(corner)))
    return out
