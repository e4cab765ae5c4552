"""Periodic solutions of the lift model: one point by Newton, curves by continuation from both ends.

``frequency_response`` and ``parameter_sweep`` differ only in their
:class:`_Branches` (what is continued, how a point is checked and named);
both trace each branch with the one :func:`_trace_branch` and join the
branches with the generic :func:`maglev.studies.two_sided.two_sided`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...continuation import ContinuationResult, Fold, Settings, continue_curve, newton
from ...errors import MaglevError, ParameterError
from ...models.lift import LiftParams, equilibrium_eigenvalues, require_stable_equilibrium
from ...models.magnet_force import check_force_model
from ...parameters import frequency_range, harmonics_count, number, positive_number
from ...status import Status, is_good
from ..two_sided import Run, TurnBack, point_collector, two_sided
from .checks import h_convergence
from .problem import OMEGA_REF, SWEEP_SCALES, SWEEP_UNITS, LiftHB, SweepProblem
from .results import Curve, PeriodicSolution

Callback = Callable[[PeriodicSolution, float], Any]
# a frequency curve of a piecewise-smooth force (bounded) may have corners where the arclength step
# collapses; continuation then jumps 0.1 %, 0.3 % or 1 % in frequency (Newton at fixed f) and goes on
NONSMOOTH_JUMPS = (1e-3, 3e-3, 1e-2)


def _initial_coefficients(hb: LiftHB, initial: PeriodicSolution | None) -> np.ndarray | None:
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


def _homotopy(hb: LiftHB, omega: float) -> ContinuationResult:
    """Continue in the forcing amplitude from 0 to A0 at fixed omega (a start when Newton fails)."""
    res = hb.res

    def fun(yy, mu):
        R, J, _ = res.evaluate(yy * hb.xs, omega)
        # dR/dmu: forcing enters as -mu * A0 * e_sin1
        return (R + (1.0 - mu) * res.F) / hb.F_ref, J * (hb.xs / hb.F_ref), -res.F / hb.F_ref

    turn = TurnBack(0.0, 1.0)

    def check(yy, mu):
        if hb.leaves_gap(yy) is not None:
            return f"the orbit leaves the physical gap (|s| >= delta0) at {100 * mu:.0f} % of A0"
        if turn.backwards(mu) and hb.current_reverses(yy * hb.xs, omega):
            return (Status.TURNED_BACK, f"the branch turned back at {100 * mu:.0f} % of A0 onto orbits whose "
                    "coil current reverses (I0 + i < 0)")
        return None

    smooth = hb.mf.smooth
    return continue_curve(fun, np.zeros(res.size), 0.0, 1.0, check=check,
                          settings=Settings(step=0.1, max_step=0.25, max_points=400, damped=not smooth,
                                            jumps=() if smooth else NONSMOOTH_JUMPS, max_jumps=5))


def _solve_point(hb: LiftHB, omega: float, a_guess: np.ndarray | None):
    """Newton at fixed omega from a guess; falls back to a homotopy in A0 from the linear response."""
    if a_guess is None:
        a_guess = hb.res.linear_solution(omega)
    y, ok, it, rn, _, _ = newton(hb.fun_omega, a_guess / hb.xs, omega / OMEGA_REF)
    if ok:
        return y * hb.xs, rn, True, ""
    if hb.params.A0 <= 0:
        return y * hb.xs, rn, False, "Newton did not converge"
    cr = _homotopy(hb, omega)
    if cr.complete:
        last = cr.points[-1]
        return last.y * hb.xs, last.residual, True, "converged (homotopy in A0)"
    a = cr.points[-1].y * hb.xs if cr.points else y * hb.xs
    return a, math.inf, False, f"no periodic solution found: homotopy in A0 stopped ({cr.message})"


def periodic_solution(params: LiftParams, f: float, *, force: str = "taylor3", harmonics: int = 5,
                      initial: PeriodicSolution | None = None, stability: bool = True) -> PeriodicSolution:
    """The periodic response at lift frequency ``f`` [Hz] (Newton from the linear response or ``initial``)."""
    f = _check_frequency(f)
    require_stable_equilibrium(params)
    hb = LiftHB(params, force, harmonics)
    omega = 2 * math.pi * f
    a, rn, ok, msg = _solve_point(hb, omega, _initial_coefficients(hb, initial))
    return hb.solution(a, omega, stability=stability, residual=rn, converged=ok, message=msg)


# --------------------------------------------------------------------------- curves

@dataclass
class _Branches:
    """What one kind of curve continues, and how it checks and names its points."""

    fun: Callable
    xs: np.ndarray  # scale of the unknowns [m]
    settings: Settings
    lam: Callable[[float], float]  # caller's value -> continuation parameter
    value: Callable[[float], float]  # continuation parameter -> caller's value
    value_of: Callable[[PeriodicSolution], float]
    solve_start: Callable[[float], tuple]  # value -> (a, residual, ok, message)
    solution: Callable  # ContinuationPoint -> PeriodicSolution
    make_check: Callable  # (branch, v_from, v_to, reach, overlap) -> check hook
    label: Callable[[int, float], str]  # (end 0/1, value) -> "fmin = 0.2 Hz"
    at: Callable[[float], str]  # value -> "f = 1.2345 Hz"
    fold_at: Callable[[float], str]  # value -> "1.234 Hz"
    fold_prefix: bool = False  # branch 0 says where it folded before why it stopped


def _branch_message(b: _Branches, cr: ContinuationResult, branch: int, v_to: float, points: list,
                    folds: list) -> str:
    """The sentence for how one branch ended (written once for every kind of curve)."""
    if b.fold_prefix and branch == 0 and folds and cr.status in (Status.STOPPED, Status.TURNED_BACK):
        if cr.status is Status.TURNED_BACK:  # the check saw the branch run away below the range
            return (f"the branch turned back at a fold at {b.fold_at(folds[0].value)} "
                    "(then unstable, it does not come back)")
        return f"the branch folds at {b.fold_at(folds[0].value)}, then {cr.message}"
    if cr.status is Status.STEP_COLLAPSE and points:
        return (f"the step size collapsed after {b.at(b.value_of(points[-1]))} "
                "(no converged solution with a smaller step)")
    if cr.status is Status.TURNED_BACK and folds and branch == 1:  # stopped at its first fold
        return f"the branch turned back at a fold at {b.fold_at(folds[-1].value)}"
    jumps = (f" ({len(cr.jumps)} jumps of at most 1 % across corners of the non-smooth branch)"
             if cr.jumps else "")
    if cr.status is Status.COMPLETE:
        return f"reached {b.label(1 - branch, v_to)} with {len(points)} points and {len(folds)} folds{jumps}"
    return cr.message + jumps


def _trace_branch(b: _Branches, branch: int, v_from: float, v_to: float, reach: float | None,
                  progress_done: list, callback: Callback | None) -> Run:
    """One continuation run of a two-sided curve, from ``v_from`` towards ``v_to``."""
    a, _, ok, msg = b.solve_start(v_from)
    if not ok:
        return Run([], [], Status.START_FAILED, f"no solution at {b.label(branch, v_from)}: {msg}")
    points: list[PeriodicSolution] = []
    overlap = [False]
    wander = Wandering(b.value_of)
    collect = point_collector(points, branch, progress_done, callback, b.solution)

    def on_point(pt, progress):
        if collect(pt, progress) is False:
            return False
        return wander.seen(points[-1])

    cr = continue_curve(b.fun, a / b.xs, b.lam(v_from), b.lam(v_to), settings=b.settings,
                        check=b.make_check(branch, v_from, v_to, reach, overlap), on_point=on_point,
                        stop_on_turn=(branch == 1))
    folds = [Fold(fd.index, b.value(fd.value), fd.kind, fd.direction) for fd in cr.folds]
    if wander.fired:
        return Run(points, folds, Status.SPURIOUS, wander.message(b.fold_at), overlap[0])
    return Run(points, folds, cr.status, _branch_message(b, cr, branch, v_to, points, folds), overlap[0])


SPURIOUS_TURNS = 4  # turns on invalid, unstable orbits after which a branch is called spurious


class Wandering:
    """Counts the turns (folds) a branch makes on orbits that are both invalid and not stable.

    Such a branch of the truncated model (the coil current reverses, the
    Taylor force is far off) can wind back and forth through dozens of folds
    and thousands of points; it means nothing physical. After
    :data:`SPURIOUS_TURNS` such turns :meth:`seen` returns ``False`` (the
    continuation's cancel) and the caller ends the run with ``SPURIOUS``.
    """

    def __init__(self, value_of: Callable[[PeriodicSolution], float]):
        self.value_of = value_of
        self.last: float | None = None
        self.direction = 0.0
        self.turns: list[float] = []
        self.fired = False

    def seen(self, p: PeriodicSolution) -> bool:
        v = self.value_of(p)
        if self.last is not None and v != self.last:
            d = 1.0 if v > self.last else -1.0
            if self.direction and d != self.direction and p.stable is not True and not p.validity.ok:
                self.turns.append(v)
            self.direction = d
        self.last = v
        self.fired = len(self.turns) >= SPURIOUS_TURNS
        return not self.fired

    def message(self, fmt: Callable[[float], str]) -> str:
        return (f"spurious: the branch wound through {len(self.turns)} folds (from {fmt(self.turns[0])}) on "
                "orbits that are outside the model's range and unstable; stopped there (a branch of the "
                "truncated model, not a physical response: try more harmonics or another force model)")


def _first_warning(fmt: Callable[[float], str]):
    """Where a run's orbits first stop being physical (current reversal, leaving the gap), as a phrase."""

    def why(points: list, values: np.ndarray) -> str:
        for p, v in zip(points, values, strict=True):
            if p.force != "bounded" and p.validity.peak_gap_ratio >= 1.0:
                return f"the orbit leaves the gap from {fmt(v)} on"
            if p.validity.current_reverses:
                return f"the coil current I0 + i reverses from {fmt(v)} on"
        return ""

    return why


def _curve(b: _Branches, parameter: str, unit: str, start: float, stop: float, fmt, end_names, *, force: str,
           harmonics: int, callback: Callback | None, t0: float, h_check: bool) -> Curve:
    progress_done = [0.0]

    def trace(branch, v_from, v_to, reach):
        return _trace_branch(b, branch, v_from, v_to, reach, progress_done, callback)

    r = two_sided(trace, b.value_of, start, stop, fmt, end_names, why=_first_warning(fmt))
    status, message = r.status, r.message
    if status is not Status.CANCELLED and any(run.status is Status.SPURIOUS for run in r.runs):
        status = Status.SPURIOUS
    curve = Curve(parameter=parameter, unit=unit, points=r.points, folds=r.folds, complete=r.complete,
                  success=False, message=message, seconds=0.0, force=force, harmonics=harmonics,
                  branch=r.branch, gap=r.gap, status=status, branch_status=tuple(run.status for run in r.runs))
    if h_check and status is not Status.CANCELLED and curve.points:
        hc = curve.h_convergence = h_convergence(curve)
        if not hc.converged and status is Status.COMPLETE:
            curve.status = Status.H_NOT_CONVERGED
            change = (f"amplitude or offset changes by {100 * hc.max_difference:.3g} %"
                      if math.isfinite(hc.max_difference) else "orbit could not be solved at all (no convergence)")
            curve.message = (f"{message}; not converged in H: with {hc.harmonics} harmonics the magnet's "
                             f"{change} (tolerance {100 * hc.tolerance:g} %)")
    curve.success = is_good(curve.status)
    curve.seconds = time.perf_counter() - t0
    return curve


def _frequency_check(hb: LiftHB):
    params = hb.params

    def make(branch: int, f_from: float, f_to: float, reach: float | None, overlap: list):
        omega0 = 2 * math.pi * f_from

        def check(y, lam):
            omega = OMEGA_REF * math.exp(lam)
            # no point outside [fmin, fmax]: a branch that folds back to its own end stops there
            if branch == 0 and omega < omega0 * (1.0 - 1e-9):
                return (Status.TURNED_BACK,
                        f"the branch turned back to fmin = {f_from:g} Hz (it folded back near resonance)")
            if branch == 1 and omega > omega0 * (1.0 + 1e-9):
                return Status.TURNED_BACK, f"the branch turned back to fmax = {f_from:g} Hz"
            peak = hb.leaves_gap(y)
            if peak is not None:
                return (f"stopped at f = {omega / (2 * math.pi):.4g} Hz: the orbit leaves the physical gap "
                        f"(peak |s| = {peak * 1e3:.3g} mm >= delta0 = {params.delta0 * 1e3:.3g} mm)")
            if reach is not None and omega / (2 * math.pi) < reach:
                overlap[0] = True
                return f"met the branch traced from fmin at {reach:.4g} Hz"
            return None

        return check

    return make


def frequency_response(params: LiftParams, fmin: float = 0.2, fmax: float = 30.0, *, force: str = "taylor3",
                       harmonics: int = 5, stability: bool = True, callback: Callback | None = None,
                       max_points: int | None = None, h_check: bool = True) -> Curve:
    """Amplitude-frequency curve from ``fmin`` to ``fmax`` [Hz] by pseudo-arclength continuation.

    If the run from ``fmin`` cannot reach ``fmax`` (it folds back, leaves the
    physical gap, the step collapses...), a second run goes from ``fmax``
    downwards and stops at its own first fold, at the frequency the first run
    reached, or for the same reasons; the curve then has two branches
    (``Curve.branch``, ``Curve.segments()``), ``status`` is ``GAP`` (or
    ``LEFT_GAP``) and ``message`` says where the gap between them is and why.
    No point lies outside ``[fmin, fmax]``: a branch that folds back to its
    own end stops there. A branch winding through many folds on invalid,
    unstable orbits stops with ``SPURIOUS`` (and so does the curve). With
    ``h_check`` the peak and each fold are re-solved with ``H + 2`` harmonics
    (``Curve.h_convergence``); a complete curve that moves by more than
    :data:`~maglev.studies.lift.checks.H_TOLERANCE` is ``H_NOT_CONVERGED``.
    """
    t0 = time.perf_counter()
    fmin, fmax = frequency_range(fmin, fmax, "Hz")
    require_stable_equilibrium(params)
    hb = LiftHB(params, force, harmonics)
    b = _Branches(
        fun=hb.fun_logomega, xs=hb.xs,
        settings=Settings(step=0.05, min_step=1e-7, max_step=0.4, max_points=int(max_points or 3000),
                          damped=not hb.mf.smooth, jumps=() if hb.mf.smooth else NONSMOOTH_JUMPS),
        lam=lambda f: math.log(2 * math.pi * f / OMEGA_REF),
        value=lambda lam: OMEGA_REF * math.exp(lam) / (2 * math.pi),
        value_of=lambda p: p.f,
        solve_start=lambda f: _solve_point(hb, 2 * math.pi * f, None),
        solution=lambda pt: hb.solution(pt.y * hb.xs, OMEGA_REF * math.exp(pt.lam), stability=stability,
                                        residual=pt.residual * hb.F_ref, converged=True),
        make_check=_frequency_check(hb),
        label=lambda end, f: f"{('fmin', 'fmax')[end]} = {f:g} Hz",
        at=lambda f: f"f = {f:.5g} Hz", fold_at=lambda f: f"{f:.4g} Hz", fold_prefix=True,
    )
    return _curve(b, "f", "Hz", fmin, fmax, lambda v: f"{v:.4g} Hz", ("fmin", "fmax"), force=force,
                  harmonics=hb.H, callback=callback, t0=t0, h_check=h_check)


def _sweep_check(prob: SweepProblem, params: LiftParams, lo: float, hi: float):
    name, scale, ref, omega = prob.name, prob.scale, prob.ref, prob.omega

    def make(branch: int, v_from: float, v_to: float, reach: float | None, overlap: list):
        d = 1.0 if v_to > v_from else -1.0
        turn = TurnBack(v_from / scale, v_to / scale)

        def check(y, lam):
            val = lam * scale
            tol = 1e-9 * (hi - lo)
            if not (lo - tol <= val <= hi + tol):  # no point outside [from, to]
                return (Status.TURNED_BACK,
                        f"the branch turned back and left the sweep range at {name} = {val:.4g} (it folded)")
            try:
                p = params.replace(**{name: val})
            except MaglevError as exc:
                return f"stopped at {name} = {val:.4g}: {exc}"
            if np.max(equilibrium_eigenvalues(p).real) >= 0:
                return f"stopped at {name} = {val:.4g}: the equilibrium becomes unstable"
            peak = ref.leaves_gap(y)
            if peak is not None:
                return (f"stopped at {name} = {val:.4g}: the orbit leaves the physical gap "
                        f"(peak |s| = {peak * 1e3:.3g} mm >= delta0)")
            if turn.backwards(lam) and prob.hb(lam).current_reverses(y * ref.xs, omega):
                # winding back and forth through folds on orbits no magnet can produce costs
                # thousands of points and means nothing: stop at the first such turn
                return (Status.TURNED_BACK, f"the branch turned back at {name} = {val:.4g} onto orbits whose "
                        "coil current reverses (I0 + i < 0)")
            if reach is not None and d * (val - reach) > 0:
                overlap[0] = True
                return f"met the branch traced from start at {name} = {reach:.4g}"
            return None

        return check

    return make


def _sweep_arguments(params: LiftParams, name: str, start, stop, f, force: str) -> tuple[float, float, float]:
    if name not in SWEEP_SCALES:
        raise ParameterError(f"cannot sweep {name!r}: choose one of {', '.join(SWEEP_SCALES)}")
    f = _check_frequency(f)
    start, stop = number(start, "start"), number(stop, "stop")
    for val in (start, stop):
        require_stable_equilibrium(params.replace(**{name: val}))
    if start == stop:
        raise ParameterError("start and stop of a sweep must differ")
    check_force_model(force)
    return start, stop, f


def parameter_sweep(params: LiftParams, name: str, start: float, stop: float, *, f: float,
                    force: str = "taylor3", harmonics: int = 5, stability: bool = True,
                    callback: Callback | None = None, max_points: int | None = None,
                    h_check: bool = True) -> Curve:
    """Periodic solutions at fixed ``f`` while ``name`` (``C_L kp kd A0``) goes from ``start`` to ``stop``.

    Like :func:`frequency_response`, a run that cannot reach ``stop`` is
    followed by a second run from ``stop`` back towards ``start``.
    """
    t0 = time.perf_counter()
    start, stop, f = _sweep_arguments(params, name, start, stop, f, force)
    omega = 2 * math.pi * f
    scale = SWEEP_SCALES[name]
    prob = SweepProblem(params.replace(**{name: start}), name, force, harmonics_count(harmonics), omega, scale,
                        (start, stop))
    ref = prob.ref
    span = abs(stop - start) / scale
    b = _Branches(
        fun=prob.fun, xs=ref.xs,
        settings=Settings(step=min(0.05, span / 20), min_step=1e-7 * max(span, 1e-3),
                          max_step=max(span / 15, 1e-3), max_points=max_points or 3000),
        lam=lambda v: v / scale, value=lambda lam: lam * scale,
        value_of=lambda p: float(getattr(p.params, name)),
        solve_start=lambda v: _solve_point(prob.hb(v / scale), omega, None),
        solution=lambda pt: prob.hb(pt.lam).solution(pt.y * ref.xs, omega, stability=stability,
                                                     residual=pt.residual * ref.F_ref, converged=True),
        make_check=_sweep_check(prob, params, min(start, stop), max(start, stop)),
        label=lambda end, v: f"{name} = {v:g}",
        at=lambda v: f"{name} = {v:.5g}", fold_at=lambda v: f"{name} = {v:.4g}",
    )
    return _curve(b, name, SWEEP_UNITS[name], start, stop, lambda v: f"{name} = {v:.4g}", ("start", "stop"),
                  force=force, harmonics=prob.H, callback=callback, t0=t0, h_check=h_check)
