"""One periodic orbit at one frequency, by either method: Newton from a guess, then (shooting) an
integration towards an attracting orbit, then the homotopy in the forcing amplitude from zero.

:func:`solve_point` returns the unknowns in the method's own units and whether they converged, with a
message saying how; :func:`maglev.periodic.orbit.periodic_solution` wraps it into a
:class:`~maglev.periodic.results.PeriodicSolution` and chooses the method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..continuation import ContinuationResult, chord_at, continue_curve, solve_at
from ..status import Status
from .families import ForcingFamily
from .two_sided import TurnBack

# a piecewise-smooth force (bounded) may give a branch with corners where the arclength step collapses; the
# continuation then jumps 0.1 %, 0.3 % or 1 % in the parameter (Newton at a fixed value) and goes on
NONSMOOTH_JUMPS = (1e-3, 3e-3, 1e-2)


@dataclass
class PointSolve:
    """The unknowns of one orbit (the method's units), whether they converged, and how."""

    u: np.ndarray
    converged: bool
    residual: float  # the scaled residual's max-norm
    message: str


def homotopy(method, omega: float, *, gap_check=None) -> ContinuationResult:
    """Continue in the forcing amplitude from 0 (the equilibrium) to the full ``A0`` at fixed ``omega``."""
    fam = ForcingFamily(method, omega)
    turn = TurnBack(0.0, 1.0)

    def check(u, mu):
        if gap_check is not None and gap_check(u):
            return f"the orbit leaves the physical gap (|s| >= delta0) at {100 * mu:.0f} % of A0"
        if turn.backwards(mu) and method.current_reverses(u, omega):
            return (Status.TURNED_BACK, f"the branch turned back at {100 * mu:.0f} % of A0 onto orbits whose "
                    "coil current reverses (I0 + i < 0)")
        return None

    smooth = method.model.smooth
    settings = method.settings(step=0.1, max_step=0.25, max_points=400, damped=not smooth,
                               jumps=() if smooth else NONSMOOTH_JUMPS, max_jumps=5)
    return continue_curve(fam.fun(), np.zeros(method.size), 0.0, 1.0, check=check, settings=settings,
                          scaling=method.scaling())


def solve_point(method, omega: float, guess: np.ndarray | None = None, *, fallbacks: bool = True,
                jacobian: np.ndarray | None = None) -> PointSolve:
    """The orbit at ``omega`` by ``method`` (an instance of harmonic balance or shooting); without
    ``fallbacks`` only Newton from the guess (a check of an orbit found otherwise). With ``jacobian`` (an
    approximate ``dR/du`` at the guess) the chord method is tried first: the residual alone at each
    iterate, which for shooting skips the variational equations; Newton follows if it does not converge."""
    u0 = method.guess(omega) if guess is None else np.asarray(guess, dtype=float)
    sc, st = method.scaling(), method.settings()
    if jacobian is not None:
        rc = chord_at(lambda u, w: method.evaluate(u, w, jacobian=False), u0, omega, jacobian, scaling=sc,
                      settings=st)
        if rc.converged:
            return PointSolve(rc.y, True, rc.residual, "")
    r = solve_at(method.evaluate, u0, omega, scaling=sc, settings=st)
    if r.converged:
        return PointSolve(r.y, True, r.residual, "")
    if not fallbacks:
        return PointSolve(r.y, False, r.residual, "Newton did not converge from the other method's orbit")
    if method.integrates:
        w = method.warm_up(u0, omega)
        if w is not None:
            r = solve_at(method.evaluate, w, omega, scaling=sc, settings=st)
            if r.converged:
                return PointSolve(r.y, True, r.residual, "converged (after integrating towards the orbit)")
    if not method.model.forced:
        return PointSolve(r.y, False, r.residual, "Newton did not converge")
    cr = homotopy(method, omega, gap_check=gap_check_of(method, omega))
    if cr.complete:
        last = cr.points[-1]
        return PointSolve(last.y, True, last.residual, "converged (homotopy in A0)")
    u = cr.points[-1].y if cr.points else r.y
    return PointSolve(u, False, math.inf, f"no periodic solution found: homotopy in A0 stopped ({cr.message})")


def gap_check_of(method, omega: float):
    """``u -> True`` when the orbit of ``u`` leaves the physical gap (harmonic balance; ``None`` otherwise:
    shooting's integration stops where the gap closes)."""
    limit = method.model.gap_limit
    if method.integrates or not math.isfinite(limit):
        return None
    return lambda u: method.peak_gap(u, omega) >= limit
