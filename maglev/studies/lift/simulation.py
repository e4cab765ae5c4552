"""Time integration of the lift model, and its comparison with a harmonic-balance orbit."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ...models.lift import LiftParams, lift_system, require_stable_equilibrium
from ...models.magnet_force import check_force_model
from ...parameters import harmonics_count, number, positive_number
from ...status import Status, is_good
from ...timeint import Event, simulate, steady_state_coefficients
from .results import LiftSimResult, PeriodicSolution

AGREEMENT_TOLERANCE = 0.05  # relative; the dashboard's verdict since the first release
S = 2  # index of the magnet DOF s in (z_c, z_f, s)


def _gap_events(d0: float) -> list[Event]:
    return [
        Event("gap_closed", lambda t, y: d0 + y[2], -1.0, "the air gap closed (the magnet hit the guideway)"),
        Event("escaped", lambda t, y: 5 * d0 - abs(y[2]), -1.0, "the magnet left the model's range (|s| > 5 delta0)"),
    ]


def _initial_state(initial: PeriodicSolution | None) -> np.ndarray:
    if initial is None:
        return np.zeros(6)
    return np.concatenate([initial.displacement(0.0)[:, 0], initial.velocity(0.0)[:, 0]])


def time_simulation(params: LiftParams, f: float, *, periods: float = 200, force: str = "taylor3",
                    initial: PeriodicSolution | None = None, harmonics: int = 5,
                    samples_per_period: int = 32, rtol: float = 1e-8, method: str = "LSODA") -> LiftSimResult:
    """Integrate the lift model at lift frequency ``f`` [Hz] for ``periods`` periods (solve_ivp).

    Starts at rest, or on the orbit of ``initial`` (a :class:`PeriodicSolution`).
    Stops when the gap closes (``delta0 + s <= 0``, status ``GAP_CLOSED``) or the
    magnet escapes (``|s| > 5 delta0``, ``DIVERGED``). ``steady`` holds the
    Fourier coefficients of the last period.
    """
    t0 = time.perf_counter()
    f = positive_number(f, "f", "Hz")
    periods = number(periods, "periods", positive=True, maximum=1e5)
    harmonics = harmonics_count(harmonics)
    check_force_model(force)
    require_stable_equilibrium(params)
    sysm, mf = lift_system(params, force)
    omega = 2 * math.pi * f
    T = 2 * math.pi / omega
    t_end = periods * T
    n_out = int(min(max(samples_per_period * periods, 200), 200000))
    t_eval = np.linspace(0.0, t_end, n_out + 1)
    scale = np.abs(np.linalg.solve(sysm.K, np.array([max(params.A0, 1.0), 0, 0])))
    atol = np.concatenate([scale, scale * max(omega, 1.0)]) * 1e-9
    sim = simulate(sysm, omega, t_end, _initial_state(initial), t_eval=t_eval, events=_gap_events(params.delta0),
                   method=method, rtol=rtol, atol=atol, dense_output=True, max_step=T / 8)
    s, v = sim.q[2], sim.v[2]
    gap_closed = any(e["name"] == "gap_closed" for e in sim.events)
    steady = None
    if sim.success and sim.sol is not None and periods >= 1:
        a0, c, sn = steady_state_coefficients(sim.sol, t_end, omega, harmonics, 3)
        steady = {"a0": a0, "cos": c, "sin": sn, "amplitude": np.hypot(c, sn)}
    with np.errstate(invalid="ignore"):
        cur = mf.current(s, v)
        frc = mf.total(s, v)
    return LiftSimResult(t=sim.t, q=sim.q, v=sim.v, current=cur, force=frc, success=sim.success,
                         message=sim.message if not sim.success else f"integrated {periods:g} periods",
                         events=sim.events, gap_closed=gap_closed, steady=steady, f=f, force_model=force,
                         seconds=time.perf_counter() - t0)


@dataclass
class Agreement:
    """Does a time integration end on a harmonic-balance orbit?

    ``first_harmonic_difference[j]`` is ``|A1_ti - A1_hb| / |A1_hb|`` of DOF ``j``
    (last period of the run against the HB solution; NaN if the run did not
    settle); ``waveform_deviation`` is ``max |s_ti - s_hb| / peak |s_hb - mean|``
    over the run's last full period. ``agrees`` when the magnet's first-harmonic
    difference and the waveform deviation are both within ``tolerance``.
    """

    first_harmonic_difference: np.ndarray  # (3,) relative, per DOF (z_c, z_f, s)
    waveform_deviation: float | None  # relative, of s over the last period
    tolerance: float
    agrees: bool
    status: Status  # COMPLETE, NOT_CONVERGED (disagrees) or the run's failure code
    message: str

    @property
    def success(self) -> bool:
        return is_good(self.status)

    def to_dict(self) -> dict:
        return {"first_harmonic_difference": self.first_harmonic_difference,
                "waveform_deviation": self.waveform_deviation, "tolerance": self.tolerance,
                "agrees": self.agrees, "status": self.status.value, "success": self.success,
                "message": self.message}


def last_period(sim: LiftSimResult, sol: PeriodicSolution) -> tuple[np.ndarray, np.ndarray]:
    """The last full period of a run, time shifted to start at 0 (phase-aligned with ``sol``)."""
    t = np.asarray(sim.t, dtype=float)
    q = np.asarray(sim.q, dtype=float)
    if t.size < 2:
        return np.zeros(0), np.zeros((3, 0))
    T = 2 * np.pi / float(sol.omega)
    n_full = np.floor((t[-1] - t[0]) / T + 1e-9)
    if n_full < 1:
        return np.zeros(0), np.zeros((3, 0))
    t0 = t[0] + (n_full - 1) * T
    m = (t >= t0 - 1e-12) & (t <= t0 + T + 1e-9)
    return t[m] - t0, q[:, m]


def _waveform_deviation(sol: PeriodicSolution, sim: LiftSimResult) -> float | None:
    tt, qq = last_period(sim, sol)
    if tt.size == 0:
        return None
    ref = np.asarray(sol.displacement(tt), dtype=float)[S]
    peak = float(np.max(np.abs(ref - np.mean(ref)))) or 1.0
    return float(np.max(np.abs(qq[S] - ref)) / peak)


def compare_with_time_integration(sol: PeriodicSolution, sim: LiftSimResult, *,
                                  tolerance: float = AGREEMENT_TOLERANCE) -> Agreement:
    """How far the last period of ``sim`` is from the harmonic-balance orbit ``sol`` (same frequency)."""
    tolerance = positive_number(tolerance, "tolerance")
    diff = np.full(3, np.nan)
    if sim.steady is not None:
        a_hb = sol.amplitude[:, 0]
        a_ti = np.asarray(sim.steady["amplitude"])[:, 0]
        diff = np.abs(a_ti - a_hb) / np.maximum(np.abs(a_hb), 1e-300)
    dev = _waveform_deviation(sol, sim) if sim.success else None
    if not sim.success:
        return Agreement(diff, dev, tolerance, False, sim.status, f"the time integration failed: {sim.message}")
    if dev is None or sim.steady is None:
        return Agreement(diff, dev, tolerance, False, Status.NOT_CONVERGED,
                         "the time integration is shorter than one period: nothing to compare")
    agrees = bool(diff[S] <= tolerance and dev <= tolerance)
    verdict = "agrees with" if agrees else "differs from"
    msg = (f"the last period {verdict} the harmonic-balance orbit: magnet first harmonic off by "
           f"{100 * diff[S]:.3g} %, waveform of s off by {100 * dev:.3g} % of its peak "
           f"(tolerance {100 * tolerance:g} %)")
    return Agreement(diff, dev, tolerance, agrees, Status.COMPLETE if agrees else Status.NOT_CONVERGED, msg)
