"""Result types of the ride study: one run (:class:`RideResult`), a speed curve (:class:`RideCurve`) and the
irregularity itself (:class:`IrregularityReport`). Dataclasses with units, ``status``, ``success``,
``message`` and ``table()``."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ...comfort.indices import INDEX_UNITS, Indices
from ...comfort.weighting import comfort, sperling_meaning
from ...results import Column, Table
from ...status import Status

METHODS = ("spectral", "montecarlo")



BATCH = 8  # samples of a group, advanced together by either sample source
LEAD_TIME = 2.0  # [s] of a nonlinear run before its record, left out of the indices


class SampleGroup(NamedTuple):
    """A group of Monte Carlo samples as either sample source gives it (the rigid guideway's TR-BDF2 runs,
    :func:`.montecarlo.rigid_records`; the flexible guideway's travel runs, :func:`.flexible.flexible_records`):
    the step, the lead-in's steps, the records ``out (S, steps + 1, 7 or 8)`` (car-body acceleration, ``s``,
    the current deviation, ``dF``, ``z_c, z_f, z_e``, and on the flexible guideway the beam under the magnet),
    each sample's status and message, and the samples."""

    dt: float
    lead_steps: int
    out: np.ndarray
    statuses: list
    messages: list
    samples: list

@dataclass
class RideSeries:
    """One sample's time histories (for plots and recordings), SI, positions downward positive."""

    t: np.ndarray  # [s]
    x: np.ndarray  # vehicle position [m]
    rail: np.ndarray  # z_r under the magnet [m]
    acc: np.ndarray  # car-body vertical acceleration [m/s^2]
    gap: np.ndarray  # gap change s [m]
    current: np.ndarray  # total coil current I0 + i [A]
    z_c: np.ndarray  # car body [m]
    z_f: np.ndarray  # frame [m]
    z_e: np.ndarray  # magnet [m]
    beam: np.ndarray  # the beam under the magnet (zeros on a rigid guideway) [m]
    seed: int | None = None

    def table(self) -> Table:
        return Table((Column("t", "s", self.t), Column("x", "m", self.x), Column("z_r", "m", self.rail),
                      Column("car-body acceleration", "m/s^2", self.acc), Column("s", "m", self.gap),
                      Column("current", "A", self.current), Column("z_c", "m", self.z_c),
                      Column("z_f", "m", self.z_f), Column("z_e", "m", self.z_e),
                      Column("beam under the magnet", "m", self.beam)))


@dataclass
class RideResult:
    """The ride indices at one speed, by the spectral method or by Monte Carlo samples."""

    v: float  # [m/s]
    method: str  # "spectral" or "montecarlo"
    guideway: str  # "rigid" or "flexible"
    force: str
    spectrum: str  # german-low, german-high or the file's name
    band: tuple[float, float]  # (Omega_min, Omega_max) applied [rad/m]
    level: float
    irregularity_rms: float  # RMS of the profile in the band [m]
    indices: Indices
    interval: dict  # name -> [low, high] of the 95 % confidence interval (Monte Carlo with >= 2 samples)
    f: np.ndarray  # frequency grid of the PSDs [Hz]
    acc_psd: np.ndarray  # car-body acceleration [(m/s^2)^2/Hz]
    gap_psd: np.ndarray  # gap change [m^2/Hz]
    samples: int  # Monte Carlo samples (0 for the spectral method)
    seeds: list  # their seeds
    length: float  # travelled per sample [m] (the spectral method: 0)
    status: Status
    success: bool
    message: str
    seconds: float = 0.0
    series: RideSeries | None = None  # one sample's time histories (the first), if kept
    sample_statuses: list = field(default_factory=list)
    sample_messages: list = field(default_factory=list)
    lift_f: float | None = None

    @property
    def v_kmh(self) -> float:
        return self.v * 3.6

    @property
    def comfort(self) -> str:
        """The ISO 2631-1 Annex C reaction(s) of the Wk-weighted RMS acceleration."""
        return comfort(self.indices.acc_wk_rms)

    def to_dict(self) -> dict:
        d = {"v_kmh": self.v_kmh, "v": self.v, "method": self.method, "guideway": self.guideway,
             "force": self.force, "spectrum": self.spectrum, "band_Omega": list(self.band),
             "band_wavelength": [2 * np.pi / self.band[1], 2 * np.pi / self.band[0]], "level": self.level,
             "irregularity_rms": self.irregularity_rms, **self.indices.to_dict(),
             "comfort": self.comfort, "sperling_meaning": sperling_meaning(self.indices.sperling_wz),
             "interval": self.interval, "units": {"irregularity_rms": "m", **INDEX_UNITS},
             "psd": {"f": self.f, "acc": self.acc_psd, "gap": self.gap_psd},
             "samples": self.samples, "seeds": self.seeds, "length": self.length, "lift_f": self.lift_f,
             "sample_statuses": [s.value for s in self.sample_statuses], "sample_messages": self.sample_messages,
             "status": self.status.value, "success": self.success, "message": self.message,
             "seconds": self.seconds}
        return d

    def table(self) -> Table:
        """The PSDs of the car-body acceleration (plain and Wk-weighted) and of the gap change."""
        from ...comfort.weighting import wk

        return Table((Column("f", "Hz", self.f), Column("acceleration PSD", "(m/s^2)^2/Hz", self.acc_psd),
                      Column("Wk-weighted acceleration PSD", "(m/s^2)^2/Hz", self.acc_psd * wk(self.f) ** 2),
                      Column("gap PSD", "m^2/Hz", self.gap_psd)))


@dataclass
class RideCurve:
    """Ride indices against speed: one :class:`RideResult` per speed (without time histories)."""

    v_kmh: np.ndarray  # [km/h]
    points: list  # RideResult per speed
    method: str
    guideway: str
    status: Status
    success: bool
    message: str
    seconds: float = 0.0

    def values(self, name: str) -> np.ndarray:
        """An index (a field of :class:`Indices`, or ``irregularity_rms``) at every speed."""
        if name == "irregularity_rms":
            return np.array([p.irregularity_rms for p in self.points])
        return np.array([getattr(p.indices, name) for p in self.points])

    @property
    def statuses(self) -> list:
        return [p.status for p in self.points]

    def to_dict(self) -> dict:
        keys = ("v_kmh", "acc_rms", "acc_wk_rms", "sperling_wz", "gap_rms", "irregularity_rms", "current_rms",
                "skid_share", "skid_per_km", "current_zero_share", "current_saturated_share", "comfort", "method",
                "interval", "status", "success", "message")
        pts = [{k: p.to_dict()[k] for k in keys} for p in self.points]
        return {"v_kmh": self.v_kmh, "method": self.method, "guideway": self.guideway, "points": pts,
                "status": self.status.value, "success": self.success, "message": self.message,
                "seconds": self.seconds}

    def table(self) -> Table:
        cols = [Column("v", "km/h", self.v_kmh), Column("irregularity_rms", "m", self.values("irregularity_rms"))]
        cols += [Column(k, INDEX_UNITS[k], self.values(k)) for k in Indices.names()]
        return Table(tuple(cols))


@dataclass
class IrregularityReport:
    """The spectrum over its band and one seeded sample with its Welch estimate (``maglev ride psd``)."""

    spectrum: str
    band: tuple[float, float]  # [rad/m]
    level: float
    Omega: np.ndarray  # [rad/m]
    S: np.ndarray  # target PSD [m^2/(rad/m)]
    rms: float  # in the band [m]
    x: np.ndarray  # sample positions [m]
    z: np.ndarray  # the sample [m]
    sample_rms: float
    welch_Omega: np.ndarray
    welch_S: np.ndarray
    seed: int | None
    status: Status
    success: bool
    message: str

    def to_dict(self) -> dict:
        return {"spectrum": self.spectrum, "band_Omega": list(self.band),
                "band_wavelength": [2 * np.pi / self.band[1], 2 * np.pi / self.band[0]], "level": self.level,
                "Omega": self.Omega, "S": self.S, "irregularity_rms": self.rms, "sample": {
                    "seed": self.seed, "x": self.x, "z": self.z, "rms": self.sample_rms,
                    "welch_Omega": self.welch_Omega, "welch_S": self.welch_S},
                "units": {"Omega": "rad/m", "S": "m^2/(rad/m)", "x": "m", "z": "m"},
                "status": self.status.value, "success": self.success, "message": self.message}

    def table(self) -> Table:
        return Table((Column("Omega", "rad/m", self.Omega), Column("wavelength", "m", 2 * np.pi / self.Omega),
                      Column("S", "m^2/(rad/m)", self.S)))


__all__ = ["METHODS", "RideSeries", "RideResult", "RideCurve", "IrregularityReport"]
