"""The trust checks of periodic orbits, and the orbits at an exact frequency.

- :func:`h_difference` re-solves a harmonic-balance orbit with more harmonics (``H + 2`` unless asked) at
  the same frequency and parameters; :func:`h_convergence` does that for the points of a curve where
  truncation matters most (the peak, each fold, the picked points);
- :func:`method_agreement` solves the same points by the other method (harmonic balance against shooting)
  where both apply;
- :func:`solutions_at` gives every orbit of a frequency curve at exactly ``f`` (Newton from the curve
  between its two nearest points, or a short continuation from the nearest point), each with its stability.

Both checks measure what the charts show: the first-harmonic amplitude and the offset of the gap ``s``
(:func:`chart_difference`), against one tolerance, :data:`TOLERANCE`.
"""

from __future__ import annotations

import math

import numpy as np

from ..continuation import continue_curve, solve_at
from ..errors import ParameterError
from ..parameters import harmonics_count, positive_number
from ..status import Status
from .families import FrequencyFamily, MethodSpec
from .results import Curve, HConvergence, MethodAgreement, PeriodicSolution
from .solve import solve_point

TOLERANCE = 0.02  # relative change of the chart quantities a trusted curve may show (more harmonics; methods)
MAX_FOLD_CHECKS = 12


def chart_difference(a: PeriodicSolution, b: PeriodicSolution) -> float:
    """``max(|A1_b - A1_a|, |a0_b - a0_a|) / A1_a`` of the gap ``s``: how far the two quantities a frequency
    chart shows (first-harmonic amplitude and offset) move, relative to the amplitude."""
    ga, gb = a.gap_coefficients, b.gap_coefficients
    A1a, A1b = math.hypot(ga[1][0], ga[2][0]), math.hypot(gb[1][0], gb[2][0])
    d = max(abs(A1b - A1a), abs(gb[0] - ga[0]))
    return d / A1a if A1a > 0 else (0.0 if d == 0 else math.inf)


def resolve(sol: PeriodicSolution, method: str, *, harmonics: int | None = None, stability: bool = False,
            segments: int = 1) -> PeriodicSolution:
    """``sol`` solved again by ``method`` (``harmonics`` for harmonic balance) at the same frequency, by Newton
    from ``sol`` alone (no homotopy: a check finds this orbit or none)."""
    H = harmonics if harmonics else (sol.harmonics if sol.method == "hb" else 5)
    spec = MethodSpec(harmonics=H, segments=segments)
    m = spec.make(method, sol.model)
    jacobian = None
    if method == "shooting":
        m.anchor(sol)  # the section in the quietest stretch of the orbit
        if sol.method == "hb":  # the chord method on the harmonic-balance orbit's own monodromy
            M = spec.make("hb", sol.model).monodromy(sol)
            jacobian = None if M is None else m.jacobian_from_monodromy(M, sol.omega)
    ps = solve_point(m, sol.omega, m.unknowns(sol), fallbacks=False, jacobian=jacobian)
    return m.solution(ps.u, sol.omega, stability=stability, converged=ps.converged, message=ps.message)


def h_difference(sol: PeriodicSolution, harmonics: int | None = None) -> float:
    """How far the harmonic-balance orbit ``sol`` moves when solved with ``harmonics`` (default ``H + 2``);
    ``inf`` if that fails."""
    H2 = harmonics_count(harmonics if harmonics is not None else sol.harmonics + 2)
    spec = MethodSpec(harmonics=H2)
    m = spec.make("hb", sol.model)
    r = solve_at(m.evaluate, m.unknowns(sol), sol.omega, scaling=m.scaling(),
                 settings=m.settings(max_iter=20))
    if not r.converged:
        return math.inf
    return chart_difference(sol, m.solution(r.y, sol.omega, stability=False))


def check_in_h(sol: PeriodicSolution, tolerance: float = TOLERANCE) -> PeriodicSolution:
    """Record ``sol.h_change`` and mark a complete orbit that moves by more than ``tolerance``."""
    sol.h_change = h_difference(sol)
    if sol.h_change > tolerance and sol.status is Status.COMPLETE:
        sol.status = Status.H_NOT_CONVERGED
        sol.message += (f"; {sol.harmonics + 2} harmonics change the amplitude or offset by "
                        f"{100 * sol.h_change:.2g} %" if math.isfinite(sol.h_change) else
                        f"; with {sol.harmonics + 2} harmonics the orbit could not be solved")
    return sol


def check_points(curve: Curve) -> list[tuple[int, str]]:
    """The peak (largest gap amplitude) and the point before each fold, without duplicates."""
    pts = curve.points
    if not pts:
        return []
    chosen = [(int(np.argmax(curve.gap_amplitude1)), "peak")]
    for fd in curve.folds[:MAX_FOLD_CHECKS]:
        chosen.append((max(0, min(fd.index - 1, len(pts) - 1)), "fold"))
    seen: set[int] = set()
    out = []
    for i, kind in chosen:
        if i not in seen:
            seen.add(i)
            out.append((i, kind))
    return out


def _value(curve: Curve, p: PeriodicSolution) -> float:
    return p.f if curve.parameter == "f" else float(getattr(p.params, curve.parameter))


def h_convergence(curve: Curve, *, harmonics: int | None = None, picked=(), tolerance: float = TOLERANCE):
    """Re-solve the curve's harmonic-balance points at the peak, before each fold and the ``picked`` ones with
    ``harmonics`` (default ``H + 2``); ``None`` if the curve has no harmonic-balance point there."""
    todo = [(curve.points[i], kind) for i, kind in check_points(curve)] + [(p, "picked") for p in picked]
    todo = [(p, k) for p, k in todo if p.method == "hb"]
    if not todo:
        return None
    H2 = harmonics_count(harmonics if harmonics is not None else max(p.harmonics for p, _ in todo) + 2)
    rows = []
    for p, kind in todo:
        diff = h_difference(p, H2)
        rows.append({"value": _value(curve, p), "kind": kind, "difference": diff, "converged": math.isfinite(diff)})
    return HConvergence(H2, max(r["difference"] for r in rows), rows, tolerance)


def method_agreement(curve: Curve, *, picked=(), tolerance: float = TOLERANCE,
                     harmonics: int | None = None) -> MethodAgreement | None:
    """Harmonic balance against shooting at the peak, the folds and the picked points where both apply."""
    todo = [(curve.points[i], kind) for i, kind in check_points(curve)] + [(p, "picked") for p in picked]
    if not todo:
        return None
    rows = []
    for p, kind in todo:
        other = resolve(p, "shooting" if p.method == "hb" else "hb", harmonics=harmonics or curve.harmonics)
        shot = other if p.method == "hb" else p
        applies = bool(other.converged and not shot.validity.switches)
        diff = chart_difference(p, other) if other.converged else math.inf
        rows.append({"value": _value(curve, p), "kind": kind, "method": p.method, "difference": diff,
                     "applies": applies})
    diffs = [r["difference"] for r in rows if r["applies"]]
    return MethodAgreement(max(diffs, default=0.0), rows, tolerance)


# --------------------------------------------------------------------------- the orbits at exactly f

def _crossings(curve: Curve, f: float):
    """Pairs of consecutive points of a branch that bracket ``f``, with the interpolation weight."""
    out = []
    for seg in curve.segments():
        for i, j in zip(seg[:-1], seg[1:], strict=True):
            fa, fb = curve.points[i].f, curve.points[j].f
            if (fa - f) * (fb - f) <= 0 and fa != fb:
                out.append((curve.points[i], curve.points[j], (f - fa) / (fb - fa)))
    return out


def _at(fam: FrequencyFamily, name: str, guess: np.ndarray, omega: float, near: PeriodicSolution,
        stability: bool) -> PeriodicSolution:
    m = fam.method(name)
    r = solve_at(m.evaluate, guess, omega, scaling=m.scaling(), settings=m.settings(max_iter=20))
    y, ok = r.y, r.converged
    if not ok:  # continue from the nearest point to exactly f
        lam0, lam1 = fam.lam(near.f), fam.lam(omega / (2 * math.pi))
        cr = continue_curve(fam.fun(name), m.unknowns(near), lam0, lam1, scaling=m.scaling(),
                            settings=m.settings(step=0.01, min_step=1e-7, max_step=0.05, max_points=400,
                                                damped=not fam.model.smooth and name == "hb"),
                            stop_on_turn=True)
        if cr.complete:
            y, ok = cr.points[-1].y, True
    msg = "solved at exactly this frequency" if ok else "no orbit found at exactly this frequency"
    return m.solution(y, omega, stability=stability, converged=ok, message=msg)


def solutions_at(curve: Curve, f: float, *, stability: bool = True, tolerance: float = 1e-5) -> list:
    """Every orbit of the frequency curve ``curve`` at exactly ``f`` [Hz], each solved there by its points'
    method (with stability).

    One per place where a branch of the curve crosses ``f`` (several where it folds: the upper, middle
    and lower orbit of a hysteresis), without duplicates; if no branch crosses ``f``, the orbit continued
    from the nearest point. Each keeps its own ``status`` (``NOT_CONVERGED`` if no orbit was found there).
    """
    if curve.parameter != "f":
        raise ParameterError("solutions_at needs a frequency curve (parameter f)")
    f = positive_number(f, "f", "Hz")
    if not curve.points:
        return []
    model = curve.points[0].model
    fam = FrequencyFamily(model, MethodSpec(harmonics=curve.harmonics if curve.harmonics > 0 else 5))
    omega = 2 * math.pi * f
    guesses = []
    for pa, pb, w in _crossings(curve, f):
        near = pa if abs(pa.f - f) <= abs(pb.f - f) else pb
        m = fam.method(near.method)
        ga, gb = m.unknowns(pa), m.unknowns(pb)
        guesses.append((near.method, ga + w * (gb - ga), near))
    if not guesses:
        near = min(curve.points, key=lambda p: abs(math.log(p.f / f)))
        guesses.append((near.method, fam.method(near.method).unknowns(near), near))
    out: list[PeriodicSolution] = []
    for name, guess, near in guesses:
        sol = _at(fam, name, guess, omega, near, stability)
        if sol.converged and any(_same(sol, o, tolerance) for o in out if o.converged):
            continue
        out.append(sol)
    good = [s for s in out if s.converged]
    return good or out[:1]


def _same(a: PeriodicSolution, b: PeriodicSolution, tol: float) -> bool:
    """The same orbit (offsets and first harmonics of every DOF within ``tol`` of their size)."""
    da = np.concatenate([a.a0, a.cos[:, 0], a.sin[:, 0]])
    db = np.concatenate([b.a0, b.cos[:, 0], b.sin[:, 0]])
    return bool(np.max(np.abs(da - db)) <= tol * max(float(np.max(np.abs(da))), 1e-300))
