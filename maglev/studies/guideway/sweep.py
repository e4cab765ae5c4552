"""Study B, gain sweeps: one gain varied, all stable gains integrated together.

The stable gains are integrated as one batched state array by the fixed-step
L-stable Rosenbrock method of :mod:`maglev.rosenbrock` on the model's batched
right-hand side (:func:`maglev.models.guideway.rhs_batch`); unstable gains are
marked from the closed-loop eigenvalues and never integrated.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ... import control as ctl
from ...errors import ParameterError
from ...models.guideway import GuidewayParams, Plant, matrices4, rhs_batch
from ...results import Column, Table
from ...rosenbrock import ros2
from ...status import Status
from .design import DEFAULT_INITIAL_GAP, GAIN_NAMES, GAIN_UNITS, gain_index, positive, precompensation, resolve_gain


@dataclass
class GainSweep:
    """One gain swept, the others held. Index arrays are masked where the run is invalid.

    ``alpha``, ``beta``, ``gamma`` are ``numpy.ma.MaskedArray`` (mask = not
    ``valid``); the data under the mask is 0, never NaN. ``stable`` is the
    linear closed-loop test; ``levitated`` says the nonlinear run ended
    without an event (gap closed, levitation lost).
    """

    index: int  #: 0-based index of the swept gain (0 = f1)
    name: str
    values: np.ndarray  #: the swept gain [GAIN_UNITS[name]]
    alpha: np.ma.MaskedArray  #: [m*s]
    beta: np.ma.MaskedArray  #: [m*s]
    gamma: np.ma.MaskedArray  #: [m*s]
    stable: np.ndarray
    levitated: np.ndarray
    stability_margin: np.ndarray  #: -max Re(closed-loop poles) [1/s]
    K: np.ndarray  #: the held gain vector
    seconds: float
    message: str = ""
    success: bool = True
    scenario: str = "liftoff"
    t_end: float = 3.0
    dt: float = 0.0
    status: Status = Status.COMPLETE  #: COMPLETE when some gain is valid; else UNSTABLE or STOPPED

    @property
    def valid(self) -> np.ndarray:
        return self.stable & self.levitated

    def table(self) -> Table:
        """One row per gain with units (masked indices are NaN): the one CSV form of a sweep."""
        return Table((
            Column(self.name, GAIN_UNITS[self.name], self.values),
            Column("alpha", "m*s", self.alpha.filled(np.nan)),
            Column("beta", "m*s", self.beta.filled(np.nan)),
            Column("gamma", "m*s", self.gamma.filled(np.nan)),
            Column("stable", "", self.stable.astype(float)),
            Column("levitated", "", self.levitated.astype(float)),
            Column("stability_margin", "1/s", self.stability_margin),
        ))

    def to_dict(self) -> dict:
        return {
            "status": self.status.value,
            "index": self.index + 1, "name": self.name, "values": self.values,
            "alpha": self.alpha, "beta": self.beta, "gamma": self.gamma,
            "stable": self.stable, "levitated": self.levitated,
            "stability_margin": self.stability_margin, "K": self.K,
            "seconds": self.seconds, "message": self.message, "success": self.success,
            "scenario": self.scenario, "t_end": self.t_end, "dt": self.dt,
        }


@dataclass
class BatchIndices:
    """Indices of a batch of lift-off or step runs (:func:`integrate_batch`), over the ``n`` gains."""

    alpha: np.ndarray  #: (n,) [m*s]
    beta: np.ndarray  #: (n,) [m*s]
    gamma: np.ndarray  #: (n,) [m*s]
    ok: np.ndarray  #: (n,) the gap stayed in (gap_min, gap_max) and the state finite
    dt: float  #: step used [s]
    Y: np.ndarray  #: final states (4, n)
    status: Status
    success: bool
    message: str
    t: np.ndarray | None = None  #: (steps + 1,) with record=True
    states: np.ndarray | None = None  #: (steps + 1, 4, n) with record=True


def integrate_batch(params: GuidewayParams, Ks, y0, t_end, dt, *, r: float = 0.0, d: float = 0.0,
                    i_max: float = math.inf, gap_min: float = 1e-3, gap_max: float | None = None,
                    record: bool = False) -> BatchIndices:
    """Integrate many gains at once with the 2-stage L-stable Rosenbrock method ROS2.

    ``Ks`` (n, 4) gains, ``y0`` (4,) or (4, n) absolute initial states, fixed step
    ``dt``; the running indices alpha, beta, gamma against the reference
    ``z0 + r``. Order 2; accuracy against ``solve_ivp`` is checked in the tests.
    """
    pl = Plant.of(params)
    Ks = np.atleast_2d(np.asarray(Ks, float))
    n = Ks.shape[0]
    KT = Ks.T.copy()
    N, M = precompensation(params)
    pre = M + Ks @ N
    gmax = 5.0 * params.z0 if gap_max is None else gap_max
    zref, zeref, g0 = params.z0 + r, params.z0 + r + pl.g0, pl.g0

    def f_jac(Y, want_jac):
        return rhs_batch(pl, Y, KT, pre, r, d, i_max, want_jac)

    def admissible(Y):
        gap = Y[2] - Y[0]
        return (gap > gap_min) & (gap < gmax)

    def integrand(Y):
        return np.array([np.abs(Y[2] - Y[0] - zref), np.abs(Y[2] - zeref), np.abs(Y[0] - g0)])

    y = np.array(np.broadcast_to(np.asarray(y0, float).reshape(4, -1), (4, n)))
    run = ros2(f_jac, y, t_end, dt, admissible=admissible, integrand=integrand, record=record)
    a, b, c = run.integrals
    return BatchIndices(alpha=a, beta=b, gamma=c, ok=run.ok, dt=run.dt, Y=run.y, status=run.status,
                        success=run.success, message=run.message, t=run.t, states=run.states)


def _check_sweep(n, start, stop, t_end, dt, scenario) -> None:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"n must be a positive integer, not {n!r}")
    if n > 20000:
        raise ParameterError(f"n = {n} gains is too many (max 20000)")
    for name, v in (("start", start), ("stop", stop)):
        if not math.isfinite(float(v)):
            raise ParameterError(f"{name} must be finite")
    positive("t_end", float(t_end))
    positive("dt", float(dt))
    if dt > t_end:
        raise ParameterError(f"dt = {dt:g} s is longer than t_end = {t_end:g} s")
    if t_end / dt > 1e6:
        raise ParameterError(f"t_end / dt = {t_end / dt:.3g} steps is too many (max 1e6)")
    if scenario not in ("liftoff", "step"):
        raise ParameterError(f"gain_sweep supports scenario liftoff or step, not {scenario!r}")


def _sweep_start(params: GuidewayParams, scenario: str, initial_gap, gap_min: float) -> tuple[np.ndarray, float]:
    """Initial state and reference step of a sweep's runs."""
    if scenario == "liftoff":
        gap0 = DEFAULT_INITIAL_GAP if initial_gap is None else float(initial_gap)
        positive("initial_gap", gap0)
        y0, r = np.array([0.0, 0.0, gap0, 0.0]), 0.0
    else:
        g0 = params.derived().static_deflection
        y0, r = np.array([g0, 0.0, g0 + params.z0, 0.0]), 1e-3
    if not gap_min < y0[2] - y0[0]:
        raise ParameterError(f"initial gap must exceed gap_min = {gap_min * 1e3:g} mm")
    return y0, r


def _sweep_status(stable: np.ndarray, lev: np.ndarray) -> tuple[Status, str]:
    valid = stable & lev
    nu, nl = int((~stable).sum()), int((stable & ~lev).sum())
    msg = f"{int(valid.sum())} of {valid.size} gains valid"
    if nu:
        msg += f"; {nu} unstable (not integrated)"
    if nl:
        msg += f"; {nl} lost levitation or closed the gap"
    if valid.any():
        return Status.COMPLETE, msg
    return (Status.UNSTABLE if nl == 0 else Status.STOPPED), msg


def gain_sweep(
    params: GuidewayParams,
    K,
    index,
    start: float,
    stop: float,
    n: int,
    *,
    scenario: str = "liftoff",
    initial_gap: float | None = None,
    t_end: float = 3.0,
    dt: float = 2e-3,
    gap_min: float = 1e-3,
    i_max: float | None = None,
) -> GainSweep:
    """Indices alpha, beta, gamma as one gain ``K[index]`` runs over ``linspace(start, stop, n)``.

    ``index`` is 0-based (0 = f1) or a name ``"f1".."f4"``. Unstable gains
    (closed-loop eigenvalues of the reduced model) are marked and not
    integrated; the stable ones are integrated together (ideal current, the
    paper's design model) with a fixed-step Rosenbrock scheme of step ``dt``.
    Scenarios ``liftoff`` and ``step`` (reference step of 1 mm). ``status`` is
    COMPLETE when at least one gain is valid, UNSTABLE when none is stable,
    STOPPED when every stable run lost levitation or closed the gap.
    """
    t0 = time.perf_counter()
    Kv = resolve_gain(K)
    j = gain_index(index)
    _check_sweep(n, start, stop, t_end, dt, scenario)
    y0, r = _sweep_start(params, scenario, initial_gap, gap_min)
    values = np.linspace(float(start), float(stop), int(n))
    Ks = np.tile(Kv, (values.size, 1))
    Ks[:, j] = values
    A4, B4, _ = matrices4(params)
    margin = -np.max(ctl.closed_loop_poles_batch(A4, B4, Ks).real, axis=1)
    stable = margin > 0.0
    idx = np.zeros((3, values.size))
    lev = np.zeros(values.size, bool)
    step = float(dt)
    if stable.any():
        out = integrate_batch(params, Ks[stable], y0, t_end, dt, r=r,
                              i_max=math.inf if i_max is None else float(i_max), gap_min=gap_min)
        idx[:, stable] = out.alpha, out.beta, out.gamma
        lev[stable] = out.ok
        step = out.dt
    valid = stable & lev
    idx[:, ~valid] = 0.0
    alpha, beta, gamma = (np.ma.MaskedArray(a, mask=~valid) for a in idx)
    status, msg = _sweep_status(stable, lev)
    return GainSweep(index=j, name=GAIN_NAMES[j], values=values, alpha=alpha, beta=beta, gamma=gamma,
                     stable=stable, levitated=lev, stability_margin=margin, K=Kv,
                     seconds=time.perf_counter() - t0, message=msg, success=status == Status.COMPLETE,
                     scenario=scenario, t_end=float(t_end), dt=float(step), status=status)
