"""Newton's method at a fixed parameter, the continuation's settings and its scaling of a problem."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.linalg.blas import dasum as _dasum
from scipy.linalg.blas import idamax as _idamax
from scipy.linalg.lapack import dgesv as _dgesv

Fun = Callable[[np.ndarray, float], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A x = b`` by LAPACK ``dgesv`` (LU with partial pivoting, as ``numpy.linalg.solve``).

    Called directly: for the small dense systems of a continuation step the
    wrapper of ``numpy.linalg.solve`` costs more than the factorisation.
    """
    _, _, x, info = _dgesv(A, b)
    if info != 0:
        raise np.linalg.LinAlgError("singular matrix")
    return x


def _maxabs(R: np.ndarray) -> float:
    """``max |R|`` (NaN or inf if ``R`` has one): BLAS ``idamax``, a tenth of numpy's reduction overhead."""
    if R.size == 0:
        return 0.0
    if not math.isfinite(_dasum(R)):  # sum |R_i| propagates NaN/inf, which idamax may skip
        return float(np.abs(R).max())
    return abs(float(R[_idamax(R)]))


@dataclass(frozen=True)
class Scaling:
    """How the continuation scales a problem: ``y = unknowns * y_scaled``, ``R_scaled = R / residual``.

    Each a number or a vector (one entry per unknown, per residual row). The default is no scaling.
    """

    unknowns: np.ndarray | float = 1.0
    residual: np.ndarray | float = 1.0

    def wrap(self, fun: Fun) -> Fun:
        """``fun`` in scaled unknowns and residual."""
        su = np.asarray(self.unknowns, dtype=float)
        sr = np.asarray(self.residual, dtype=float)
        inv = 1.0 / sr
        col = su * inv if sr.ndim == 0 else None

        def scaled(y: np.ndarray, lam: float):
            R, J, Jl = fun(y * su, lam)
            if col is not None:
                return R * inv, J * col, Jl * inv
            return R * inv, (J * su) * inv[:, None], Jl * inv

        make = getattr(fun, "scaled_corrector", None)  # a compiled corrector of the problem, if it has one
        if make is not None:
            scaled.corrector = make(su, sr)
        return scaled

    def scaled(self, y: np.ndarray) -> np.ndarray:
        return np.asarray(y, dtype=float) / self.unknowns

    def physical(self, y: np.ndarray) -> np.ndarray:
        return y * self.unknowns


@dataclass
class Settings:
    step: float = 0.05
    min_step: float = 1e-6
    max_step: float = 0.5
    max_points: int = 2000
    rtol: float = 1e-9  # scaled residual max-norm
    xtol: float = 1e-10  # scaled Newton step
    max_iter: int = 8
    max_angle: float = 0.35  # rad between successive tangents
    grow: float = 1.6
    shrink: float = 0.5
    damped: bool = False  # backtrack Newton steps that do not halve the residual (piecewise-smooth problems)
    jumps: tuple = ()  # on a step collapse, try Newton at lam + each of these (in the direction of travel)
    max_jumps: int = 20
    jump_below: float = 0.0  # try the jumps once a failed step shrinks below this (0: below min_step)
    contraction: float = 0.0  # give a corrector up once an iteration shrinks the residual less than this (0: never)
    sharp_at_min_step: bool = True  # accept a sharp turn of the tangent once the step is down to its minimum
    grow_below: int = 2  # the step grows after a corrector that took at most this many iterations


@dataclass
class NewtonResult:
    """A Newton solve at fixed ``lam``: the unknowns (caller's units) and the scaled residual's max-norm."""

    y: np.ndarray
    converged: bool
    iterations: int
    residual: float
    jacobian: np.ndarray | None = None  # scaled dR/dy at ``y``
    jacobian_lam: np.ndarray | None = None


def solve_at(fun: Fun, y0: np.ndarray, lam: float, *, scaling: Scaling | None = None,
             settings: Settings | None = None) -> NewtonResult:
    """Newton on ``R(y, lam) = 0`` at fixed ``lam`` from ``y0`` (caller's units), with the continuation's scaling."""
    sc = scaling or Scaling()
    y, ok, it, rn, J, Jl = newton(sc.wrap(fun), sc.scaled(y0), lam, settings)
    return NewtonResult(sc.physical(y), ok, it, rn, J, Jl)


def newton(fun: Fun, y: np.ndarray, lam: float, settings: Settings | None = None):
    """Newton at fixed ``lam`` on a scaled ``fun``. Returns ``(y, converged, iterations, rnorm, J, J_lam)``."""
    settings = settings or Settings()
    y = np.array(y, dtype=float)
    rn = math.inf
    for it in range(settings.max_iter + 4):
        R, J, Jl = fun(y, lam)
        rn = _maxabs(R)
        if not math.isfinite(rn):
            return y, False, it, rn, J, Jl
        if rn <= settings.rtol:
            return y, True, it, rn, J, Jl
        try:
            dy = _solve(J, -R)
        except np.linalg.LinAlgError:
            return y, False, it, rn, J, Jl
        y = y + dy
        if _maxabs(dy) <= settings.xtol * (1.0 + _maxabs(y)):
            R, J, Jl = fun(y, lam)
            rn = _maxabs(R)
            return y, bool(rn <= 1e3 * settings.rtol), it + 1, rn, J, Jl
    return y, False, settings.max_iter + 4, rn, J, Jl


def chord_at(residual: Callable[[np.ndarray, float], np.ndarray], y0: np.ndarray, lam: float,
             jacobian: np.ndarray, *, scaling: Scaling | None = None, settings: Settings | None = None,
             ) -> NewtonResult:
    """The chord method on ``R(y, lam) = 0`` at fixed ``lam``: Newton's iteration with one fixed Jacobian
    ``jacobian`` (the caller's units, ``dR/dy``), the residual alone evaluated at each iterate.

    For a problem whose Jacobian is dear (shooting's variational equations) and known approximately (the
    monodromy of a nearby orbit of another method): it converges to the same zero as Newton, linearly at
    the rate of how far ``jacobian`` is from the true one, and gives up (``converged=False``) as soon as an
    iteration fails to halve the residual. Same stopping rules as :func:`newton`; the result's Jacobian
    is the scaled fixed one.
    """
    s = settings or Settings()
    sc = scaling or Scaling()
    su = np.broadcast_to(np.asarray(sc.unknowns, dtype=float), (np.size(y0),))
    sr = np.broadcast_to(np.asarray(sc.residual, dtype=float), (np.size(y0),))
    Js = np.asarray(jacobian, dtype=float) * su[None, :] / sr[:, None]
    y = np.array(y0, dtype=float) / su
    rn, rn_prev = math.inf, math.inf
    for it in range(s.max_iter + 4):
        R = np.asarray(residual(y * su, lam), dtype=float) / sr
        rn = _maxabs(R)
        if not math.isfinite(rn) or rn > 0.5 * rn_prev:
            return NewtonResult(y * su, False, it, rn, Js, None)
        if rn <= s.rtol:
            return NewtonResult(y * su, True, it, rn, Js, None)
        try:
            dy = _solve(Js, -R)  # (dgesv on a copy: Js stays as it is)
        except np.linalg.LinAlgError:
            return NewtonResult(y * su, False, it, rn, Js, None)
        y = y + dy
        rn_prev = rn
    return NewtonResult(y * su, False, s.max_iter + 4, rn, Js, None)
