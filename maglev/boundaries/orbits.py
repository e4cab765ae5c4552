"""Boundaries of the forced periodic orbit in two parameters: fold, period-doubling and Neimark-Sacker curves.

For each kind: one-parameter curves of the orbit (in P1, by harmonic balance) at a few values of P2 give the
starting points (the folds the curve finds, the points between which a test function of its Floquet
multipliers changes sign); each starting point is solved on its system (:mod:`.systems`) and continued in
P2 both ways until the curve leaves the (P1, P2) box, the model refuses a value, the equilibrium becomes
unstable, or the continuation cannot go on (then the curve keeps what it found and says why). A starting
point that lies on a curve already traced is skipped. The special points on the curves are in
:mod:`.codim2`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..continuation import Settings, continue_curve, locate_zero, sign_changes, solve_at
from ..errors import MaglevError
from ..periodic import frequency_response, parameter_sweep
from ..periodic.families import FrequencyFamily, MethodSpec, SweepFamily
from ..periodic.model import OrbitModel
from ..periodic.shooting import quiet_phase, switch_phases
from ..status import Status
from .polyline import on_polylines
from .results import BoundaryCurve
from .systems import FoldSystem, MonodromySystem, TwoParameters, ns_pair

SAME_CURVE = 5e-3  # |d lam1| under which a starting point lies on a curve already traced
SATURATED = 0.99  # |test| beyond this at a sign change: every multiplier is huge (no crossing of the circle)
NS_NEAR = 0.25  # a complex pair this close to the unit circle (| |mu| - 1 |) makes a Neimark-Sacker start


@dataclass
class OrbitRequest:
    """What to trace: the model, the kind, P1 (``"f"`` or a parameter, its range; ``f`` [Hz] fixed when P1 is a
    parameter), P2 and its range, the harmonics, how many P2 values seed the curves, the point limit."""

    model: OrbitModel
    kind: str
    p1: str
    range1: tuple
    p2: str
    range2: tuple
    f: float = 1.0
    harmonics: int = 5
    seeds: int = 5
    max_points: int = 400
    key1: str = ""  # P1's name in words (``omega`` for a frequency shown in rad/s)
    scale1: float = 1.0  # P1 in words = value * scale1
    method: str = "hb"  # or "shooting" (folds only: the saltation monodromy of a switching orbit)

    def words1(self, v: float) -> str:
        """``f = 1.0066`` (or ``omega = ...`` in rad/s, or the parameter)."""
        return f"{self.key1 or self.p1} = {v * self.scale1:.6g}"


def make_system(tp: TwoParameters, kind: str):
    return FoldSystem(tp) if kind == "fold" else MonodromySystem(tp, kind)


def seed_curve(req: OrbitRequest, value: float):
    """The one-parameter curve (in P1) at ``P2 = value``, or ``(None, why)``."""
    try:
        m = req.model.replace(**{req.p2: value})
        if not m.equilibrium_stable():
            return None, f"{req.p2} = {value:.4g}: the equilibrium is unstable"
        kw = {"method": req.method, "harmonics": req.harmonics, "stability": req.kind != "fold", "h_check": False,
              "agreement": False}
        if req.p1 == "f":
            return frequency_response(m, *req.range1, **kw), ""
        return parameter_sweep(m, req.p1, *req.range1, f=req.f, **kw), ""
    except MaglevError as exc:
        return None, f"{req.p2} = {value:.4g}: {exc}"


def starts(req: OrbitRequest, tp: TwoParameters, system, curve, value: float) -> list:
    """Starting unknowns ``y`` at ``lam2 = tp.lam2(value)`` from the one-parameter ``curve``."""
    lam2 = tp.lam2(value)
    out = []
    if req.kind == "fold":
        for fd in curve.folds:
            p = curve.points[min(fd.index, len(curve.points) - 1)]
            a = tp.method(tp.lam1(fd.value), lam2).unknowns(p)
            out.append(system.start(a, tp.lam1(fd.value), lam2))
        return out
    g = [system.test(p.multipliers) if p.multipliers.size else math.nan for p in curve.points]
    fam = _family(req, value)
    for i in sign_changes(g):
        if curve.branch[i] != curve.branch[i + 1] or max(abs(g[i]), abs(g[i + 1])) > SATURATED:
            continue
        if req.kind == "ns" and not _complex_near(curve.points[i], curve.points[i + 1]):
            continue
        ends = [(fam.method("hb", fam.lam(v)).unknowns(p), fam.lam(v))
                for p, v in ((curve.points[i], curve.values[i]), (curve.points[i + 1], curve.values[i + 1]))]

        def test(u, lam):  # the same test function on the orbit of the one-parameter curve
            return system.g(u, tp.lam1(fam.value(lam)), lam2)

        loc = locate_zero(fam.fun("hb"), *ends[0], *ends[1], test, scaling=fam.scaling("hb"),
                          values=(g[i], g[i + 1]), tol=1e-8)
        out.append(system.start(loc.y, tp.lam1(fam.value(loc.lam)), lam2))
    return out


def section_starts(req: OrbitRequest, tp: TwoParameters, system, curve, value: float) -> list:
    """``(y, tau0)`` per starting point: by shooting each fold's own section (the longest stretch of its
    period without a switch, where the state does not ring after an impact); ``tau0 = None`` otherwise."""
    if tp.kind != "shooting":
        return [(y, None) for y in starts(req, tp, system, curve, value)]
    lam2, out = tp.lam2(value), []
    for fd in curve.folds:
        p = curve.points[min(fd.index, len(curve.points) - 1)]
        tp.set_section(quiet_phase(switch_phases(p.model or req.model, p)))
        a = tp.method(tp.lam1(fd.value), lam2).unknowns(p)
        out.append((system.start(a, tp.lam1(fd.value), lam2), tp.tau0))
    return out


def _family(req: OrbitRequest, value: float):
    """The one-parameter curve's own continuation problem at ``P2 = value`` (to locate a start on it)."""
    spec = MethodSpec(harmonics=req.harmonics)
    m = req.model.replace(**{req.p2: value})
    if req.p1 == "f":
        return FrequencyFamily(m, spec)
    lo, hi = req.range1
    return SweepFamily(m.replace(**{req.p1: lo}), spec, req.p1, 2 * math.pi * req.f, (lo, hi))


def _complex_near(*sols) -> bool:
    for p in sols:
        mu = ns_pair(np.asarray(p.multipliers, dtype=complex))
        if mu is not None and abs(abs(mu) - 1.0) < NS_NEAR:
            return True
    return False


def _on_traced(lam1: float, lam2: float, traced: list) -> bool:
    return on_polylines(lam1, lam2, traced, SAME_CURVE)


def _check(req: OrbitRequest, tp: TwoParameters, system):
    lo1, hi1 = req.range1
    lo2, hi2 = req.range2
    tol1, tol2 = 1e-9 * (hi1 - lo1), 1e-9 * (hi2 - lo2)

    def check(y, lam2):
        v1, v2 = tp.value1(float(y[system.N])), tp.value2(lam2)
        if not lo1 - tol1 <= v1 <= hi1 + tol1:
            return Status.COMPLETE, f"left the range at {req.p1} = {v1:.5g}"
        if not lo2 - tol2 <= v2 <= hi2 + tol2:
            return Status.COMPLETE, f"left the range at {req.p2} = {v2:.5g}"
        try:
            m = tp.model_at(float(y[system.N]), lam2)
        except MaglevError as exc:
            return Status.STOPPED, f"stopped at {req.p2} = {v2:.5g}: {exc}"
        if not m.equilibrium_stable():
            return Status.STOPPED, f"stopped at {req.p2} = {v2:.5g}: the equilibrium becomes unstable"
        return None

    return check


def settings(req: OrbitRequest, tp: TwoParameters) -> Settings:
    span = abs(tp.lam2(req.range2[1]) - tp.lam2(req.range2[0]))
    return Settings(step=min(0.05, span / 20), min_step=1e-7, max_step=max(min(1.0, span / 2), 1e-3),
                    max_points=req.max_points, rtol=1e-9, xtol=1e-11, grow_below=3)


def trace(req: OrbitRequest, tp: TwoParameters, system, y0: np.ndarray, value: float):
    """One curve through the solved start ``y0`` at ``P2 = value``, both ways: ``(points, folds, status,
    message)`` with the points ``(y, lam2)`` in order along the curve and the folds (turning points in P2) as
    ``(index, lam2)``."""
    lam2 = tp.lam2(value)
    st, check, sc = settings(req, tp), _check(req, tp, system), system.scaling()
    runs = [continue_curve(system.fun, y0, lam2, tp.lam2(end), settings=st, scaling=sc, check=check)
            for end in req.range2]
    down, up = runs
    pts = [(p.y, p.lam) for p in reversed(down.points)] + [(p.y, p.lam) for p in up.points[1:]]
    n_down = len(down.points)
    folds = [(n_down - fd.index, fd.value) for fd in down.folds] + [(n_down - 1 + fd.index, fd.value)
                                                                      for fd in up.folds]
    ends = [(f"towards {req.p2} = {v:g}", k) for v, k in zip(req.range2, (0, -1), strict=True)]
    bad = [(r, end) for r, end in zip(runs, ends, strict=True) if r.status is not Status.COMPLETE]
    if not bad:
        msg = "; ".join(r.message for r in runs)
        return pts, folds, Status.COMPLETE, msg
    r, (where, k) = bad[0]
    y, lam2 = pts[k]
    last = f"{req.words1(tp.value1(float(y[system.N])))}, {req.p2} = {tp.value2(lam2):.6g}"
    return pts, folds, r.status, f"{where}: could not go on past {last} ({r.message})"


def trace_kind(req: OrbitRequest) -> tuple[list, list, TwoParameters, list]:
    """Every curve of ``req.kind`` found from the seeds: ``(curves, raw, tp, notes)`` with ``raw`` per curve
    ``(system, points, folds)`` for the special points."""
    tp = TwoParameters(req.model, req.p1, req.p2, req.harmonics, req.f, method=req.method)
    system = make_system(tp, req.kind)
    curves, raw, traced, notes = [], [], [], []
    for value in np.linspace(req.range2[0], req.range2[1], max(2, int(req.seeds))):
        curve, why = seed_curve(req, float(value))
        if curve is None:
            notes.append(why)
            continue
        lam2 = tp.lam2(float(value))
        for y, tau0 in section_starts(req, tp, system, curve, float(value)):
            if _on_traced(float(y[system.N]), lam2, traced):
                continue
            if tau0 is not None:
                tp.set_section(tau0)
            r = solve_at(system.fun, y, lam2, scaling=system.scaling(), settings=settings(req, tp))
            if not r.converged or _on_traced(float(r.y[system.N]), lam2, traced):
                continue
            pts, folds, status, message = trace(req, tp, system, r.y, float(value))
            line = [(float(y[system.N]), lam) for y, lam in pts]
            if any(_on_traced(q1, q2, traced) for q1, q2 in line[len(line) // 4: 3 * len(line) // 4 + 1]):
                continue  # (the same curve, from a start beyond the last point of the one traced)
            traced.append(line)
            curves.append(to_curve(req, tp, system, pts, status, message, float(value)))
            raw.append((system, pts, folds))
    return curves, raw, tp, notes


def to_curve(req: OrbitRequest, tp: TwoParameters, system, pts: list, status: Status, message: str,
             seed: float) -> BoundaryCurve:
    """The traced points as a :class:`BoundaryCurve` (P1, P2, the orbit's first harmonics and validity)."""
    p1, p2, amp, gap, ok, theta, switch = [], [], [], [], [], [], []
    for y, lam2 in pts:
        a, lam1 = y[:system.N], float(y[system.N])
        p1.append(tp.value1(lam1))
        p2.append(tp.value2(lam2))
        m = tp.method(lam1, lam2)
        sol = m.solution(a, tp.omega(lam1), stability=False)
        amp.append(sol.amplitude[:, 0])
        _, gc, gs = sol.gap_coefficients
        gap.append(float(np.hypot(gc[0], gs[0])))
        ok.append(bool(sol.validity.ok))
        switch.append(bool(sol.validity.switches) and not m.model.smooth)  # (a smooth force only warns)
        if req.kind == "ns":
            mu = tp.multipliers(a, lam1, lam2)
            pair = None if mu is None else ns_pair(mu)
            theta.append(None if pair is None else float(np.angle(pair)))
    extra = {"amplitude1": amp, "gap_amplitude1": gap, "validity_ok": ok, "switches": switch}
    if req.kind == "ns":
        extra["theta"] = theta
    return BoundaryCurve(req.kind, np.array(p1), np.array(p2), extra, status, message, seed)


__all__ = ["OrbitRequest", "trace_kind", "trace", "seed_curve", "starts", "make_system", "to_curve"]
