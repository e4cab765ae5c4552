"""The whole car's ride over a rough rigid guideway: spectral and Monte Carlo, at the front, centre and rear.

Spectral: the rail under magnet ``k`` is the centre's rail shifted by ``x_k``, so the magnets' inputs have
the cross-spectral matrix ``S_kl(omega) = S(omega / v) / v e^(j omega (x_k - x_l) / v)``; it has rank one, and
an output with the transfer functions ``H_k`` from each magnet's input has the PSD
``sum_kl H_k S_kl conj(H_l) = |sum_k H_k e^(j omega x_k / v)|^2 S / v``: the one solve per frequency of
:meth:`.linear.VehicleLinear.rail_response`.

Monte Carlo: seeded samples of the rail (:meth:`maglev.models.irregularity.Irregularity.sample`) read at
every magnet's own position, through the linearised car in the time domain (a first-order-hold state-space
run), after a lead of :data:`LEAD_TIME` that the indices leave out; mean and 95 % interval over the samples
(:func:`maglev.comfort.indices.combine`).

The position's indices take the body's acceleration there and the gap and current of the magnet nearest to
it; every magnet's own margins come with them. The validity rule is the ride study's
(:func:`maglev.comfort.verdict.verdict`), applied to the worst magnet.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ...comfort.indices import GRID, Limits, combine, from_psd, from_record, t_quantile
from ...comfort.verdict import verdict
from ...errors import ParameterError
from ...models.irregularity import Irregularity
from ...models.magnet_force import check_force_model
from ...models.vehicle import VehicleParams, current_rows, gap_rows, static_loads
from ...parameters import positive_number
from ...status import Status
from .linear import POSITIONS, VehicleLinear
from .results import VehicleRide, VehicleRideCurve, worst

KMH = 1.0 / 3.6
LEAD_TIME = 6.0  # [s] run before the record (the body's ~1 Hz modes, damped 15 %, settle to 0.4 %)
STEPS_PER_PERIOD = 40  # time steps per period of the shortest wavelength's excitation (as the ride study's)
DT_MAX = 1e-3  # [s]


def _at_speed(params: VehicleParams, v_kmh: float) -> VehicleParams:
    p = params.replace(v=positive_number(v_kmh, "v", "km/h") * KMH)
    if p.flexible:
        raise ParameterError("the whole car's ride needs guideway=rigid (the spans pass under the car: the loop is "
                             "time-varying)")
    return p


def _limits(p: VehicleParams) -> list[Limits]:
    return [Limits(p.delta0 - p.skid_gap, p.derived_at(F0).I0, p.i_max, p.v) for F0 in static_loads(p)]


def _nearest(lin: VehicleLinear) -> dict[str, int]:
    x = lin.x_magnets
    return {k: int(np.argmin(np.abs(x - lin.position(k)))) for k in POSITIONS}


def _result(p, irr, method, positions, margins, interval, f, psd, samples, t0, what) -> VehicleRide:
    lay = p.layout
    labels = [lay.label(k) for k in range(lay.n_magnets)]
    w = worst(margins)
    status, msg = verdict(w, p, what)
    centre = positions["centre"]
    msg += (f"; Wk-weighted front {positions['front'].acc_wk_rms:.3g}, centre {centre.acc_wk_rms:.3g}, rear "
            f"{positions['rear'].acc_wk_rms:.3g} m/s^2")
    return VehicleRide(p.v, method, irr.name, irr.rms(), positions, margins, lay.x_magnets.ravel(), interval, f,
                       psd, samples, status, status == Status.COMPLETE, msg, time.perf_counter() - t0, labels)


def spectral_ride(params: VehicleParams, irr: Irregularity, v_kmh: float, *, n: int = GRID) -> VehicleRide:
    """The ride at ``v_kmh`` [km/h] by the spectral method (linearised car, rigid guideway)."""
    t0 = time.perf_counter()
    p = _at_speed(params, v_kmh)
    lin = VehicleLinear(p)
    W = irr.grid(n)
    w = p.v * W
    R = lin.rail_response(w)
    S = 2 * math.pi * irr.psd(W) / p.v  # one-sided, per Hz
    f = w / (2 * math.pi)
    lims = _limits(p)

    def G(k: int, acc: np.ndarray) -> dict:
        return {"acc": np.abs(acc) ** 2 * S, "gap": np.abs(R["gap"][:, k]) ** 2 * S,
                "gap_rate": np.abs(R["gap_rate"][:, k]) ** 2 * S, "current": np.abs(R["current"][:, k]) ** 2 * S}

    near = _nearest(lin)
    positions = {k: from_psd(f, G(near[k], R["acc"][k]), lims[near[k]]) for k in POSITIONS}
    margins = [from_psd(f, G(k, R["acc"]["centre"]), lims[k]) for k in range(lin.x_magnets.size)]
    psd = {k: np.abs(R["acc"][k]) ** 2 * S for k in POSITIONS}
    what = f"spectral method at {v_kmh:g} km/h on {irr.name} ({irr.rms() * 1e3:.3g} mm RMS in the band)"
    return _result(p, irr, "spectral", positions, margins, {}, f, psd, 0, t0, what)


def _state_space(lin: VehicleLinear):
    """``A, B, C, D`` of the linearised car with inputs ``(z_r,k, z_r,k')`` and outputs the body's acceleration
    at each position, every magnet's gap change and current deviation."""
    p = lin.params
    M, Cm, K = lin.matrices
    n, nk = M.shape[0], lin.x_magnets.size
    Bg = gap_rows(p)
    mu1, mu2 = lin.mu[:, 0], lin.mu[:, 1]
    a, c = (mu1, mu2) if p.controller == "pd" else (mu1 + mu2 * p.f1, mu2 * p.f2)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ Cm]])
    F = np.hstack([Bg.T * a, Bg.T * c])  # generalised force per (z_r, z_r')
    B = np.vstack([np.zeros((n, 2 * nk)), Minv @ F])
    rows = np.array([lin.dofs.body_row(lin.position(k), p.layout) for k in POSITIONS])
    Cq, Cv = current_rows(p)
    eye, zero = np.eye(nk), np.zeros((nk, nk))
    if p.controller == "pd":
        rail_i = np.hstack([-p.kp * eye, -p.kd * eye])
    else:
        rail_i = np.hstack([-p.f1 * eye, -p.f2 * eye])
    C = np.vstack([rows @ A[n:], np.hstack([Bg, np.zeros((nk, n))]), np.hstack([Cq, Cv])])
    D = np.vstack([rows @ B[n:], np.hstack([-eye, zero]), rail_i])
    return A, B, C, D


def _sample_indices(lin, ss, irr, length, seed, lims, near, force: str = "linear") -> tuple[dict, list]:
    from scipy.signal import lsim

    p = lin.params
    v = float(p.v)
    dt = min(DT_MAX, 2 * math.pi / irr.band[1] / (STEPS_PER_PERIOD * v))
    lead = LEAD_TIME * v
    if force != "linear":  # every magnet's own law, stepped in Python (see .ride_nonlinear)
        from .ride_nonlinear import nonlinear_record

        dt, acc, gap, cur = nonlinear_record(lin, irr, length, seed, force, dt, lead)
    else:
        smp = irr.sample(length + lead + p.body_length, seed, repeat=True)
        t = np.arange(int(math.ceil((length + lead) / (v * dt))) + 1) * dt
        x = v * t - lead
        z, dz = smp.at(x[:, None] + lin.x_magnets[None, :])
        _, y, _ = lsim(ss, np.hstack([z, v * dz]), t)
        keep = x >= 0
        nk = lin.x_magnets.size
        acc, gap, cur = y[keep, :3], y[keep, 3:3 + nk], y[keep, 3 + nk:]
    nk = lin.x_magnets.size
    pos = {k: from_record(dt, acc[:, j], gap[:, near[k]], cur[:, near[k]], lims[near[k]])
           for j, k in enumerate(POSITIONS)}
    return pos, [from_record(dt, acc[:, 1], gap[:, k], cur[:, k], lims[k]) for k in range(nk)]


def montecarlo_ride(params: VehicleParams, irr: Irregularity, v_kmh: float, *, seeds: int = 8,
                    length: float = 2000.0, seed0: int = 0, force: str = "linear") -> VehicleRide:
    """The ride at ``v_kmh`` [km/h] from ``seeds`` samples of ``length`` [m] in the time domain: the linearised
    car, or with ``force`` (``taylor3``, ``exact``, ``bounded``) every magnet's own law (slow: Python steps)."""
    t0 = time.perf_counter()
    check_force_model(force)
    p = _at_speed(params, v_kmh)
    seeds = int(positive_number(seeds, "seeds", "-"))
    length = positive_number(length, "length", "m")
    lin = VehicleLinear(p)
    ss = _state_space(lin)
    lims, near = _limits(p), _nearest(lin)
    runs = [_sample_indices(lin, ss, irr, length, seed0 + s, lims, near, force) for s in range(seeds)]
    tq = t_quantile(seeds)
    positions, interval = {}, {}
    for k in POSITIONS:
        positions[k], interval[k] = combine([r[0][k] for r in runs], tq)
    margins = [combine([r[1][j] for r in runs], tq)[0] for j in range(lin.x_magnets.size)]
    car = "linearised car" if force == "linear" else f"every magnet's {force} force"
    what = (f"Monte Carlo ({seeds} samples of {length:g} m, {car}) at {v_kmh:g} km/h on {irr.name} "
            f"({irr.rms() * 1e3:.3g} mm RMS in the band)")
    return _result(p, irr, "montecarlo", positions, margins, interval, np.zeros(0), {}, seeds, t0, what)


def ride(params: VehicleParams, irr: Irregularity, v_kmh: float, *, method: str = "spectral", seeds: int = 8,
         length: float = 2000.0, seed0: int = 0, force: str = "linear") -> VehicleRide:
    if method == "spectral":
        if force != "linear":
            raise ParameterError("the spectral ride is the linearised car's; a nonlinear force needs --method "
                                 "montecarlo")
        return spectral_ride(params, irr, v_kmh)
    if method == "montecarlo":
        return montecarlo_ride(params, irr, v_kmh, seeds=seeds, length=length, seed0=seed0, force=force)
    raise ParameterError(f"method must be spectral or montecarlo, not {method!r}")


def speed_curve(params: VehicleParams, irr: Irregularity, v_from: float, v_to: float, n: int) -> VehicleRideCurve:
    """The spectral ride at ``n`` speeds from ``v_from`` to ``v_to`` [km/h]."""
    t0 = time.perf_counter()
    lo, hi = positive_number(v_from, "from", "km/h"), positive_number(v_to, "to", "km/h")
    n = int(positive_number(n, "n", "-"))
    if hi < lo:
        raise ParameterError(f"--to ({hi:g} km/h) must not be below --from ({lo:g} km/h)")
    pts = [spectral_ride(params, irr, float(v)) for v in np.linspace(lo, hi, n)]
    bad = [p for p in pts if not p.success]
    status = Status.COMPLETE if not bad else bad[0].status
    msg = (f"spectral ride at {n} speeds from {lo:g} to {hi:g} km/h on {irr.name}"
           + (f"; {len(bad)} outside the linear model's range, first at {bad[0].v_kmh:.4g} km/h" if bad else ""))
    return VehicleRideCurve(pts, status, status == Status.COMPLETE, msg, time.perf_counter() - t0)


__all__ = ["LEAD_TIME", "spectral_ride", "montecarlo_ride", "ride", "speed_curve"]
