"""The special points of a boundary curve: where two conditions meet (codimension two), where the curve turns
in P2, where it leaves the model's range of validity.

On a fold curve two scalars of the fold's normal form are watched (:meth:`.systems.FoldSystem.coefficients`):
``c``, the quadratic coefficient (a **cusp** where it vanishes: the two folds of one branch meet and
vanish), and ``b = w . dR/dlam1`` (where it vanishes the fold curve turns in P2 without a cusp; the
one-parameter curve has a singular point there). Both make the fold curve turn in P2, so every turning
point is one of the two; the second is classified by the reduced equation on the null direction
``xi`` and P1 (``eta``), a quadratic form ``c xi^2 / 2 + d xi eta + e eta^2 / 2 = -g_p dP2``: indefinite
(``d^2 > c e``), two branches cross at the singular point and, through it, join on one side and part on
the other (``branches_join``); definite, a closed branch (an **isola**) is born there. The one-parameter
curves on either side are traced too, and their branches and folds reported. A multiplier through -1 on
a fold curve is a **fold-flip** point; the same point seen from a period-doubling curve is where its
Jacobian becomes singular. On a Neimark-Sacker curve the pair's angle gives the strong resonances 1:1,
1:2, 1:3, 1:4.
"""

from __future__ import annotations

import math

import numpy as np

from ..continuation import locate_zero, sign_changes
from ..errors import MaglevError
from ..hb.stability import FLOQUET_STEPS, REFINE_STEPS
from ..periodic import frequency_response, parameter_sweep
from .results import Codim2Point
from .systems import pd_test

EPS_FORM = 1e-3  # scaled step of the second differences of the reduced equation
SIDE = 0.02  # the one-parameter curves either side of a turning point, this share of the P2 range away
SAME_TURN = 0.05  # a continuation turning point within this (lam1, lam2) of a located point is that point


def _locate(system, pts, i, test, values, st):
    (y0, l0), (y1, l1) = pts[i], pts[i + 1]
    return locate_zero(system.fun, y0, l0, y1, l1, test, scaling=system.scaling(), settings=st, values=values)


def _coefficients(system, pts):
    cs, bs, ws, w = [], [], [], None
    for y, lam2 in pts:
        c, b, w = system.coefficients(y, lam2, w)
        cs.append(c)
        bs.append(b)
        ws.append(w)
    return cs, bs, ws


def reduced_form(system, y: np.ndarray, lam2: float) -> dict:
    """``c, d, e`` of the reduced equation at a singular point of the one-parameter curve (see the module
    doc), and ``g_p`` (the reduced equation's derivative in ``lam2``)."""
    tp, su, sr = system.tp, system.su, system.sr
    a, lam1, v = system.split(y)
    _, J, Rl1, Rl2, _, _ = tp.derivatives(a, lam1, lam2)
    Js = J * su[None, :] / sr[:, None]
    U, _, Vt = np.linalg.svd(Js)
    w = U[:, -1]
    phi = -np.linalg.lstsq(Js, Rl1 / sr, rcond=1e-10)[0]
    phi -= (phi @ v) * v

    def g(xi: float, eta: float) -> float:
        R = tp.residual(a + su * (xi * v + eta * phi), lam1 + eta, lam2, jacobian=False)
        return float(w @ (R / sr))

    h = EPS_FORM
    g0 = g(0.0, 0.0)
    c = (g(h, 0) - 2 * g0 + g(-h, 0)) / h**2
    e = (g(0, h) - 2 * g0 + g(0, -h)) / h**2
    d = (g(h, h) - g(h, -h) - g(-h, h) + g(-h, -h)) / (4 * h * h)
    return {"c": c, "d": d, "e": e, "g_p": float(w @ (Rl2 / sr)), "discriminant": d * d - c * e}


def either_side(req, p1: float, p2: float) -> list:
    """The one-parameter curves at ``P2 = p2 -+ SIDE`` of the range around ``p1``: their folds and branches."""
    lo1, hi1 = req.range1
    lo, hi = max(lo1, p1 / 1.4), min(hi1, p1 * 1.4)
    if req.p1 != "f":
        span = hi1 - lo1
        lo, hi = max(lo1, p1 - 0.2 * span), min(hi1, p1 + 0.2 * span)
    out = []
    delta = SIDE * (req.range2[1] - req.range2[0])
    for v in (p2 - delta, p2 + delta):
        kw = {"method": "hb", "harmonics": req.harmonics, "stability": True, "h_check": False, "agreement": False}
        try:
            m = req.model.replace(**{req.p2: v})
            c = (frequency_response(m, lo, hi, **kw) if req.p1 == "f"
                 else parameter_sweep(m, req.p1, lo, hi, f=req.f, **kw))
        except MaglevError as exc:
            out.append({req.p2: v, "message": str(exc)})
            continue
        out.append({req.p2: v, "folds": [float(fd.value) for fd in c.folds], "branches": len(c.segments()),
                    "status": c.status.value, "message": c.message})
    return out


def _fold_side(pts, i: int, lam2: float) -> int:
    """+1 if the fold curve lies at larger P2 than ``lam2`` next to point ``i`` (the side with folds), else -1."""
    near = [p[1] for p in pts[max(0, i - 2):i + 4]]
    return 1 if np.mean(near) > lam2 else -1


def _branch_point(req, system, loc, pts, i: int, curve: int) -> Codim2Point:
    tp = system.tp
    p1, p2 = tp.value1(float(loc.y[system.N])), tp.value2(loc.lam)
    form = reduced_form(system, loc.y, loc.lam)
    side = _fold_side(pts, i, loc.lam)
    sides = either_side(req, p1, p2)
    where = "above" if side > 0 else "below"
    if form["discriminant"] > 0:
        kind = "branches_join"
        msg = (f"two branches of the {req.key1 or req.p1}-curve touch at {req.words1(p1)}, {req.p2} = {p2:.6g} and "
               f"reconnect: {where} it each of them turns back at its own fold (the two folds lie on "
               "different branches, the response has a gap between them); on the other side the branches "
               "pass without folds. Not a cusp.")
    else:
        kind = "isola"
        msg = (f"a closed branch (isola) with two folds is born at {req.words1(p1)}, {req.p2} = {p2:.6g} and "
               f"exists {where} it, apart from the main curve. Not a cusp.")
    return Codim2Point(kind, p1, p2, curve, msg, {"normal_form": form, "either_side": sides,
                                                   "folds_side": where})


def fold_points(req, system, pts: list, folds: list, curve: int, st) -> list:
    """The cusps, branch points, other turning points and fold-flip points of one fold curve."""
    tp, N = system.tp, system.N
    cs, bs, ws = _coefficients(system, pts)
    out = []
    for i in sign_changes(cs):
        w_ref = ws[i]
        loc = _locate(system, pts, i, lambda y, lam, w=w_ref: system.coefficients(y, lam, w)[0],
                      (cs[i], cs[i + 1]), st)
        p1, p2 = tp.value1(float(loc.y[N])), tp.value2(loc.lam)
        where = "above" if _fold_side(pts, i, loc.lam) > 0 else "below"
        out.append(Codim2Point("cusp", p1, p2, curve, f"cusp: the two folds of one branch meet at "
                               f"{req.words1(p1)}, {req.p2} = {p2:.6g}; the branch has two folds {where} it, none on "
                               "the other side", {"converged": loc.converged}))
    for i in sign_changes(bs):
        w_ref = ws[i]
        loc = _locate(system, pts, i, lambda y, lam, w=w_ref: system.coefficients(y, lam, w)[1],
                      (bs[i], bs[i + 1]), st)
        out.append(_branch_point(req, system, loc, pts, i, curve))
    out += _other_turns(system, pts, folds, out, curve)
    g = [_pd_value(tp, y, lam2, N, FLOQUET_STEPS) for y, lam2 in pts]  # (the scan on the coarse grid)
    for i in sign_changes(g):
        ends = (_pd_value(tp, *pts[i], N), _pd_value(tp, *pts[i + 1], N))
        if not (ends[0] * ends[1] < 0):
            continue
        loc = _locate(system, pts, i, lambda y, lam: _pd_value(tp, y, lam, N), ends, st)
        p1, p2 = tp.value1(float(loc.y[N])), tp.value2(loc.lam)
        out.append(Codim2Point("fold_flip", p1, p2, curve, "a Floquet multiplier passes through -1 on the fold "
                               "curve: the fold and period-doubling curves meet"))
    return out


def _pd_value(tp, y, lam2, N, steps: int = REFINE_STEPS) -> float:
    mu = tp.multipliers(y[:N], float(y[N]), lam2, steps)
    return math.nan if mu is None else pd_test(mu)


def _other_turns(system, pts, folds, found, curve: int) -> list:
    """Turning points of the curve in P2 that are none of the ``found`` points (words only)."""
    tp, N = system.tp, system.N
    out = []
    for idx, lam2 in folds:
        y = pts[min(max(idx, 0), len(pts) - 1)][0]
        lam1 = float(y[N])
        if any(abs(tp.lam2(p.p2) - lam2) < SAME_TURN and abs(tp.lam1(p.p1) - lam1) < SAME_TURN
               for p in [*found, *out]):
            continue  # (a cusp or junction found already, or the same turn seen from both runs)
        p1, p2 = tp.value1(lam1), tp.value2(lam2)
        out.append(Codim2Point("turning_point", p1, p2, curve, f"the curve turns back in {tp.p2} at {tp.p2} = "
                               f"{p2:.5g} ({tp.p1} = {p1:.5g})"))
    return out


def monodromy_points(req, system, pts: list, folds: list, curve: int, st) -> list:
    """Turning points of a period-doubling or Neimark-Sacker curve, fold-flip points on a period-doubling
    curve and the strong resonances on a Neimark-Sacker one."""
    tp, N = system.tp, system.N
    out = _other_turns(system, pts, folds, [], curve)
    if system.kind == "pd":
        g = [_fold_value(system, y, lam2) for y, lam2 in pts]
        for i in sign_changes(g):
            loc = _locate(system, pts, i, lambda y, lam: _fold_value(system, y, lam), (g[i], g[i + 1]), st)
            p1, p2 = tp.value1(float(loc.y[N])), tp.value2(loc.lam)
            out.append(Codim2Point("fold_flip", p1, p2, curve, "the period-doubling curve meets a fold curve"))
        return out
    from .systems import ns_pair

    theta = []
    for y, lam2 in pts:
        mu = tp.multipliers(y[:N], float(y[N]), lam2)
        pair = None if mu is None else ns_pair(mu)
        theta.append(math.nan if pair is None else float(np.angle(pair)))
    for name, ref in (("resonance_1_3", 2 * math.pi / 3), ("resonance_1_4", math.pi / 2)):
        for i in sign_changes([t - ref for t in theta]):
            y, lam2 = pts[i]
            out.append(Codim2Point(name, tp.value1(float(y[N])), tp.value2(lam2), curve,
                                   f"the Neimark-Sacker pair passes the angle {ref:.4g} rad (a strong resonance)"))
    for i in range(len(theta) - 1):
        if math.isfinite(theta[i]) != math.isfinite(theta[i + 1]):
            j = i if math.isfinite(theta[i]) else i + 1
            y, lam2 = pts[j]
            name = "resonance_1_1" if abs(theta[j]) < math.pi / 2 else "resonance_1_2"
            out.append(Codim2Point(name, tp.value1(float(y[N])), tp.value2(lam2), curve, "the pair on the unit "
                                   "circle becomes real here (beyond it the curve is a neutral saddle, no torus)"))
    return out


def _fold_value(system, y, lam2) -> float:
    tp, N = system.tp, system.N
    try:
        J = tp.residual(y[:N], float(y[N]), lam2)[1]
    except MaglevError:
        return math.nan
    sign, logdet = np.linalg.slogdet(J * system.su[None, :] / system.sr[:, None])
    return float(sign * math.exp(logdet / N))


def validity_points(curve_obj, curve: int, p1name: str, p2name: str) -> list:
    """Where the orbit on a curve leaves (or re-enters) the model's range of validity, and where it starts to
    cross a switching surface of the force (a contact begins, the current clips)."""
    ok = curve_obj.extra.get("validity_ok", [])
    sw = curve_obj.extra.get("switches", [])
    out = []
    for i in range(len(sw) - 1):
        if sw[i] != sw[i + 1]:
            j = i + 1 if not sw[i] else i
            out.append(Codim2Point("contact_begins" if not sw[i] else "contact_ends", float(curve_obj.p1[j]),
                                   float(curve_obj.p2[j]), curve, f"the orbit on the boundary "
                                   f"{'starts' if not sw[i] else 'stops'} crossing a switching surface of the force "
                                   f"(current clipped, rail contact, set-down) near {p1name} = "
                                   f"{curve_obj.p1[j]:.5g}, {p2name} = {curve_obj.p2[j]:.5g}"))
    for i in range(len(ok) - 1):
        if ok[i] != ok[i + 1]:
            j = i + 1 if ok[i] else i
            word = "leaves_validity" if ok[i] else "enters_validity"
            out.append(Codim2Point(word, float(curve_obj.p1[j]), float(curve_obj.p2[j]), curve,
                                   f"the orbit on the boundary {'leaves' if ok[i] else 're-enters'} the model's "
                                   f"range of validity near {p1name} = {curve_obj.p1[j]:.5g}, "
                                   f"{p2name} = {curve_obj.p2[j]:.5g}"))
    return out


__all__ = ["fold_points", "monodromy_points", "validity_points", "reduced_form", "either_side"]
