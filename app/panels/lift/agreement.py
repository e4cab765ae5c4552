"""Harmonic balance against time integration, as the dashboard measures it today.

TO MOVE to the library: ``maglev.studies.lift.compare_with_time_integration(sol,
sim) -> Agreement`` (the one comparison shared by the CLI, the dashboard and
the report scripts) replaces this module; the panel imports
``compare_with_time_integration`` and ``last_period`` from here only, so the
switch is an import change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maglev.models.lift import DOFS
from maglev.status import Status
from maglev.studies.lift import LiftSimResult, PeriodicSolution

from ..common import succeeded

TOLERANCE = 0.05  # agreement: last period off by less than 5 % of the orbit's peak, per DOF


@dataclass
class Agreement:
    """How far the last integrated period is from the harmonic-balance orbit.

    ``relative_difference[j]`` is the largest difference over the last full
    period for DOF ``DOFS[j]``, relative to that DOF's peak deviation from its
    mean on the orbit (NaN when no full period was integrated).
    """

    agrees: bool
    status: Status
    message: str
    relative_difference: np.ndarray
    periods: int

    @property
    def success(self) -> bool:
        return self.status is Status.COMPLETE


def last_period(sim: LiftSimResult, sol: PeriodicSolution) -> tuple[np.ndarray, np.ndarray]:
    """The last full period of a simulation, time shifted to start at 0 (phase-aligned with ``sol``)."""
    t = np.asarray(sim.t, dtype=float)
    q = np.asarray(sim.q, dtype=float)
    empty = np.zeros(0), np.zeros((len(DOFS), 0))
    if t.size < 2:
        return empty
    T = 2 * np.pi / float(sol.omega)
    n_full = np.floor((t[-1] - t[0]) / T + 1e-9)
    if n_full < 1:
        return empty
    t0 = t[0] + (n_full - 1) * T
    m = (t >= t0 - 1e-12) & (t <= t0 + T + 1e-9)
    return t[m] - t0, q[:, m]


def relative_difference(sol: PeriodicSolution, sim: LiftSimResult) -> np.ndarray:
    """Per DOF: max |integrated - orbit| over the last period / the orbit's peak deviation from its mean."""
    tt, qq = last_period(sim, sol)
    if tt.size == 0:
        return np.full(len(DOFS), np.nan)
    ref = np.asarray(sol.displacement(tt), dtype=float)
    peak = np.max(np.abs(ref - ref.mean(axis=1, keepdims=True)), axis=1)
    peak[peak == 0.0] = 1.0
    return np.max(np.abs(qq - ref), axis=1) / peak


def compare_with_time_integration(sol: PeriodicSolution, sim: LiftSimResult, periods: int) -> Agreement:
    """The verdict of "check by time integration" (``periods`` integrated from the orbit's state)."""
    diff = relative_difference(sol, sim)
    s = DOFS.index("s")
    if not succeeded(sim) or sim.gap_closed:
        status = Status.GAP_CLOSED if sim.gap_closed else Status.FAILED
        return Agreement(False, status, f"Time integration: {sim.message}", diff, periods)
    dev = float(diff[s])
    agrees = bool(np.isfinite(dev) and dev < TOLERANCE)
    verdict = "agrees with" if agrees else "differs from"
    shown = f"{100 * dev:.3g}" if np.isfinite(dev) else "-"
    simulated = float(sim.t[-1] - sim.t[0]) if len(sim.t) else 0.0
    message = (f"Integration over {periods} periods ({simulated:.3g} s simulated) {verdict} the harmonic-balance orbit: "
               f"last period of s off by {shown} % of its peak.")
    # a disagreement is not a success: the integration did not settle onto the orbit
    return Agreement(agrees, Status.COMPLETE if agrees else Status.NOT_CONVERGED, message, diff, periods)
