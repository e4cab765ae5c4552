"""The result types of the periodic-orbit layer, one of each for every study (plain dataclasses with units,
a status code and one table each): :class:`PeriodicSolution`, :class:`Curve`, :class:`Validity`,
:class:`HConvergence`, :class:`MethodAgreement`.

A solution's DOFs are its model's (``z_c, z_f, s`` in Study A; ``z_c, z_f, z_e, z_g`` in Study C): every
array is indexed by them, and the gap ``s = b . q`` (a DOF in Study A, a difference in Study C) is asked of
the model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..continuation import Fold
from ..hb.basis import evaluate_series, evaluate_series_derivative
from ..results import Column, Table
from ..status import Status, is_good
from .model import OrbitModel

METHODS = ("hb", "shooting")


@dataclass
class Validity:
    """Whether a periodic solution lies where the model means something."""

    peak_gap_ratio: float  # peak |s| / delta0
    peak_current_ratio: float  # peak |i| / I0
    current_reverses: bool  # I0 + i < 0 somewhere on the orbit
    taylor_error: float | None  # max |dF_taylor - dF_exact| / max |dF_exact| (taylor3 only)
    warnings: list = field(default_factory=list)
    # shares of the period [0..1]: current_zero and saturated (the controller's demand below 0 / above i_max),
    # rail_contact (gap < skid_gap), set_down (gap > gap_max); see MagnetForce.shares
    fractions: dict = field(default_factory=dict)
    highest_harmonic: float = 0.0  # A_H / sqrt(sum A_k^2) of the gap s: near 0 when H is enough (HB)
    peak_stroke: float = 0.0  # peak |z_c - z_f| [m], the secondary suspension's stroke
    stroke_limit: float = math.inf  # the model's stroke_max [m] (assumed): beyond it, a note, not a warning

    @property
    def ok(self) -> bool:
        return not self.warnings

    @property
    def stroke_exceeded(self) -> bool:
        """The car body moves against the frame further than the suspension's assumed travel (``stroke_max``).

        A note beside the status, not a warning: the orbit is the model's (a linear secondary suspension
        without bump stops), converged and inside the magnet's range; a real suspension would hit its stops.
        """
        return bool(self.peak_stroke > self.stroke_limit)

    @property
    def notes(self) -> list:
        if not self.stroke_exceeded:
            return []
        return [f"the secondary suspension's stroke reaches {self.peak_stroke * 1e3:.3g} mm, beyond the assumed "
                f"travel of {self.stroke_limit * 1e3:.3g} mm (stroke_max): a real suspension would hit its stops"]

    @property
    def switches(self) -> bool:
        """The orbit crosses a switching surface of the force (current clipped, a contact)."""
        return any(v > 0 for v in self.fractions.values())

    def to_dict(self) -> dict:
        return {
            "peak_gap_ratio": self.peak_gap_ratio, "peak_current_ratio": self.peak_current_ratio,
            "current_reverses": self.current_reverses, "taylor_error": self.taylor_error,
            "warnings": list(self.warnings), "ok": self.ok, "fractions": dict(self.fractions),
            "highest_harmonic": self.highest_harmonic, "peak_stroke": self.peak_stroke,
            "stroke_max": self.stroke_limit, "stroke_exceeded": self.stroke_exceeded, "notes": self.notes,
        }


@dataclass
class PeriodicSolution:
    """A periodic response ``q(t) = a0 + sum cos_k cos(k w t) + sin_k sin(k w t)`` [m].

    ``method`` says what produced it: ``"hb"`` (harmonic balance with ``harmonics`` harmonics; its
    ``residual`` is ``max |R|`` in N) or ``"shooting"`` (the zero of the period map of the time
    integration; the series holds the orbit's Fourier coefficients up to ``harmonics``, ``state0`` the
    state at ``t = 0``, ``residual`` the largest mismatch of a position after one period [m]).
    ``status`` is ``COMPLETE`` for a converged orbit inside the model's range, ``INVALID`` for a
    converged one outside it (see ``validity``) and ``NOT_CONVERGED`` otherwise.
    """

    f: float  # [Hz]
    omega: float  # [rad/s]
    harmonics: int
    force: str
    a0: np.ndarray  # (n,) [m]
    cos: np.ndarray  # (n, H) [m]
    sin: np.ndarray  # (n, H) [m]
    stable: bool | None
    multipliers: np.ndarray
    validity: Validity
    residual: float  # max |R|: [N] for harmonic balance, [m] for shooting
    converged: bool
    message: str
    params: object  # the model's parameter set
    exponents: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    dofs: tuple = ()
    status: Status | None = None  # derived from converged / validity when not given
    method: str = "hb"
    state0: np.ndarray | None = None  # (2n,) q, q' at t = 0 (shooting)
    model: OrbitModel | None = field(default=None, repr=False, compare=False)
    h_change: float | None = None  # relative change of the chart quantities with 2 more harmonics (if checked)
    switch_phases: np.ndarray | None = field(default=None, repr=False)  # tau of the force's switches (shooting)
    #: harmonics the JSON and CSV carry: shooting's series holds the orbit's Fourier coefficients from dense
    #: samples (about a thousand harmonics), of which the requested H are written; None: all of them
    reported_harmonics: int | None = None

    def __post_init__(self) -> None:
        if self.status is None:
            self.status = (Status.NOT_CONVERGED if not self.converged
                           else Status.COMPLETE if self.validity.ok else Status.INVALID)

    @property
    def success(self) -> bool:
        return is_good(self.status)

    @property
    def residual_unit(self) -> str:
        return "N" if self.method == "hb" else "m"

    @property
    def amplitude(self) -> np.ndarray:
        return np.hypot(self.cos, self.sin)

    @property
    def reported(self) -> int:
        """How many harmonics the JSON and CSV write: ``harmonics``, or fewer for shooting (the requested H)."""
        return self.harmonics if self.reported_harmonics is None else min(self.reported_harmonics, self.harmonics)

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    @property
    def instability(self) -> str | None:
        """How the orbit is unstable (see :func:`loss_of_stability`); ``None`` if stable or not computed."""
        return loss_of_stability(self.multipliers) if self.stable is False else None

    def phases_text(self) -> str:
        """The shares of the period in words ("" if nothing clips or touches), e.g. for a status line."""
        words = dict(PHASE_WORDS)
        if self.force != "bounded":
            words["current_zero"] = "the coil current would have to reverse"
            words["saturated"] = "the current would exceed i_max"
        return "; ".join(f"{words[k]} for {100 * v:.3g} % of the period"
                         for k, v in self.validity.fractions.items() if v > 0 and k in words)

    # --- the orbit in time --------------------------------------------------------------------------
    def displacement(self, t) -> np.ndarray:
        """``q(t)``, shape (n, len(t)) [m]."""
        return evaluate_series(self.a0, self.cos, self.sin, self.omega, t)

    def velocity(self, t) -> np.ndarray:
        """``q'(t)``, shape (n, len(t)) [m/s]."""
        return evaluate_series_derivative(self.cos, self.sin, self.omega, t)

    @property
    def gap_coefficients(self) -> tuple[float, np.ndarray, np.ndarray]:
        """``(a0, cos, sin)`` of the gap change ``s = b . q``."""
        b = self.model.gap_row
        return float(b @ self.a0), b @ self.cos, b @ self.sin

    def gap(self, t) -> np.ndarray:
        """Gap change ``s(t)`` [m]."""
        return self.model.gap_row @ self.displacement(t)

    def _inputs(self, t):
        law = self.model.law
        q, v = self.displacement(t), self.velocity(t)
        return law.b @ q, law.b @ v, law.cq @ q + law.cv @ v

    def current(self, t) -> np.ndarray:
        """Total coil current ``I0 + i`` [A] (clipped to ``[0, i_max]`` by ``bounded``)."""
        return self.model.magnet.current_at(self._inputs(t)[2])

    def magnet_force(self, t) -> np.ndarray:
        """Total magnet force ``F0 + dF`` of this solution's force model [N]."""
        s, sd, i = self._inputs(t)
        return self.model.magnet.F0 + self.model.magnet.delta_at(s, sd, i)

    def table(self) -> Table:
        """Fourier coefficients per harmonic (row 0: the offset ``a0``)."""
        H = self.reported
        cols = [Column("harmonic", "", np.arange(0, H + 1))]
        amp = self.amplitude[:, :H]
        for j, d in enumerate(self.dofs):
            cols += [Column(f"{d} cos", "m", np.r_[self.a0[j], self.cos[j, :H]]),
                     Column(f"{d} sin", "m", np.r_[0.0, self.sin[j, :H]]),
                     Column(f"{d} amplitude", "m", np.r_[abs(self.a0[j]), amp[j]])]
        return Table(tuple(cols))

    def to_dict(self) -> dict:
        H = self.reported
        return {
            "f": self.f, "omega": self.omega, "harmonics": H, "force": self.force, "method": self.method,
            "dofs": list(self.dofs), "a0": self.a0, "cos": self.cos[:, :H], "sin": self.sin[:, :H],
            "amplitude": self.amplitude[:, :H], "stable": self.stable, "multipliers": self.multipliers,
            "instability": self.instability, "validity": self.validity.to_dict(), "residual": self.residual,
            "residual_unit": self.residual_unit, "converged": self.converged, "h_change": self.h_change,
            "status": self.status.value, "success": self.success, "message": self.message,
        }


INSTABILITIES = ("period_doubling", "torus", "fold")
PHASE_WORDS = {  # Validity.fractions in words (bounded model)
    "current_zero": "the coil current is at zero (the magnet cannot push)",
    "saturated": "the current is saturated at i_max",
    "rail_contact": "the magnet strikes the rail",
    "set_down": "levitation is lost (the vehicle sits on its skids)",
}


def loss_of_stability(multipliers: np.ndarray, tol: float = 1e-6) -> str | None:
    """How an orbit with these Floquet multipliers is unstable, from the largest one outside the unit circle:
    ``period_doubling`` (real, below -1), ``torus`` (a complex pair: Neimark-Sacker, quasi-periodic motion
    nearby) or ``fold`` (real, above +1: a saddle, between two folds). ``None`` if none lies outside."""
    mu = np.asarray(multipliers, dtype=complex).reshape(-1)
    mu = mu[np.isfinite(mu)]
    if mu.size == 0:
        return None
    m = mu[np.argmax(np.abs(mu))]
    if abs(m) <= 1.0 + tol:
        return None
    if abs(m.imag) > 1e-6 * abs(m):
        return "torus"
    return "period_doubling" if m.real < 0 else "fold"


@dataclass
class HConvergence:
    """The check of a curve in the number of harmonics: chosen harmonic-balance points re-solved with
    ``harmonics``.

    ``points`` are ``{"value", "kind" ("peak", "fold", "picked"), "difference", "converged"}``; a
    difference is ``max(|A1_H2 - A1_H|, |a0_H2 - a0_H|) / A1_H`` of the gap ``s`` (what the charts show:
    first-harmonic amplitude and offset), ``inf`` where the re-solve did not converge. ``converged`` when
    ``max_difference <= tolerance``.
    """

    harmonics: int
    max_difference: float
    points: list
    tolerance: float

    @property
    def converged(self) -> bool:
        return bool(self.max_difference <= self.tolerance)

    def to_dict(self) -> dict:
        return {"harmonics": self.harmonics, "max_difference": self.max_difference, "points": list(self.points),
                "tolerance": self.tolerance, "converged": self.converged}


@dataclass
class MethodAgreement:
    """Harmonic balance against shooting at the points where both apply (the peak, folds, picked points).

    ``points`` are ``{"value", "kind", "method" (the curve's), "difference", "applies"}``: the same
    chart difference as :class:`HConvergence` between the point and the other method's orbit at the same
    frequency and parameters; ``applies`` is false where harmonic balance does not (the orbit switches:
    a clipped current or a contact), and such points are left out of ``max_difference``.
    """

    max_difference: float
    points: list
    tolerance: float

    @property
    def agrees(self) -> bool:
        return bool(self.max_difference <= self.tolerance)

    def to_dict(self) -> dict:
        return {"max_difference": self.max_difference, "points": list(self.points), "tolerance": self.tolerance,
                "agrees": self.agrees}


@dataclass
class Curve:
    """Periodic solutions against ``f`` or a swept parameter, in one or two branches.

    ``branch[i]`` is 0 for points traced from the start of the range (``fmin`` or ``start``) and 1 for
    points traced back from its end, used when the first run cannot reach the end; :meth:`segments`
    gives the index arrays of the branches, each in continuation order. ``complete`` means the union of
    the branches covers the range; otherwise ``gap`` is the uncovered ``(low, high)`` interval (or
    ``None``), ``status`` says why in a code (``GAP``, ``LEFT_GAP``, ``CANCELLED``; ``branch_status``
    how each run ended) and ``message`` in words. ``folds`` are :class:`maglev.continuation.Fold` in the
    curve's unit. ``method`` is what was asked (``hb``, ``shooting`` or ``auto``); each point records the
    method that produced it. The trust checks: ``h_convergence`` (harmonic-balance points re-solved with
    more harmonics) and ``method_agreement`` (harmonic balance against shooting where both apply).
    """

    parameter: str
    unit: str
    points: list
    folds: list
    complete: bool
    success: bool
    message: str
    seconds: float
    force: str = "taylor3"
    harmonics: int = 5
    branch: np.ndarray | None = None
    gap: tuple | None = None
    status: Status | None = None  # COMPLETE when complete and not given
    branch_status: tuple = ()  # how each continuation run ended (branch 0, then 1)
    h_convergence: HConvergence | None = None  # the check in H (None if not run)
    dofs: tuple = ()
    method: str = "hb"
    method_agreement: MethodAgreement | None = None

    def __post_init__(self) -> None:
        if self.branch is None:
            self.branch = np.zeros(len(self.points), dtype=int)
        self.branch = np.asarray(self.branch, dtype=int).reshape(-1)
        if self.branch.size != len(self.points):
            raise ValueError("Curve.branch needs one entry per point")
        if self.status is None:
            self.status = Status.COMPLETE if self.complete else Status.FAILED

    def segments(self) -> list:
        """Index arrays of the branches (0 first), each in continuation order; empty branches omitted."""
        return [np.flatnonzero(self.branch == b) for b in np.unique(self.branch)]

    @property
    def values(self) -> np.ndarray:
        """The continuation parameter at each point (``f`` [Hz] or the swept parameter, in its unit)."""
        if self.parameter == "f":
            return np.array([p.f for p in self.points])
        return np.array([float(getattr(p.params, self.parameter)) for p in self.points])

    @property
    def amplitude1(self) -> np.ndarray:
        """First-harmonic amplitudes, shape (points, DOFs) [m]."""
        return np.array([p.amplitude[:, 0] for p in self.points]).reshape(-1, len(self.dofs))

    @property
    def a0(self) -> np.ndarray:
        """Offsets of the vibration centre, shape (points, DOFs) [m]."""
        return np.array([p.a0 for p in self.points]).reshape(-1, len(self.dofs))

    @property
    def gap_amplitude1(self) -> np.ndarray:
        """First-harmonic amplitude of the gap change ``s`` at each point [m]."""
        return np.array([math.hypot(*(c[0] for c in p.gap_coefficients[1:])) for p in self.points])

    @property
    def stable(self) -> np.ndarray:
        """Floquet stability per point (``None`` where not computed)."""
        return np.array([p.stable for p in self.points], dtype=object)

    @property
    def notes(self) -> list:
        """Flags beside the status (they do not change it): the largest secondary-suspension stroke when it
        exceeds the model's assumed travel ``stroke_max``, with where it happens."""
        over = [(p.validity.peak_stroke, v, p.validity.stroke_limit) for p, v in zip(self.points, self.values,
                                                                                      strict=True)
                if p.validity.stroke_exceeded]
        if not over:
            return []
        stroke, where, limit = max(over)
        return [f"the secondary suspension's stroke reaches {stroke * 1e3:.3g} mm (at {where:.4g} {self.unit}), "
                f"beyond the assumed travel of {limit * 1e3:.3g} mm (stroke_max) at {len(over)} of "
                f"{len(self.points)} points: a real suspension would hit its stops there"]

    @property
    def methods(self) -> np.ndarray:
        """The method of each point (``"hb"`` or ``"shooting"``)."""
        return np.array([p.method for p in self.points], dtype=object)

    def table(self) -> Table:
        """The curve's one table: parameter, offsets, first-harmonic amplitudes (and the gap's where it is
        not a DOF), stability, branch and method. ``stable`` is 1/0 (empty where not computed); ``method``
        is 0 for harmonic balance, 1 for shooting. The CLI's ``--csv`` and the dashboard write exactly this.
        """
        a0, a1 = self.a0, self.amplitude1
        cols = [Column(self.parameter, self.unit, self.values)]
        cols += [Column(f"{d} a0", "m", a0[:, j]) for j, d in enumerate(self.dofs)]
        cols += [Column(f"{d} amplitude1", "m", a1[:, j]) for j, d in enumerate(self.dofs)]
        if "s" not in self.dofs:
            cols.append(Column("s amplitude1", "m", self.gap_amplitude1))
        cols.append(Column("stable", "", np.array([np.nan if s is None else float(bool(s)) for s in self.stable])))
        cols.append(Column("branch", "", np.asarray(self.branch, dtype=float)))
        cols.append(Column("method", "", np.array([float(m == "shooting") for m in self.methods])))
        return Table(tuple(cols))

    def to_dict(self) -> dict:
        pts = []
        for p, v, b, g in zip(self.points, self.values, self.branch, self.gap_amplitude1, strict=True):
            pts.append({
                self.parameter: float(v), "f": p.f, "a0": p.a0, "amplitude1": p.amplitude[:, 0],
                "amplitude": p.amplitude[:, :p.reported], "gap_amplitude1": float(g), "stable": p.stable,
                "branch": int(b),
                "method": p.method, "validity_ok": p.validity.ok, "peak_gap_ratio": p.validity.peak_gap_ratio,
                "fractions": p.validity.fractions, "highest_harmonic": p.validity.highest_harmonic,
                "instability": p.instability, "peak_stroke": p.validity.peak_stroke,
            })
        return {
            "parameter": self.parameter, "unit": self.unit, "force": self.force, "harmonics": self.harmonics,
            "method": self.method, "dofs": list(self.dofs), "points": pts,
            "folds": [fold_dict(f) for f in self.folds], "complete": self.complete,
            "gap": None if self.gap is None else [float(self.gap[0]), float(self.gap[1])],
            "status": self.status.value, "branch_status": [Status(b).value for b in self.branch_status],
            "success": self.success, "message": self.message, "seconds": self.seconds,
            "h_convergence": None if self.h_convergence is None else self.h_convergence.to_dict(),
            "method_agreement": None if self.method_agreement is None else self.method_agreement.to_dict(),
            "notes": self.notes,
        }


def fold_dict(fd: Fold) -> dict:
    """A turning point as JSON: the index of the point after it, its value (curve units), kind and direction."""
    return {"index": int(fd.index), "value": float(fd.value), "kind": fd.kind, "direction": fd.direction}


__all__ = ["Validity", "PeriodicSolution", "Curve", "HConvergence", "MethodAgreement", "loss_of_stability",
           "INSTABILITIES", "PHASE_WORDS", "METHODS", "Fold", "fold_dict"]
