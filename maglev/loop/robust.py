"""A fixed controller under parameter uncertainty: a box of intervals, its corners and a Monte Carlo inside it.

The study supplies ``loop_of(params) -> Loop`` (its plant linearised at those parameters, its controller
unchanged) and its nominal parameter set; the box holds ``{name: (low, high)}`` over fields of that set. Every
bound is checked before any work: low <= high, and the parameter set accepts both ends (so a negative mass is
the parameter set's own one-line error). The worst case is taken over the box's ``2^d`` corners and over
``n`` samples drawn uniformly inside it (seeded); each sample's margins come from :func:`~.margins.analyse`.
``runner(fn, chunks)`` evaluates the chunks of samples: serially by default, on Dask through
:func:`maglev.maps.samples.run_chunks`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..errors import MaglevError, ParameterError
from ..parameters import ParameterSet
from ..results import Column, Table
from ..status import Status
from .margins import analyse
from .system import Loop

#: (record field, "min" or "max" is the worse end, unit)
METRICS = (("gain_margin_upper", "min", "-"), ("gain_margin_lower", "max", "-"),
           ("phase_margin_deg", "min", "deg"), ("delay_margin_s", "min", "s"), ("disk_margin", "min", "-"),
           ("sensitivity_peak", "max", "-"))
GRID_POINTS = 300  # frequency points per sample (the margins are refined off the grid)


@dataclass(frozen=True)
class Box:
    """Intervals of uncertain parameters: ``names[i]`` in ``[low[i], high[i]]``, in the parameter set's units."""

    names: tuple
    low: tuple
    high: tuple
    units: tuple

    @property
    def dim(self) -> int:
        return len(self.names)

    def corners(self) -> np.ndarray:
        return np.array(list(itertools.product(*zip(self.low, self.high, strict=True))), dtype=float)

    def sample(self, n: int, seed: int = 0) -> np.ndarray:
        rng = np.random.default_rng(seed)
        lo, hi = np.asarray(self.low), np.asarray(self.high)
        return lo + (hi - lo) * rng.random((int(n), self.dim))


def make_box(params: ParameterSet, intervals: dict, allowed: tuple | None = None) -> Box:
    """A checked :class:`Box` over fields of ``params`` (``{name: (low, high)}``); one-line errors otherwise."""
    if not intervals:
        raise ParameterError("the uncertainty box is empty: give at least one interval NAME=LOW:HIGH")
    info = params.info()
    names, lows, highs, units = [], [], [], []
    for name, bounds in intervals.items():
        if name not in info or (allowed is not None and name not in allowed):
            choices = ", ".join(allowed if allowed is not None else info)
            raise ParameterError(f"unknown uncertain parameter {name!r}; choose from {choices}")
        try:
            lo, hi = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise ParameterError(f"the interval of {name} must be two numbers LOW:HIGH, not {bounds!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ParameterError(f"the interval of {name} must be finite, not {lo:g}:{hi:g}")
        if lo > hi:
            raise ParameterError(f"the interval of {name} has low {lo:g} > high {hi:g}")
        for v in (lo, hi):
            try:
                params.replace(**{name: v})
            except MaglevError as exc:
                raise ParameterError(f"the interval of {name} reaches a non-physical value: {exc}") from None
        names.append(name)
        lows.append(lo)
        highs.append(hi)
        units.append(info[name].unit)
    return Box(tuple(names), tuple(lows), tuple(highs), tuple(units))


def evaluate(loop_of: Callable[[ParameterSet], Loop], params: ParameterSet, names: tuple, rows) -> np.ndarray:
    """Records (len(rows), 1 + len(METRICS)) of ``loop_of`` at each row: stable (1/0) then the metrics (NaN
    where unbounded or unstable). Module level, so that a Dask worker can run it."""
    out = np.full((len(rows), 1 + len(METRICS)), np.nan)
    for i, row in enumerate(rows):
        try:
            loop = loop_of(params.replace(**dict(zip(names, (float(v) for v in row), strict=True))))
        except MaglevError:
            out[i, 0] = 0.0
            continue
        a = analyse(loop, loop.grid(GRID_POINTS))
        out[i, 0] = 1.0 if a.stable else 0.0
        if a.stable:
            vals = (a.gain_margin["upper"], a.gain_margin["lower"], a.phase_margin_deg, a.delay_margin_s,
                    a.disk_margin, a.sensitivity_peak)
            out[i, 1:] = [np.nan if v is None else v for v in vals]
    return out


def serial_runner(fn, chunks: list) -> list:
    return [fn(c) for c in chunks]


@dataclass
class Robustness:
    """The loop over the box: its corners, the Monte Carlo samples, the worst margins and where they fall."""

    box: Box
    corners: np.ndarray  #: (2^d, d)
    corner_records: np.ndarray  #: (2^d, 1 + metrics)
    samples: np.ndarray  #: (n, d)
    sample_records: np.ndarray
    share_stable: float  #: over the samples
    unstable_corners: list  #: [{name: value}, ...]
    worst: dict  #: {metric: {"value", "unit", "at": {name: value}, "from": "corner" | "sample"}}
    status: Status
    message: str
    seed: int = 0

    @property
    def success(self) -> bool:
        return self.status == Status.COMPLETE

    def table(self) -> Table:
        pts = np.vstack([self.corners, self.samples])
        rec = np.vstack([self.corner_records, self.sample_records])
        kind = np.r_[np.ones(len(self.corners)), np.zeros(len(self.samples))]
        cols = [Column("corner", "-", kind)]
        cols += [Column(n, u, pts[:, j]) for j, (n, u) in enumerate(zip(self.box.names, self.box.units,
                                                                         strict=True))]
        cols.append(Column("stable", "-", rec[:, 0]))
        cols += [Column(m, u, rec[:, 1 + j]) for j, (m, _, u) in enumerate(METRICS)]
        return Table(tuple(cols))

    def to_dict(self) -> dict:
        return {"status": self.status.value, "success": self.success, "message": self.message,
                "box": {n: {"low": lo, "high": hi, "unit": u}
                        for n, lo, hi, u in zip(self.box.names, self.box.low, self.box.high, self.box.units,
                                                strict=True)},
                "corners": len(self.corners), "samples": len(self.samples), "seed": self.seed,
                "share_stable": self.share_stable, "unstable_corners": self.unstable_corners,
                "worst": self.worst}


def _worst(box: Box, pts: np.ndarray, rec: np.ndarray, kinds: np.ndarray) -> dict:
    out = {}
    for j, (name, sense, unit) in enumerate(METRICS):
        col = rec[:, 1 + j]
        ok = np.isfinite(col) & (rec[:, 0] == 1.0)
        if not ok.any():
            out[name] = {"value": None, "unit": unit, "at": None, "from": None}
            continue
        idx = np.flatnonzero(ok)
        i = idx[int(np.argmin(col[idx]) if sense == "min" else np.argmax(col[idx]))]
        out[name] = {"value": float(col[i]), "unit": unit, "at": dict(zip(box.names, map(float, pts[i]),
                                                                          strict=True)),
                     "from": str(kinds[i])}
    return out


def robustness(loop_of: Callable[[ParameterSet], Loop], params: ParameterSet, box: Box, *, samples: int = 200,
               seed: int = 0, chunk: int = 50, runner: Callable | None = None) -> Robustness:
    """Corners and ``samples`` Monte Carlo points of ``box`` (each loop's margins), chunked through ``runner``."""
    if isinstance(samples, bool) or int(samples) != samples or samples < 0 or samples > 1_000_000:
        raise ParameterError(f"the number of samples must be a whole number in 0..1e6, not {samples!r}")
    corners = box.corners()
    pts = box.sample(int(samples), seed)
    fn = partial(evaluate, loop_of, params, box.names)
    allpts = np.vstack([corners, pts])
    chunks = [allpts[i:i + chunk] for i in range(0, len(allpts), chunk)]
    rec = np.vstack((runner or serial_runner)(fn, chunks)) if chunks else np.zeros((0, 1 + len(METRICS)))
    nc = len(corners)
    crec, srec = rec[:nc], rec[nc:]
    kinds = np.array(["corner"] * nc + ["sample"] * len(pts))
    share = float(srec[:, 0].mean()) if len(srec) else float(crec[:, 0].mean())
    unstable = [dict(zip(box.names, map(float, c), strict=True)) for c, r in zip(corners, crec, strict=True)
                if r[0] != 1.0]
    worst = _worst(box, allpts, rec, kinds)
    n_bad = int((rec[:, 0] != 1.0).sum())
    if n_bad:
        status = Status.UNSTABLE
        msg = (f"unstable somewhere in the box: {len(unstable)} of {nc} corners, "
               f"{int((srec[:, 0] != 1.0).sum())} of {len(srec)} samples ({share:.1%} of the samples stable)")
    else:
        status = Status.COMPLETE
        dm = worst["disk_margin"]
        msg = (f"stable at all {nc} corners and {len(srec)} samples; smallest disk margin {dm['value']:.4g} "
               f"at {_at(dm['at'])}")
    return Robustness(box, corners, crec, pts, srec, share, unstable, worst, status, msg, seed)


def _at(at: dict | None) -> str:
    return "-" if not at else ", ".join(f"{k} = {v:.4g}" for k, v in at.items())
