"""Root locus over one scalar: closed-loop poles as branches, with the design's poles marked.

:func:`root_locus` is handed ``closed(value) -> A_cl`` (any scalar family of closed-loop matrices: ``k K``, a
gain entry, a PD gain, the LQR weight ``rho`` scaling ``R``) and the values; the eigenvalues at neighbouring
values are matched by the assignment of least total distance (``scipy.optimize.linear_sum_assignment``), so
each column of :attr:`RootLocus.poles` is one continuous branch. The design value is always one of the
points, so the locus passes exactly through the design's poles.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..results import Column, Table
from ..status import Status


@dataclass
class RootLocus:
    """Closed-loop poles against a scalar; ``poles[:, j]`` is branch ``j``."""

    parameter: str
    unit: str
    values: np.ndarray  #: (m,) the scalar, increasing
    poles: np.ndarray  #: (m, n) complex [1/s], columns are branches
    design_value: float
    design_poles: np.ndarray  #: (n,) the closed loop at the design value [1/s]
    stable: np.ndarray  #: (m,) whether every pole is in the open left half plane
    changes: list  #: values between which stability changes: [(value_before, value_after), ...]
    status: Status
    message: str

    @property
    def success(self) -> bool:
        return self.status == Status.COMPLETE

    @property
    def design_index(self) -> int:
        return int(np.argmin(np.abs(self.values - self.design_value)))

    def at(self, value: float) -> np.ndarray:
        """The poles at the grid point nearest ``value``."""
        return self.poles[int(np.argmin(np.abs(self.values - value)))]

    def table(self) -> Table:
        cols = [Column(self.parameter, self.unit, self.values),
                Column("stable", "-", self.stable.astype(float))]
        for j in range(self.poles.shape[1]):
            cols.append(Column(f"re_{j + 1}", "1/s", self.poles[:, j].real))
            cols.append(Column(f"im_{j + 1}", "1/s", self.poles[:, j].imag))
        return Table(tuple(cols))

    def to_dict(self) -> dict:
        return {"status": self.status.value, "success": self.success, "message": self.message,
                "parameter": self.parameter, "unit": self.unit, "values": self.values, "poles": self.poles,
                "design_value": self.design_value, "design_poles": self.design_poles, "stable": self.stable,
                "stability_changes": [list(c) for c in self.changes]}


def track(eigs: list[np.ndarray]) -> np.ndarray:
    """Order each step's eigenvalues so that column ``j`` follows one branch (least total jump per step)."""
    from scipy.optimize import linear_sum_assignment

    out = np.empty((len(eigs), eigs[0].size), dtype=complex)
    out[0] = eigs[0]
    for i in range(1, len(eigs)):
        prev = out[i - 1]
        cost = np.abs(prev[:, None] - eigs[i][None, :])
        _, col = linear_sum_assignment(cost)
        out[i] = eigs[i][col]
    return out


def root_locus(closed: Callable[[float], np.ndarray], values, *, design_value: float, parameter: str,
               unit: str = "-") -> RootLocus:
    """Poles of ``closed(v)`` for each ``v`` of ``values`` (the design value added), tracked as branches."""
    try:
        v = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"the {parameter} values must be numbers") from None
    if v.size < 2 or not np.all(np.isfinite(v)):
        raise ParameterError(f"a root locus over {parameter} needs at least two finite values")
    v = np.unique(np.append(v, float(design_value)))
    eigs = [np.linalg.eigvals(closed(x)) for x in v]
    poles = track(eigs)
    design = poles[int(np.argmin(np.abs(v - design_value)))]
    stable = np.max(poles.real, axis=1) < 0
    flips = np.flatnonzero(stable[1:] != stable[:-1])
    changes = [(float(v[i]), float(v[i + 1])) for i in flips]
    share = float(stable.mean())
    where = "; ".join(f"{'loses' if stable[i] else 'gains'} stability between {v[i]:.4g} and {v[i + 1]:.4g}"
                      for i in flips)
    msg = f"{v.size} points over {parameter} [{unit}], stable at {share:.0%} of them" + (f"; {where}" if where else "")
    return RootLocus(parameter, unit, v, poles, float(design_value), design, stable, changes, Status.COMPLETE, msg)


def gain_locus(loop, points: int = 200, span: tuple = (1e-2, 1e2)) -> RootLocus:
    """The classical root locus: the poles of ``A - k B K`` for ``k`` log-spaced over ``span`` (design 1)."""
    values = np.logspace(np.log10(span[0]), np.log10(span[1]), check_points(points))
    return root_locus(loop.closed, values, design_value=1.0, parameter="gain factor k", unit="-")


def parameter_locus(loop_of, params, name: str, values, unit: str) -> RootLocus:
    """The poles of ``loop_of(params.replace(name=v))`` for each ``v`` (a PD gain, a gain entry), design at
    ``params``' own value."""
    return root_locus(lambda v: loop_of(params.replace(**{name: float(v)})).closed(), values,
                      design_value=float(getattr(params, name)), parameter=name, unit=unit)


def check_points(points) -> int:
    if isinstance(points, bool) or int(points) != points or not 2 <= points <= 100_000:
        raise ParameterError(f"a root locus needs 2..100000 points, not {points!r}")
    return int(points)
