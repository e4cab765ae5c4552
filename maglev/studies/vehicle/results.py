"""Result types of the whole-car study: the modes (:class:`VehicleModes`) and the ride (:class:`VehicleRide`).
Dataclasses with units, ``status``, ``success``, ``message`` and ``table()``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...comfort.indices import INDEX_UNITS, Indices
from ...comfort.weighting import comfort, sperling_meaning
from ...results import Column, Table
from ...status import Status

#: the margins of one magnet, from its own indices
MARGIN_KEYS = ("gap_rms", "gap_rate_rms", "skid_share", "skid_per_km", "current_rms", "current_zero_share",
               "current_saturated_share", "peak_gap", "min_current")


@dataclass(frozen=True)
class Mode:
    """One mode: ``kind`` (bounce, pitch, module, magnet, guideway), which one (1-based; 0 for the body and
    beam), natural frequency ``|lambda| / 2 pi`` [Hz], damping ratio, eigenvalue [1/s], energy shares."""

    kind: str
    number: int
    f_hz: float
    damping: float
    eigenvalue: complex
    shares: dict

    def to_dict(self) -> dict:
        return {"kind": self.kind, "number": self.number, "f_hz": self.f_hz, "damping": self.damping,
                "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag], "energy_shares": self.shares}


@dataclass
class VehicleModes:
    modes: list  # Mode, oscillating (Im lambda > 0), by |lambda|
    overdamped: list  # Mode with a real eigenvalue
    dofs: tuple
    stable: bool
    status: Status
    success: bool
    message: str

    def of_kind(self, kind: str) -> list:
        return [m for m in self.modes if m.kind == kind]

    def to_dict(self) -> dict:
        return {"modes": [m.to_dict() for m in self.modes], "overdamped": [m.to_dict() for m in self.overdamped],
                "dofs": list(self.dofs), "stable": self.stable, "units": {"f_hz": "Hz", "damping": "-",
                                                                           "eigenvalue": "1/s"},
                "status": self.status.value, "success": self.success, "message": self.message}

    def table(self) -> Table:
        """One row per oscillating mode: frequency, damping ratio, which one, and the kinetic-energy share of
        each kind (the kind is the largest; a CSV holds numbers only)."""
        from ...models.vehicle import KINDS

        ms = self.modes
        cols = [Column("f", "Hz", np.array([m.f_hz for m in ms])),
                Column("damping ratio", "", np.array([m.damping for m in ms])),
                Column("number", "", np.array([m.number for m in ms], dtype=float))]
        cols += [Column(f"{k} share", "", np.array([m.shares[k] for m in ms])) for k in KINDS]
        return Table(tuple(cols))


@dataclass
class VehicleRide:
    """The ride at one speed: indices at the body's front, centre and rear, and every magnet's margins."""

    v: float  # [m/s]
    method: str  # spectral or montecarlo
    spectrum: str
    irregularity_rms: float  # [m]
    positions: dict  # name -> Indices (the body's acceleration there; gap and current of the nearest magnet)
    margins: list  # per magnet: Indices (its gap and current)
    x_magnets: np.ndarray  # [m]
    interval: dict  # position -> index -> [low, high] (Monte Carlo with >= 2 samples)
    f: np.ndarray  # [Hz] (the spectral method's grid; empty for Monte Carlo)
    acc_psd: dict  # position -> [(m/s^2)^2/Hz]
    samples: int
    status: Status
    success: bool
    message: str
    seconds: float = 0.0
    labels: list = field(default_factory=list)

    @property
    def v_kmh(self) -> float:
        return self.v * 3.6

    def to_dict(self) -> dict:
        pos = {}
        for k, ind in self.positions.items():
            d = ind.to_dict()
            d["comfort"] = comfort(ind.acc_wk_rms)
            d["sperling_meaning"] = sperling_meaning(ind.sperling_wz)
            d["interval"] = self.interval.get(k, {})
            pos[k] = d
        mags = [{"magnet": lab, "x": float(x), **{k: float(getattr(ind, k)) for k in MARGIN_KEYS}}
                for lab, x, ind in zip(self.labels, self.x_magnets, self.margins, strict=True)]
        return {"v_kmh": self.v_kmh, "v": self.v, "method": self.method, "spectrum": self.spectrum,
                "irregularity_rms": self.irregularity_rms, "positions": pos, "magnets": mags,
                "units": {"irregularity_rms": "m", "x": "m", **INDEX_UNITS}, "samples": self.samples,
                "psd": {"f": self.f, **self.acc_psd}, "status": self.status.value, "success": self.success,
                "message": self.message, "seconds": self.seconds}

    def table(self) -> Table:
        """The spectral method's acceleration PSDs at the three positions; a Monte Carlo run (no spectrum):
        every magnet's margins, one row per magnet."""
        if self.f.size == 0:
            cols = [Column("x", "m", np.asarray(self.x_magnets, dtype=float))]
            cols += [Column(k, INDEX_UNITS[k], np.array([getattr(m, k) for m in self.margins])) for k in MARGIN_KEYS]
            return Table(tuple(cols))
        cols = [Column("f", "Hz", self.f)]
        cols += [Column(f"{k} acceleration PSD", "(m/s^2)^2/Hz", v) for k, v in self.acc_psd.items()]
        return Table(tuple(cols))


def worst(margins: list) -> Indices:
    """The magnet with the largest gap change."""
    return max(margins, key=lambda m: m.gap_rms)




@dataclass
class VehicleRideCurve:
    """The spectral ride at every speed of a range."""

    points: list  # VehicleRide per speed
    status: Status
    success: bool
    message: str
    seconds: float = 0.0

    @property
    def v_kmh(self) -> np.ndarray:
        return np.array([p.v_kmh for p in self.points])

    def values(self, position: str, name: str) -> np.ndarray:
        return np.array([getattr(p.positions[position], name) for p in self.points])

    def to_dict(self) -> dict:
        pos = {k: {n: self.values(k, n) for n in ("acc_rms", "acc_wk_rms", "sperling_wz", "gap_rms")}
               for k in self.points[0].positions}
        return {"v_kmh": self.v_kmh, "positions": pos,
                "max_gap_rms": np.array([worst(p.margins).gap_rms for p in self.points]),
                "statuses": [p.status.value for p in self.points], "units": dict(INDEX_UNITS),
                "status": self.status.value, "success": self.success, "message": self.message,
                "seconds": self.seconds}

    def table(self) -> Table:
        cols = [Column("v", "km/h", self.v_kmh)]
        for k in self.points[0].positions:
            cols += [Column(f"{k} Wk-weighted acceleration", "m/s^2", self.values(k, "acc_wk_rms")),
                     Column(f"{k} Sperling Wz", "", self.values(k, "sperling_wz"))]
        cols.append(Column("largest gap RMS", "m", np.array([worst(p.margins).gap_rms for p in self.points])))
        return Table(tuple(cols))


__all__ = ["MARGIN_KEYS", "Mode", "VehicleModes", "VehicleRide", "VehicleRideCurve", "worst"]
