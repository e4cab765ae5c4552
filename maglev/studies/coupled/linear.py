"""Study C1: linear modes, the LQR design of the state feedback and time integration.

Modes are the eigenvalues of the linearised coupled closed loop; the LQR
gain is designed with python-control (through :mod:`maglev.control`) on
Study B's reduced plant ``x = (z_g, z_g', z_e, z_e')`` for this vehicle and
always checked on the whole coupled loop; time integration uses
:func:`maglev.timeint.simulate` on the same :class:`ForcedSystem` that the
harmonic balance solves.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ... import control as ctl
from ...errors import ParameterError
from ...models.coupled import (
    CoupledParams,
    coupled_system,
    current_rows,
    design_plant,
    dofs,
    gap_row,
    linear_matrices,
    require_stable_equilibrium,
    state_matrix,
)
from ...models.magnet_force import check_force_model
from ...models.system import companion_matrix
from ...parameters import positive_number
from ...status import Status
from .results import (
    CoupledModes,
    CoupledSimResult,
    GainDesign,
    PeriodicSolution,
    total_force,
)

_H = np.array([-1.0, 0.0, 1.0, 0.0])  # the gap s = z_e - z_g in x = (z_g, z_g', z_e, z_e')
_HD = np.array([0.0, -1.0, 0.0, 1.0])  # its rate
#: Default LQR weights (Bryson's rule): 1 mm of gap change, 0.05 m/s of its rate, 0.1 m of beam or magnet
#: motion and 5 A of current: the design holds the gap, as Study B's printed gains do (f1 ~ -f3, f2 ~ -f4).
DEFAULT_Q = 1.0e6 * np.outer(_H, _H) + 4.0e2 * np.outer(_HD, _HD) + 1.0e2 * np.eye(4)
DEFAULT_R = 1.0 / 25.0


def linear_modes(params: CoupledParams) -> CoupledModes:
    """Natural frequencies, damping ratios and the dominant body of each mode of the linearised loop."""
    M, C, K = linear_matrices(params)
    ev, vec = np.linalg.eig(companion_matrix(M, C, K))
    order = np.argsort(np.abs(ev))
    ev, vec = ev[order], vec[:, order]
    keep = ev.imag >= 0
    modes, vecs = ev[keep], vec[:, keep]
    n = M.shape[0]
    names = dofs(params)
    labels = []
    for k in range(modes.size):
        energy = np.diag(M) * np.abs(vecs[n:, k]) ** 2  # kinetic energy share per body
        labels.append(names[int(np.argmax(energy))])
    mag = np.abs(modes)
    zeta = np.where(mag > 0, -modes.real / np.where(mag > 0, mag, 1.0), 1.0)
    mx = float(np.max(ev.real))
    stable = mx < 0
    sag = params.beam().static_sag if params.flexible else 0.0
    freqs = mag / (2 * math.pi)
    if stable:
        first = ", ".join(f"{f:.4g} Hz ({lab})" for f, lab, z in zip(freqs, labels, zeta, strict=True) if z < 1)[:160]
        msg = f"stable coupled loop; oscillatory modes {first}"
        status = Status.COMPLETE
    else:
        msg = f"unstable coupled loop (largest eigenvalue real part {mx:.3g} 1/s)"
        status = Status.UNSTABLE
    return CoupledModes(ev, freqs, zeta, labels, stable, status, stable, msg, sag)


def lqr_design(params: CoupledParams, Q=DEFAULT_Q, R=DEFAULT_R) -> GainDesign:
    """LQR gain on Study B's reduced plant for this vehicle (:func:`design_plant`), checked on the whole loop.

    ``Q``: a scalar, 4 diagonal entries or a 4x4 matrix on ``(z_g, z_g', z_e, z_e')``;
    ``R``: the positive weight of the current deviation.
    """
    A, B = design_plant(params)
    K, design_poles = ctl.lqr_gain(A, B, Q, R)
    K = np.asarray(K, float).ravel()
    return gain_check(params, K, design_poles, "LQR")


def gain_check(params: CoupledParams, K, design_poles=None, what: str = "the gain") -> GainDesign:
    """The poles of the whole coupled loop under ``i = -K x``; ``status`` UNSTABLE if any is not stable."""
    p = params.with_gains(K)
    ev = np.linalg.eigvals(state_matrix(p))
    ev = ev[np.lexsort((ev.imag, ev.real))]
    stable = bool(np.max(ev.real) < 0)
    Kt = ", ".join(f"{k:.5g}" for k in p.gains)
    if stable:
        msg = f"{what} K = ({Kt}) stabilises the whole coupled loop (margin {-np.max(ev.real):.3g} 1/s)"
    else:
        msg = f"{what} K = ({Kt}) leaves the whole coupled loop unstable (largest real part {np.max(ev.real):.3g} 1/s)"
    dp = np.zeros(0, complex) if design_poles is None else np.asarray(design_poles, complex)
    status = Status.COMPLETE if stable else Status.UNSTABLE
    return GainDesign(p.gains, dp, ev, stable, status, stable, msg)


def time_simulation(params: CoupledParams, f: float, *, periods: float = 100, force: str = "taylor3",
                    initial: PeriodicSolution | None = None, harmonics: int = 5, samples_per_period: int = 32,
                    rtol: float = 1e-8, method: str = "LSODA") -> CoupledSimResult:
    """Integrate the coupled model at lift frequency ``f`` [Hz] for ``periods`` periods (solve_ivp).

    Starts at rest or on the orbit of ``initial``; stops when the gap closes
    (``delta0 + s <= 0``) or the magnet leaves the model's range
    (``|s| > 5 delta0``). ``steady`` holds the Fourier coefficients of the last period.
    """
    from ...timeint import Event, simulate, steady_state_coefficients

    t0 = time.perf_counter()
    f = positive_number(f, "f", "Hz")
    periods = positive_number(periods, "periods")
    if periods > 1e5:
        raise ParameterError(f"periods = {periods:g} is too many (at most 1e5)")
    check_force_model(force)
    require_stable_equilibrium(params)
    sysm, _ = coupled_system(params, force)
    n = sysm.n
    omega = 2 * math.pi * f
    T = 2 * math.pi / omega
    t_end = periods * T
    y0 = np.zeros(2 * n) if initial is None else np.r_[initial.displacement(0.0)[:, 0], initial.velocity(0.0)[:, 0]]
    b = gap_row(params)
    d0 = params.delta0
    events = [Event("gap_closed", lambda t, y: d0 + b @ y[:n], -1.0, "the air gap closed (the magnet hit the rail)"),
              Event("escaped", lambda t, y: 5 * d0 - abs(b @ y[:n]), -1.0,
                    "the magnet left the model's range (|s| > 5 delta0)")]
    t_eval = np.linspace(0.0, t_end, int(min(max(samples_per_period * periods, 200), 200000)) + 1)
    load = np.zeros(n)
    load[0] = max(params.A0, 1.0)
    scale = np.abs(np.linalg.solve(sysm.K, load))
    atol = np.r_[scale, scale * max(omega, 1.0)] * 1e-9
    sim = simulate(sysm, omega, t_end, y0, t_eval=t_eval, events=events, method=method, rtol=rtol, atol=atol,
                   dense_output=True, max_step=T / 8)
    steady = None
    if sim.success and sim.sol is not None and periods >= 1:
        a0, c, s = steady_state_coefficients(sim.sol, t_end, omega, int(harmonics), n)
        steady = {"a0": a0, "cos": c, "sin": s, "amplitude": np.hypot(c, s)}
    cq, cv = current_rows(params)
    with np.errstate(invalid="ignore"):
        cur = params.derived().I0 + cq @ sim.q + cv @ sim.v
        frc = total_force(params, force, sim.q, sim.v)
    if sim.success:
        status, msg = Status.COMPLETE, f"integrated {periods:g} periods"
    elif any(e["name"] == "gap_closed" for e in sim.events):
        status, msg = Status.GAP_CLOSED, sim.message
    else:
        status, msg = Status.DIVERGED, sim.message
    return CoupledSimResult(sim.t, sim.q, sim.v, b @ sim.q, cur, frc, dofs(params), f, status, sim.success, msg,
                            steady, time.perf_counter() - t0)
