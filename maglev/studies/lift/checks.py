"""Trust checks of harmonic-balance results: convergence in H, and the orbits at an exact frequency.

- :func:`h_difference` re-solves one periodic solution with more harmonics
  (``H + 2`` unless asked) at the same frequency and parameters and says how
  far the magnet's waveform moves;
- :func:`h_convergence` does that for the points of a curve where
  truncation matters most (the peak, each fold, the picked points);
- :func:`solutions_at` gives every orbit of a frequency curve at exactly the
  frequency ``f`` (Newton from the curve between its two nearest points, or a
  short continuation from the nearest point), each with its stability.
"""

from __future__ import annotations

import math

import numpy as np

from ...continuation import Settings, continue_curve, newton
from ...errors import ParameterError
from ...models.lift import LiftParams
from ...parameters import harmonics_count, positive_number
from .problem import FINE_SAMPLES, OMEGA_REF, LiftHB, orbit_samples
from .results import Curve, HConvergence, PeriodicSolution

H_TOLERANCE = 0.02  # relative change of the magnet's amplitude / offset with more harmonics a curve may show
MAX_FOLD_CHECKS = 12


def _coefficients(hb: LiftHB, sol: PeriodicSolution) -> np.ndarray:
    h = min(hb.H, sol.harmonics)
    cos = np.zeros((3, hb.H))
    sin = np.zeros((3, hb.H))
    cos[:, :h], sin[:, :h] = sol.cos[:, :h], sol.sin[:, :h]
    return hb.res.pack(sol.a0, cos, sin)


def _resolve(sol: PeriodicSolution, harmonics: int, stability: bool = False) -> PeriodicSolution:
    """``sol`` solved again with ``harmonics`` at the same frequency (Newton from ``sol``)."""
    hb = LiftHB(sol.params, sol.force, harmonics)
    a = _coefficients(hb, sol)
    y, ok, _, rn, _, _ = newton(hb.fun_omega, a / hb.xs, sol.omega / OMEGA_REF, Settings(max_iter=20))
    return hb.solution(y * hb.xs, sol.omega, stability=stability, residual=rn * hb.F_ref, converged=ok)


def chart_difference(a: PeriodicSolution, b: PeriodicSolution) -> float:
    """``max(|A1_b - A1_a|, |a0_b - a0_a|) / A1_a`` of the magnet DOF: how far the two quantities a
    frequency chart shows (first-harmonic amplitude and offset of ``s``) move, relative to the amplitude."""
    A1a, A1b = float(np.hypot(a.cos[2, 0], a.sin[2, 0])), float(np.hypot(b.cos[2, 0], b.sin[2, 0]))
    d = max(abs(A1b - A1a), abs(float(b.a0[2]) - float(a.a0[2])))
    return d / A1a if A1a > 0 else (0.0 if d == 0 else math.inf)


def waveform_difference(a: PeriodicSolution, b: PeriodicSolution) -> float:
    """``max |s_b - s_a| / max |s_a - mean s_a|`` over one period (the magnet DOF)."""
    sa, _ = orbit_samples(a.a0[2], a.cos[2], a.sin[2], a.omega, FINE_SAMPLES)
    sb, _ = orbit_samples(b.a0[2], b.cos[2], b.sin[2], b.omega, FINE_SAMPLES)
    ref = float(np.max(np.abs(sa - np.mean(sa))))
    return float(np.max(np.abs(sb - sa)) / ref) if ref > 0 else 0.0


def h_difference(sol: PeriodicSolution, harmonics: int | None = None) -> float:
    """How far ``sol`` moves when solved with ``harmonics`` (default ``H + 2``); ``inf`` if that fails."""
    H2 = harmonics_count(harmonics if harmonics is not None else sol.harmonics + 2)
    other = _resolve(sol, H2)
    return chart_difference(sol, other) if other.converged else math.inf


def _check_points(curve: Curve) -> list[tuple[int, str]]:
    pts = curve.points
    if not pts:
        return []
    chosen = [(int(np.argmax(curve.amplitude1[:, 2])), "peak")]
    for fd in curve.folds[:MAX_FOLD_CHECKS]:
        chosen.append((max(0, min(fd.index - 1, len(pts) - 1)), "fold"))
    seen: set[int] = set()
    out = []
    for i, kind in chosen:
        if i not in seen:
            seen.add(i)
            out.append((i, kind))
    return out


def h_convergence(curve: Curve, *, harmonics: int | None = None, picked: list[PeriodicSolution] = (),
                  tolerance: float = H_TOLERANCE) -> HConvergence:
    """Re-solve the curve's peak, the point before each fold and the ``picked`` solutions with
    ``harmonics`` (default ``H + 2``) and report the largest waveform difference."""
    H2 = harmonics_count(harmonics if harmonics is not None else curve.harmonics + 2)
    rows = []
    todo = [(curve.points[i], kind) for i, kind in _check_points(curve)] + [(p, "picked") for p in picked]
    for p, kind in todo:
        diff = h_difference(p, H2)
        value = p.f if curve.parameter == "f" else float(getattr(p.params, curve.parameter))
        rows.append({"value": value, "kind": kind, "difference": diff, "converged": math.isfinite(diff)})
    worst = max((r["difference"] for r in rows), default=0.0)
    return HConvergence(H2, worst, rows, tolerance)


def _crossings(curve: Curve, f: float) -> list[tuple[PeriodicSolution, PeriodicSolution, float]]:
    """Pairs of consecutive points of a branch that bracket ``f``, with the interpolation weight."""
    out = []
    for seg in curve.segments():
        for i, j in zip(seg[:-1], seg[1:], strict=True):
            fa, fb = curve.points[i].f, curve.points[j].f
            if (fa - f) * (fb - f) <= 0 and fa != fb:
                out.append((curve.points[i], curve.points[j], (f - fa) / (fb - fa)))
    return out


def _at(hb: LiftHB, guess: np.ndarray, omega: float, near: PeriodicSolution | None, stability: bool):
    y, ok, _, rn, _, _ = newton(hb.fun_omega, guess / hb.xs, omega / OMEGA_REF, Settings(max_iter=20))
    if not ok and near is not None:  # continue from the nearest point to exactly f
        lam0, lam1 = math.log(near.omega / OMEGA_REF), math.log(omega / OMEGA_REF)
        cr = continue_curve(hb.fun_logomega, _coefficients(hb, near) / hb.xs, lam0, lam1,
                            settings=Settings(step=0.01, min_step=1e-7, max_step=0.05, max_points=400,
                                              damped=not hb.mf.smooth), stop_on_turn=True)
        if cr.complete:
            y, ok, rn = cr.points[-1].y, True, cr.points[-1].residual
    msg = "solved at exactly this frequency" if ok else "no orbit found at exactly this frequency"
    return hb.solution(y * hb.xs, omega, stability=stability, residual=rn * hb.F_ref, converged=ok, message=msg)


def solutions_at(params: LiftParams, curve: Curve, f: float, *, stability: bool = True,
                 tolerance: float = 1e-5) -> list[PeriodicSolution]:
    """Every orbit of the frequency curve ``curve`` at exactly ``f`` [Hz], each solved there (with stability).

    One per place where a branch of the curve crosses ``f`` (several where it
    folds: the upper, middle and lower orbit of a hysteresis), without
    duplicates; if no branch crosses ``f``, the orbit continued from the
    nearest point. Each keeps its own ``status`` (``NOT_CONVERGED`` if no orbit was
    found there).
    """
    if curve.parameter != "f":
        raise ParameterError("solutions_at needs a frequency curve (parameter f)")
    f = positive_number(f, "f", "Hz")
    if not curve.points:
        return []
    hb = LiftHB(params, curve.force, curve.harmonics)
    omega = 2 * math.pi * f
    guesses = []
    for pa, pb, w in _crossings(curve, f):
        ga, gb = _coefficients(hb, pa), _coefficients(hb, pb)
        guesses.append((ga + w * (gb - ga), pa if abs(pa.f - f) <= abs(pb.f - f) else pb))
    if not guesses:
        near = min(curve.points, key=lambda p: abs(math.log(p.f / f)))
        guesses.append((_coefficients(hb, near), near))
    out: list[PeriodicSolution] = []
    for guess, near in guesses:
        sol = _at(hb, guess, omega, near, stability)
        if sol.converged and any(_same(sol, o, tolerance) for o in out if o.converged):
            continue
        out.append(sol)
    good = [s for s in out if s.converged]
    return good or out[:1]


def _same(a: PeriodicSolution, b: PeriodicSolution, tol: float) -> bool:
    da = np.concatenate([a.a0, a.cos.ravel(), a.sin.ravel()])
    db = np.concatenate([b.a0, b.cos.ravel(), b.sin.ravel()])
    return bool(np.max(np.abs(da - db)) <= tol * max(float(np.max(np.abs(da))), 1e-300))
