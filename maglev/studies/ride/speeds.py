"""One ride run by either method, index curves against speed, the speed where comfort ends, the irregularity.

``method="auto"`` is the spectral method on a rigid guideway and Monte
Carlo on the flexible one (the spectral method needs a time-invariant loop).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from ...comfort.weighting import NOT_UNCOMFORTABLE
from ...errors import ParameterError
from ...models.coupled import CoupledParams
from ...models.irregularity import Irregularity, MeasuredProfile
from ...parameters import number, positive_number, speed_kmh
from ...status import Status
from .montecarlo import DEFAULT_LENGTH, montecarlo_ride
from .results import METHODS, IrregularityReport, RideCurve, RideResult
from .spectral import spectral_ride
from .verdict import overall

MAX_SPEEDS = 500


def resolve_method(method: str, params: CoupledParams) -> str:
    """``spectral`` or ``montecarlo`` (``auto``: spectral on a rigid guideway, Monte Carlo on the flexible one)."""
    if method == "auto":
        return "montecarlo" if params.flexible else "spectral"
    if method not in METHODS:
        raise ParameterError(f"method must be one of auto, {', '.join(METHODS)}, not {method!r}")
    if method == "spectral" and params.flexible:
        raise ParameterError("the spectral method needs guideway=rigid (the passing spans make the flexible "
                             "guideway's loop time-varying): use --method montecarlo or --set guideway=rigid")
    return method


def ride(params: CoupledParams, irr: Irregularity, v_kmh: float, *, method: str = "auto", seeds=8,
         length=DEFAULT_LENGTH, force: str = "taylor3", lift_f: float | None = None, seed0: int = 0,
         keep_series: bool = True) -> RideResult:
    """The ride indices at ``v_kmh`` [km/h] by either method (:func:`.spectral.spectral_ride`,
    :func:`.montecarlo.montecarlo_ride`)."""
    m = resolve_method(method, params)
    if m == "spectral":
        return spectral_ride(params, irr, v_kmh, force=force, lift_f=lift_f)
    return montecarlo_ride(params, irr, v_kmh, seeds=seeds, length=length, force=force, lift_f=lift_f,
                           seed0=seed0, keep_series=keep_series)


def speeds_grid(v_from, v_to, n) -> np.ndarray:
    """``n`` speeds from ``v_from`` to ``v_to`` [km/h], both positive, ``v_from < v_to`` unless ``n = 1``."""
    lo, hi = speed_kmh(v_from, "from"), speed_kmh(v_to, "to")
    k = int(number(n, "n", positive=True, integer=True, maximum=MAX_SPEEDS))
    if k > 1 and not lo < hi:
        raise ParameterError(f"the speed range needs from < to, not {lo:g} and {hi:g} km/h")
    return np.linspace(lo, hi, k) if k > 1 else np.array([lo])


def _curve_status(points: list[RideResult]) -> tuple[Status, str]:
    """A curve's status and the reason for every speed that is not complete, grouped in words."""
    bad = [p for p in points if p.status != Status.COMPLETE]
    if not bad:
        return Status.COMPLETE, "every speed complete"
    status = overall([p.status for p in bad])
    v = [p.v_kmh for p in bad]
    kinds = ", ".join(sorted({p.status.value for p in bad}))
    return status, (f"{len(bad)} of {len(points)} speeds not complete ({kinds}, {min(v):.4g}..{max(v):.4g} km/h); "
                    f"at {bad[0].v_kmh:.4g} km/h: {bad[0].message}")


def speed_curve(params: CoupledParams, irr: Irregularity, v_from=50.0, v_to=600.0, n=50, *, method: str = "auto",
                seeds=4, length=DEFAULT_LENGTH, force: str = "taylor3", lift_f: float | None = None,
                callback: Callable[[float], bool | None] | None = None) -> RideCurve:
    """The ride indices at ``n`` speeds; ``callback(progress)`` after each speed (returning ``False`` cancels)."""
    t0 = time.perf_counter()
    speeds = speeds_grid(v_from, v_to, n)
    m = resolve_method(method, params)
    points: list[RideResult] = []
    for i, v in enumerate(speeds):
        points.append(ride(params, irr, float(v), method=m, seeds=seeds, length=length, force=force, lift_f=lift_f,
                           keep_series=False))
        if callback is not None and callback((i + 1) / speeds.size) is False:
            return RideCurve(speeds[:len(points)], points, m, params.guideway, Status.CANCELLED, False,
                             f"cancelled after {len(points)} of {speeds.size} speeds", time.perf_counter() - t0)
    status, why = _curve_status(points)
    msg = f"{speeds.size} speeds from {speeds[0]:g} to {speeds[-1]:g} km/h ({m}, {params.guideway} guideway): {why}"
    return RideCurve(speeds, points, m, params.guideway, status, status == Status.COMPLETE, msg,
                     time.perf_counter() - t0)


def comfort_limit(params: CoupledParams, irr: Irregularity, *, limit: float = NOT_UNCOMFORTABLE,
                  v_from: float = 10.0, v_to: float = 1000.0, step: float = 20.0,
                  force: str = "taylor3") -> float | None:
    """The lowest speed [km/h] at which the Wk-weighted RMS acceleration reaches ``limit`` [m/s^2] (spectral
    method, rigid guideway; to 0.1 km/h by bisection after a scan in ``step``), ``None`` if not below ``v_to``."""
    v_from, v_to = speed_kmh(v_from, "from"), speed_kmh(v_to, "to")
    if params.flexible:
        params = params.replace(guideway="rigid")

    def a_w(v: float) -> float:
        return spectral_ride(params, irr, v, force=force).indices.acc_wk_rms

    prev = v_from
    if a_w(prev) >= limit:
        return prev
    for v in np.arange(v_from + step, v_to + 0.5 * step, step):
        if a_w(float(v)) >= limit:
            lo, hi = prev, float(v)
            while hi - lo > 0.1:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if a_w(mid) >= limit else (mid, hi)
            return hi
        prev = float(v)
    return None


def irregularity_report(irr: Irregularity, *, length: float = 1000.0, seed: int = 0, points: int = 400
                        ) -> IrregularityReport:
    """The spectrum over its band and one sample (``length`` [m], ``seed``) with its Welch estimate."""
    from scipy.signal import welch

    length = positive_number(length, "length", "m")
    measured = isinstance(irr.spectrum, MeasuredProfile)
    smp = irr.sample(irr.spectrum.length if measured else length, seed)
    W = irr.grid(points)
    nper = int(min(smp.z.size, 2 ** math.ceil(math.log2(max(4 * 2 * math.pi / irr.band[0] / smp.dx, 64)))))
    k, G = welch(smp.z, fs=1.0 / smp.dx, nperseg=nper)
    keep = k > 0
    msg = (f"{irr.name}: {irr.rms() * 1e3:.4g} mm RMS in wavelengths {2 * math.pi / irr.band[1]:.4g}.."
           f"{2 * math.pi / irr.band[0]:.4g} m; sample {'(the measured profile)' if measured else f'seed {seed}'} "
           f"over {smp.length:.4g} m: {smp.rms * 1e3:.4g} mm RMS")
    status = Status.COMPLETE
    if irr.clipped:
        msg += "; the source does not cover the whole band"
    stride = max(1, smp.z.size // 4000)
    return IrregularityReport(irr.name, irr.band, irr.params.level, W, irr.psd(W), irr.rms(), smp.x[::stride],
                              smp.z[::stride], smp.rms, 2 * math.pi * k[keep], G[keep] / (2 * math.pi), smp.seed,
                              status, True, msg)


__all__ = ["resolve_method", "ride", "speeds_grid", "speed_curve", "comfort_limit", "irregularity_report"]
