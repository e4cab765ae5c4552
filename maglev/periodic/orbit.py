"""One periodic orbit at one frequency as a :class:`~maglev.periodic.results.PeriodicSolution`, by the
method asked for (``auto``: harmonic balance, then shooting where the orbit switches or the check in ``H``
fails).

It stands above :mod:`~maglev.periodic.solve` (the Newton solve and homotopy of one point) and
:mod:`~maglev.periodic.checks` (the check in ``H``), which both use the solve and neither this module.
"""

from __future__ import annotations

import math

from ..status import Status
from .checks import check_in_h
from .families import MethodSpec
from .model import OrbitModel
from .results import PeriodicSolution
from .solve import solve_point

#: every study's one-orbit answer is checked against H + 2 harmonics unless the caller says otherwise (the
#: curves' default too): a result that more harmonics move is never shown as complete
H_CHECK = True


def periodic_solution(model: OrbitModel, f: float, *, method: str = "hb", harmonics: int = 5,
                      segments: int = 1, initial: PeriodicSolution | None = None, stability: bool = True,
                      h_check: bool = H_CHECK) -> PeriodicSolution:
    """The periodic response of ``model`` at ``f`` [Hz] by ``method`` (``hb``, ``shooting`` or ``auto``);
    ``initial``, a solution of a model with the same DOFs, starts the solver."""
    if initial is not None and tuple(initial.dofs) != tuple(getattr(model, "dofs", initial.dofs)):
        from ..errors import ParameterError

        raise ParameterError(f"the initial solution has DOFs {initial.dofs}, this model {model.dofs}")
    spec = MethodSpec(harmonics=harmonics, segments=segments)
    omega = 2 * math.pi * f
    first = "shooting" if method == "shooting" else "hb"
    sol = _solve_with(spec.make(first, model), omega, initial, stability)
    if method == "auto" and (sol.converged and sol.validity.switches or not sol.converged):
        other = _solve_with(spec.make("shooting", model), omega, sol if sol.converged else initial, stability)
        if other.converged or not sol.converged:
            sol = other
    if h_check and sol.converged and sol.method == "hb":
        check_in_h(sol)
        if method == "auto" and sol.status is Status.H_NOT_CONVERGED:
            other = _solve_with(spec.make("shooting", model), omega, sol, stability)
            if other.converged:
                sol = other
    return sol


def _solve_with(method, omega: float, initial: PeriodicSolution | None, stability: bool) -> PeriodicSolution:
    guess = None if initial is None else method.unknowns(initial)
    ps = solve_point(method, omega, guess)
    return method.solution(ps.u, omega, stability=stability, converged=ps.converged, message=ps.message)
