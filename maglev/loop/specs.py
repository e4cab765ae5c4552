"""Step specifications of a closed loop: the reference step and the disturbance step, row by row pass/fail.

The reference response is ``x' = (A - B K) x + b_r r`` with ``y = H x`` for a unit step of ``r`` (``b_r`` is
the precompensated input ``B (M + K N)``); the disturbance response is the same loop driven by a step force
through ``b_d``. ``control.step_info`` gives rise time (10-90 %), settling time (2 % band), overshoot and peak;
the steady-state values are the exact DC gains ``-H (A - B K)^-1 b``.

A :class:`Spec` is a table of limits a user sets; every row is checked (:class:`StepReport`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..results import Column, Table
from ..status import Status
from .system import Loop

#: Each row: (limit, unit, what it measures). Upper limits; a row passes when value <= limit.
ROW_INFO = {
    "reference.rise_time": ("s", "10-90 % rise time of the gap after a reference step"),
    "reference.settling_time": ("s", "time after which the gap stays within 2 % of its final value"),
    "reference.overshoot": ("%", "overshoot of the gap beyond its final value"),
    "reference.steady_state_error": ("%", "|reference - final gap| in % of the step"),
    "disturbance.peak": ("m", "largest gap deviation after the disturbance step"),
    "disturbance.settling_time": ("s", "time after which the gap stays within 2 % of its final deviation"),
    "disturbance.steady_state_error": ("m", "final gap deviation under the held disturbance"),
}


@dataclass(frozen=True)
class Spec:
    """A specification table: ``{row name: (limit, reason)}``, every limit an upper bound in the row's unit."""

    rows: dict

    def __post_init__(self) -> None:
        if not self.rows:
            raise ParameterError("the step specification is empty: give at least one row")
        for name, (limit, _) in self.rows.items():
            if name not in ROW_INFO:
                raise ParameterError(f"unknown specification row {name!r}; rows: {', '.join(ROW_INFO)}")
            if not (isinstance(limit, (int, float)) and math.isfinite(limit) and limit >= 0):
                raise ParameterError(f"the limit of {name} must be a finite number >= 0, not {limit!r}")

    def with_limits(self, changes: dict) -> Spec:
        """A copy with limits changed (``{name: value}``; the value ``None`` removes the row)."""
        rows = dict(self.rows)
        for name, value in changes.items():
            if name not in ROW_INFO:
                raise ParameterError(f"unknown specification row {name!r}; rows: {', '.join(ROW_INFO)}")
            if value is None:
                rows.pop(name, None)
            else:
                rows[name] = (float(value), "set by the user")
        return Spec(rows)


@dataclass
class SpecRow:
    name: str
    value: float | None
    limit: float
    unit: str
    passed: bool
    reason: str  #: why this limit (the default's justification, or "set by the user")


@dataclass
class StepReport:
    """The step specifications of one closed loop, with the responses they were read from."""

    rows: list[SpecRow]
    t: np.ndarray  #: [s]
    reference_response: np.ndarray  #: gap per unit reference step [-]
    disturbance_response: np.ndarray  #: gap deviation under the disturbance step [m]
    disturbance: float  #: the disturbance step [N]
    passed: bool
    status: Status
    message: str

    @property
    def success(self) -> bool:
        return self.status == Status.COMPLETE

    def row(self, name: str) -> SpecRow:
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(name)

    def table(self) -> Table:
        return Table((Column("t", "s", self.t), Column("reference_response", "-", self.reference_response),
                      Column("disturbance_response", "m", self.disturbance_response)))

    def to_dict(self) -> dict:
        return {"status": self.status.value, "success": self.success, "message": self.message,
                "passed": self.passed, "disturbance": self.disturbance,
                "rows": [{"name": r.name, "value": r.value, "limit": r.limit, "unit": r.unit, "passed": r.passed,
                          "reason": r.reason} for r in self.rows]}


def _info(Acl, b, H, t) -> dict:
    import control

    sys = control.ss(Acl, b.reshape(-1, 1), H[None, :], [[0.0]])
    y = np.asarray(control.forced_response(sys, T=t, U=np.ones_like(t)).outputs).ravel()
    final = float(-H @ np.linalg.solve(Acl, b))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        info = control.step_info(y, t, yfinal=final, SettlingTimeThreshold=0.02, RiseTimeLimits=(0.1, 0.9))
    info["final"] = final
    info["y"] = y
    return info


def step_report(loop: Loop, spec: Spec, *, reference_input, disturbance_input, disturbance: float,
                t_final: float) -> StepReport:
    """Each row of ``spec`` for the loop's reference step (``reference_input`` = ``b_r``) and its disturbance
    step of ``disturbance`` [N] through ``disturbance_input`` (``b_d``), on ``0..t_final`` [s]."""
    if not (math.isfinite(t_final) and t_final > 0):
        raise ParameterError(f"the step response needs a positive duration, not {t_final!r}")
    t = np.linspace(0.0, t_final, 4001)
    Acl = loop.closed()
    if not loop.stable():
        rows = [SpecRow(n, None, lim, ROW_INFO[n][0], False, why) for n, (lim, why) in spec.rows.items()]
        z = np.full_like(t, np.nan)
        return StepReport(rows, t, z, z, disturbance, False, Status.UNSTABLE,
                          "the closed loop is unstable: no step response to measure")
    ref = _info(Acl, np.asarray(reference_input, dtype=float), loop.H, t)
    dist = _info(Acl, np.asarray(disturbance_input, dtype=float) * disturbance, loop.H, t)
    values = {
        "reference.rise_time": ref["RiseTime"], "reference.settling_time": ref["SettlingTime"],
        "reference.overshoot": ref["Overshoot"],
        "reference.steady_state_error": abs(1.0 - ref["final"]) * 100.0,
        "disturbance.peak": float(np.max(np.abs(dist["y"]))),
        "disturbance.settling_time": dist["SettlingTime"],
        "disturbance.steady_state_error": abs(dist["final"]),
    }
    for name in ("reference.settling_time", "disturbance.settling_time"):
        if values[name] >= t[-2]:  # not settled inside the window: no settling time to report
            values[name] = math.inf
    rows = []
    for name, (limit, why) in spec.rows.items():
        v = float(values[name])
        rows.append(SpecRow(name, v, float(limit), ROW_INFO[name][0], bool(v <= limit), why))
    failed = [r.name for r in rows if not r.passed]
    passed = not failed
    msg = (f"all {len(rows)} specification rows pass" if passed
           else f"{len(failed)} of {len(rows)} rows fail: {', '.join(failed)}")
    return StepReport(rows, t, ref["y"], dist["y"], float(disturbance), passed, Status.COMPLETE, msg)
