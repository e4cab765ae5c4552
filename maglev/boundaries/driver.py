"""One request for stability boundaries: check it, trace each kind asked for, collect the special points and
say in one status and one message what was found (see :func:`stability_boundary`)."""

from __future__ import annotations

import time

import numpy as np

from ..errors import ParameterError
from ..parameters import harmonics_count, number
from ..periodic.model import OrbitModel
from ..status import Status
from .codim2 import fold_points, monodromy_points, validity_points
from .equilibrium import equilibrium_boundary
from .orbits import OrbitRequest, settings, trace_kind
from .period2 import period2_branch
from .results import ASKED, KIND_WORDS, QUIET, Boundary

ORBIT_KINDS = ("fold", "pd", "ns")
MONODROMY_POINTS = 120  # the point limit of a period-doubling or Neimark-Sacker curve (about a second a point)


def kinds_of(model: OrbitModel, kind: str, study: str) -> tuple:
    """The kinds ``kind`` asks for (``all``: every kind the study has); a kind the study lacks is an error."""
    have = tuple(model.boundary_kinds)
    if kind == "all":
        return have
    if kind not in ASKED:
        raise ParameterError(f"unknown kind {kind!r} (choose one of {', '.join(ASKED)} or all)")
    if kind not in have:
        raise ParameterError(f"the {study or 'this'} study has no {KIND_WORDS[kind]} boundary (it has: "
                             f"{', '.join(have)})")
    return (kind,)


def _check_names(model: OrbitModel, kinds: tuple, p1: str, p2: str) -> None:
    if p1 == p2:
        raise ParameterError(f"--param and --vary are both {p1!r}: the boundary needs two different parameters")
    orbit = [k for k in kinds if k in ORBIT_KINDS]
    names = tuple(model.sweep_scales)
    if orbit:
        for name, what in ((p2, "--vary"), (p1, "--param")):
            if not (name in names or (what == "--param" and name == "f")):
                raise ParameterError(f"{what} {name!r} is not a parameter of the orbit's boundaries (choose one of "
                                     f"{', '.join(('f',) + names if what == '--param' else names)})")
    if "equilibrium" in kinds and kinds == ("equilibrium",):
        eq = tuple(model.equilibrium_parameters)
        for name, what in ((p1, "--param"), (p2, "--vary")):
            if name not in eq:
                raise ParameterError(f"{what} {name!r} is not a parameter of the equilibrium's boundary (choose two "
                                     f"of {', '.join(eq)})")


def _check_method(method: str, kinds: tuple) -> None:
    if method not in ("hb", "shooting"):
        raise ParameterError(f"unknown method {method!r} for a boundary (choose hb or shooting)")
    other = [k for k in kinds if k != "fold"]
    if method == "shooting" and other:
        raise ParameterError(f"--method shooting traces fold curves only, not {', '.join(KIND_WORDS[k] for k in other)}"
                             " (use --kind fold, or --method hb)")


def _range(model: OrbitModel, name: str, given, what: str) -> tuple:
    if given is None:
        if name not in model.parameter_ranges:
            raise ParameterError(f"give the range of {name} ({what})")
        return tuple(model.parameter_ranges[name])
    lo, hi = (number(given[0], f"{what} start"), number(given[1], f"{what} end"))
    if not lo < hi:
        raise ParameterError(f"the range of {name} must have its start below its end, not {lo:g} >= {hi:g}")
    return lo, hi


def stability_boundary(model: OrbitModel, kind: str, p2: str, vmin: float, vmax: float, *, p1: str = "f",
                       range1: tuple | None = None, f: float = 1.0, harmonics: int = 5, seeds: int = 5,
                       max_points: int = 400, study: str = "", key1: str = "", scale1: float = 1.0,
                       method: str = "hb") -> Boundary:
    """The stability boundaries of ``kind`` (``fold``, ``pd``, ``ns``, ``equilibrium`` or ``all``) of ``model`` in
    the plane (P1 = ``p1``, P2 = ``p2``), P2 in ``[vmin, vmax]`` and P1 in ``range1`` (Hz for ``f``; default the
    model's range of the parameter). Bad input raises :class:`~maglev.errors.ParameterError` before any
    computation; a range without such a bifurcation is an answer (``COMPLETE``, the message says so).
    ``method``: ``hb`` (harmonic balance) or ``shooting`` (fold curves, with the saltation monodromy of an orbit
    that switches: the bounded magnet)."""
    t0 = time.perf_counter()
    kinds = kinds_of(model, kind, study)
    _check_method(method, kinds)
    _check_names(model, kinds, p1, p2)
    vmin, vmax = number(vmin, "--vmin"), number(vmax, "--vmax")
    if not vmin < vmax:
        raise ParameterError(f"--vmin must be below --vmax, not {vmin:g} >= {vmax:g}")
    range1 = _range(model, p1, range1, "--fmin/--fmax" if p1 == "f" else "--pmin/--pmax")
    if p1 == "f" and range1[0] <= 0:
        raise ParameterError("the frequency range must be positive")
    H = harmonics_count(harmonics)
    f = number(f, "--f", positive=True)
    unit1 = ("rad/s" if key1 == "omega" else "Hz") if p1 == "f" else model.sweep_units.get(p1, "")
    units = (unit1, model.sweep_units.get(p2, ""))
    eq = tuple(model.equilibrium_parameters)
    if "equilibrium" in kinds and len(kinds) > 1 and (p1 not in eq or p2 not in eq):
        kinds = tuple(k for k in kinds if k != "equilibrium")  # (all, in a plane the loop does not depend on)
        note = f"no equilibrium boundary in ({p1}, {p2}): it needs two of {', '.join(eq)}"
    else:
        note = None
    out = Boundary(kinds, p1, p2, units, range1, (vmin, vmax), study=study, key1=key1, scale1=scale1)
    out.notes += [note] if note else []
    for k in kinds:
        if k == "equilibrium":
            _equilibrium(out, model, p1, range1, p2, (vmin, vmax))
            continue
        points = max_points if k == "fold" else min(max_points, MONODROMY_POINTS)
        req = OrbitRequest(model, k, p1, range1, p2, (vmin, vmax), f, H, seeds, points, key1, scale1, method)
        _orbit(out, req)
    _judge(out)
    out.seconds = time.perf_counter() - t0
    return out


def _equilibrium(out: Boundary, model: OrbitModel, p1: str, range1: tuple, p2: str, range2: tuple) -> None:
    curves, codim2, notes = equilibrium_boundary(model, p1, range1, p2, range2)
    base = len(out.curves)
    for c in codim2:
        c.curve += base
    out.curves += curves
    out.codim2 += codim2
    out.notes += notes


def _orbit(out: Boundary, req: OrbitRequest) -> None:
    curves, raw, tp, notes = trace_kind(req)
    st = settings(req, tp)
    period2 = []
    for curve, (system, pts, folds) in zip(curves, raw, strict=True):
        index = len(out.curves)
        out.curves.append(curve)
        special = (fold_points(req, system, pts, folds, index, st) if req.kind == "fold"
                   else monodromy_points(req, system, pts, folds, index, st))
        out.codim2 += special + validity_points(curve, index, req.p1, req.p2)
        if req.method == "hb" and any(curve.extra.get("switches", [])):
            out.notes.append(f"orbits on curve {index} ({curve.kind}) cross a switching surface of the force: "
                             "harmonic balance is not to be trusted there (docs/periodic.md): trace it with --method "
                             "shooting")
        ok = curve.extra.get("validity_ok", [])
        if ok and not any(ok):
            out.notes.append(f"every orbit on curve {index} ({curve.kind}) is outside the model's range of validity "
                             "(e.g. the coil current reverses): a boundary of the model, not of a real magnet")
        if req.kind == "pd":
            period2.append(_period2(req, tp, system, curve, pts, index))
    for c in period2:
        if c is None:
            out.notes.append("no period-2 orbit was found next to a period-doubling point (see docs/boundaries.md)")
            continue
        out.curves.append(c)
        if c.extra["validity_ok"] and not any(c.extra["validity_ok"]):
            out.notes.append(f"every orbit on curve {len(out.curves) - 1} (period2) is outside the model's range of "
                             "validity")
    out.notes += notes


def _period2(req: OrbitRequest, tp, system, curve, pts: list, index: int):
    """Branch switching at the period-doubling curve's point nearest its seed: the period-2 orbit in P1 at that
    P2 (:mod:`.period2`), or None (then a note says so)."""
    i = int(np.argmin(np.abs(np.asarray(curve.p2) - curve.seed)))
    y, lam2 = pts[i]
    c = period2_branch(tp, y[:system.N], float(y[system.N]), lam2, req.range1, max_points=req.max_points)
    if c is not None:
        c.message = f"from the period doubling of curve {index} at {req.p2} = {tp.value2(lam2):.6g}: {c.message}"
        c.extra["from_curve"] = [index] * len(c)
    return c


def _judge(out: Boundary) -> None:
    """The status (the first curve that could not go on, else ``COMPLETE``) and the message."""
    bad = [c for c in out.curves if c.status is not Status.COMPLETE]
    lo, hi = out.range2
    where = f"{out.param2} {lo:g}..{hi:g} {out.units[1]}".rstrip()
    parts = []
    for k in out.kinds:
        n = len(out.of_kind(k))
        parts.append(f"{n} {KIND_WORDS[k]} curve{'' if n == 1 else 's'}")
    n2 = len(out.of_kind("period2"))
    parts += [f"{n2} period-2 orbit{'' if n2 == 1 else 's'} traced from them"] if n2 else []
    special = ", ".join(f"{p.kind} at {out.key1} = {p.p1 * out.scale1:.5g}, {out.param2} = {p.p2:.5g}"
                        for p in out.codim2 if p.kind not in QUIET)
    out.message = f"{'; '.join(parts)} for {where}" + (f"; {special}" if special else "")
    if not out.curves:
        out.message = (f"no {' or '.join(KIND_WORDS[k] for k in out.kinds)} boundary for {where} "
                       f"({out.key1} in {out.range1[0] * out.scale1:g}..{out.range1[1] * out.scale1:g} {out.units[0]})")
        if out.notes and all("unstable" in n for n in out.notes):
            out.status = Status.UNSTABLE
            out.message += ": the equilibrium is unstable at every value tried"
        return
    if bad:
        out.status = bad[0].status
        out.message += f"; a {KIND_WORDS[bad[0].kind]} curve could not go on ({bad[0].message})"


__all__ = ["stability_boundary", "kinds_of", "ORBIT_KINDS"]
