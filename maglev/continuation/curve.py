"""Generic pseudo-arclength continuation of ``R(y, lam) = 0``.

Knows nothing about maglev: it is handed a function returning the residual
and its Jacobians ``(R, dR/dy, dR/dlam)`` in the caller's units and a
:class:`Scaling` (as NLvib's ``Dscale``: ``y = unknowns * y_scaled``,
``R_scaled = R / residual``), so that the scaled unknowns, residual and
``lam`` are O(1) where the steps, tolerances and the arclength are measured,
and follows the solution curve from ``lam0`` towards ``lam_end``:

- tangent predictor, Newton corrector on the residual plus the
  pseudo-arclength condition ``t · (u - u_pred) = 0``;
- adaptive step (grows after quick convergence, halves after a failure or a
  sharp turn of the tangent; a step whose tangent turns by more than twice
  ``max_angle`` is rejected, since it may have jumped to another branch);
- turning points (folds) detected by a sign change of the tangent's
  ``lam`` component and located by regula falsi along the arc;
- a ``fun`` may carry ``scaled_corrector(su, sr)``, which returns the same
  plain corrector compiled for the scaled problem (``correct(u_pred, t,
  settings)``, e.g. :meth:`maglev.hb.residual.HBResidual.corrector`, which
  also gives the new tangent); it serves the steps without backtracking or
  a contraction test;
- a ``check(y, lam)`` hook that may stop the run with a reason (leaving a
  physical region), a per-point ``on_point(point, progress)`` hook that may
  cancel it by returning ``False``, a point limit;
- the last point is solved exactly at ``lam_end``;
- with ``stop_on_turn`` the run ends at its first fold (status
  ``TURNED_BACK``, the point just past the fold included), for a caller that
  traces a curve from both ends and wants each run to stop where its branch
  turns away from the other end.

Every run ends with ``status`` (a :class:`maglev.status.Status`),
``complete``/``success`` and a human ``message``, and keeps the points found,
like ``scipy.integrate.solve_ivp``. A ``check`` hook returns ``None``, a
message (status ``STOPPED``) or a ``(Status, message)`` pair.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..status import Status
from .newton import Fun, Scaling, Settings, _maxabs, _solve, newton

JUMP_MIN_SLOPE = 0.5  # a jump is tried only where dlam/ds is at least this share of its recent largest
JUMP_HISTORY = 6  # points looked back at for that


@dataclass
class ContinuationPoint:
    y: np.ndarray  # the unknowns in the caller's units
    lam: float
    tangent: np.ndarray  # unit tangent (dy, dlam) in scaled unknowns
    iterations: int
    residual: float  # max-norm of the scaled residual
    jacobian: np.ndarray  # dR/dy at the point, scaled (reused for stability)


@dataclass
class Fold:
    """A turning point of the curve in ``lam``: between points ``index - 1`` and ``index``."""

    index: int
    value: float  # located parameter value (in the caller's units once mapped)
    kind: str = "fold"
    direction: str = "max"  # "max": lam reaches a local maximum, "min": a local minimum


@dataclass
class ContinuationResult:
    points: list[ContinuationPoint] = field(default_factory=list)
    folds: list[Fold] = field(default_factory=list)
    complete: bool = False
    success: bool = False
    message: str = ""
    # COMPLETE, CANCELLED, STEP_COLLAPSE, STOPPED (or the code a check returned), POINT_LIMIT,
    # START_FAILED, TURNED_BACK (only with stop_on_turn)
    status: Status = Status.FAILED
    jumps: list[int] = field(default_factory=list)  # indices of points reached by a jump (Settings.jumps)
    jump_failed: int = -1  # the point after which the jumps were tried in vain


Check = Callable[[np.ndarray, float], "str | tuple[Status, str] | None"]


def _stop(out: ContinuationResult, verdict) -> ContinuationResult:
    """End ``out`` with a check's verdict: a message (``STOPPED``) or a ``(Status, message)`` pair."""
    if isinstance(verdict, tuple):
        out.status, out.message = Status(verdict[0]), verdict[1]
    else:
        out.status, out.message = Status.STOPPED, verdict
    return out


def _tangent(J: np.ndarray, Jl: np.ndarray, t_prev: np.ndarray) -> np.ndarray:
    n = J.shape[0]
    A = np.empty((n + 1, n + 1))
    A[:n, :n] = J
    A[:n, n] = Jl
    A[n, :] = t_prev
    rhs = np.zeros(n + 1)
    rhs[n] = 1.0
    t = _solve(A, rhs)
    return t / math.sqrt(float(t @ t))


def _corrector(fun: Fun, u_pred: np.ndarray, t: np.ndarray, s: Settings):
    """``(u, iterations, rn, J, Jl, tangent)`` at the corrected point (``tangent``: the new unit tangent when
    a compiled corrector gives it, else None), or None if the corrector fails."""
    fast = getattr(fun, "corrector", None)  # the same iteration compiled (a plain corrector only)
    if fast is not None and not s.damped and not s.contraction:
        return fast(u_pred, t, s)
    u = u_pred.copy()
    n = u.size - 1
    A = np.empty((n + 1, n + 1))
    rhs = np.empty(n + 1)
    back = _Backtrack(s)
    rn_prev = math.inf
    for it in range(s.max_iter + (2 * s.max_iter if s.damped else 0)):
        R, J, Jl = fun(u[:n], float(u[n]))
        rn = _maxabs(R)
        u_back = back.retry(u, rn)
        if u_back is not None:
            u = u_back
            continue
        if not math.isfinite(rn) or (s.contraction and it >= 2 and rn > s.contraction * rn_prev):
            return None  # (not converging: a shorter step is cheaper than more iterations)
        rn_prev = rn
        A[:n, :n] = J
        A[:n, n] = Jl
        A[n, :] = t
        if rn <= s.rtol and it > 0:
            return u, it, rn, J, Jl, None
        rhs[:n] = -R
        rhs[n] = -float(t @ (u - u_pred))
        try:
            du = _solve(A, rhs)
        except np.linalg.LinAlgError:
            return None
        back.accept(u, du, rn)
        u = u + du
        if _maxabs(du) <= s.xtol * (1.0 + _maxabs(u)):
            R, J, Jl = fun(u[:n], float(u[n]))
            rn = _maxabs(R)
            if rn <= 1e3 * s.rtol:
                return u, it + 1, rn, J, Jl, None
            return None
    return None


class _Backtrack:
    """Damping of the corrector for a piecewise-smooth residual (``Settings.damped``).

    Newton on a residual with kinks (clipped or contact forces sampled by
    AFT) can cycle between two iterates; a step that does not halve the
    residual is halved (at most three times) before it is taken.
    """

    def __init__(self, s: Settings):
        self.on = s.damped
        self.u = self.du = None
        self.rn = math.inf
        self.cuts = 0

    def accept(self, u: np.ndarray, du: np.ndarray, rn: float) -> None:
        self.u, self.du, self.rn, self.cuts = u, du, rn, 0

    def retry(self, u: np.ndarray, rn: float) -> np.ndarray | None:
        if not self.on or self.u is None or self.cuts >= 3 or (math.isfinite(rn) and rn <= 0.5 * self.rn):
            return None
        self.cuts += 1
        self.du = 0.5 * self.du
        return self.u + self.du


def _locate_fold(fun: Fun, u: np.ndarray, t: np.ndarray, h: float, t_new: np.ndarray, s: Settings) -> float:
    """Parameter value where the tangent's ``lam`` component vanishes between ``u`` and ``u + h t``.

    Regula falsi on the arclength ``sigma`` (each trial is one corrector
    solve); falls back to Hermite interpolation if a corrector fails.
    """
    n = u.size - 1
    a, fa = 0.0, float(t[n])
    b, fb = h, float(t_new[n])
    lam_best = float(u[n]) + fa * (h * fa / (fa - fb)) + (fb - fa) / (2 * h) * (h * fa / (fa - fb)) ** 2
    for _ in range(8):
        sig = a - fa * (b - a) / (fb - fa)
        res = _corrector(fun, u + sig * t, t, s)
        if res is None:
            break
        uc, _, _, J, Jl, _ = res
        try:
            tc = _tangent(J, Jl, t)
        except np.linalg.LinAlgError:
            break
        fc = float(tc[n])
        lam_best = float(uc[n])
        if abs(fc) < 1e-8:
            break
        if fc * fa > 0:
            a, fa = sig, fc
            fb *= 0.5  # Illinois modification keeps both ends moving
        else:
            b, fb = sig, fc
            fa *= 0.5
        if abs(b - a) < 1e-9 * h:
            break
    return lam_best


def _step(fun: Fun, u: np.ndarray, t: np.ndarray, h: float, s: Settings):
    """One predictor-corrector step of length ``h``: ``(u_new, t_new, it, rn, J, sharp)`` or ``None`` if rejected.

    Rejected when the corrector fails, the tangent cannot be formed, or the
    tangent turns by more than ``2 max_angle`` (it may have jumped branches);
    ``sharp`` marks a turn by more than ``max_angle`` (accepted, next step shorter).
    """
    res = _corrector(fun, u + h * t, t, s)
    if res is None:
        return None
    u_new, it, rn, J, Jl, t_new = res
    if t_new is None:
        try:
            t_new = _tangent(J, Jl, t)
        except np.linalg.LinAlgError:
            return None
    c = float(t_new @ t)
    if c < 0.0 or (c < math.cos(2 * s.max_angle) and (h > s.min_step * 4 or not s.sharp_at_min_step)):
        return None  # (c < 0: it would retrace its path)
    return u_new, t_new, it, rn, J, c < math.cos(s.max_angle)


def _land(fun: Fun, u: np.ndarray, u_new: np.ndarray, t: np.ndarray, t_new: np.ndarray, it: int, rn: float,
          J: np.ndarray, lam_end: float, s: Settings):
    """Solve exactly at ``lam_end`` after a step passed it, from linear interpolation.

    Keeps the step's own point if that Newton solve fails.
    """
    n = u.size - 1
    lam_prev, lam_new = float(u[n]), float(u_new[n])
    w = (lam_end - lam_prev) / (lam_new - lam_prev) if lam_new != lam_prev else 1.0
    yf, okf, itf, rnf, Jf, Jlf = newton(fun, u[:n] + w * (u_new[:n] - u[:n]), lam_end, s)
    if not okf:
        return u_new, t_new, it, rn, J
    return np.concatenate([yf, [lam_end]]), _tangent(Jf, Jlf, t), itf, rnf, Jf


def _jump(fun: Fun, u: np.ndarray, t: np.ndarray, s: Settings, recent: list):
    """Past a point where the step collapsed (a corner of a piecewise-smooth branch): Newton at
    ``lam + d`` for each ``d`` of ``Settings.jumps``, in the direction the branch was travelling.

    Only where the branch is not turning towards a fold: its tangent's ``lam`` part is no smaller than
    :data:`JUMP_MIN_SLOPE` of the largest over the ``recent`` points (near a fold a jump in ``lam`` could
    land on another branch), and the branch goes on in about the same direction after the jump.
    Returns a step ``(u, t, it, rn, J, sharp)`` or ``None``."""
    n = u.size - 1
    slope = abs(float(t[n]))
    if slope < 1e-6 or slope < JUMP_MIN_SLOPE * max([abs(float(p.tangent[n])) for p in recent] + [slope]):
        return None
    sign = 1.0 if t[n] >= 0 else -1.0
    for d in s.jumps:
        lam = float(u[n]) + sign * d
        guess = u[:n] + t[:n] * (sign * d / float(t[n]))  # along the tangent, where the branch was heading
        y, ok, it, rn, J, Jl = newton(fun, guess, lam, s)
        if not ok:
            y, ok, it, rn, J, Jl = newton(fun, u[:n], lam, s)
        if not ok:
            continue
        try:
            t_new = _tangent(J, Jl, t)
        except np.linalg.LinAlgError:
            continue
        if t_new[n] * sign < 0:
            t_new = -t_new
        if float(t_new @ t) < 0.0:  # it would head off elsewhere: not the same branch
            continue
        return np.concatenate([y, [lam]]), t_new, it, rn, J, True
    return None


def _step_or_jump(fun: Fun, u: np.ndarray, t: np.ndarray, h: float, s: Settings, out: ContinuationResult):
    """One step of length ``h``; after a failure the step is shrunk, and once it is below ``min_step`` a
    jump is tried (``Settings.jumps``). Returns ``(step or None, next h)``."""
    step = _step(fun, u, t, h, s)
    if step is not None:
        return step, h
    h *= s.shrink
    here = len(out.points)
    if (h < max(s.min_step, s.jump_below) and s.jumps and len(out.jumps) < s.max_jumps
            and (out.jump_failed != here or h < s.min_step)):
        jumped = _jump(fun, u, t, s, out.points[-JUMP_HISTORY:])
        if jumped is not None:
            out.jumps.append(here)
            return jumped, s.step
        out.jump_failed = here  # (tried again only once the step is below min_step)
    return None, h


def _next_step(h: float, sharp: bool, it: int, s: Settings) -> float:
    if sharp:
        return max(h * s.shrink, s.min_step)
    if it <= s.grow_below:
        return min(h * s.grow, s.max_step)
    if it >= 5:
        return max(h * 0.7, s.min_step)
    return h


def _went_back(out: ContinuationResult) -> bool:
    """The last step went back in ``lam`` against the branch's direction before its first fold."""
    p = out.points
    if len(p) < 2:
        return True
    first = out.folds[0].index
    before = float(p[min(first, len(p) - 1) - 1].lam) - float(p[0].lam) if first > 0 else 0.0
    d = 1.0 if before >= 0 else -1.0
    return d * (float(p[-1].lam) - float(p[-2].lam)) < 0


def _end(out: ContinuationResult, status: Status, message: str) -> ContinuationResult:
    out.status, out.message = status, message
    out.complete = out.success = status is Status.COMPLETE
    return out


def _start(fun: Fun, y0: np.ndarray, lam0: float, direction: float, s: Settings, hint: np.ndarray | None = None):
    """``((y, t, it, rn, J), rn)`` at the converged start, its tangent towards ``direction`` (oriented like
    ``hint`` when given); ``(None, rn)`` if none."""
    y, ok, it, rn, J, Jl = newton(fun, y0, lam0, s)
    if not ok:
        return None, rn
    n = y.size
    t0 = np.zeros(n + 1)
    t0[n] = direction
    if hint is not None and np.all(np.isfinite(hint)) and float(hint @ hint) > 0:
        t0 = hint / math.sqrt(float(hint @ hint))
    try:
        t = _tangent(J, Jl, t0)
    except np.linalg.LinAlgError:
        return None, rn
    if hint is not None:
        return (y, t if float(t @ t0) >= 0 else -t, it, rn, J), rn
    if t[n] * direction < 0:
        t = -t
    return (y, t, it, rn, J), rn


def _emit(out: ContinuationResult, p: ContinuationPoint, on_point, frame: tuple[float, float, float]) -> bool:
    """Append ``p`` and report it with its progress in ``[0, 1]``; False when the callback cancels."""
    out.points.append(p)
    if on_point is None:
        return True
    lam0, direction, span = frame
    progress = min(1.0, max(0.0, direction * (p.lam - lam0) / span))
    return on_point(p, progress) is not False


def _record_fold(out: ContinuationResult, fun: Fun, u: np.ndarray, t: np.ndarray, h: float, t_new: np.ndarray,
                 s: Settings) -> None:
    """A fold between the last point and the new one (the tangent's parameter component changed sign)."""
    n = u.size - 1
    if t_new[n] * t[n] < 0.0:
        lam_f = _locate_fold(fun, u, t, h, t_new, s)
        out.folds.append(Fold(index=len(out.points), value=lam_f, direction="max" if t[n] > 0 else "min"))


def _land_if_passed(fun: Fun, u: np.ndarray, t: np.ndarray, step: tuple, lam_end: float, direction: float,
                    s: Settings) -> tuple:
    """The accepted step ``(u, t, it, rn, J, sharp, passed)``, landed exactly on ``lam_end`` if it went past."""
    u_new, t_new, it, rn, J, sharp = step
    passed = direction * (float(u_new[-1]) - lam_end) >= 0.0
    if passed:
        u_new, t_new, it, rn, J = _land(fun, u, u_new, t, t_new, it, rn, J, lam_end, s)
    return u_new, t_new, it, rn, J, sharp, passed


def _ending(out: ContinuationResult, stop_on_turn: bool, passed: bool) -> ContinuationResult | None:
    """The finished result after an accepted point (turned back on request, once a point lies back past the
    fold, or the end reached); else None."""
    if stop_on_turn and out.folds and _went_back(out):
        return _end(out, Status.TURNED_BACK,
                    f"the branch turned back at a fold near parameter {out.folds[-1].value:.6g}")
    if passed:
        return _end(out, Status.COMPLETE, "reached the end of the range")
    return None


def continue_curve(
    fun: Fun,
    y0: np.ndarray,
    lam0: float,
    lam_end: float,
    *,
    settings: Settings | None = None,
    check: Check | None = None,
    on_point: Callable[[ContinuationPoint, float], Any] | None = None,
    stop_on_turn: bool = False,
    scaling: Scaling | None = None,
    tangent: np.ndarray | None = None,
) -> ContinuationResult:
    """Follow ``R(y, lam) = 0`` from ``(y0, lam0)`` to ``lam = lam_end`` (see module doc).

    ``fun``, ``y0``, the ``check`` hook and the points are in the caller's units; ``scaling`` says how
    the continuation measures them. ``tangent`` (scaled, ``(dy, dlam)``) orients the first step, e.g. a
    run that takes over from another one with other unknowns.
    """
    s = settings or Settings()
    sc = scaling or Scaling()
    out = _continue(sc.wrap(fun), sc.scaled(y0), lam0, lam_end, s, _physical_check(check, sc),
                    _physical_points(on_point, sc), stop_on_turn, tangent)
    for p in out.points:
        p.y = sc.physical(p.y)
    return out


def _physical_check(check: Check | None, sc: Scaling) -> Check | None:
    if check is None:
        return None
    return lambda y, lam: check(sc.physical(y), lam)


def _physical_points(on_point, sc: Scaling):
    """The per-point hook, handed a copy of the point in the caller's units."""
    if on_point is None:
        return None

    def hook(p: ContinuationPoint, progress: float):
        q = ContinuationPoint(sc.physical(p.y), p.lam, p.tangent, p.iterations, p.residual, p.jacobian)
        return on_point(q, progress)

    return hook


def _continue(fun: Fun, y0: np.ndarray, lam0: float, lam_end: float, s: Settings, check: Check | None,
              on_point, stop_on_turn: bool, hint: np.ndarray | None) -> ContinuationResult:
    """:func:`continue_curve` on the scaled problem."""
    out = ContinuationResult()
    direction = 1.0 if lam_end >= lam0 else -1.0
    span = abs(lam_end - lam0) or 1.0

    start, rn = _start(fun, y0, lam0, direction, s, hint)
    if start is None:
        return _end(out, Status.START_FAILED, f"no converged solution at the start (residual {rn:.3g})")
    y, t, it, rn, J = start
    n = y.size

    def emit(p: ContinuationPoint) -> bool:
        return _emit(out, p, on_point, (lam0, direction, span))

    verdict = check(y, lam0) if check else None
    if verdict:
        return _stop(out, verdict)
    if not emit(ContinuationPoint(y, lam0, t, it, rn, J)):
        return _end(out, Status.CANCELLED, "cancelled")

    u = np.concatenate([y, [lam0]])
    h = s.step
    while True:
        if len(out.points) >= s.max_points:
            return _end(out, Status.POINT_LIMIT, f"stopped after the maximum of {s.max_points} points")
        step, h = _step_or_jump(fun, u, t, h, s, out)
        if step is None:
            if h < s.min_step:
                return _end(out, Status.STEP_COLLAPSE, f"step size collapsed near parameter {float(u[n]):.6g} "
                            "(no convergence with a smaller step)")
            continue
        u_new, t_new, it, rn, J, sharp, passed = _land_if_passed(fun, u, t, step, lam_end, direction, s)
        lam_new = float(u_new[n])
        verdict = check(u_new[:n], lam_new) if check else None
        if verdict:
            return _stop(out, verdict)
        _record_fold(out, fun, u, t, h, t_new, s)
        if not emit(ContinuationPoint(u_new[:n].copy(), lam_new, t_new, it, rn, J)):
            return _end(out, Status.CANCELLED, "cancelled")
        ended = _ending(out, stop_on_turn, passed)
        if ended is not None:
            return ended
        u, t = u_new, t_new
        h = _next_step(h, sharp, it, s)
