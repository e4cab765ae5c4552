"""One branch of a curve: continuation from one end of the range towards the other, by one method or, with
``auto``, by harmonic balance where it applies and shooting where the orbit switches.

A branch is traced as one or more continuation runs. With ``auto`` a harmonic-balance run stops before
the first point whose orbit crosses a switching surface of the force (the current clips at zero or
``i_max``, the magnet strikes the rail, the vehicle sets down), and a shooting run takes over from the
last point, oriented by the last secant; a shooting run hands back to harmonic balance after two
points in a row that switch no more. The checks are the same for every study and method: the range of
the curve, a value the model refuses, an unstable equilibrium, an orbit that leaves the physical gap,
a branch that turns back onto orbits no magnet can produce, the other branch reached, and the guard
against a branch winding through folds on invalid, unstable orbits (``SPURIOUS``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..continuation import ContinuationPoint, Fold, continue_curve, solve_at
from ..status import Status
from .results import PeriodicSolution
from .solve import NONSMOOTH_JUMPS, gap_check_of, solve_point
from .two_sided import Run, TurnBack

SPURIOUS_TURNS = 4  # turns on invalid, unstable orbits after which a branch is called spurious
BACK_TO_HB = 2  # shooting points in a row without a switch after which harmonic balance takes over again
MAX_SWITCHES = 8  # method changes per branch; past them the branch stays with shooting
MAX_HAND_OVERS = 40  # hand-overs of any kind (method, section) per branch; past them the run goes on as it is
JUMP_BELOW = 1e-3  # (arclength) shooting on a switching force jumps across a corner once its step is this short
CORNER_STABLE = 0.9  # a shooting branch that turns back on orbits this stable met a corner, not a fold
CORNER_JUMPS = (1e-3, 3e-3, 1e-2, 3e-2)  # in lam, past such a corner (Newton at a fixed value)
MAX_CORNER_JUMPS = 20  # per branch
SECTION_MARGIN = 0.03  # shooting's section moves when a switch comes within this share of the period of it


class Wandering:
    """Counts the turns (folds) a branch makes on orbits that are both invalid and not stable.

    Such a branch of the truncated model (the coil current reverses, the Taylor force is far off) can wind
    back and forth through dozens of folds and thousands of points; it means nothing physical. After
    :data:`SPURIOUS_TURNS` such turns :meth:`seen` returns ``False`` (the continuation's cancel) and the
    caller ends the run with ``SPURIOUS``.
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
                "truncated model, not a physical response: try more harmonics, shooting or another force model)")


@dataclass
class Tracer:
    """Everything a branch needs: the family, the method policy, stability, limits and the caller's hook."""

    family: object
    policy: str  # "hb", "shooting" or "auto"
    stability: bool = True
    max_points: int = 3000
    settings: dict = field(default_factory=dict)  # the continuation's step settings for this kind of curve
    callback: Callable | None = None
    progress_done: list = field(default_factory=lambda: [0.0])

    def first_method(self) -> str:
        return "shooting" if self.policy == "shooting" else "hb"

    def settings_for(self, name: str, lam: float):
        """The continuation's settings for a run of method ``name`` (damped, with jumps, on a switching force)."""
        method = self.family.method(name, lam)
        kw = {"max_points": self.max_points, **self.settings}
        if not method.model.smooth and self.family.corners:
            kw.update(jumps=NONSMOOTH_JUMPS, damped=(name == "hb"))
            if name == "shooting":  # grazing orbits give the branch corners: jump early, do not crawl into them
                kw.update(jump_below=JUMP_BELOW, contraction=0.5, sharp_at_min_step=False)
        return method.settings(**kw)

    def progress(self, branch: int, lam: float, lam_from: float, lam_to: float) -> float:
        """Overall progress in [0, 1]: branch 0 covers the range up to where it got, branch 1 the rest."""
        p = 1.0 if lam_to == lam_from else min(1.0, max(0.0, (lam - lam_from) / (lam_to - lam_from)))
        if branch == 0:
            self.progress_done[0] = max(self.progress_done[0], p)
            return p
        return self.progress_done[0] + (1.0 - self.progress_done[0]) * p


@dataclass
class _State:
    """A branch under way: its points and folds so far, the method in use and the runs' bookkeeping."""

    method: str
    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)
    switches: int = 0
    sticky: bool = False  # stay with shooting (the methods kept handing over)
    smooth_run: int = 0  # shooting points in a row that switch no more
    switch: bool = False  # the last run stopped to change method (or to move shooting's section)
    reanchor: bool = False  # ... to move the section
    hand_overs: int = 0
    since: int = 0  # points found since the last hand-over (a hand-over needs progress)
    corner: bool = False  # ... to jump past a corner of the branch
    corner_jumps: int = 0
    overlap: bool = False
    cancelled: bool = False
    message: str = ""


def trace_branch(tr: Tracer, branch: int, v_from: float, v_to: float, reach: float | None) -> Run:
    """One branch from ``v_from`` towards ``v_to`` (``reach``: how far branch 0 got, where branch 1 may stop)."""
    fam = tr.family
    lam_from, lam_to = fam.lam(v_from), fam.lam(v_to)
    st = _State(method=tr.first_method())
    u = _start(tr, st, lam_from)
    if u is None:
        return Run([], [], Status.START_FAILED, f"no solution at {fam.label(branch, v_from)}: {st.message}")
    lam, hint = lam_from, None
    wander = Wandering(fam.value_of)
    ends = (lam_from, lam_to, None if reach is None else fam.lam(reach))
    turn = TurnBack(lam_from, lam_to)
    while True:
        cr = _run(tr, st, branch, u, lam, ends, hint, wander, (turn, TurnBack(lam, lam_to)))
        if (cr.status is Status.STEP_COLLAPSE and st.method == "shooting" and not fam.model.smooth
                and st.points and st.corner_jumps < MAX_CORNER_JUMPS and not st.cancelled):
            st.switch = st.corner = True  # a grazing contact: the period map has a corner here, jump past it
        if st.cancelled or wander.fired or not st.switch:
            break
        handed = _hand_over(tr, st)
        if handed is None:
            break
        u, lam, hint = handed
    status = Status.CANCELLED if st.cancelled else Status.SPURIOUS if wander.fired else cr.status
    message = wander.message(fam.fold_at) if wander.fired else branch_message(fam, cr, branch, v_to, st.points,
                                                                             st.folds)
    return Run(st.points, st.folds, status, message, st.overlap)


def _start(tr: Tracer, st: _State, lam: float) -> np.ndarray | None:
    """The unknowns of the first point (with ``auto``, by shooting if the first orbit switches)."""
    fam = tr.family
    omega = fam.omega(lam)
    method = fam.method(st.method, lam)
    ps = solve_point(method, omega)
    if ps.converged and tr.policy == "auto" and st.method == "hb" and method.switches(ps.u, omega):
        sol = method.solution(ps.u, omega, stability=False)
        fam.anchor(sol)
        other = fam.method("shooting", lam)
        ps2 = solve_point(other, omega, other.unknowns(sol))
        if ps2.converged:
            st.method, ps = "shooting", ps2
    elif ps.converged and st.method == "shooting" and method.switches(ps.u, omega):
        fam.anchor(method.solution(ps.u, omega, stability=False))  # then solve again from the quiet section
        m2 = fam.method("shooting", lam)
        ps2 = solve_point(m2, omega, m2.unknowns(method.solution(ps.u, omega, stability=False)))
        ps = ps2 if ps2.converged else ps
    st.message = ps.message
    return ps.u if ps.converged else None


def _run(tr: Tracer, st: _State, branch: int, u, lam, ends, hint, wander: Wandering, turns: tuple):
    """One continuation run with the current method; it stops to hand over when ``auto`` says so."""
    fam = tr.family
    lam_from, lam_to, _ = ends
    name = st.method
    skip = [bool(st.points)]  # a hand-over starts on the last point found: do not keep it twice
    offset = len(st.points) - (1 if skip[0] else 0)
    st.switch = False

    def on_point(pt: ContinuationPoint, _progress: float):
        if skip[0]:
            skip[0] = False
            return None
        sol = _solution(tr, name, pt)
        st.points.append(sol)
        st.since += 1
        if tr.callback is not None and tr.callback(sol, tr.progress(branch, pt.lam, lam_from, lam_to)) is False:
            st.cancelled = True
            return False
        return wander.seen(sol)

    cr = continue_curve(fam.fun(name), u, lam, lam_to, settings=tr.settings_for(name, lam),
                        scaling=fam.scaling(name), check=_check(tr, st, branch, ends, turns), on_point=on_point,
                        stop_on_turn=(branch == 1), tangent=hint)
    found = len(st.points) - offset  # the run's points (with its first, when it was not kept twice)
    folds = [fd for fd in cr.folds if not (st.corner and fd.index >= found - 1)]  # a corner is not a fold
    st.folds += [Fold(fd.index + offset, fam.value(fd.value), fd.kind, fd.direction) for fd in folds]
    return cr


def _solution(tr: Tracer, name: str, pt: ContinuationPoint) -> PeriodicSolution:
    fam = tr.family
    method = fam.method(name, pt.lam)
    omega = fam.omega(pt.lam)
    if name == "shooting":  # the monodromy from the point's Jacobian (residual and unknowns share scales)
        su = np.asarray(fam.scaling(name).unknowns, dtype=float)
        return method.solution(pt.y, omega, stability=tr.stability, jacobian=pt.jacobian * su[:, None] / su)
    sr = fam.scaling(name).residual
    if np.ndim(sr) == 0:  # the corrector's scaled max-norm at this very point, in N
        return method.solution(pt.y, omega, stability=tr.stability, residual=pt.residual * float(sr))
    return method.solution(pt.y, omega, stability=tr.stability)


def _check(tr: Tracer, st: _State, branch: int, ends, turns: tuple):
    """The continuation's check hook: the family's range, the gap, turning onto reversing orbits, reaching
    the other branch, a corner of a shooting branch, and (``auto``) the hand-over between the methods."""
    fam = tr.family
    turn, turn_here = turns
    lam_from, lam_to, lam_reach = ends
    d = 1.0 if lam_to >= lam_from else -1.0
    name = st.method

    def check(u, lam):
        v = fam.verdict(lam, branch, lam_from)
        if v:
            return v
        method = fam.method(name, lam)
        omega = fam.omega(lam)
        leaves = gap_check_of(method, omega)
        if leaves is not None and leaves(u):
            peak = method.peak_gap(u, omega)
            return (f"stopped at {fam.at(fam.value(lam))}: the orbit leaves the physical gap "
                    f"(peak |s| = {peak * 1e3:.3g} mm >= delta0 = {method.model.delta0 * 1e3:.3g} mm)")
        if fam.turn_back_on_reversal and turn.backwards(lam) and method.current_reverses(u, omega):
            # winding back and forth through folds on orbits no magnet can produce costs thousands of points
            # and means nothing: stop at the first such turn
            return (Status.TURNED_BACK, f"the branch turned back at {fam.at(fam.value(lam))} onto orbits whose "
                    "coil current reverses (I0 + i < 0)")
        if lam_reach is not None and d * (lam - lam_reach) > 0:
            st.overlap = True
            return f"met the branch traced from {fam.end_names[0]} at {fam.fmt(fam.value(lam_reach))}"
        back_here = turn_here.backwards(lam)
        if st.since == 0 or st.hand_overs >= MAX_HAND_OVERS:  # no hand-over without progress, and not forever
            return None
        if (name == "shooting" and back_here and not method.model.smooth and st.corner_jumps < MAX_CORNER_JUMPS
                and method.largest_multiplier() < CORNER_STABLE):
            st.switch = st.corner = True  # a smooth fold passes a multiplier through +1; this one did not
            return Status.STOPPED, "a corner of the branch"
        if tr.policy == "auto" and _hand_over_wanted(st, method, u, omega):
            st.switch = True
            return Status.STOPPED, "the method changes here"
        if name == "shooting" and _section_too_close(method):
            st.switch = st.reanchor = True
            return Status.STOPPED, "shooting's section moves here"
        return None

    return check


def _section_too_close(method) -> bool:
    """A switch came within :data:`SECTION_MARGIN` of shooting's section, and a quieter one exists."""
    if method.last_events == 0 or method.section_margin() >= SECTION_MARGIN:
        return False
    p = np.sort(np.mod(method.last_event_taus, 2 * np.pi))
    gaps = np.diff(np.concatenate([p, [p[0] + 2 * np.pi]]))
    return float(gaps.max()) / (4 * np.pi) >= 2 * SECTION_MARGIN  # the middle of the longest stretch is better


def _hand_over_wanted(st: _State, method, u, omega: float) -> bool:
    if method.model.smooth or st.sticky:
        return False
    if st.method == "hb":
        return method.switches(u, omega)
    st.smooth_run = 0 if method.switches(u, omega) else st.smooth_run + 1
    return st.smooth_run >= BACK_TO_HB


def _hand_over(tr: Tracer, st: _State):
    """Change method at the last point found: its unknowns in the other method, and the secant as the hint."""
    if not st.points:
        return None
    fam = tr.family
    last = st.points[-1]
    st.hand_overs += 1
    st.since = 0
    if st.corner:
        return _jump_corner(tr, st)
    if st.reanchor:
        new, st.reanchor = "shooting", False
    else:
        st.switches += 1
        st.sticky = st.switches >= MAX_SWITCHES
        new = "shooting" if (st.method == "hb" or st.sticky) else "hb"  # (sticky: shooting goes on from here)
    if new == "shooting":
        fam.anchor(last)
    lam = fam.lam(fam.value_of(last))
    u = fam.method(new, lam).unknowns(last)
    hint = None
    if len(st.points) >= 2:
        prev = st.points[-2]
        lam_p = fam.lam(fam.value_of(prev))
        su = np.asarray(fam.scaling(new).unknowns, dtype=float)
        hint = np.concatenate([(u - fam.method(new, lam_p).unknowns(prev)) / su, [lam - lam_p]])
    st.method, st.smooth_run = new, 0
    return u, lam, hint


def _jump_corner(tr: Tracer, st: _State):
    """Past a corner of a shooting branch (a grazing switch): Newton at a few values beyond the last point,
    from the secant's extrapolation; the first orbit found is kept (as a point reached by a jump) and the
    run goes on from it. ``None`` (the branch ends there) if none is found."""
    fam = tr.family
    st.corner, st.corner_jumps = False, st.corner_jumps + 1
    pts = st.points
    lam1 = fam.lam(fam.value_of(pts[-1]))
    m1 = fam.method("shooting", lam1)
    u1 = m1.unknowns(pts[-1])
    lam0 = fam.lam(fam.value_of(pts[-2])) if len(pts) >= 2 else lam1
    u0 = fam.method("shooting", lam0).unknowns(pts[-2]) if len(pts) >= 2 else u1
    d = 1.0 if lam1 >= lam0 else -1.0
    sc = fam.scaling("shooting")
    slope = (u1 - u0) / (lam1 - lam0) if lam1 != lam0 else 0.0 * u1
    for dl in CORNER_JUMPS:
        lam = lam1 + d * dl
        m = fam.method("shooting", lam)
        r = solve_at(fam.fun("shooting"), u1 + slope * (lam - lam1), lam, scaling=sc, settings=m.settings())
        if not r.converged and pts[-1].stable:  # a stable orbit: let the integration find its neighbour
            warm = m.warm_up(u1 + slope * (lam - lam1), fam.omega(lam))
            if warm is not None:
                r = solve_at(fam.fun("shooting"), warm, lam, scaling=sc, settings=m.settings())
        if r.converged:
            sol = _solution_at(tr, r.y, lam)
            st.points.append(sol)
            su = np.asarray(sc.unknowns, dtype=float)
            return r.y, lam, np.concatenate([(r.y - u1) / su, [lam - lam1]])
    return None


def _solution_at(tr: Tracer, u, lam: float) -> PeriodicSolution:
    method = tr.family.method("shooting", lam)
    return method.solution(u, tr.family.omega(lam), stability=tr.stability)


def branch_message(fam, cr, branch: int, v_to: float, points: list, folds: list) -> str:
    """How a run ended, in the curve's terms (where it folded, the end reached, why it stopped)."""
    if fam.fold_prefix and branch == 0 and folds and cr.status is not Status.COMPLETE:
        if cr.status is Status.TURNED_BACK:  # the check saw the branch run away below the range
            return (f"the branch turned back at a fold at {fam.fold_at(folds[0].value)} "
                    "(then unstable, it does not come back)")
        return f"the branch folds at {fam.fold_at(folds[0].value)}, then {cr.message}"
    if cr.status is Status.STEP_COLLAPSE and points:
        return (f"the step size collapsed after {fam.at(fam.value_of(points[-1]))} "
                "(no converged solution with a smaller step)")
    if cr.status is Status.TURNED_BACK and folds and branch == 1:  # stopped at its first fold
        return f"the branch turned back at a fold at {fam.fold_at(folds[-1].value)}"
    jumps = (f" ({len(cr.jumps)} jumps of at most 1 % across corners of the non-smooth branch)"
             if cr.jumps else "")
    if cr.status is Status.COMPLETE:
        return f"reached {fam.label(1 - branch, v_to)} with {len(points)} points and {len(folds)} folds{jumps}"
    return cr.message + jumps


__all__ = ["Tracer", "trace_branch", "Wandering", "SPURIOUS_TURNS", "branch_message"]
