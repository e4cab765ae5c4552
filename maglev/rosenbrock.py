"""A batched, fixed-step, L-stable Rosenbrock integrator (ROS2).

Integrates many independent copies of one small stiff system at once, as one
state array ``Y`` of shape ``(m, n)`` (``m`` states, ``n`` members), with
one ``(n, m, m)`` linear solve per stage. The two-stage scheme with
``gamma = 1 + 1/sqrt(2)`` is order 2 and L-stable (Hairer & Wanner, *Solving
Ordinary Differential Equations II*, Sec. IV.7), so stiff members (fast
closed-loop poles) need no step reduction.

Nothing here knows about maglev: the right-hand side and its Jacobian, the
admissible set of states and the integrands of running integrals are passed
in. A member that leaves the admissible set (or turns non-finite) is frozen
at its last admissible state and marked in ``ok``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .status import Status

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)

#: ``f_jac(Y, want_jac) -> (f (m, n), J (n, m, m) or None)``
BatchRhs = Callable[[np.ndarray, bool], tuple[np.ndarray, np.ndarray | None]]


@dataclass
class BatchRun:
    """A batched fixed-step run. Arrays are over the ``n`` members (last axis)."""

    y: np.ndarray  #: final states (m, n); frozen members hold their last admissible state
    ok: np.ndarray  #: (n,) True where the member stayed admissible and finite to the end
    integrals: np.ndarray  #: (k, n) trapezoidal integrals over [0, t_end] of the k integrands
    dt: float  #: the step actually used (t_end / steps) [s]
    steps: int
    status: Status  #: COMPLETE (all members ok), STOPPED (some left the admissible set), DIVERGED
    success: bool
    message: str
    t: np.ndarray | None = None  #: (steps + 1,) output times with ``record=True``
    states: np.ndarray | None = None  #: (steps + 1, m, n) with ``record=True``


def _step(f_jac: BatchRhs, Y: np.ndarray, h: float) -> np.ndarray:
    f1, J = f_jac(Y, True)
    W = np.eye(Y.shape[0])[None] - GAMMA * h * J
    k1 = np.linalg.solve(W, f1.T[:, :, None])[:, :, 0].T
    f2, _ = f_jac(Y + h * k1, False)
    k2 = np.linalg.solve(W, (f2 - 2.0 * k1).T[:, :, None])[:, :, 0].T
    return Y + h * (1.5 * k1 + 0.5 * k2)


def _status(ok: np.ndarray, diverged: bool) -> tuple[Status, str]:
    n_bad = int((~ok).sum())
    if n_bad == 0:
        return Status.COMPLETE, f"all {ok.size} members ran to t_end"
    if diverged:
        return Status.DIVERGED, f"{n_bad} of {ok.size} members diverged or left the admissible set"
    return Status.STOPPED, f"{n_bad} of {ok.size} members left the admissible set"


def ros2(f_jac: BatchRhs, y0: np.ndarray, t_end: float, dt: float, *,
         admissible: Callable[[np.ndarray], np.ndarray] | None = None,
         integrand: Callable[[np.ndarray], np.ndarray] | None = None, record: bool = False) -> BatchRun:
    """Integrate ``Y' = f(Y)`` (autonomous, batched) over ``[0, t_end]`` with steps of about ``dt``.

    ``y0`` (m, n) initial states. ``admissible(Y) -> (n,) bool`` marks states
    that may continue (default: all finite ones). ``integrand(Y) -> (k, n)``
    is integrated along the run by the trapezoidal rule.
    """
    if not (math.isfinite(t_end) and t_end > 0.0 and math.isfinite(dt) and 0.0 < dt <= t_end):
        raise ParameterError(f"ros2 needs 0 < dt <= t_end, got dt = {dt:g}, t_end = {t_end:g}")
    Y = np.array(y0, dtype=float)
    steps = int(math.ceil(t_end / dt - 1e-9))
    h = t_end / steps
    ok = np.ones(Y.shape[1], bool)
    diverged = False
    prev = np.zeros((0, Y.shape[1])) if integrand is None else np.asarray(integrand(Y))
    acc = np.zeros_like(prev)
    rec = [Y.copy()] if record else None
    for _ in range(steps):
        Yn = _step(f_jac, Y, h)
        finite = np.isfinite(Yn).all(axis=0)
        good = finite if admissible is None else finite & admissible(Yn)
        if not good.all():
            diverged |= bool((ok & ~finite).any())
            ok &= good
            Yn[:, ~good] = Y[:, ~good]
        Y = Yn
        if integrand is not None:
            cur = np.asarray(integrand(Y))
            acc += 0.5 * h * (prev + cur)
            prev = cur
        if record:
            rec.append(Y.copy())
    status, message = _status(ok, diverged)
    return BatchRun(y=Y, ok=ok, integrals=acc, dt=h, steps=steps, status=status, success=bool(ok.all()),
                    message=message, t=np.linspace(0.0, t_end, steps + 1) if record else None,
                    states=np.array(rec) if record else None)
