"""Result types of Study A (plain dataclasses with units, a status code and one table each)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...continuation import Fold
from ...hb.basis import evaluate_series, evaluate_series_derivative
from ...models.lift import DOFS, LiftParams, magnet_force
from ...models.magnet_force import MagnetForce
from ...results import Column, Table
from ...status import Status, is_good
from ..curve_points import PointArrays


@dataclass
class Validity:
    """Whether a periodic solution lies where the model means something."""

    peak_gap_ratio: float  # peak |s| / delta0
    peak_current_ratio: float  # peak |i| / I0
    current_reverses: bool  # I0 + i < 0 somewhere on the orbit
    taylor_error: float | None  # max |dF_taylor - dF_exact| / max |dF_exact| (taylor3 only)
    warnings: list = field(default_factory=list)
    # shares of the period [0..1]: current_zero and saturated (the PD demand below 0 / above i_max),
    # rail_contact (gap < skid_gap), set_down (gap > gap_max); see MagnetForce.fractions
    fractions: dict = field(default_factory=dict)
    highest_harmonic: float = 0.0  # A_H / sqrt(sum A_k^2) of the magnet s: near 0 when H is enough

    @property
    def ok(self) -> bool:
        return not self.warnings

    def to_dict(self) -> dict:
        return {
            "peak_gap_ratio": self.peak_gap_ratio,
            "peak_current_ratio": self.peak_current_ratio,
            "current_reverses": self.current_reverses,
            "taylor_error": self.taylor_error,
            "warnings": list(self.warnings),
            "ok": self.ok,
            "fractions": dict(self.fractions),
            "highest_harmonic": self.highest_harmonic,
        }


@dataclass
class PeriodicSolution:
    """A periodic response ``q(t) = a0 + sum cos_k cos(k w t) + sin_k sin(k w t)`` [m].

    ``status`` is ``COMPLETE`` for a converged orbit inside the model's range,
    ``INVALID`` for a converged one outside it (see ``validity``) and
    ``NOT_CONVERGED`` otherwise; ``success`` is true only for ``COMPLETE``.
    """

    f: float  # [Hz]
    omega: float  # [rad/s]
    harmonics: int
    force: str
    a0: np.ndarray  # (3,) [m]
    cos: np.ndarray  # (3, H) [m]
    sin: np.ndarray  # (3, H) [m]
    stable: bool | None
    multipliers: np.ndarray
    validity: Validity
    residual: float  # [N]
    converged: bool
    message: str
    params: LiftParams
    exponents: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    dofs: tuple = DOFS
    status: Status | None = None  # derived from converged / validity when not given

    def __post_init__(self) -> None:
        if self.status is None:
            self.status = (Status.NOT_CONVERGED if not self.converged
                           else Status.COMPLETE if self.validity.ok else Status.INVALID)

    @property
    def success(self) -> bool:
        return is_good(self.status)

    @property
    def amplitude(self) -> np.ndarray:
        return np.hypot(self.cos, self.sin)

    def phases_text(self) -> str:
        """The shares of the period in words ("" if nothing clips or touches), e.g. for a status line."""
        words = dict(PHASE_WORDS)
        if self.force != "bounded":
            words["current_zero"] = "the coil current would have to reverse"
            words["saturated"] = "the current would exceed i_max"
        return "; ".join(f"{words[k]} for {100 * v:.3g} % of the period"
                         for k, v in self.validity.fractions.items() if v > 0 and k in words)

    @property
    def instability(self) -> str | None:
        """How the orbit is unstable (see :func:`loss_of_stability`); ``None`` if stable or not computed."""
        return loss_of_stability(self.multipliers) if self.stable is False else None

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    def _force_model(self) -> MagnetForce:
        return magnet_force(self.params, self.force)

    def displacement(self, t) -> np.ndarray:
        """``q(t)``, shape (3, n) [m]."""
        return evaluate_series(self.a0, self.cos, self.sin, self.omega, t)

    def velocity(self, t) -> np.ndarray:
        """``q'(t)``, shape (3, n) [m/s]."""
        return evaluate_series_derivative(self.cos, self.sin, self.omega, t)

    def current(self, t) -> np.ndarray:
        """Total coil current ``I0 + kp s + kd s'`` [A]."""
        return self._force_model().current(self.displacement(t)[2], self.velocity(t)[2])

    def magnet_force(self, t) -> np.ndarray:
        """Total magnet force ``F0 + dF`` of this solution's force model [N]."""
        return self._force_model().total(self.displacement(t)[2], self.velocity(t)[2])

    def table(self) -> Table:
        """Fourier coefficients per harmonic (row 0: the offset ``a0``)."""
        cols = [Column("harmonic", "", np.arange(0, self.harmonics + 1))]
        amp = self.amplitude
        for j, d in enumerate(self.dofs):
            cols += [Column(f"{d} cos", "m", np.r_[self.a0[j], self.cos[j]]),
                     Column(f"{d} sin", "m", np.r_[0.0, self.sin[j]]),
                     Column(f"{d} amplitude", "m", np.r_[abs(self.a0[j]), amp[j]])]
        return Table(tuple(cols))

    def to_dict(self) -> dict:
        return {
            "f": self.f, "omega": self.omega, "harmonics": self.harmonics, "force": self.force,
            "dofs": list(self.dofs), "a0": self.a0, "cos": self.cos, "sin": self.sin,
            "amplitude": self.amplitude, "stable": self.stable, "multipliers": self.multipliers,
            "instability": self.instability,
            "validity": self.validity.to_dict(), "residual": self.residual, "converged": self.converged,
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
    """The check of a curve in the number of harmonics: chosen points re-solved with ``harmonics``.

    ``points`` are ``{"value", "kind" ("peak", "fold", "picked"), "difference", "converged"}``;
    a difference is ``max(|A1_H2 - A1_H|, |a0_H2 - a0_H|) / A1_H`` of the magnet ``s`` (what the
    charts show: first-harmonic amplitude and offset), ``inf`` where the re-solve did not converge. ``converged`` when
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
class Curve(PointArrays):
    """Periodic solutions against ``f`` or a swept parameter, in one or two branches.

    ``branch[i]`` is 0 for points traced from the start of the range (``fmin``
    or ``start``) and 1 for points traced back from its end, used when the
    first run cannot reach the end; :meth:`segments` gives the index arrays of
    the branches, each in continuation order. ``complete`` means the union of
    the branches covers the range; otherwise ``gap`` is the uncovered
    ``(low, high)`` interval (or ``None``), ``status`` says why in a code
    (``GAP``, ``LEFT_GAP``, ``CANCELLED``; ``branch_status`` how each run
    ended) and ``message`` in words. ``folds`` are :class:`maglev.continuation.Fold` in
    the curve's unit.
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
    dofs: tuple = DOFS

    def __post_init__(self) -> None:
        if self.branch is None:
            self.branch = np.zeros(len(self.points), dtype=int)
        self.branch = np.asarray(self.branch, dtype=int).reshape(-1)
        if self.branch.size != len(self.points):
            raise ValueError("Curve.branch needs one entry per point")
        if self.status is None:
            self.status = Status.COMPLETE if self.complete else Status.FAILED

    def table(self) -> Table:
        """The curve's one table: parameter, offsets, first-harmonic amplitudes, stability, branch.

        ``stable`` is 1/0 (empty where not computed); ``branch`` is 0 for
        points traced from the start of the range, 1 for those traced back
        from its end. The CLI's ``--csv`` and the dashboard write exactly this.
        """
        a0, a1 = self.a0, self.amplitude1
        cols = [Column(self.parameter, self.unit, self.values)]
        cols += [Column(f"{d} a0", "m", a0[:, j]) for j, d in enumerate(DOFS)]
        cols += [Column(f"{d} amplitude1", "m", a1[:, j]) for j, d in enumerate(DOFS)]
        cols.append(Column("stable", "", np.array([np.nan if s is None else float(bool(s)) for s in self.stable])))
        cols.append(Column("branch", "", np.asarray(self.branch, dtype=float)))
        return Table(tuple(cols))

    def to_dict(self) -> dict:
        pts = []
        for p, v, b in zip(self.points, self.values, self.branch, strict=True):
            pts.append({
                self.parameter: float(v), "f": p.f, "a0": p.a0, "amplitude1": p.amplitude[:, 0],
                "amplitude": p.amplitude, "stable": p.stable, "branch": int(b),
                "validity_ok": p.validity.ok, "peak_gap_ratio": p.validity.peak_gap_ratio,
                "fractions": p.validity.fractions, "highest_harmonic": p.validity.highest_harmonic,
                "instability": p.instability,
            })
        return {
            "parameter": self.parameter, "unit": self.unit, "force": self.force, "harmonics": self.harmonics,
            "dofs": list(DOFS), "points": pts,
            "folds": [{"index": f.index, "value": f.value, "kind": f.kind, "direction": f.direction}
                      for f in self.folds],
            "complete": self.complete,
            "gap": None if self.gap is None else [float(self.gap[0]), float(self.gap[1])],
            "status": self.status.value, "branch_status": [Status(b).value for b in self.branch_status],
            "success": self.success, "message": self.message, "seconds": self.seconds,
            "h_convergence": None if self.h_convergence is None else self.h_convergence.to_dict(),
        }


@dataclass
class LiftModes:
    eigenvalues: np.ndarray  # (6,) complex [1/s], sorted by magnitude
    frequencies_hz: np.ndarray  # one per mode (complex pair or real eigenvalue): |lambda| / 2 pi
    damping_ratios: np.ndarray  # -Re(lambda) / |lambda| (1 for a real, overdamped eigenvalue)
    stable: bool
    success: bool
    message: str
    kp_min: float  # [A/m]
    status: Status = Status.COMPLETE  # UNSTABLE for an unstable equilibrium

    def table(self) -> Table:
        n = len(self.frequencies_hz)
        return Table((Column("mode", "", np.arange(1, n + 1)), Column("f", "Hz", self.frequencies_hz),
                      Column("damping ratio", "", self.damping_ratios)))

    def to_dict(self) -> dict:
        return {
            "eigenvalues": self.eigenvalues, "frequencies_hz": self.frequencies_hz,
            "damping_ratios": self.damping_ratios, "stable": self.stable, "status": self.status.value,
            "success": self.success, "message": self.message, "kp_min": self.kp_min,
        }


@dataclass
class LiftSimResult:
    """A time integration of the lift model (``q``, ``v`` per DOF ``z_c, z_f, s``)."""

    t: np.ndarray  # [s]
    q: np.ndarray  # (3, n) [m]
    v: np.ndarray  # (3, n) [m/s]
    current: np.ndarray  # total coil current [A]
    force: np.ndarray  # total magnet force [N]
    success: bool
    message: str
    events: list
    gap_closed: bool
    steady: dict | None  # a0, cos, sin, amplitude of the last period [m] (None if it stopped early)
    f: float = 0.0  # [Hz]
    force_model: str = "taylor3"
    seconds: float = 0.0
    status: Status | None = None  # COMPLETE, GAP_CLOSED, DIVERGED (escaped, or the solver gave up) or FAILED

    def __post_init__(self) -> None:
        if self.status is None:
            names = {e.get("name") for e in self.events}
            # a solver that gives up without an event (step size underflow) has met a blow-up
            self.status = (Status.COMPLETE if self.success else Status.GAP_CLOSED if self.gap_closed
                           else Status.DIVERGED if ("escaped" in names or not names) else Status.FAILED)

    def table(self) -> Table:
        cols = [Column("t", "s", self.t)] + [Column(d, "m", self.q[j]) for j, d in enumerate(DOFS)]
        cols += [Column("current", "A", self.current), Column("force", "N", self.force)]
        return Table(tuple(cols))

    @property
    def event(self) -> dict | None:
        """What ended a failed run, ``{"name", "t", "message"}``: its terminal event or, when the solver
        gave up, ``name`` = the status (``diverged``) at the last time reached; ``None`` for a full run."""
        if self.events:
            return self.events[-1]
        if self.success:
            return None
        t_end = float(self.t[-1]) if np.size(self.t) else 0.0
        return {"name": self.status.value, "t": t_end, "message": self.message}

    def to_dict(self) -> dict:
        ev = self.event
        return {
            "f": self.f, "force": self.force_model, "dofs": list(DOFS), "status": self.status.value,
            "success": self.success, "message": self.message, "events": self.events,
            "event": None if ev is None else ev.get("name"), "time": None if ev is None else ev.get("t"),
            "gap_closed": self.gap_closed, "steady": self.steady, "seconds": self.seconds,
            "samples": int(self.t.size),
        }


__all__ = ["Validity", "PeriodicSolution", "Fold", "Curve", "HConvergence", "LiftModes", "LiftSimResult",
           "loss_of_stability", "INSTABILITIES", "PHASE_WORDS"]
