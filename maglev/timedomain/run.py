"""The time-domain driver: :func:`integrate` a :class:`~maglev.timedomain.system.FirstOrderSystem` with its
magnet force over a uniform grid, for a batch of members (rail samples) at once, into one :class:`TimeRun`.

Methods:

- ``"trbdf2"``: the compiled L-stable TR-BDF2 integrator (:mod:`maglev.kernels.trbdf2`) with the force
  solved exactly at each stage; the fixed step is the grid's;
- ``"radau"`` (or any other name :func:`scipy.integrate.solve_ivp` knows): scipy's adaptive integrator on
  the same system and force, the grid as its output points; the reference the compiled stepper is held to.

Each member's end code maps to a :class:`~maglev.status.Status` through the one table of
:mod:`maglev.kernels.codes`; a member that ends early gives a typed :class:`~maglev.timedomain.events.Ended`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..kernels import codes
from ..kernels.gap_force import KINDS, current, force, force_parameters
from ..status import Status
from .events import Ended
from .system import FirstOrderSystem

#: ``t (N + 1, 2) -> (s_r, r_r)``: one member's rail offsets at the grid times ``[:, 0]`` and at the TR-BDF2
#: stage times ``[:, 1]`` (any shape of ``t`` for the adaptive methods)
Rail = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
RECORDED = ("acc", "s", "current", "dF")  # the first columns of TimeRun.y, then the first `record` states


@dataclass
class TimeRun:
    """Every member over the grid ``t``: ``y (members, len(t), 4 + record)`` holds the car body's
    acceleration (the state row ``n``'s derivative), the gap change ``s``, the current deviation, the force
    change ``dF`` and the first ``record`` states; NaN after a member's end."""

    t: np.ndarray
    y: np.ndarray
    status: list[Status]  # per member
    codes: np.ndarray  # per member, the stepper's end codes (maglev.kernels.codes)
    last: np.ndarray  # per member, the index of the last recorded point
    method: str
    events: list[Ended] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(s == Status.COMPLETE for s in self.status)

    @property
    def message(self) -> str:
        if not self.events:
            return f"{len(self.status)} member(s) integrated over {self.t[-1] - self.t[0]:.4g} s by {self.method}"
        return "; ".join(e.words() for e in self.events)


def _check(t, y0, system: FirstOrderSystem, rail) -> tuple[np.ndarray, np.ndarray, float]:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
        raise ParameterError("the time grid needs at least two finite points")
    h = (t[-1] - t[0]) / (t.size - 1)
    if not h > 0 or not np.allclose(np.diff(t), h, rtol=1e-9, atol=0.0):
        raise ParameterError("the time grid must be uniform and increasing")
    y0 = np.atleast_2d(np.asarray(y0, dtype=float))
    if y0.shape[1] != 2 * system.n:
        raise ParameterError(f"each initial state needs {2 * system.n} entries, not {y0.shape[1]}")
    if rail is not None and len(rail) != y0.shape[0]:
        raise ParameterError(f"{y0.shape[0]} initial states but {len(rail)} rail samples")
    return t, y0, float(h)


def integrate(system: FirstOrderSystem, t, y0, *, magnet, method: str = "trbdf2", rail: Sequence[Rail] | None = None,
              record: int = 3, rtol: float = 1e-9) -> TimeRun:
    """Integrate ``system`` with the force model ``magnet`` (a :class:`~maglev.models.magnet_force.
    MagnetForce` of ``(s, r)``: ``r = s'`` under PD; ``kp = 0, kd = 1`` and ``r = i`` under state feedback,
    :func:`maglev.models.coupled.force_model`) from the states ``y0``
    (members, 2 n) over the uniform grid ``t``, each member on its own rail (``None``: a smooth rail)."""
    t, y0, h = _check(t, y0, system, rail)
    if magnet.kind not in KINDS:
        raise ParameterError(f"unknown force model {magnet.kind!r} (known: {', '.join(KINDS)})")
    if method == "trbdf2":
        return _trbdf2(system, t, y0, h, magnet, rail, record)
    return _scipy(system, t, y0, magnet, rail, record, method, rtol)


def _offsets(rail, m: int, tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if rail is None:
        return np.zeros(tt.shape), np.zeros(tt.shape)
    s_r, r_r = rail[m](tt)
    return np.broadcast_to(s_r, tt.shape), np.broadcast_to(r_r, tt.shape)


def _finish(t, out, code, last, method) -> TimeRun:
    status = [codes.status_of(c) for c in code]
    events = [Ended(codes.message_of(c), float(t[k]), m, status[m])
              for m, (c, k) in enumerate(zip(code, last, strict=True)) if c != codes.OK]
    return TimeRun(t, out, status, np.asarray(code, dtype=np.int64), np.asarray(last, dtype=np.int64), method,
                   events)


def _trbdf2(system, t, y0, h, magnet, rail, record) -> TimeRun:
    from ..kernels.trbdf2 import GAMMA
    from ..kernels.trbdf2 import integrate as march

    tt = np.stack([t, t + GAMMA * h], axis=1)
    so = np.empty((y0.shape[0], t.size, 2))
    ro = np.empty_like(so)
    for m in range(y0.shape[0]):
        so[m], ro[m] = _offsets(rail, m, tt)
    n2 = 2 * system.n
    M = np.linalg.inv(np.eye(n2) - 0.5 * GAMMA * h * system.A)
    out = np.full((y0.shape[0], t.size, 4 + record), np.nan)
    code, last = march(system.A, M, system.u, system.cs, system.cr, system.lift, system.n, h, so, ro,
                       system.lift_at(tt), KINDS[magnet.kind], force_parameters(magnet), y0, out)
    return _finish(t, out, code, last, "trbdf2")


def _scipy(system, t, y0, magnet, rail, record, method, rtol) -> TimeRun:
    from scipy.integrate import solve_ivp

    kind, fp = KINDS[magnet.kind], force_parameters(magnet)
    out = np.full((y0.shape[0], t.size, 4 + record), np.nan)
    code, last = np.zeros(y0.shape[0], np.int64), np.full(y0.shape[0], t.size - 1, np.int64)
    for m in range(y0.shape[0]):
        def args(tk, y, m=m):
            s_r, r_r = _offsets(rail, m, np.asarray(tk, dtype=float))
            return float(system.cs @ y + s_r), float(system.cr @ y + r_r)

        def rhs(tk, y):
            return system.rhs(tk, y, force(kind, fp, *args(tk, y))[0])

        def jac(tk, y):
            _, Fs, Fr, _ = force(kind, fp, *args(tk, y))
            return system.A + np.outer(system.u, Fs * system.cs + Fr * system.cr)

        sol = solve_ivp(rhs, (t[0], t[-1]), y0[m], method=method, t_eval=t, rtol=rtol, atol=1e-12,
                        **({"jac": jac} if method in ("Radau", "BDF", "LSODA") else {}))
        k = sol.t.size
        if sol.status != 0:
            code[m], last[m] = codes.DIVERGED, max(k - 1, 0)
        for j in range(k):
            y = sol.y[:, j]
            s, r = args(sol.t[j], y)
            dF = force(kind, fp, s, r)[0]
            out[m, j, :4] = system.rhs(sol.t[j], y, dF)[system.n], s, current(fp, s, r), dF
            out[m, j, 4:] = y[:record]
    return _finish(t, out, code, last, method)


__all__ = ["RECORDED", "Rail", "TimeRun", "integrate"]
