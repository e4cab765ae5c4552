"""Study A: periodic response of the lift model by harmonic balance, continuation and time integration.

Composes :mod:`maglev.models.lift` (the model), :mod:`maglev.hb` (residual,
Hill stability) and :mod:`maglev.continuation` (the generic engine). No I/O.

Scaling: unknowns are the Fourier coefficients divided by a per-DOF length
(the static deflection of that DOF under ``max(A0, 1 % F0)`` on the car body;
the car body moves ~60-100x more than the magnet), ``omega`` is divided by
``2 pi · 1 rad/s``-ish ``OMEGA_REF`` and the residual by that force. Swept
parameters are divided by a typical magnitude (``SWEEP_SCALES``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

import numpy as np

from ..continuation import ContinuationPoint, Settings, continue_curve, newton
from ..errors import MaglevError, ParameterError
from ..hb.basis import evaluate_series, evaluate_series_derivative
from ..hb.residual import HBResidual
from ..hb.stability import floquet_stability
from ..models.lift import (
    DOFS, LiftParams, equilibrium_eigenvalues, lift_system, require_stable_equilibrium,
)
from ..models.magnet_force import FORCE_MODELS, MagnetForce, check_force_model
from ..parameters import positive_number

OMEGA_REF = 2.0 * math.pi  # rad/s: frequency scale of the continuation (1 Hz)
SWEEP_SCALES = {"C_L": 1.0, "kp": 1000.0, "kd": 10.0, "A0": 1.0e4}
SWEEP_UNITS = {"C_L": "-", "kp": "A/m", "kd": "A s/m", "A0": "N"}
VALIDITY_SAMPLES = 128


# --------------------------------------------------------------------------- results

@dataclass
class Validity:
    """Whether a periodic solution lies where the model means something."""

    peak_gap_ratio: float  # peak |s| / delta0
    peak_current_ratio: float  # peak |i| / I0
    current_reverses: bool  # I0 + i < 0 somewhere on the orbit
    taylor_error: Optional[float]  # max |dF_taylor - dF_exact| / max |dF_exact| (taylor3 only)
    warnings: list = field(default_factory=list)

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
        }


@dataclass
class PeriodicSolution:
    """A periodic response ``q(t) = a0 + sum cos_k cos(k w t) + sin_k sin(k w t)`` [m]."""

    f: float
    omega: float
    harmonics: int
    force: str
    a0: np.ndarray  # (3,)
    cos: np.ndarray  # (3, H)
    sin: np.ndarray  # (3, H)
    stable: Optional[bool]
    multipliers: np.ndarray
    validity: Validity
    residual: float
    converged: bool
    message: str
    params: LiftParams
    exponents: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    dofs: tuple = DOFS

    @property
    def amplitude(self) -> np.ndarray:
        return np.hypot(self.cos, self.sin)

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    def _force_model(self) -> MagnetForce:
        from ..models.lift import magnet_force

        return magnet_force(self.params, self.force)

    def displacement(self, t) -> np.ndarray:
        """``q(t)``, shape (3, n) [m]."""
        return evaluate_series(self.a0, self.cos, self.sin, self.omega, t)

    def velocity(self, t) -> np.ndarray:
        """``q'(t)``, shape (3, n) [m/s]."""
        return evaluate_series_derivative(self.cos, self.sin, self.omega, t)

    def current(self, t) -> np.ndarray:
        """Total coil current ``I0 + kp s + kd s'`` [A]."""
        s = self.displacement(t)[2]
        v = self.velocity(t)[2]
        return self._force_model().current(s, v)

    def magnet_force(self, t) -> np.ndarray:
        """Total magnet force ``F0 + dF`` of this solution's force model [N]."""
        s = self.displacement(t)[2]
        v = self.velocity(t)[2]
        return self._force_model().total(s, v)

    def to_dict(self) -> dict:
        return {
            "f": self.f,
            "omega": self.omega,
            "harmonics": self.harmonics,
            "force": self.force,
            "dofs": list(self.dofs),
            "a0": self.a0,
            "cos": self.cos,
            "sin": self.sin,
            "amplitude": self.amplitude,
            "stable": self.stable,
            "multipliers": self.multipliers,
            "validity": self.validity.to_dict(),
            "residual": self.residual,
            "converged": self.converged,
            "message": self.message,
        }


@dataclass
class Fold:
    index: int  # the point after the turning point
    value: float  # located parameter value (Hz for frequency curves)
    kind: str = "fold"
    direction: str = "max"

    def to_dict(self) -> dict:
        return {"index": self.index, "value": self.value, "kind": self.kind, "direction": self.direction}


@dataclass
class Curve:
    """Periodic solutions against ``f`` or a swept parameter, in one or two branches.

    ``branch[i]`` is 0 for points traced from the start of the range (``fmin``
    or ``start``) and 1 for points traced back from its end, used when the
    first run cannot reach the end; :meth:`segments` gives the index arrays of
    the branches, each in continuation order. ``complete`` means the union of
    the branches covers the range; otherwise ``gap`` is the uncovered
    ``(low, high)`` interval (or ``None``) and ``message`` says why.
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
    branch: Optional[np.ndarray] = None
    gap: Optional[tuple] = None

    def __post_init__(self) -> None:
        if self.branch is None:
            self.branch = np.zeros(len(self.points), dtype=int)
        self.branch = np.asarray(self.branch, dtype=int).reshape(-1)
        if self.branch.size != len(self.points):
            raise ValueError("Curve.branch needs one entry per point")

    def segments(self) -> list:
        """Index arrays of the branches (0 first), each in continuation order; empty branches omitted."""
        return [np.flatnonzero(self.branch == b) for b in np.unique(self.branch)]

    @property
    def values(self) -> np.ndarray:
        if self.parameter == "f":
            return np.array([p.f for p in self.points])
        return np.array([getattr(p.params, self.parameter) for p in self.points])

    @property
    def amplitude1(self) -> np.ndarray:
        return np.array([p.amplitude[:, 0] for p in self.points]).reshape(-1, 3)

    @property
    def a0(self) -> np.ndarray:
        return np.array([p.a0 for p in self.points]).reshape(-1, 3)

    @property
    def stable(self) -> np.ndarray:
        return np.array([p.stable for p in self.points], dtype=object)

    def to_dict(self) -> dict:
        pts = []
        for p, v, b in zip(self.points, self.values, self.branch):
            pts.append({
                self.parameter: float(v),
                "f": p.f,
                "a0": p.a0,
                "amplitude1": p.amplitude[:, 0],
                "amplitude": p.amplitude,
                "stable": p.stable,
                "branch": int(b),
                "validity_ok": p.validity.ok,
                "peak_gap_ratio": p.validity.peak_gap_ratio,
            })
        return {
            "parameter": self.parameter,
            "unit": self.unit,
            "force": self.force,
            "harmonics": self.harmonics,
            "dofs": list(DOFS),
            "points": pts,
            "folds": [f.to_dict() for f in self.folds],
            "complete": self.complete,
            "gap": None if self.gap is None else [float(self.gap[0]), float(self.gap[1])],
            "success": self.success,
            "message": self.message,
            "seconds": self.seconds,
        }


@dataclass
class LiftModes:
    eigenvalues: np.ndarray  # (6,) complex [1/s], sorted by magnitude
    frequencies_hz: np.ndarray  # one per mode (complex pair or real eigenvalue): |lambda| / 2 pi
    damping_ratios: np.ndarray  # -Re(lambda) / |lambda| (1 for a real, overdamped eigenvalue)
    stable: bool
    success: bool
    message: str
    kp_min: float

    def to_dict(self) -> dict:
        return {
            "eigenvalues": self.eigenvalues,
            "frequencies_hz": self.frequencies_hz,
            "damping_ratios": self.damping_ratios,
            "stable": self.stable,
            "success": self.success,
            "message": self.message,
            "kp_min": self.kp_min,
        }


# --------------------------------------------------------------------------- linear analysis

def linear_modes(params: LiftParams) -> LiftModes:
    """Eigenvalues, natural frequencies and damping ratios of the linearised closed loop."""
    ev = equilibrium_eigenvalues(params)
    ev = ev[np.argsort(np.abs(ev))]
    modes = ev[ev.imag >= 0]
    mag = np.abs(modes)
    freqs = mag / (2 * math.pi)
    zeta = np.where(mag > 0, -modes.real / np.where(mag > 0, mag, 1.0), 1.0)
    stable = bool(np.max(ev.real) < 0)
    d = params.derived()
    if stable:
        msg = f"stable equilibrium; first mode {freqs[0]:.4g} Hz (damping ratio {zeta[0]:.3g})"
    else:
        msg = f"unstable equilibrium (largest real part {np.max(ev.real):.3g} 1/s); kp must exceed {d.kp_min:.4g} A/m"
    return LiftModes(ev, freqs, zeta, stable, True, msg, d.kp_min)


# --------------------------------------------------------------------------- harmonic balance

class LiftHB:
    """Scaled HB problem of the lift model at fixed parameters (used by every HB function here)."""

    def __init__(self, params: LiftParams, force: str, harmonics: int, n_samples: int | None = None):
        check_force_model(force)
        if int(harmonics) != harmonics or harmonics < 1 or harmonics > 50:
            raise ParameterError(f"harmonics must be an integer between 1 and 50, not {harmonics!r}")
        self.params = params
        self.force = force
        self.H = int(harmonics)
        self.system, self.mf = lift_system(params, force)
        self.res = HBResidual(self.system, self.H, n_samples)
        d = params.derived()
        self.F_ref = max(params.A0, 0.01 * d.F0)
        static = np.abs(np.linalg.solve(self.system.K, np.array([self.F_ref, 0.0, 0.0])))
        static = np.maximum(static, 1e-12)
        self.dof_scale = static
        self.xs = np.repeat(static, self.res.m)

    def fun_omega(self, y: np.ndarray, lam: float):
        """Scaled residual with ``lam = omega / OMEGA_REF``."""
        R, J, Jw = self.res.evaluate(y * self.xs, lam * OMEGA_REF)
        inv = 1.0 / self.F_ref
        return R * inv, J * (self.xs * inv), Jw * (OMEGA_REF * inv)

    def fun_logomega(self, y: np.ndarray, lam: float):
        """Scaled residual with ``lam = ln(omega / OMEGA_REF)`` (the frequency-continuation parameter)."""
        omega = OMEGA_REF * math.exp(lam)
        R, J, Jw = self.res.evaluate(y * self.xs, omega)
        inv = 1.0 / self.F_ref
        return R * inv, J * (self.xs * inv), Jw * (omega * inv)

    def gap_samples(self, y: np.ndarray) -> np.ndarray:
        """The gap change ``s`` on a fine grid (128 samples per period) for scaled unknowns ``y``."""
        c = (y * self.xs)[self.res.sl]
        Ec, Es = _validity_grid(self.H)
        return c[0] + Ec @ c[1 : self.H + 1] + Es @ c[self.H + 1 :]

    def current_reverses(self, a: np.ndarray, omega: float) -> bool:
        """Whether the coil current ``I0 + kp s + kd s'`` becomes negative on the orbit of coefficients ``a`` [m]."""
        c = a[self.res.sl]
        Ec, Es = _validity_grid(self.H)
        k = np.arange(1, self.H + 1) * omega
        s = c[0] + Ec @ c[1 : self.H + 1] + Es @ c[self.H + 1 :]
        v = Ec @ (k * c[self.H + 1 :]) - Es @ (k * c[1 : self.H + 1])
        return bool(np.min(self.mf.I0 + self.params.kp * s + self.params.kd * v) < 0)

    def solution(self, a: np.ndarray, omega: float, *, stability: bool, residual: float,
                 converged: bool, message: str = "") -> PeriodicSolution:
        a0, cos, sin = self.res.unpack(a)
        exps = np.zeros(0, complex)
        mult = np.zeros(0, complex)
        stable = None
        if stability and converged:
            hr = floquet_stability(self.res, a, omega)
            exps, mult, stable = hr.exponents, hr.multipliers, hr.stable
        val = validity(self.params, self.mf, a0, cos, sin, omega)
        return PeriodicSolution(
            f=omega / (2 * math.pi), omega=omega, harmonics=self.H, force=self.force,
            a0=np.array(a0), cos=np.array(cos), sin=np.array(sin), stable=stable,
            multipliers=mult, validity=val, residual=residual, converged=converged,
            message=message or ("converged" if converged else "not converged"),
            params=self.params, exponents=exps,
        )


_GRIDS: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _validity_grid(H: int):
    g = _GRIDS.get(H)
    if g is None:
        tau = 2 * math.pi * np.arange(VALIDITY_SAMPLES) / VALIDITY_SAMPLES
        kt = np.outer(tau, np.arange(1, H + 1))
        g = _GRIDS[H] = (np.cos(kt), np.sin(kt))
    return g


_BASES: dict[int, np.ndarray] = {}


def _validity_basis(H: int) -> np.ndarray:
    """``[1, cos k tau, sin k tau]`` on the validity grid, shape (VALIDITY_SAMPLES, 2H + 1)."""
    G = _BASES.get(H)
    if G is None:
        Ec, Es = _validity_grid(H)
        G = _BASES[H] = np.hstack([np.ones((VALIDITY_SAMPLES, 1)), Ec, Es])
    return G


def validity(params: LiftParams, mf: MagnetForce, a0, cos, sin, omega: float) -> Validity:
    """Validity indicators of an orbit (peak gap and current ratios, current reversal, Taylor error)."""
    H = cos.shape[-1]
    G = _validity_basis(H)
    k = np.arange(1, H + 1) * omega
    # s and s' on the grid in one product: rows [a0, cos, sin] and [0, k sin, -k cos]
    C = np.empty((2 * H + 1, 2))
    C[0] = (a0[2], 0.0)
    C[1:H + 1, 0], C[H + 1:, 0] = cos[2], sin[2]
    C[1:H + 1, 1], C[H + 1:, 1] = k * sin[2], -k * cos[2]
    sv = G @ C
    s, v = sv[:, 0], sv[:, 1]
    i = params.kp * s + params.kd * v
    I0 = mf.I0
    gap = float(np.abs(s).max() / params.delta0)
    cur = float(np.abs(i).max() / I0) if I0 > 0 else math.inf
    rev = bool(i.min() < -I0)
    terr = None
    warns = []
    if gap >= 1.0:
        warns.append(f"peak |s| is {gap:.2f} delta0: the orbit leaves the physical gap")
    elif gap > 0.5:
        warns.append(f"peak |s| is {gap:.2f} delta0: far outside small-gap linearisation")
    if rev:
        warns.append("the coil current I0 + i becomes negative, which a real magnet cannot do")
    if mf.kind == "taylor3":
        if s.min() > -params.delta0:
            # inline (same formulas as MagnetForce.exact_delta / taylor_delta: the gap is open here)
            u = I0 + i
            w = params.delta0 + s
            ex = mf.G * (u / w) ** 2 - mf.F0
            m1, m2, m3, m4, m5, m6, m7, m8 = mf.mu
            ss, vv = s * s, v * v
            ta = m1 * s + m2 * v + ss * (m3 + m6 * s) + (s * v) * (m4 + m7 * s) + vv * (m5 + m8 * s)
            den = float(np.abs(ex).max())
            terr = float(np.abs(ta - ex).max() / den) if den > 0 else 0.0
        else:
            terr = math.inf
        if terr > 0.1:
            warns.append(f"the third-order force differs from the exact one by {100 * min(terr, 99.99):.0f} % on this orbit")
    return Validity(gap, cur, rev, terr, warns)


def _initial_coefficients(hb: LiftHB, initial: Optional[PeriodicSolution]) -> np.ndarray:
    if initial is None:
        return None
    H = hb.H
    h = min(H, initial.harmonics)
    cos = np.zeros((3, H))
    sin = np.zeros((3, H))
    cos[:, :h] = initial.cos[:, :h]
    sin[:, :h] = initial.sin[:, :h]
    return hb.res.pack(initial.a0, cos, sin)


def _check_frequency(f: float, name: str = "f") -> float:
    return positive_number(f, name, "Hz")


class _TurnBack:
    """For a ``check`` hook: is the run moving away from its end (between a fold and the next)?

    ``check`` is called once per accepted point, in order, so comparing with
    the previous call's parameter tells the direction of travel.
    """

    def __init__(self, lam0: float, lam_end: float):
        self.d = 1.0 if lam_end >= lam0 else -1.0
        self.last = lam0

    def backwards(self, lam: float) -> bool:
        back = self.d * (lam - self.last) < 0
        self.last = lam
        return back


def _solve_point(hb: LiftHB, omega: float, a_guess: Optional[np.ndarray]):
    """Newton at fixed omega from a guess; falls back to a homotopy in A0 from the linear response."""
    lam = omega / OMEGA_REF
    if a_guess is None:
        a_guess = hb.res.linear_solution(omega)
    y, ok, it, rn, _, _ = newton(hb.fun_omega, a_guess / hb.xs, lam)
    if ok:
        return y * hb.xs, rn, True, ""
    # homotopy: continue in the forcing amplitude from 0 to A0 at fixed omega
    p = hb.params
    if p.A0 <= 0:
        return y * hb.xs, rn, False, "Newton did not converge"
    res = hb.res

    def fun(yy, mu):
        a = yy * hb.xs
        R, J, _ = res.evaluate(a, omega)
        # dR/dmu: forcing enters as -mu * A0 * e_sin1
        Jl = -res.F
        R = R + (1.0 - mu) * res.F
        return R / hb.F_ref, J * (hb.xs / hb.F_ref), Jl / hb.F_ref

    turn = _TurnBack(0.0, 1.0)

    def check(yy, mu):
        if np.max(np.abs(hb.gap_samples(yy))) >= p.delta0:
            return f"the orbit leaves the physical gap (|s| >= delta0) at {100 * mu:.0f} % of A0"
        if turn.backwards(mu) and hb.current_reverses(yy * hb.xs, omega):
            return (f"the branch turned back at {100 * mu:.0f} % of A0 onto orbits whose coil current "
                    "reverses (I0 + i < 0)")
        return None

    cr = continue_curve(fun, np.zeros(res.size), 0.0, 1.0, settings=Settings(step=0.1, max_step=0.25, max_points=400),
                        check=check)
    if cr.complete:
        last = cr.points[-1]
        return last.y * hb.xs, last.residual, True, "converged (homotopy in A0)"
    msg = f"no periodic solution found: homotopy in A0 stopped ({cr.message})"
    a = cr.points[-1].y * hb.xs if cr.points else y * hb.xs
    return a, math.inf, False, msg


def periodic_solution(params: LiftParams, f: float, *, force: str = "taylor3", harmonics: int = 5,
                      initial: Optional[PeriodicSolution] = None, stability: bool = True) -> PeriodicSolution:
    """The periodic response at lift frequency ``f`` [Hz] (Newton from the linear response or ``initial``)."""
    f = _check_frequency(f)
    require_stable_equilibrium(params)
    hb = LiftHB(params, force, harmonics)
    omega = 2 * math.pi * f
    a, rn, ok, msg = _solve_point(hb, omega, _initial_coefficients(hb, initial))
    return hb.solution(a, omega, stability=stability, residual=rn, converged=ok, message=msg)


@dataclass
class _Run:
    """One continuation run of a two-sided curve: its solutions, folds (caller's units) and engine result."""

    points: list
    folds: list
    cr: Any
    message: str
    overlap: bool = False  # stopped because it reached the part of the range the other run covers


def _first_warning(points: list, values: np.ndarray, fmt) -> str:
    """Where a run's orbits first stop being physical (current reversal, leaving the gap), as a phrase."""
    for p, v in zip(points, values):
        if p.validity.peak_gap_ratio >= 1.0:
            return f"the orbit leaves the gap from {fmt(v)} on"
        if p.validity.current_reverses:
            return f"the coil current I0 + i reverses from {fmt(v)} on"
    return ""


def _two_sided(trace: Callable[[int, float, float, Optional[float]], _Run], value_of, start: float, stop: float,
               fmt, end_names: tuple[str, str]) -> tuple[list, list, np.ndarray, bool, str, Optional[tuple]]:
    """Trace from ``start`` to ``stop``; if that run cannot reach ``stop``, trace a second run from ``stop`` back.

    ``trace(branch, from, to, reach)`` runs one continuation (``reach``: the
    value the first run got to, at which the second one may stop). Returns
    ``(points, folds, branch, complete, message, gap)``; ``gap`` is
    ``(low, high)`` of the uncovered interval or ``None``.
    """
    d = 1.0 if stop > start else -1.0
    r0 = trace(0, start, stop, None)
    branch0 = np.zeros(len(r0.points), dtype=int)
    if r0.cr.complete or r0.cr.reason == "cancelled":
        return r0.points, r0.folds, branch0, r0.cr.complete, r0.message, None
    v0 = np.array([value_of(p) for p in r0.points])
    reach = float(v0[np.argmax(d * v0)]) if v0.size else None
    r1 = trace(1, stop, start, reach)
    points = r0.points + r1.points
    folds = r0.folds + [Fold(fd.index + len(r0.points), fd.value, fd.kind, fd.direction) for fd in r1.folds]
    branch = np.concatenate([branch0, np.ones(len(r1.points), dtype=int)])
    v1 = np.array([value_of(p) for p in r1.points])
    lo_name, hi_name = end_names
    if r1.cr.reason == "cancelled":
        return points, folds, branch, False, "cancelled", None
    reach1 = float(v1[np.argmin(d * v1)]) if v1.size else stop
    covered = r1.cr.complete or r1.overlap or (reach is not None and d * reach >= d * reach1)
    if covered:
        msg = (f"covered {fmt(start)} to {fmt(stop)} in two branches: from {lo_name} {r0.message}; "
               f"the rest was traced from {hi_name}")
        return points, folds, branch, True, msg, None
    a = start if reach is None else reach
    gap = (min(a, reach1), max(a, reach1))
    why0 = _first_warning(r0.points, v0, fmt) if r0.points else ""
    why1 = _first_warning(r1.points, v1, fmt)
    physical = {r0.cr.reason, r1.cr.reason} & {"stopped", "turned_back", "start_failed"}
    lead = "no physical periodic solution found" if physical else "not covered (limits of the continuation)"
    msg = (f"{lead} between {fmt(gap[0])} and {fmt(gap[1])}: "
           f"from {lo_name}, {r0.message}" + (f" ({why0})" if why0 else "")
           + f"; from {hi_name}, {r1.message}" + (f" ({why1})" if why1 else ""))
    return points, folds, branch, False, msg, gap


def _point_collector(points: list, branch: int, progress_done: list, callback, make_solution):
    """The continuation's per-point hook for one branch of a two-sided run.

    Builds the :class:`PeriodicSolution` of each accepted point, keeps it, and
    reports overall progress to the user's ``callback`` (branch 0 covers the
    range up to where it got, branch 1 the rest); the callback's ``False``
    cancels the run.
    """

    def on_point(pt: ContinuationPoint, progress: float):
        sol = make_solution(pt)
        points.append(sol)
        if branch == 0:
            progress_done[0] = max(progress_done[0], progress)
        else:
            progress = progress_done[0] + (1.0 - progress_done[0]) * progress
        if callback is not None:
            return callback(sol, progress)
        return None

    return on_point


def frequency_response(params: LiftParams, fmin: float = 0.2, fmax: float = 30.0, *, force: str = "taylor3",
                       harmonics: int = 5, stability: bool = True,
                       callback: Optional[Callable[[PeriodicSolution, float], Any]] = None,
                       max_points: int | None = None) -> Curve:
    """Amplitude-frequency curve from ``fmin`` to ``fmax`` [Hz] by pseudo-arclength continuation.

    If the run from ``fmin`` cannot reach ``fmax`` (it folds back, leaves the
    physical gap, the step collapses...), a second run goes from ``fmax``
    downwards and stops at its own first fold, at the frequency the first run
    reached, or for the same reasons; the curve then has two branches
    (``Curve.branch``, ``Curve.segments()``) and ``message`` says where the
    gap between them is and why.
    """
    from ..continuation import ContinuationResult

    t0 = time.perf_counter()
    fmin = _check_frequency(fmin, "fmin")
    fmax = _check_frequency(fmax, "fmax")
    if fmax <= fmin:
        raise ParameterError(f"fmax ({fmax:g} Hz) must be larger than fmin ({fmin:g} Hz)")
    require_stable_equilibrium(params)
    hb = LiftHB(params, force, harmonics)
    settings = Settings(step=0.05, min_step=1e-7, max_step=0.4, max_points=int(max_points or 3000))
    progress_done = [0.0]
    hz = lambda v: f"{v:.4g} Hz"  # noqa: E731

    def trace(branch: int, f_from: float, f_to: float, reach: Optional[float]) -> _Run:
        omega0 = 2 * math.pi * f_from
        a, rn, ok, msg = _solve_point(hb, omega0, None)
        points: list[PeriodicSolution] = []
        end = "fmin" if branch == 0 else "fmax"
        if not ok:
            cr = ContinuationResult(message=f"no solution at {end} = {f_from:g} Hz: {msg}", reason="start_failed")
            return _Run(points, [], cr, cr.message)
        overlap = [False]

        def check(y, lam):
            omega = OMEGA_REF * math.exp(lam)
            if branch == 0 and omega < 0.5 * omega0:
                return f"the branch turned back below fmin/2 = {f_from / 2:g} Hz (it folded back near resonance)"
            if branch == 1 and omega > 2.0 * omega0:
                return f"the branch turned back above 2 fmax = {2 * f_from:g} Hz"
            peak = float(np.max(np.abs(hb.gap_samples(y))))
            if peak >= params.delta0:
                return (f"stopped at f = {omega / (2 * math.pi):.4g} Hz: the orbit leaves the physical gap "
                        f"(peak |s| = {peak * 1e3:.3g} mm >= delta0 = {params.delta0 * 1e3:.3g} mm)")
            if reach is not None and omega / (2 * math.pi) < reach:
                overlap[0] = True
                return f"met the branch traced from fmin at {reach:.4g} Hz"
            return None

        on_point = _point_collector(
            points, branch, progress_done, callback,
            lambda pt: hb.solution(pt.y * hb.xs, OMEGA_REF * math.exp(pt.lam), stability=stability,
                                   residual=pt.residual * hb.F_ref, converged=True))

        lam0, lam1 = math.log(omega0 / OMEGA_REF), math.log(2 * math.pi * f_to / OMEGA_REF)
        cr = continue_curve(hb.fun_logomega, a / hb.xs, lam0, lam1, settings=settings, check=check,
                            on_point=on_point, stop_on_turn=(branch == 1))
        folds = [Fold(fd.index, OMEGA_REF * math.exp(fd.value) / (2 * math.pi), fd.kind, fd.direction)
                 for fd in cr.folds]
        message = cr.message
        if cr.reason == "step_collapse" and points:
            message = f"the step size collapsed after f = {points[-1].f:.5g} Hz (no converged solution with a smaller step)"
        elif cr.reason == "turned_back" and folds:
            message = f"the branch turned back at a fold at {folds[-1].value:.4g} Hz"
        elif cr.reason == "done":
            message = f"reached {'fmax' if branch == 0 else 'fmin'} = {f_to:g} Hz with {len(points)} points and {len(folds)} folds"
        if branch == 0 and folds and cr.reason == "stopped":
            if "turned back below" in message:
                message = f"the branch turned back at a fold at {folds[0].value:.4g} Hz (then unstable, it does not come back)"
            else:
                message = f"the branch folds at {folds[0].value:.4g} Hz, then {message}"
        return _Run(points, folds, cr, message, overlap[0])

    points, folds, branch, complete, message, gap = _two_sided(
        trace, lambda p: p.f, fmin, fmax, hz, ("fmin", "fmax"))
    return Curve(parameter="f", unit="Hz", points=points, folds=folds, complete=complete, success=complete,
                 message=message, seconds=time.perf_counter() - t0, force=force, harmonics=hb.H,
                 branch=branch, gap=gap)



class _SweepProblem:
    """Residual of the lift HB at fixed omega as a function of one parameter (scaled)."""

    def __init__(self, params: LiftParams, name: str, force: str, H: int, omega: float, scale: float):
        self.base, self.name, self.force, self.H, self.omega, self.scale = params, name, force, H, omega, scale
        self.ref = LiftHB(params, force, H)
        self._cache: dict[float, LiftHB] = {}

    def rescale(self, values) -> None:
        """Scale the unknowns by the response's size over the sweep, not by the static deflection.

        Near a resonance the orbit is many times the static deflection, so
        with static scales the arclength is almost all coefficient change and
        the parameter advances by tiny steps (an A0 sweep at 1 Hz took ~1000
        points). Per DOF, the largest coefficient of the linear response at
        the sweep's ends (at least the static deflection) is used.
        """
        ref = self.ref
        scale = ref.dof_scale.copy()
        for v in values:
            hb = self.hb(v / self.scale)
            lin = np.abs(hb.res.linear_solution(self.omega)).reshape(ref.res.n, ref.res.m)
            scale = np.maximum(scale, lin.max(axis=1))
        ref.dof_scale = scale
        ref.xs = np.repeat(scale, ref.res.m)

    def hb(self, lam: float) -> LiftHB:
        hb = self._cache.get(lam)
        if hb is None:
            if len(self._cache) > 8:
                self._cache.clear()
            p = self.base.replace(**{self.name: lam * self.scale})
            hb = LiftHB(p, self.force, self.H)
            self._cache[lam] = hb
        return hb

    def fun(self, y: np.ndarray, lam: float):
        ref = self.ref
        a = y * ref.xs
        try:
            hb = self.hb(lam)
            R, J, _ = hb.res.evaluate(a, self.omega)
            dl = 1e-6 * max(1.0, abs(lam))
            R2 = self.hb(lam + dl).res.evaluate(a, self.omega, jacobian=False)
        except MaglevError:
            n = y.size
            return np.full(n, np.nan), np.full((n, n), np.nan), np.full(n, np.nan)
        inv = 1.0 / ref.F_ref
        return R * inv, J * (ref.xs * inv), (R2 - R) / dl * inv


def parameter_sweep(params: LiftParams, name: str, start: float, stop: float, *, f: float,
                    force: str = "taylor3", harmonics: int = 5, stability: bool = True,
                    callback: Optional[Callable[[PeriodicSolution, float], Any]] = None,
                    max_points: int | None = None) -> Curve:
    """Periodic solutions at fixed ``f`` while ``name`` (``C_L kp kd A0``) goes from ``start`` to ``stop``.

    Like :func:`frequency_response`, a run that cannot reach ``stop`` is
    followed by a second run from ``stop`` back towards ``start``.
    """
    from ..continuation import ContinuationResult

    t0 = time.perf_counter()
    if name not in SWEEP_SCALES:
        raise ParameterError(f"cannot sweep {name!r}: choose one of {', '.join(SWEEP_SCALES)}")
    f = _check_frequency(f)
    for label, val in (("start", start), ("stop", stop)):
        try:
            val = float(val)
        except (TypeError, ValueError):
            raise ParameterError(f"{label} must be a number, not {val!r}") from None
        if not math.isfinite(val):
            raise ParameterError(f"{label} must be finite")
        require_stable_equilibrium(params.replace(**{name: val}))
    start, stop = float(start), float(stop)
    if start == stop:
        raise ParameterError("start and stop of a sweep must differ")
    check_force_model(force)
    omega = 2 * math.pi * f
    scale = SWEEP_SCALES[name]
    p0 = params.replace(**{name: start})
    prob = _SweepProblem(p0, name, force, int(harmonics), omega, scale)
    prob.rescale((start, stop))
    ref = prob.ref
    lo, hi = min(start, stop), max(start, stop)
    span = abs(stop - start) / scale
    settings = Settings(step=min(0.05, span / 20), min_step=1e-7 * max(span, 1e-3), max_step=max(span / 15, 1e-3),
                        max_points=max_points or 3000)
    unit = SWEEP_UNITS[name]
    fmt = lambda v: f"{name} = {v:.4g}"  # noqa: E731
    progress_done = [0.0]

    def trace(branch: int, v_from: float, v_to: float, reach: Optional[float]) -> _Run:
        d = 1.0 if v_to > v_from else -1.0
        hb0 = prob.hb(v_from / scale)
        a, rn, ok, msg = _solve_point(hb0, omega, None)
        points: list[PeriodicSolution] = []
        if not ok:
            cr = ContinuationResult(message=f"no solution at {name} = {v_from:g}: {msg}", reason="start_failed")
            return _Run(points, [], cr, cr.message)
        overlap = [False]
        turn = _TurnBack(v_from / scale, v_to / scale)

        def check(y, lam):
            val = lam * scale
            if not (lo - 0.5 * (hi - lo) <= val <= hi + 0.5 * (hi - lo)):
                return f"the branch turned back and left the sweep range at {name} = {val:.4g} (it folded)"
            try:
                p = params.replace(**{name: val})
            except MaglevError as exc:
                return f"stopped at {name} = {val:.4g}: {exc}"
            if np.max(equilibrium_eigenvalues(p).real) >= 0:
                return f"stopped at {name} = {val:.4g}: the equilibrium becomes unstable"
            peak = float(np.max(np.abs(ref.gap_samples(y))))
            if peak >= params.delta0:
                return (f"stopped at {name} = {val:.4g}: the orbit leaves the physical gap "
                        f"(peak |s| = {peak * 1e3:.3g} mm >= delta0)")
            if turn.backwards(lam) and prob.hb(lam).current_reverses(y * ref.xs, omega):
                # winding back and forth through folds on orbits no magnet can produce costs
                # thousands of points and means nothing: stop at the first such turn
                return (f"the branch turned back at {name} = {val:.4g} onto orbits whose coil current "
                        "reverses (I0 + i < 0)")
            if reach is not None and d * (val - reach) > 0:
                overlap[0] = True
                return f"met the branch traced from start at {name} = {reach:.4g}"
            return None

        on_point = _point_collector(
            points, branch, progress_done, callback,
            lambda pt: prob.hb(pt.lam).solution(pt.y * ref.xs, omega, stability=stability,
                                                residual=pt.residual * ref.F_ref, converged=True))

        cr = continue_curve(prob.fun, a / ref.xs, v_from / scale, v_to / scale, settings=settings, check=check,
                            on_point=on_point, stop_on_turn=(branch == 1))
        folds = [Fold(fd.index, fd.value * scale, fd.kind, fd.direction) for fd in cr.folds]
        message = cr.message
        if cr.reason == "step_collapse" and points:
            message = (f"the step size collapsed after {name} = {getattr(points[-1].params, name):.5g} "
                       "(no converged solution with a smaller step)")
        elif cr.reason == "turned_back" and folds:
            message = f"the branch turned back at a fold at {name} = {folds[-1].value:.4g}"
        elif cr.reason == "done":
            message = f"reached {name} = {v_to:g} with {len(points)} points and {len(folds)} folds"
        return _Run(points, folds, cr, message, overlap[0])

    points, folds, branch, complete, message, gap = _two_sided(
        trace, lambda p: float(getattr(p.params, name)), start, stop, fmt, ("start", "stop"))
    return Curve(parameter=name, unit=unit, points=points, folds=folds, complete=complete, success=complete,
                 message=message, seconds=time.perf_counter() - t0, force=force, harmonics=prob.H,
                 branch=branch, gap=gap)



__all__ = [
    "FORCE_MODELS", "LiftParams", "Validity", "PeriodicSolution", "Fold", "Curve", "LiftModes",
    "linear_modes", "periodic_solution", "frequency_response", "parameter_sweep", "time_simulation",
    "LiftSimResult", "validity", "LiftHB",
]


# --------------------------------------------------------------------------- time integration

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
    steady: Optional[dict]  # a0, cos, sin, amplitude of the last period (None if it stopped early)
    f: float = 0.0
    force_model: str = "taylor3"
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {
            "f": self.f, "force": self.force_model, "dofs": list(DOFS), "success": self.success,
            "message": self.message, "events": self.events, "gap_closed": self.gap_closed,
            "steady": self.steady, "seconds": self.seconds, "samples": int(self.t.size),
        }


def time_simulation(params: LiftParams, f: float, *, periods: float = 200, force: str = "taylor3",
                    initial: Optional[PeriodicSolution] = None, harmonics: int = 5,
                    samples_per_period: int = 32, rtol: float = 1e-8, method: str = "LSODA") -> LiftSimResult:
    """Integrate the lift model at lift frequency ``f`` [Hz] for ``periods`` periods (solve_ivp).

    Starts at rest, or on the orbit of ``initial`` (a :class:`PeriodicSolution`).
    Stops when the gap closes (``delta0 + s <= 0``) or the magnet escapes
    (``|s| > 5 delta0``). ``steady`` holds the Fourier coefficients of the last period.
    """
    from ..timeint import Event, simulate, steady_state_coefficients

    t0 = time.perf_counter()
    f = _check_frequency(f)
    try:
        periods = float(periods)
    except (TypeError, ValueError):
        raise ParameterError(f"periods must be a number, not {periods!r}") from None
    if not math.isfinite(periods) or periods <= 0 or periods > 1e5:
        raise ParameterError(f"periods = {periods!r} must be positive (at most 1e5)")
    if int(harmonics) != harmonics or not 1 <= harmonics <= 50:
        raise ParameterError(f"harmonics must be an integer between 1 and 50, not {harmonics!r}")
    check_force_model(force)
    require_stable_equilibrium(params)
    sysm, mf = lift_system(params, force)
    omega = 2 * math.pi * f
    T = 2 * math.pi / omega
    t_end = periods * T
    if initial is not None:
        y0 = np.concatenate([initial.displacement(0.0)[:, 0], initial.velocity(0.0)[:, 0]])
    else:
        y0 = np.zeros(6)
    d0 = params.delta0
    events = [
        Event("gap_closed", lambda t, y: d0 + y[2], -1.0, "the air gap closed (the magnet hit the guideway)"),
        Event("escaped", lambda t, y: 5 * d0 - abs(y[2]), -1.0, "the magnet left the model's range (|s| > 5 delta0)"),
    ]
    n_out = int(min(max(samples_per_period * periods, 200), 200000))
    t_eval = np.linspace(0.0, t_end, n_out + 1)
    scale = np.abs(np.linalg.solve(sysm.K, np.array([max(params.A0, 1.0), 0, 0])))
    atol = np.concatenate([scale, scale * max(omega, 1.0)]) * 1e-9
    sim = simulate(sysm, omega, t_end, y0, t_eval=t_eval, events=events, method=method, rtol=rtol, atol=atol,
                   dense_output=True, max_step=T / 8)
    s, v = sim.q[2], sim.v[2]
    gap_closed = any(e["name"] == "gap_closed" for e in sim.events)
    steady = None
    if sim.success and sim.sol is not None and periods >= 1:
        a0, c, sn = steady_state_coefficients(sim.sol, t_end, omega, harmonics, 3)
        steady = {"a0": a0, "cos": c, "sin": sn, "amplitude": np.hypot(c, sn)}
    with np.errstate(invalid="ignore"):
        cur = mf.current(s, v)
        frc = mf.total(s, v)
    return LiftSimResult(t=sim.t, q=sim.q, v=sim.v, current=cur, force=frc, success=sim.success,
                         message=sim.message if not sim.success else f"integrated {periods:g} periods",
                         events=sim.events, gap_closed=gap_closed, steady=steady, f=f, force_model=force,
                         seconds=time.perf_counter() - t0)
