"""Study C1 by harmonic balance: periodic solutions, amplitude-frequency curves and parameter sweeps.

The generic HB residual (:mod:`maglev.hb.residual`, vector-form force on the
gap ``s = z_e - z_g``), Floquet stability (:mod:`maglev.hb.stability`) and
pseudo-arclength continuation (:mod:`maglev.continuation`) on the model of
:mod:`maglev.models.coupled`. Scaling as in Study A: unknowns divided by the
static deflection of each DOF under ``max(A0, 1 % F0)`` on the car body,
``omega`` by ``2 pi rad/s``, the residual by that force.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from ...continuation import Fold, Settings, continue_curve, newton
from ...errors import MaglevError, ParameterError
from ...hb.residual import HBResidual
from ...hb.stability import floquet_stability
from ...models.coupled import (
    CoupledParams,
    coupled_system,
    current_rows,
    dofs,
    equilibrium_eigenvalues,
    gap_row,
    require_stable_equilibrium,
)
from ...models.magnet_force import check_force_model
from ...parameters import harmonics_count, positive_number
from ...status import Status
from ..sweep_problem import ScaledSweep
from ..two_sided import Run, TurnBack, point_collector, two_sided
from .results import Curve, PeriodicSolution, Validity

OMEGA_REF = 2.0 * math.pi
SWEEP_SCALES = {"C_L": 1.0, "kp": 1000.0, "kd": 10.0, "A0": 1.0e4, "f1": 1000.0, "f2": 10.0, "f3": 1000.0,
                "f4": 10.0, "omega1": 1.0}
SWEEP_UNITS = {"C_L": "-", "kp": "A/m", "kd": "A s/m", "A0": "N", "f1": "A/m", "f2": "A s/m", "f3": "A/m",
               "f4": "A s/m", "omega1": "rad/s"}
VALIDITY_SAMPLES = 128
H_CHECK_TOL = 0.01  # relative change of the first-harmonic amplitudes allowed when 2 harmonics are added


class CoupledHB:
    """Scaled HB problem of the coupled model at fixed parameters."""

    def __init__(self, params: CoupledParams, force: str, harmonics: int):
        check_force_model(force)
        self.params, self.force, self.H = params, force, harmonics_count(harmonics)
        self.system, self.mf = coupled_system(params, force)
        self.res = HBResidual(self.system, self.H)
        self.dofs = dofs(params)
        n = self.system.n
        self.F_ref = max(params.A0, 0.01 * params.derived().F0)
        load = np.zeros(n)
        load[0] = self.F_ref
        self.dof_scale = np.maximum(np.abs(np.linalg.solve(self.system.K, load)), 1e-12)
        if params.flexible:
            # the lightly damped beam mode (eta = 2 %) answers ~25x its static deflection: scaled by the
            # linear response at its resonance, the arclength is not all beam and the curve needs ~4x fewer points
            peak = np.abs(self.res.linear_solution(params.omega1)).reshape(n, self.res.m).max(axis=1)
            self.dof_scale = np.maximum(self.dof_scale, peak)
        self.xs = np.repeat(self.dof_scale, self.res.m)
        self.b = gap_row(params)
        self.cq, self.cv = current_rows(params)

    def fun_omega(self, y: np.ndarray, lam: float):
        R, J, Jw = self.res.evaluate(y * self.xs, lam * OMEGA_REF)
        inv = 1.0 / self.F_ref
        return R * inv, J * (self.xs * inv), Jw * (OMEGA_REF * inv)

    def fun_logomega(self, y: np.ndarray, lam: float):
        omega = OMEGA_REF * math.exp(lam)
        R, J, Jw = self.res.evaluate(y * self.xs, omega)
        inv = 1.0 / self.F_ref
        return R * inv, J * (self.xs * inv), Jw * (omega * inv)

    def samples(self, a: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(s, s', i)``: gap change, its rate and the current deviation on a 128-point grid over one period."""
        A = a.reshape(self.res.n, self.res.m)
        G, GD = _grid(self.H)
        q, qt = A @ G.T, omega * (A @ GD.T)
        return self.b @ q, self.b @ qt, self.cq @ q + self.cv @ qt

    def current_reverses(self, a: np.ndarray, omega: float) -> bool:
        """Whether the coil current ``I0 + i`` becomes negative on the orbit of coefficients ``a`` [m]."""
        return bool(np.min(self.samples(a, omega)[2]) < -self.params.derived().I0)

    def peak_gap(self, y: np.ndarray) -> float:
        A = (y * self.xs).reshape(self.res.n, self.res.m)
        return float(np.max(np.abs(self.b @ (A @ _grid(self.H)[0].T))))

    def solution(self, a: np.ndarray, omega: float, *, stability: bool, residual: float, converged: bool,
                 message: str = "") -> PeriodicSolution:
        a0, cos, sin = self.res.unpack(a)
        mult, stable = np.zeros(0, complex), None
        if stability and converged:
            hr = floquet_stability(self.res, a, omega)
            mult, stable = hr.multipliers, hr.stable
        val = validity(self, a, omega)
        if not converged:
            status = Status.NOT_CONVERGED
        elif not val.ok:
            status = Status.INVALID
        else:
            status = Status.COMPLETE
        msg = message or ("converged" if converged else "not converged")
        if converged and not val.ok:
            msg += "; " + "; ".join(val.warnings)
        return PeriodicSolution(f=omega / (2 * math.pi), omega=omega, harmonics=self.H, force=self.force,
                                dofs=self.dofs, a0=np.array(a0), cos=np.array(cos), sin=np.array(sin),
                                stable=stable, multipliers=mult, validity=val, residual=residual,
                                converged=converged, status=status, success=status == Status.COMPLETE,
                                message=msg, params=self.params)


_GRIDS: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _grid(H: int) -> tuple[np.ndarray, np.ndarray]:
    """``[1, cos k tau, sin k tau]`` and its tau-derivative on the validity grid."""
    g = _GRIDS.get(H)
    if g is None:
        tau = 2 * math.pi * np.arange(VALIDITY_SAMPLES) / VALIDITY_SAMPLES
        kt = np.outer(tau, np.arange(1, H + 1))
        k = np.arange(1, H + 1)
        G = np.hstack([np.ones((VALIDITY_SAMPLES, 1)), np.cos(kt), np.sin(kt)])
        GD = np.hstack([np.zeros((VALIDITY_SAMPLES, 1)), -k * np.sin(kt), k * np.cos(kt)])
        g = _GRIDS[H] = (G, GD)
    return g


def validity(hb: CoupledHB, a: np.ndarray, omega: float) -> Validity:
    """Peak gap and current ratios, current reversal and (taylor3) the error against the exact force."""
    p, mf = hb.params, hb.mf
    s, sd, i = hb.samples(a, omega)
    I0 = p.derived().I0
    gap = float(np.abs(s).max() / p.delta0)
    cur = float(np.abs(i).max() / I0)
    rate = sd if p.controller == "pd" else i  # the force model's second argument (kp = 0, kd = 1 for feedback)
    rev = mf.current_reverses(s, rate)
    warns = []
    if gap >= 1.0:
        warns.append(f"peak |s| is {gap:.2f} delta0: the orbit leaves the physical gap")
    elif gap > 0.5:
        warns.append(f"peak |s| is {gap:.2f} delta0: far outside small-gap linearisation")
    if rev:
        warns.append("the coil current I0 + i becomes negative, which a real magnet cannot do")
    terr = mf.taylor_error(s, rate) if mf.kind == "taylor3" else None
    if terr is not None and terr > 0.1:
        warns.append(f"the third-order force differs from the exact one by {100 * min(terr, 99.99):.0f} % "
                     "on this orbit")
    return Validity(gap, cur, rev, terr, warns)


def _solve_point(hb: CoupledHB, omega: float, a_guess: np.ndarray | None):
    """Newton from the linear response (or a guess); else a homotopy in A0 from zero forcing."""
    if a_guess is None:
        a_guess = hb.res.linear_solution(omega)
    y, ok, _, rn, _, _ = newton(hb.fun_omega, a_guess / hb.xs, omega / OMEGA_REF)
    if ok:
        return y * hb.xs, rn * hb.F_ref, True, ""
    res = hb.res

    def fun(yy, mu):
        R, J, _ = res.evaluate(yy * hb.xs, omega)
        return (R + (1.0 - mu) * res.F) / hb.F_ref, J * (hb.xs / hb.F_ref), -res.F / hb.F_ref

    def check(yy, mu):
        if hb.peak_gap(yy) >= hb.params.delta0:
            return f"the orbit leaves the physical gap at {100 * mu:.0f} % of A0"
        return None

    cr = continue_curve(fun, np.zeros(res.size), 0.0, 1.0, check=check,
                        settings=Settings(step=0.1, max_step=0.25, max_points=400))
    if cr.complete:
        last = cr.points[-1]
        return last.y * hb.xs, last.residual * hb.F_ref, True, "converged (homotopy in A0)"
    a = cr.points[-1].y * hb.xs if cr.points else y * hb.xs
    return a, math.inf, False, f"no periodic solution found: homotopy in A0 stopped ({cr.message})"


def harmonic_change(hb: CoupledHB, a: np.ndarray, omega: float) -> float:
    """Relative change of the first-harmonic amplitudes when the solution is recomputed with ``H + 2``."""
    big = CoupledHB(hb.params, hb.force, hb.H + 2)
    a0, c, s = hb.res.unpack(a)
    n = hb.res.n
    pad = np.zeros((n, 2))
    guess = big.res.pack(a0, np.hstack([c, pad]), np.hstack([s, pad]))
    y, ok, _, _, _, _ = newton(big.fun_omega, guess / big.xs, omega / OMEGA_REF)
    if not ok:
        return math.inf
    _, c2, s2 = big.res.unpack(y * big.xs)
    A1, A2 = np.hypot(c[:, 0], s[:, 0]), np.hypot(c2[:, 0], s2[:, 0])
    return float(np.max(np.abs(A2 - A1) / np.maximum(A2, 1e-12 * max(A2.max(), 1e-300))))



def periodic_solution(params: CoupledParams, f: float, *, force: str = "taylor3", harmonics: int = 5,
                      stability: bool = True, h_check: bool = True,
                      initial: PeriodicSolution | None = None) -> PeriodicSolution:
    """The periodic response at lift frequency ``f`` [Hz]; ``h_check`` compares with ``H + 2`` harmonics."""
    f = positive_number(f, "f", "Hz")
    require_stable_equilibrium(params)
    hb = CoupledHB(params, force, harmonics)
    omega = 2 * math.pi * f
    guess = None
    if initial is not None:
        if tuple(initial.dofs) != tuple(hb.dofs):
            raise ParameterError(f"the initial solution has DOFs {initial.dofs}, this model {hb.dofs}")
        h = min(hb.H, initial.harmonics)
        n = hb.res.n
        c, s = np.zeros((n, hb.H)), np.zeros((n, hb.H))
        c[:, :h], s[:, :h] = initial.cos[:, :h], initial.sin[:, :h]
        guess = hb.res.pack(initial.a0, c, s)
    a, rn, ok, msg = _solve_point(hb, omega, guess)
    sol = hb.solution(a, omega, stability=stability, residual=rn, converged=ok, message=msg)
    if ok and h_check:
        sol.h_change = harmonic_change(hb, a, omega)
        if sol.h_change > H_CHECK_TOL and sol.status == Status.COMPLETE:
            sol.status, sol.success = Status.H_NOT_CONVERGED, False
            sol.message += f"; {hb.H + 2} harmonics change the amplitudes by {100 * sol.h_change:.2g} %"
    return sol


def _checked(check, stopped: list):
    """``check`` that records in ``stopped[0]`` whether it ended the run."""

    def run_check(y, lam):
        verdict = check(y, lam)
        stopped[0] = verdict is not None
        return verdict

    return run_check


def _run_message(cr, folds: list, stopped: bool, fmt: Callable[[float], str]) -> str:
    """The continuation's message, with a turn at a fold (``stop_on_turn``) told in the curve's units."""
    if cr.status is Status.TURNED_BACK and not stopped and folds:
        return f"the branch turned back at a fold near {fmt(folds[-1].value)}"
    return cr.message


def _finish(curve: Curve, hb_of: Callable[[PeriodicSolution], CoupledHB], h_check: bool) -> Curve:
    """Validity over the points and the H check at the point of largest gap amplitude set the status."""
    bad = [p for p in curve.points if not p.validity.ok]
    if curve.points and h_check:
        p = curve.points[int(np.argmax(curve.gap_amplitude1))]
        hb = hb_of(p)
        a = hb.res.pack(p.a0, p.cos, p.sin)
        curve.h_change = harmonic_change(hb, a, p.omega)
    if curve.status == Status.COMPLETE and bad:
        curve.status = Status.INVALID
        curve.message += f"; {len(bad)} of {len(curve.points)} orbits are outside the model's validity"
    if curve.status == Status.COMPLETE and curve.h_change is not None and curve.h_change > H_CHECK_TOL:
        curve.status = Status.H_NOT_CONVERGED
        curve.message += f"; at the peak, 2 more harmonics change the amplitudes by {100 * curve.h_change:.2g} %"
    curve.success = curve.status == Status.COMPLETE
    curve.complete = curve.status in (Status.COMPLETE, Status.INVALID, Status.H_NOT_CONVERGED)
    return curve


def frequency_response(params: CoupledParams, fmin: float = 0.2, fmax: float = 30.0, *, force: str = "taylor3",
                       harmonics: int = 5, stability: bool = True, h_check: bool = True,
                       callback: Callable | None = None, max_points: int | None = None) -> Curve:
    """Amplitude-frequency curve from ``fmin`` to ``fmax`` [Hz] by pseudo-arclength continuation in ``ln f``."""
    t0 = time.perf_counter()
    fmin, fmax = positive_number(fmin, "fmin", "Hz"), positive_number(fmax, "fmax", "Hz")
    if fmax <= fmin:
        raise ParameterError(f"fmax ({fmax:g} Hz) must be larger than fmin ({fmin:g} Hz)")
    require_stable_equilibrium(params)
    hb = CoupledHB(params, force, harmonics)
    settings = Settings(step=0.05, min_step=1e-7, max_step=0.4, max_points=int(max_points or 3000))

    progress_done = [0.0]

    def run(branch: int, f_from: float, f_to: float, reach: float | None) -> Run:
        omega0 = 2 * math.pi * f_from
        a, _, ok, msg = _solve_point(hb, omega0, None)
        if not ok:
            return Run([], [], Status.START_FAILED, f"no solution at {f_from:g} Hz: {msg}")
        points: list[PeriodicSolution] = []
        overlap = [False]
        lam0, lam1 = math.log(omega0 / OMEGA_REF), math.log(2 * math.pi * f_to / OMEGA_REF)
        turn = TurnBack(lam0, lam1)

        def check(y, lam):
            omega = OMEGA_REF * math.exp(lam)
            back = turn.backwards(lam)
            if not 0.5 * 2 * math.pi * fmin <= omega <= 2.0 * 2 * math.pi * fmax:
                return (Status.TURNED_BACK,
                        f"the branch turned back and left the range at {omega / (2 * math.pi):.4g} Hz")
            if hb.peak_gap(y) >= params.delta0:
                return f"the orbit leaves the physical gap at {omega / (2 * math.pi):.4g} Hz"
            if reach is not None and omega < 2 * math.pi * reach:
                overlap[0] = True
                return f"met the branch traced from the start at {reach:.4g} Hz"
            if back and hb.current_reverses(y * hb.xs, omega):
                # winding back through folds on orbits no magnet can produce costs many points and means nothing
                return (Status.TURNED_BACK, f"the branch turned back at {omega / (2 * math.pi):.4g} Hz onto orbits "
                        "whose coil current reverses (I0 + i < 0)")
            return None

        def make(pt):
            return hb.solution(pt.y * hb.xs, OMEGA_REF * math.exp(pt.lam), stability=stability,
                               residual=pt.residual * hb.F_ref, converged=True)

        stopped = [False]
        cr = continue_curve(hb.fun_logomega, a / hb.xs, lam0, lam1, settings=settings,
                            check=_checked(check, stopped),
                            on_point=point_collector(points, branch, progress_done, callback, make),
                            stop_on_turn=branch == 1)
        folds = [Fold(fd.index, OMEGA_REF * math.exp(fd.value) / (2 * math.pi), fd.kind, fd.direction)
                 for fd in cr.folds]
        return Run(points, folds, cr.status, _run_message(cr, folds, stopped[0], lambda v: f"{v:.4g} Hz"),
                   overlap[0])

    r = two_sided(run, lambda p: p.f, fmin, fmax, lambda v: f"{v:.4g} Hz", ("the low end", "the high end"))
    curve = Curve("f", "Hz", r.points, r.folds, r.branch, False, r.status, False, r.message, 0.0, force, hb.H,
                  hb.dofs, r.gap)
    curve = _finish(curve, lambda p: hb, h_check)
    curve.seconds = time.perf_counter() - t0
    return curve


class _SweepProblem(ScaledSweep):
    """HB residual at fixed omega as a function of one parameter (scaled by ``SWEEP_SCALES``)."""

    def __init__(self, params: CoupledParams, name: str, force: str, H: int, omega: float):
        self.force, self.H = force, H
        super().__init__(params, name, SWEEP_SCALES[name], omega, CoupledHB(params, force, H))

    def build(self, params: CoupledParams) -> CoupledHB:
        return CoupledHB(params, self.force, self.H)

    def rescale(self, values) -> None:
        """Unknowns scaled by the linear response's size at the sweep's ends (as in Study A)."""
        ref = self.ref
        scale = ref.dof_scale.copy()
        for v in values:
            lin = np.abs(self.hb(v / self.scale).res.linear_solution(self.omega)).reshape(ref.res.n, ref.res.m)
            scale = np.maximum(scale, lin.max(axis=1))
        ref.dof_scale, ref.xs = scale, np.repeat(scale, ref.res.m)


def _sweep_ends(params: CoupledParams, name: str, start, stop) -> tuple[float, float]:
    """The sweep's ends as numbers, each with a stable equilibrium (typed errors otherwise)."""
    vals = []
    for label, val in (("from", start), ("to", stop)):
        try:
            val = float(val)
        except (TypeError, ValueError):
            raise ParameterError(f"{label} must be a number, not {val!r}") from None
        if not math.isfinite(val):
            raise ParameterError(f"{label} must be finite")
        require_stable_equilibrium(params.replace(**{name: val}))
        vals.append(val)
    if vals[0] == vals[1]:
        raise ParameterError("the start and the end of a sweep must differ")
    return vals[0], vals[1]


def parameter_sweep(params: CoupledParams, name: str, start: float, stop: float, *, f: float,
                    force: str = "taylor3", harmonics: int = 5, stability: bool = True, h_check: bool = True,
                    callback: Callable | None = None, max_points: int | None = None) -> Curve:
    """Periodic solutions at fixed ``f`` [Hz] while ``name`` goes from ``start`` to ``stop``."""
    t0 = time.perf_counter()
    if name not in SWEEP_SCALES:
        raise ParameterError(f"cannot sweep {name!r}: choose one of {', '.join(SWEEP_SCALES)}")
    f = positive_number(f, "f", "Hz")
    start, stop = _sweep_ends(params, name, start, stop)
    omega = 2 * math.pi * f
    prob = _SweepProblem(params.replace(**{name: start}), name, force, harmonics_count(harmonics), omega)
    prob.rescale((start, stop))
    ref, scale = prob.ref, prob.scale
    span = abs(stop - start) / scale
    lo, hi = min(start, stop), max(start, stop)
    settings = Settings(step=min(0.05, span / 20), min_step=1e-7 * max(span, 1e-3), max_step=max(span / 15, 1e-3),
                        max_points=max_points or 3000)

    progress_done = [0.0]

    def run(branch: int, v_from: float, v_to: float, reach: float | None) -> Run:
        a, _, ok, msg = _solve_point(prob.hb(v_from / scale), omega, None)
        if not ok:
            return Run([], [], Status.START_FAILED, f"no solution at {name} = {v_from:g}: {msg}")
        points: list[PeriodicSolution] = []
        overlap = [False]

        def check(y, lam):
            val = lam * scale
            if not lo - 0.5 * (hi - lo) <= val <= hi + 0.5 * (hi - lo):
                return Status.TURNED_BACK, f"the branch turned back and left the sweep range at {name} = {val:.4g}"
            try:
                unstable = np.max(equilibrium_eigenvalues(params.replace(**{name: val})).real) >= 0
            except MaglevError as exc:
                return f"stopped at {name} = {val:.4g}: {exc}"
            if unstable:
                return f"stopped at {name} = {val:.4g}: the equilibrium becomes unstable"
            if ref.peak_gap(y) >= params.delta0:
                return f"stopped at {name} = {val:.4g}: the orbit leaves the physical gap"
            if reach is not None and (v_to - v_from) * (val - reach) > 0:
                overlap[0] = True
                return f"met the branch traced from the start at {name} = {reach:.4g}"
            return None

        def make(pt):
            return prob.hb(pt.lam).solution(pt.y * ref.xs, omega, stability=stability,
                                            residual=pt.residual * ref.F_ref, converged=True)

        stopped = [False]
        cr = continue_curve(prob.fun, a / ref.xs, v_from / scale, v_to / scale, settings=settings,
                            check=_checked(check, stopped),
                            on_point=point_collector(points, branch, progress_done, callback, make),
                            stop_on_turn=branch == 1)
        folds = [Fold(fd.index, fd.value * scale, fd.kind, fd.direction) for fd in cr.folds]
        return Run(points, folds, cr.status, _run_message(cr, folds, stopped[0], lambda v: f"{name} = {v:.4g}"),
                   overlap[0])

    r = two_sided(run, lambda p: float(getattr(p.params, name)), start, stop, lambda v: f"{name} = {v:.4g}")
    curve = Curve(name, SWEEP_UNITS[name], r.points, r.folds, r.branch, False, r.status, False, r.message, 0.0,
                  force, prob.H, ref.dofs, r.gap)
    curve = _finish(curve, lambda p: CoupledHB(p.params, force, prob.H), h_check)
    curve.seconds = time.perf_counter() - t0
    return curve
