"""Method (a): the ride indices of the linearised closed loop on the rigid guideway, in the frequency domain.

Each output ``y`` (car-body acceleration, gap change, its rate, the current)
has the response ``H_y(j omega)`` per unit rail displacement
(:meth:`.model.RideModel.response`), so its one-sided PSD is
``|H_y(j omega)|^2 S(omega / v) / v`` and its variance the integral over the
band ``v Omega_min .. v Omega_max``, here over ``Omega`` on a log-spaced grid
(the trapezoidal rule in ``log Omega`` on :data:`GRID` points, 600 per decade
over the default two decades: the car body's resonance, about 30 % wide,
gets some 70 of them; 20 000 points change the RMS values by less than 1e-5).
A periodic lift adds one line. The PSDs per Hz are ``2 pi`` times the PSDs
per rad/s.

Validity (the status): the linear model is trusted while the gap change stays
within half the nominal gap and the coil current keeps its sign, both judged
at four standard deviations (``4 sigma_s <= delta0 / 2`` and
``4 sigma_i < I0``); otherwise the result is ``invalid`` (a Gaussian process
exceeds 4 sigma about 3e-5 of the time).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ...comfort.indices import GRID, from_psd
from ...comfort.verdict import SIGMAS, limits, verdict
from ...comfort.weighting import sperling_weight, wk
from ...errors import ParameterError
from ...models.coupled import CoupledParams
from ...models.irregularity import Irregularity, MeasuredProfile
from ...status import Status
from .model import RideModel, speed_params
from .results import RideResult, RideSeries


def _lines(model: RideModel) -> dict[str, float]:
    """Variances of the periodic lift's line (none without ``lift_f``)."""
    if model.lift_f is None or model.params.A0 == 0:
        return {}
    w = 2 * math.pi * model.lift_f
    H = model.lift_response(w)
    A0 = model.params.A0
    out = {k: 0.5 * A0**2 * abs(H[k]) ** 2 for k in ("acc", "gap", "gap_rate", "current")}
    out["acc_wk"] = out["acc"] * float(wk(model.lift_f)) ** 2
    out["acc_b"] = out["acc"] * float(sperling_weight(model.lift_f)) ** 2
    return out


def psds(model: RideModel, irr: Irregularity, n: int = GRID) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """``(f [Hz], {"acc", "gap", "gap_rate", "current": one-sided PSD per Hz})`` at the model's speed."""
    W = irr.grid(n)
    omega = model.v * W
    H = model.response(omega)
    S_t = irr.psd(W) / model.v  # per rad/s
    G = {k: 2 * math.pi * np.abs(H[k]) ** 2 * S_t for k in ("acc", "gap", "gap_rate", "current")}
    return omega / (2 * math.pi), G


def spectral_ride(params: CoupledParams, irr: Irregularity, v_kmh: float, *, force: str = "taylor3",
                  lift_f: float | None = None, n: int = GRID) -> RideResult:
    """The ride indices at ``v_kmh`` [km/h] by the spectral method (``guideway=rigid``)."""
    t0 = time.perf_counter()
    if params.flexible:
        raise ParameterError("the spectral method needs guideway=rigid (on the flexible guideway the passing "
                             "spans make the loop time-varying): use the Monte Carlo method")
    p = speed_params(params, v_kmh)
    model = RideModel(p, force, lift_f)
    f, G = psds(model, irr, n)
    G["lines"] = _lines(model)
    ind = from_psd(f, G, limits(p))
    lift = f"; periodic lift {p.A0:g} N at {lift_f:g} Hz" if lift_f is not None else ""
    what = (f"spectral method at {v_kmh:g} km/h on {irr.name} ({irr.rms() * 1e3:.3g} mm RMS in the band{lift}): "
            f"Wk-weighted {ind.acc_wk_rms:.3g} m/s^2")
    if irr.clipped:
        lo, hi = 2 * math.pi / irr.band[1], 2 * math.pi / irr.band[0]
        what += f"; the source covers only wavelengths {lo:.3g}..{hi:.3g} m of the band"
    status, msg = verdict(ind, p, what)
    return RideResult(v=p.v, method="spectral", guideway="rigid", force=force, spectrum=irr.name, band=irr.band,
                      level=irr.params.level, irregularity_rms=irr.rms(), indices=ind, interval={}, f=f,
                      acc_psd=G["acc"], gap_psd=G["gap"], samples=0, seeds=[], length=0.0, status=status,
                      success=status == Status.COMPLETE, message=msg, seconds=time.perf_counter() - t0,
                      lift_f=lift_f)


def linear_series(params: CoupledParams, irr: Irregularity, v_kmh: float, *, seed: int = 0,
                  length: float = 1000.0) -> RideSeries:
    """The linearised loop's exact periodic response to one seeded sample over ``length`` [m] (rigid guideway):
    every spatial harmonic of the sample times its transfer function, summed by an inverse FFT. The time
    histories a spectral result stands for, at no cost of integration."""
    if params.flexible:
        raise ParameterError("the linearised response needs guideway=rigid")
    p = speed_params(params, v_kmh)
    model = RideModel(p, "linear")
    smp = irr.sample(length if not isinstance(irr.spectrum, MeasuredProfile) else irr.spectrum.length, seed)
    n = smp.z.size
    X = np.fft.rfft(smp.z)
    w = p.v * 2 * math.pi * np.arange(X.size) / smp.length
    H = {k: np.zeros(X.size, complex) for k in ("acc", "gap", "current")}
    Hq = np.zeros((X.size, 3), complex)
    nz = np.flatnonzero(np.abs(X) > 1e-12 * max(float(np.abs(X).max()), 1e-300))
    nz = nz[nz > 0]
    if nz.size:
        resp = model.response(w[nz])
        for k in H:
            H[k][nz] = resp[k]
        Hq[nz] = model.state_response(w[nz])

    def series(Hk):
        return np.fft.irfft(X * Hk, n)

    t = smp.x / p.v
    return RideSeries(t=t, x=smp.x, rail=smp.z, acc=series(H["acc"]), gap=series(H["gap"]),
                      current=p.derived().I0 + series(H["current"]), z_c=series(Hq[:, 0]), z_f=series(Hq[:, 1]),
                      z_e=series(Hq[:, 2]), beam=np.zeros(n), seed=smp.seed)


__all__ = ["GRID", "SIGMAS", "limits", "psds", "verdict", "spectral_ride", "linear_series"]
