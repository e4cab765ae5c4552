"""Result types of Study C (plain dataclasses with units, ``status``, ``success``, ``message``, ``table()``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...continuation import Fold
from ...hb.basis import evaluate_series, evaluate_series_derivative
from ...models.coupled import CoupledParams, current_rows, force_model, gap_row
from ...results import Column, Table
from ...status import Status
from ..curve_points import PointArrays
from ..lift.results import Validity  # the one validity type, shared with Study A


@dataclass
class CoupledModes:
    """Linear modes of the coupled closed loop about the loaded equilibrium."""

    eigenvalues: np.ndarray  # complex [1/s], sorted by magnitude
    frequencies_hz: np.ndarray  # |lambda| / 2 pi, one per complex pair or real eigenvalue [Hz]
    damping_ratios: np.ndarray  # -Re(lambda) / |lambda| [-]
    labels: list  # the body that dominates each mode (largest share of kinetic energy)
    stable: bool
    status: Status
    success: bool
    message: str
    static_sag: float  # the beam's sag under F0 [m] (0 on a rigid guideway)

    def to_dict(self) -> dict:
        return {"eigenvalues": self.eigenvalues, "frequencies_hz": self.frequencies_hz,
                "damping_ratios": self.damping_ratios, "labels": list(self.labels), "stable": self.stable,
                "status": self.status.value, "success": self.success, "message": self.message,
                "static_sag": self.static_sag}

    def table(self) -> Table:
        n = len(self.frequencies_hz)
        return Table((Column("mode", "", np.arange(1, n + 1)), Column("f", "Hz", self.frequencies_hz),
                      Column("damping ratio", "", self.damping_ratios)))


@dataclass
class GainDesign:
    """A state-feedback gain ``K`` for ``i = -K (z_g, z_g', z_e, z_e')`` and the poles it gives."""

    K: np.ndarray  # (4,) [A/m, A s/m, A/m, A s/m]
    design_poles: np.ndarray  # poles of the reduced design plant [1/s]
    poles: np.ndarray  # poles of the whole coupled loop with this K [1/s]
    stable: bool  # of the whole coupled loop
    status: Status
    success: bool
    message: str

    def to_dict(self) -> dict:
        return {"K": self.K, "design_poles": self.design_poles, "poles": self.poles, "stable": self.stable,
                "status": self.status.value, "success": self.success, "message": self.message}


@dataclass
class PeriodicSolution:
    """A periodic response ``q(t) = a0 + sum cos_k cos(k w t) + sin_k sin(k w t)`` [m] of the coupled model."""

    f: float  # [Hz]
    omega: float  # [rad/s]
    harmonics: int
    force: str
    dofs: tuple
    a0: np.ndarray  # (n,) [m]
    cos: np.ndarray  # (n, H) [m]
    sin: np.ndarray  # (n, H) [m]
    stable: bool | None
    multipliers: np.ndarray
    validity: Validity
    residual: float  # max |R| [N]
    converged: bool
    status: Status
    success: bool
    message: str
    params: CoupledParams
    h_change: float | None = None  # relative change of the amplitudes with 2 more harmonics (None: not checked)

    @property
    def amplitude(self) -> np.ndarray:
        return np.hypot(self.cos, self.sin)

    @property
    def gap_coefficients(self) -> tuple[float, np.ndarray, np.ndarray]:
        b = gap_row(self.params)
        return float(b @ self.a0), b @ self.cos, b @ self.sin

    def displacement(self, t) -> np.ndarray:
        """``q(t)``, shape (n, len(t)) [m]."""
        return evaluate_series(self.a0, self.cos, self.sin, self.omega, t)

    def velocity(self, t) -> np.ndarray:
        return evaluate_series_derivative(self.cos, self.sin, self.omega, t)

    def gap(self, t) -> np.ndarray:
        """Gap change ``s(t) = z_e - z_g`` [m]."""
        return gap_row(self.params) @ self.displacement(t)

    def current(self, t) -> np.ndarray:
        """Total coil current ``I0 + i(t)`` [A]."""
        cq, cv = current_rows(self.params)
        return self.params.derived().I0 + cq @ self.displacement(t) + cv @ self.velocity(t)

    def magnet_force(self, t) -> np.ndarray:
        """Total magnet force ``F0 + dF`` [N]."""
        return total_force(self.params, self.force, self.displacement(t), self.velocity(t))

    def to_dict(self) -> dict:
        return {"f": self.f, "omega": self.omega, "harmonics": self.harmonics, "force": self.force,
                "dofs": list(self.dofs), "a0": self.a0, "cos": self.cos, "sin": self.sin,
                "amplitude": self.amplitude, "stable": self.stable, "multipliers": self.multipliers,
                "validity": self.validity.to_dict(), "residual": self.residual, "converged": self.converged,
                "h_change": self.h_change, "status": self.status.value, "success": self.success,
                "message": self.message}

    def table(self) -> Table:
        H = self.harmonics
        cols = [Column("harmonic", "", np.arange(0, H + 1))]
        for j, d in enumerate(self.dofs):
            cols += [Column(f"{d} cos", "m", np.r_[self.a0[j], self.cos[j]]),
                     Column(f"{d} sin", "m", np.r_[0.0, self.sin[j]]),
                     Column(f"{d} amplitude", "m", np.r_[abs(self.a0[j]), self.amplitude[j]])]
        return Table(tuple(cols))


def total_force(p: CoupledParams, force: str, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Total magnet force ``F0 + dF`` [N] on DOF histories ``q``, ``v`` (shape (n, ...))."""
    mf = force_model(p, force)
    b = gap_row(p)
    s, sd = b @ q, b @ v
    if p.controller == "pd":
        return mf.total(s, sd)
    cq, cv = current_rows(p)
    return mf.total(s, cq @ q + cv @ v)


def fold_dict(fd: Fold) -> dict:
    """A turning point as JSON: the index of the point after it, its value (curve units), kind and direction."""
    return {"index": int(fd.index), "value": float(fd.value), "kind": fd.kind, "direction": fd.direction}


@dataclass
class Curve(PointArrays):
    """Periodic solutions against ``f`` or a swept parameter (``branch`` 0: from the start, 1: from the end)."""

    parameter: str
    unit: str
    points: list
    folds: list
    branch: np.ndarray
    complete: bool
    status: Status
    success: bool
    message: str
    seconds: float
    force: str
    harmonics: int
    dofs: tuple
    gap: tuple | None = None
    h_change: float | None = None  # at the point of largest gap amplitude

    @property
    def gap_amplitude1(self) -> np.ndarray:
        return np.array([math.hypot(p.gap_coefficients[1][0], p.gap_coefficients[2][0]) for p in self.points])

    def to_dict(self) -> dict:
        pts = [{self.parameter: float(v), "f": p.f, "a0": p.a0, "amplitude1": p.amplitude[:, 0],
                "gap_amplitude1": float(g), "stable": p.stable, "branch": int(b), "validity_ok": p.validity.ok,
                "peak_gap_ratio": p.validity.peak_gap_ratio}
               for p, v, b, g in zip(self.points, self.values, self.branch, self.gap_amplitude1, strict=True)]
        return {"parameter": self.parameter, "unit": self.unit, "force": self.force, "harmonics": self.harmonics,
                "dofs": list(self.dofs), "points": pts, "folds": [fold_dict(f) for f in self.folds],
                "complete": self.complete, "gap": None if self.gap is None else list(self.gap),
                "h_change": self.h_change, "status": self.status.value, "success": self.success,
                "message": self.message, "seconds": self.seconds}

    def table(self) -> Table:
        cols = [Column(self.parameter, self.unit, self.values)]
        A = self.amplitude1
        for j, d in enumerate(self.dofs):
            cols.append(Column(f"{d} amplitude1", "m", A[:, j]))
        cols += [Column("s amplitude1", "m", self.gap_amplitude1),
                 Column("stable", "", np.array([np.nan if s is None else float(s) for s in self.stable])),
                 Column("branch", "", self.branch.astype(float))]
        return Table(tuple(cols))


@dataclass
class CoupledSimResult:
    """A time integration of the coupled model (C1)."""

    t: np.ndarray  # [s]
    q: np.ndarray  # (n, len(t)) [m]
    v: np.ndarray  # (n, len(t)) [m/s]
    gap: np.ndarray  # s = z_e - z_g [m]
    current: np.ndarray  # I0 + i [A]
    force: np.ndarray  # F0 + dF [N]
    dofs: tuple
    f: float
    status: Status
    success: bool
    message: str
    steady: dict | None  # a0, cos, sin, amplitude of the last period
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"f": self.f, "dofs": list(self.dofs), "status": self.status.value, "success": self.success,
                "message": self.message, "steady": self.steady, "seconds": self.seconds,
                "samples": int(self.t.size)}

    def table(self) -> Table:
        cols = [Column("t", "s", self.t)]
        cols += [Column(d, "m", self.q[j]) for j, d in enumerate(self.dofs)]
        cols += [Column("s", "m", self.gap), Column("current", "A", self.current), Column("force", "N", self.force)]
        return Table(tuple(cols))
