"""The linearised car's periodic response to the aerodynamic lift ``A0 sin(2 pi f t)`` on the body.

The lift is ``N M A0`` in all (``A0`` per levitation point, as in Study A), split between the body's front
and rear halves by ``lift_front`` (acting at ``x = +-L/4``): a bounce force and a pitch moment
(:func:`maglev.models.vehicle.lift_loads`). The steady response of the linearised car is
``Z(j omega)^-1 f`` (:meth:`.linear.VehicleLinear.lift_response`): amplitudes of the body at its front,
centre and rear, and of every magnet's gap change and current. The nonlinear orbit (harmonic balance,
shooting) of the periodic-orbit layer is a single magnet's law; the whole car's several laws are not in
that layer yet, so this is the linear response, and it says so.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...models.vehicle import VehicleParams
from ...parameters import positive_number
from ...results import Column, Table
from ...status import Status
from .linear import POSITIONS, VehicleLinear


@dataclass
class VehicleLiftResponse:
    """Amplitudes against the lift's frequency (one frequency: the periodic response)."""

    f: np.ndarray  # [Hz]
    body: dict  # position -> displacement amplitude [m]
    acc: dict  # position -> acceleration amplitude [m/s^2]
    gap: np.ndarray  # (n_f, n_magnets) gap-change amplitude [m]
    current: np.ndarray  # (n_f, n_magnets) current amplitude [A]
    A0: float
    status: Status
    success: bool
    message: str
    seconds: float = 0.0

    @property
    def max_gap(self) -> np.ndarray:
        return self.gap.max(axis=1)

    def to_dict(self) -> dict:
        return {"f": self.f, "A0": self.A0, "body": self.body, "acc": self.acc, "gap": self.gap,
                "current": self.current, "max_gap": self.max_gap, "method": "linear",
                "units": {"f": "Hz", "A0": "N", "body": "m", "acc": "m/s^2", "gap": "m", "current": "A"},
                "status": self.status.value, "success": self.success, "message": self.message,
                "seconds": self.seconds}

    def table(self) -> Table:
        cols = [Column("f", "Hz", self.f)]
        cols += [Column(f"{k} body amplitude", "m", self.body[k]) for k in POSITIONS]
        cols += [Column(f"{k} acceleration amplitude", "m/s^2", self.acc[k]) for k in POSITIONS]
        cols += [Column("largest gap amplitude", "m", self.max_gap)]
        return Table(tuple(cols))


def lift_response(params: VehicleParams, f) -> VehicleLiftResponse:
    """The linearised car's steady response to ``A0 sin(2 pi f t)`` at the frequencies ``f`` [Hz]."""
    t0 = time.perf_counter()
    f = np.atleast_1d(np.asarray(f, dtype=float))
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ParameterError("the lift's frequencies must be positive numbers [Hz]")
    lin = VehicleLinear(params)
    R = lin.lift_response(2 * math.pi * f)
    A0 = float(params.A0)
    body = {k: np.abs(R["acc"][k]) / (2 * math.pi * f) ** 2 * A0 for k in POSITIONS}
    acc = {k: np.abs(R["acc"][k]) * A0 for k in POSITIONS}
    gap, cur = np.abs(R["gap"]) * A0, np.abs(R["current"]) * A0
    peak = float(gap.max())
    status, what = Status.COMPLETE, f"linearised car under {A0:g} N of lift per levitation point"
    if peak > 0.5 * params.delta0:
        status = Status.INVALID
        what += f"; the gap changes by up to {peak / params.delta0:.2f} delta0, beyond the linear model"
    if f.size == 1:
        what += (f" at {f[0]:g} Hz: body {body['front'][0] * 1e3:.3g} / {body['centre'][0] * 1e3:.3g} / "
                 f"{body['rear'][0] * 1e3:.3g} mm (front / centre / rear), largest gap {peak * 1e3:.3g} mm")
    else:
        j = int(np.argmax(body["front"]))
        what += f"; the front of the body moves most at {f[j]:.3g} Hz ({body['front'][j] * 1e3:.3g} mm)"
    return VehicleLiftResponse(f, body, acc, gap, cur, A0, status, status == Status.COMPLETE, what,
                               time.perf_counter() - t0)


def frequency_response(params: VehicleParams, fmin: float = 0.2, fmax: float = 30.0, n: int = 300
                       ) -> VehicleLiftResponse:
    """:func:`lift_response` on ``n`` log-spaced frequencies from ``fmin`` to ``fmax`` [Hz]."""
    lo, hi = positive_number(fmin, "fmin", "Hz"), positive_number(fmax, "fmax", "Hz")
    n = int(positive_number(n, "n", "-"))
    if hi <= lo:
        raise ParameterError(f"fmax ({hi:g} Hz) must exceed fmin ({lo:g} Hz)")
    return lift_response(params, np.geomspace(lo, hi, n))


__all__ = ["VehicleLiftResponse", "lift_response", "frequency_response"]
