"""Duffing study: frequency response by harmonic balance and continuation (teaching and engine check).

Same engine as the lift study: :class:`maglev.hb.residual.HBResidual`,
:func:`maglev.continuation.continue_curve`, Floquet stability. Frequencies
are angular (rad/s): the oscillator's natural unit. Unknowns are scaled by
the linear resonance amplitude ``F/(c w_n)`` (at most ``10 F/k``), ``omega`` by ``sqrt(k/m)``, the residual by ``F``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..continuation import ContinuationPoint, Fold, Scaling, Settings, continue_curve
from ..errors import ParameterError, UnstableEquilibriumError
from ..hb.residual import HBResidual
from ..hb.stability import floquet_stability
from ..kernels.corrector import LINEAR
from ..models.duffing import DuffingParams, duffing_system
from ..parameters import frequency_range, harmonics_count
from ..periodic.model import OrbitModel
from ..results import Column, Table
from ..status import Status


class DuffingModel(OrbitModel):
    """The Duffing oscillator as the periodic-orbit layer sees it (one DOF ``x``, no magnet; the layer's
    frequencies are in Hz, ``f = omega / 2 pi``): shooting and harmonic balance on the textbook case."""

    dofs = ("x",)
    sweep_scales = {"F": 0.1, "k3": 1.0, "c": 0.05}
    sweep_units = {"F": "N", "k3": "N/m^3", "c": "N s/m"}
    #: one DOF: its two multipliers multiply to exp(-c T / m) < 1, so no complex pair reaches the unit circle
    #: (no Neimark-Sacker point), and its equilibrium is stable exactly for c > 0, k > 0 (no boundary to trace)
    boundary_kinds = ("fold", "pd")
    parameter_ranges = {"F": (0.0, 10.0), "k3": (-1.0, 10.0), "c": (0.0, 1.0)}

    def __init__(self, params: DuffingParams, force: str = "cubic"):
        super().__init__(params, "cubic")

    def build(self):
        return duffing_system(self.params), None

    def require_stable(self) -> None:
        if not self.equilibrium_stable():
            raise UnstableEquilibriumError("the Duffing oscillator needs c > 0 and k > 0 for a stable equilibrium")

    def equilibrium_stable(self) -> bool:
        return self.params.c > 0 and self.params.k > 0

    @property
    def F_ref(self) -> float:
        return float(self.params.F)

    @property
    def delta0(self) -> float:
        return math.inf

    @property
    def stroke_row(self) -> np.ndarray:
        return np.zeros(1)

    @property
    def scale_frequencies(self) -> tuple[float, ...]:
        return (math.sqrt(self.params.k / self.params.m),)


@dataclass
class DuffingPoint:
    omega: float  # [rad/s]
    a0: float
    cos: np.ndarray  # (H,)
    sin: np.ndarray  # (H,)
    stable: bool | None
    multipliers: np.ndarray

    @property
    def amplitude(self) -> np.ndarray:
        return np.hypot(self.cos, self.sin)

    def to_dict(self) -> dict:
        return {"omega": self.omega, "a0": self.a0, "cos": self.cos, "sin": self.sin,
                "amplitude": self.amplitude, "amplitude1": float(self.amplitude[0]), "stable": self.stable}


@dataclass
class DuffingCurve:
    """Periodic solutions against ``omega`` [rad/s]; ``folds`` are :class:`maglev.continuation.Fold` in rad/s."""

    points: list
    folds: list
    complete: bool
    success: bool
    message: str
    seconds: float
    harmonics: int
    status: Status = Status.COMPLETE

    @property
    def omega(self) -> np.ndarray:
        return np.array([p.omega for p in self.points])

    @property
    def amplitude1(self) -> np.ndarray:
        return np.array([p.amplitude[0] for p in self.points])

    @property
    def stable(self) -> np.ndarray:
        return np.array([p.stable for p in self.points], dtype=object)

    def table(self) -> Table:
        return Table((
            Column("omega", "rad/s", self.omega), Column("a0", "m", np.array([p.a0 for p in self.points])),
            Column("amplitude1", "m", self.amplitude1),
            Column("stable", "", np.array([np.nan if s is None else float(bool(s)) for s in self.stable])),
        ))

    def to_dict(self) -> dict:
        folds = [{"index": f.index, "omega": f.value, "value": f.value, "direction": f.direction}
                 for f in self.folds]
        return {"parameter": "omega", "unit": "rad/s", "harmonics": self.harmonics,
                "points": [p.to_dict() for p in self.points], "folds": folds, "complete": self.complete,
                "status": self.status.value, "success": self.success, "message": self.message,
                "seconds": self.seconds}


def frequency_response(params: DuffingParams, wmin: float = 0.5, wmax: float = 3.0, *, harmonics: int = 1,
                       stability: bool = True, callback: Callable[[DuffingPoint, float], Any] | None = None,
                       max_points: int = 3000) -> DuffingCurve:
    """Amplitude-frequency curve of the Duffing oscillator from ``wmin`` to ``wmax`` [rad/s]."""
    t0 = time.perf_counter()
    wmin, wmax = frequency_range(wmin, wmax, "rad/s", ("wmin", "wmax"))
    harmonics = harmonics_count(harmonics)
    if params.F <= 0:
        raise ParameterError("F must be > 0 for a forced response")
    sysm = duffing_system(params)
    res = HBResidual(sysm, int(harmonics))
    wref = math.sqrt(params.k / params.m)
    # amplitude scale: the linear resonance peak F/(c w_n) (or 10 F/k without damping), capped by the static one
    peak = params.F / (params.c * wref) if params.c > 0 else 10 * params.F / params.k
    scaling = Scaling(np.full(res.size, min(peak, 10 * params.F / params.k)), params.F)

    def fun(a, lam):  # lam = omega / w_n
        R, J, Jw = res.evaluate(a, lam * wref)
        return R, J, Jw * wref

    fun.scaled_corrector = lambda su, sr: res.corrector(LINEAR, wref, su, sr)  # the same corrector, compiled

    points: list[DuffingPoint] = []

    def on_point(pt: ContinuationPoint, progress: float):
        w = pt.lam * wref
        a = pt.y
        a0, c, s = res.unpack(a)
        st, mult = None, np.zeros(0, complex)
        if stability:
            hr = floquet_stability(res, a, w)
            st, mult = hr.stable, hr.multipliers
        p = DuffingPoint(w, float(a0[0]), c[0].copy(), s[0].copy(), st, mult)
        points.append(p)
        return callback(p, progress) if callback else None

    def check(y, lam):
        if lam <= 0:
            return (Status.TURNED_BACK, "the curve turned back to omega <= 0")
        return None

    cr = continue_curve(fun, res.linear_solution(wmin), wmin / wref, wmax / wref, scaling=scaling,
                        settings=Settings(step=0.02, max_step=0.1, max_points=max_points), check=check,
                        on_point=on_point)
    folds = [Fold(f.index, f.value * wref, f.kind, f.direction) for f in cr.folds]
    msg = cr.message
    if cr.status is Status.COMPLETE:
        msg = f"reached wmax = {wmax:g} rad/s with {len(points)} points and {len(folds)} folds"
    return DuffingCurve(points, folds, cr.complete, cr.success, msg, time.perf_counter() - t0, harmonics,
                        cr.status)


@dataclass
class DuffingSweep:
    """A slow frequency sweep by time integration: each frequency starts from the previous one's end state.

    Swept up and down through a fold region it shows the jump phenomenon: the
    response follows one stable branch until that branch ends at a fold, then
    jumps to the other one.
    """

    omega: np.ndarray  #: [rad/s], in the order swept
    amplitude1: np.ndarray  #: first-harmonic amplitude of x over the last period [m]
    direction: str  #: "up" or "down"
    settle_periods: int
    status: Status
    success: bool
    message: str
    seconds: float

    def table(self) -> Table:
        return Table((Column("omega", "rad/s", self.omega), Column("amplitude1", "m", self.amplitude1)))

    def to_dict(self) -> dict:
        return {"direction": self.direction, "settle_periods": self.settle_periods, "omega": self.omega,
                "amplitude1": self.amplitude1, "units": {"omega": "rad/s", "amplitude1": "m"},
                "status": self.status.value, "success": self.success, "message": self.message,
                "seconds": self.seconds}


def _first_harmonic(x: np.ndarray, phase: np.ndarray) -> float:
    """Amplitude of the first harmonic of samples ``x`` at ``phase`` = omega t over one period."""
    return float(2.0 * abs(np.mean(x * np.exp(-1j * phase))))


def time_sweep(params: DuffingParams, omegas, *, direction: str = "up", settle_periods: int = 40,
               samples: int = 64, escape: float | None = None, callback=None) -> DuffingSweep:
    """Sweep ``omegas`` [rad/s] up (ascending) or down (descending) by time integration.

    At each frequency the state left by the previous one is integrated for
    ``settle_periods`` periods (transients decay), then one more period is
    sampled and its first-harmonic amplitude recorded. The sweep stops with
    status ``DIVERGED`` when ``|x|`` exceeds ``escape`` (default ``100 F/k``:
    a softening spring can lose its bounded orbit) and keeps what it found.
    ``callback(None, progress)`` is called after each frequency (progress in
    0..1); returning ``False`` stops the sweep (status ``CANCELLED``).
    """
    from scipy.integrate import solve_ivp

    t0 = time.perf_counter()
    if direction not in ("up", "down"):
        raise ParameterError(f"direction must be 'up' or 'down', got {direction!r}")
    w = np.sort(np.asarray(omegas, dtype=float).ravel())
    if w.size == 0 or not np.all(np.isfinite(w)) or w[0] <= 0:
        raise ParameterError("omegas must be finite and > 0 rad/s")
    if int(settle_periods) < 1:
        raise ParameterError("settle_periods must be >= 1")
    w = w if direction == "up" else w[::-1]
    m, c, k, k3, F = params.m, params.c, params.k, params.k3, params.F
    limit = escape if escape is not None else 100.0 * F / k

    def rhs(t, y, om):
        return (y[1], (F * math.cos(om * t) - c * y[1] - k * y[0] - k3 * y[0] ** 3) / m)

    y, amps = np.zeros(2), []
    status, msg = Status.COMPLETE, ""
    for om in w:
        T = 2.0 * math.pi / om
        n = int(settle_periods)
        # the last sample is the end state (phase 0 again), the start of the next frequency
        t_eval = np.minimum(n * T + np.linspace(0.0, T, samples + 1), (n + 1) * T)
        sol = solve_ivp(rhs, (0.0, (n + 1) * T), y, args=(om,), t_eval=t_eval, rtol=1e-7, atol=1e-10, method="DOP853")
        if not sol.success or not np.all(np.isfinite(sol.y)) or np.max(np.abs(sol.y[0])) > limit:
            status, msg = Status.DIVERGED, f"|x| left the bounded range (> {limit:g} m) at omega = {om:.4g} rad/s"
            break
        amps.append(_first_harmonic(sol.y[0, :-1], om * t_eval[:-1]))
        y = sol.y[:, -1]
        if callback is not None and callback(None, len(amps) / w.size) is False:
            status, msg = Status.CANCELLED, f"cancelled at omega = {om:.4g} rad/s"
            break
    done = w[:len(amps)]
    if status is Status.COMPLETE:
        msg = f"swept {direction} over {done.size} frequencies, {int(settle_periods)} periods each"
    return DuffingSweep(done, np.asarray(amps), direction, int(settle_periods), status, status is Status.COMPLETE,
                        msg, time.perf_counter() - t0)
