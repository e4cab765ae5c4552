"""Random vertical irregularity of the guideway: spectra, user tables and profiles, seeded samples.

The rail's vertical profile ``z_r(x)`` [m] is positive **downward**, like
every coordinate of the models, so ``z_r > 0`` moves the rail away from the
magnet and opens the gap. A profile is described by its one-sided spatial
power spectral density ``S(Omega)`` [m^2/(rad/m)] over the spatial frequency
``Omega = 2 pi / lambda`` [rad/m], normalised so that the variance is
``sigma^2 = integral S(Omega) dOmega`` over ``Omega >= 0``. At speed ``v``
the rail moves under the magnet as a time signal whose one-sided PSD in
``omega`` [rad/s] is ``S(omega / v) / v`` (:meth:`Irregularity.temporal_psd`).

Sources (:class:`Spectrum`):

- :class:`GermanSpectrum`: the German high-speed track spectra for the
  vertical profile, ``S = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))``
  with the low-disturbance (``german-low``) or high-disturbance
  (``german-high``) roughness constant (:class:`GermanConstants`);
- :class:`TableSpectrum`: a user's table, a CSV file with a header and two
  columns ``wavelength [m]`` (or ``Omega [rad/m]``) and ``S [m^2/(rad/m)]``,
  interpolated log-log and zero outside its range;
- :class:`MeasuredProfile`: a user's measured profile, a CSV file with a header
  and two columns ``x [m]`` and ``z [m]``; its PSD is its own periodogram averaged in
  log-spaced bands (:data:`ESTIMATE_BANDS` per decade), which keeps its variance.

:class:`Irregularity` joins a source with a level factor and a wavelength band
(:class:`IrregularityParams`: ``level``, ``lambda_min``, ``lambda_max``, default
1 m to 100 m). :meth:`Irregularity.sample` draws a seeded sample by the
spectral representation: cosines at the discrete spatial frequencies
``Omega_k = 2 pi k / L`` of the sample length ``L``, each with amplitude
``sqrt(2 sigma_k^2)``, ``sigma_k^2`` the band's variance in the bin
``Omega_k +- dOmega / 2`` (``~ S(Omega_k) dOmega``), and an independent uniform
random phase (summed by an inverse FFT), so the sample is periodic over ``L``
and its variance is the band's whatever the length.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..parameters import ParameterSet, param, positive_number
from .coupled import rail_offsets  # Study C's controller algebra, kept importable here

GERMAN_SOURCE = ("German high-speed track spectrum of the vertical profile (low- and high-disturbance), as "
                 "tabulated in the vehicle-track coupled dynamics literature (e.g. Zhai, Vehicle-Track Coupled "
                 "Dynamics: Theory and Applications)")
SPECTRA = ("german-low", "german-high")
#: samples per shortest wavelength of a generated profile (linear interpolation between them is then exact to 0.1 %)
SAMPLES_PER_WAVELENGTH = 64
MAX_SAMPLE_POINTS = 2**23
#: bands per decade of a measured profile's PSD estimate
ESTIMATE_BANDS = 24


@dataclass(frozen=True)
class GermanConstants(ParameterSet):
    """Constants of the German vertical track spectra (one-sided in ``Omega``, ``sigma^2 = integral S dOmega``)."""

    Omega_c: float = param(0.8246, "rad/m", "paper", f"cut-off spatial frequency; {GERMAN_SOURCE}",
                           minimum=0.0, exclusive_minimum=True)
    Omega_r: float = param(0.0206, "rad/m", "paper", f"long-wave corner spatial frequency; {GERMAN_SOURCE}",
                           minimum=0.0, exclusive_minimum=True)
    A_low: float = param(4.032e-7, "m rad", "paper", f"roughness constant A_v of the low-disturbance line; "
                         f"{GERMAN_SOURCE}", minimum=0.0, exclusive_minimum=True)
    A_high: float = param(1.080e-6, "m rad", "paper", f"roughness constant A_v of the high-disturbance line; "
                          f"{GERMAN_SOURCE}", minimum=0.0, exclusive_minimum=True)


@dataclass(frozen=True)
class IrregularityParams(ParameterSet):
    """How much of a spectrum is applied: level factor and wavelength band."""

    level: float = param(1.0, "-", "convention", "factor on the profile's amplitude (the PSD scales with "
                         "level^2); 0 is a perfect guideway", minimum=0.0, maximum=100.0)
    lambda_min: float = param(1.0, "m", "assumed", "shortest wavelength applied: shorter waves are filtered by "
                              "the magnet's length (about 1.5 m of pole face) and the rail's local stiffness",
                              minimum=0.01, maximum=1e4)
    lambda_max: float = param(100.0, "m", "assumed", "longest wavelength applied: longer waves are the guideway's "
                              "alignment, which the vehicle follows without vertical acceleration at any speed here",
                              minimum=0.01, maximum=1e5)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.lambda_min < self.lambda_max:
            raise ParameterError(f"the band needs lambda_min < lambda_max, not {self.lambda_min:g} m and "
                                 f"{self.lambda_max:g} m")

    @property
    def band(self) -> tuple[float, float]:
        """``(Omega_min, Omega_max)`` [rad/m] of the band."""
        return 2 * math.pi / self.lambda_max, 2 * math.pi / self.lambda_min


class Spectrum:
    """A source of irregularity: ``psd(Omega)`` [m^2/(rad/m)], a ``name``, the ``Omega`` range it covers."""

    name: str = ""
    kind: str = ""

    def psd(self, Omega) -> np.ndarray:
        raise NotImplementedError

    @property
    def coverage(self) -> tuple[float, float]:
        """``(Omega_lo, Omega_hi)`` where the source has data [rad/m] (a model: all of it)."""
        return 0.0, math.inf


@dataclass(frozen=True)
class GermanSpectrum(Spectrum):
    """``S = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))``."""

    A_v: float  # [m rad]
    Omega_c: float  # [rad/m]
    Omega_r: float  # [rad/m]
    name: str = "german-low"
    kind: str = "model"

    def psd(self, Omega) -> np.ndarray:
        W2 = np.asarray(Omega, dtype=float) ** 2
        return self.A_v * self.Omega_c**2 / ((W2 + self.Omega_r**2) * (W2 + self.Omega_c**2))


def german(name: str = "german-low", constants: GermanConstants | None = None) -> GermanSpectrum:
    """The German spectrum ``german-low`` or ``german-high``."""
    c = constants or GermanConstants()
    if name not in SPECTRA:
        raise ParameterError(f"unknown spectrum {name!r} (choose one of {', '.join(SPECTRA)} or a CSV file)")
    A = c.A_low if name == "german-low" else c.A_high
    return GermanSpectrum(A, c.Omega_c, c.Omega_r, name)


@dataclass(frozen=True, eq=False)
class TableSpectrum(Spectrum):
    """A PSD given at points ``Omega`` (ascending) [rad/m]; log-log interpolation, zero outside the points."""

    Omega: np.ndarray
    S: np.ndarray
    name: str = "table"
    kind: str = "table"

    def psd(self, Omega) -> np.ndarray:
        W = np.asarray(Omega, dtype=float)
        out = np.zeros(W.shape)
        inside = (W >= self.Omega[0]) & (W <= self.Omega[-1])
        if np.any(inside):
            with np.errstate(divide="ignore"):
                logS = np.log(self.S)
            y = np.interp(np.log(W[inside]), np.log(self.Omega), logS)
            out[inside] = np.exp(y)
        return out

    @property
    def coverage(self) -> tuple[float, float]:
        return float(self.Omega[0]), float(self.Omega[-1])


def _read_two_columns(path: str | Path, what: str) -> tuple[list[str], np.ndarray]:
    """The header and the (n, 2) numbers of a two-column CSV file; one clear error otherwise."""
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"{what} file {str(p)!r} does not exist")
    rows = [r for r in csv.reader(p.read_text(encoding="utf-8").splitlines()) if r and any(c.strip() for c in r)]
    rows = [r for r in rows if not r[0].lstrip().startswith("#")]
    if len(rows) < 3:
        raise ParameterError(f"{what} file {str(p)!r} needs a header line and at least two rows of numbers")
    header, body = [c.strip() for c in rows[0]], rows[1:]
    if len(header) < 2 or any(len(r) < 2 for r in body):
        raise ParameterError(f"{what} file {str(p)!r} needs two columns, found one")
    try:
        data = np.array([[float(r[0]), float(r[1])] for r in body])
    except ValueError:
        raise ParameterError(f"{what} file {str(p)!r}: every row after the header must hold two numbers") from None
    if not np.all(np.isfinite(data)):
        raise ParameterError(f"{what} file {str(p)!r} holds a value that is not finite")
    return header, data


def read_psd_table(path: str | Path) -> TableSpectrum:
    """A user's PSD table: header ``wavelength [m]`` (or ``lambda``) or ``Omega [rad/m]``, then ``S [m^2/(rad/m)]``."""
    header, data = _read_two_columns(path, "PSD table")
    first = header[0].lower()
    if any(w in first for w in ("wavelength", "lambda")):
        if np.any(data[:, 0] <= 0):
            raise ParameterError(f"PSD table {str(path)!r}: wavelengths must be positive")
        Omega = 2 * math.pi / data[:, 0]
    elif "omega" in first or "rad/m" in first:
        Omega = data[:, 0]
        if np.any(Omega <= 0):
            raise ParameterError(f"PSD table {str(path)!r}: Omega must be positive")
    else:
        raise ParameterError(f"PSD table {str(path)!r}: the first column's header must say 'wavelength [m]' or "
                             f"'Omega [rad/m]', not {header[0]!r}")
    S = data[:, 1]
    if np.any(S < 0):
        raise ParameterError(f"PSD table {str(path)!r} holds a negative PSD value ({float(S.min()):g}): a power "
                             "spectral density is never negative")
    order = np.argsort(Omega)
    Omega, S = Omega[order], S[order]
    if np.any(np.diff(Omega) <= 0):
        raise ParameterError(f"PSD table {str(path)!r} lists one spatial frequency twice")
    return TableSpectrum(Omega, S, Path(path).name)


@dataclass(frozen=True, eq=False)
class MeasuredProfile(Spectrum):
    """A measured profile ``z(x)`` resampled on a uniform grid ``x = x0 + k dx``; its PSD is its periodogram
    averaged in log-spaced bands."""

    dx: float  # [m]
    z: np.ndarray  # [m], downward positive, mean removed
    name: str = "profile"
    kind: str = "profile"

    @property
    def length(self) -> float:
        return self.dx * self.z.size

    @cached_property
    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Omega, S)``: the one-sided periodogram [m^2/(rad/m)] averaged in bands of :data:`ESTIMATE_BANDS`
        per decade (each band at the mean of its frequencies): the profile's variance is kept."""
        n = self.z.size
        X = np.fft.rfft(self.z)
        dW = 2 * math.pi / (n * self.dx)
        W = dW * np.arange(X.size)
        P = 2.0 * np.abs(X) ** 2 / (n**2 * dW)  # so that sum(P dW) over k >= 1 is the mean square
        if n % 2 == 0:
            P[-1] /= 2.0
        W, P = W[1:], P[1:]
        bands = max(2, int(math.ceil(ESTIMATE_BANDS * math.log10(W[-1] / W[0]))))
        which = np.minimum(np.searchsorted(np.geomspace(W[0], W[-1] * (1 + 1e-12), bands + 1), W, "right") - 1,
                           bands - 1)
        count = np.bincount(which, minlength=bands)
        keep = count > 0
        Wm = np.bincount(which, W, bands)[keep] / count[keep]
        Sm = np.bincount(which, P, bands)[keep] / count[keep]
        return Wm, Sm

    def psd(self, Omega) -> np.ndarray:
        W, S = self.estimate
        return TableSpectrum(W, np.maximum(S, 1e-300), self.name).psd(Omega)

    @property
    def coverage(self) -> tuple[float, float]:
        return 2 * math.pi / self.length, math.pi / self.dx


def read_profile(path: str | Path) -> MeasuredProfile:
    """A user's measured profile: header ``x [m], z [m]``, then increasing ``x``; resampled to its median spacing."""
    _, data = _read_two_columns(path, "profile")
    x, z = data[:, 0], data[:, 1]
    if np.any(np.diff(x) <= 0):
        raise ParameterError(f"profile {str(path)!r}: x must increase from row to row")
    dx = float(np.median(np.diff(x)))
    n = int(math.floor((x[-1] - x[0]) / dx)) + 1
    if n < 16:
        raise ParameterError(f"profile {str(path)!r} is too short: it needs at least 16 samples")
    grid = x[0] + dx * np.arange(n)
    zz = np.interp(grid, x, z)
    return MeasuredProfile(dx, zz - zz.mean(), Path(path).name)


@dataclass
class ProfileSample:
    """One rail profile on a uniform grid: ``z`` and its slope ``dz`` at ``x = k dx`` (periodic over ``length``)."""

    dx: float  # [m]
    z: np.ndarray  # [m]
    dz: np.ndarray  # dz/dx [-]
    seed: int | None  # None for a measured profile
    source: str

    @property
    def length(self) -> float:
        return self.dx * self.z.size

    @property
    def x(self) -> np.ndarray:
        return self.dx * np.arange(self.z.size)

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.z**2)))

    def at(self, x) -> tuple[np.ndarray, np.ndarray]:
        """``(z, dz/dx)`` at positions ``x`` [m] (linear interpolation, periodic)."""
        xx = np.mod(np.asarray(x, dtype=float), self.length)
        grid = self.dx * np.arange(self.z.size + 1)
        return (np.interp(xx, grid, np.append(self.z, self.z[0])),
                np.interp(xx, grid, np.append(self.dz, self.dz[0])))


@dataclass(frozen=True)
class Irregularity:
    """A source, a level factor and a band: the irregularity one ride run applies."""

    spectrum: Spectrum
    params: IrregularityParams = IrregularityParams()

    @property
    def name(self) -> str:
        return self.spectrum.name

    @property
    def band(self) -> tuple[float, float]:
        """``(Omega_min, Omega_max)`` [rad/m] applied: the band, within what the source covers."""
        lo, hi = self.params.band
        c0, c1 = self.spectrum.coverage
        return max(lo, c0), min(hi, c1)

    @property
    def clipped(self) -> bool:
        """Whether the source does not cover the whole band (a table or a profile too short or too coarse)."""
        return self.band != self.params.band

    def psd(self, Omega) -> np.ndarray:
        """``level^2 S(Omega)`` inside the band, 0 outside [m^2/(rad/m)]."""
        W = np.asarray(Omega, dtype=float)
        lo, hi = self.band
        inside = (W >= lo) & (W <= hi)
        out = np.zeros(W.shape)
        if np.any(inside):
            out[inside] = self.params.level**2 * self.spectrum.psd(W[inside])
        return out

    def temporal_psd(self, omega, v: float) -> np.ndarray:
        """The PSD of ``z_r(v t)`` in ``omega`` [rad/s]: ``S(omega / v) / v`` [m^2/(rad/s)]."""
        v = positive_number(v, "v", "m/s")
        return self.psd(np.asarray(omega, dtype=float) / v) / v

    def grid(self, n: int = 2000) -> np.ndarray:
        """Log-spaced ``Omega`` over the band [rad/m] (the quadrature grid of the spectral method)."""
        lo, hi = self.band
        return np.geomspace(lo, hi, int(n)) if hi > lo else np.array([lo])

    def variance(self) -> float:
        """``integral S dOmega`` over the band [m^2] (trapezoidal rule in ``log Omega`` on 4000 points)."""
        W = self.grid(4000)
        if W.size < 2:
            return 0.0
        return float(np.trapezoid(self.psd(W) * W, np.log(W)))

    def rms(self) -> float:
        """The profile's RMS in the band [m]."""
        return math.sqrt(self.variance())

    def sample(self, length: float, seed: int = 0, *, dx: float | None = None, repeat: bool = False
               ) -> ProfileSample:
        """A seeded sample over ``length`` [m] (spectral representation, random phases), or the measured profile
        (``repeat``: a run may be longer than it, the band-passed profile then repeats)."""
        if isinstance(self.spectrum, MeasuredProfile):
            return self._measured(None if repeat else length)
        length = positive_number(length, "length", "m")
        lo, hi = self.band
        from scipy.fft import next_fast_len

        dx = dx or 2 * math.pi / hi / SAMPLES_PER_WAVELENGTH
        n = next_fast_len(int(2 * math.ceil(length / dx / 2)), real=True)
        n += n % 2
        if n > MAX_SAMPLE_POINTS:
            raise ParameterError(f"a {length:g} m sample with wavelengths down to {2 * math.pi / hi:g} m needs "
                                 f"{n} points (at most {MAX_SAMPLE_POINTS}): shorten it or raise lambda_min")
        dx = length / n
        dW = 2 * math.pi / length
        k = np.arange(n // 2 + 1)
        W = k * dW
        amp = np.sqrt(2.0 * self._bin_variances(W, dW))
        amp[0] = amp[-1] = 0.0
        rng = np.random.default_rng(int(seed))
        phase = rng.uniform(0.0, 2 * math.pi, k.size)
        X = 0.5 * n * amp * np.exp(1j * phase)
        return ProfileSample(dx, np.fft.irfft(X, n), np.fft.irfft(1j * W * X, n), int(seed), self.name)

    def _bin_variances(self, W: np.ndarray, dW: float) -> np.ndarray:
        """The band's variance in each frequency bin ``[W_k - dW/2, W_k + dW/2]`` (Simpson's rule on the bin's
        part inside the band), so that a sample of any length carries the band's variance."""
        lo, hi = self.band
        a, b = np.clip(W - 0.5 * dW, lo, hi), np.clip(W + 0.5 * dW, lo, hi)
        width = b - a
        out = np.zeros(W.shape)
        inside = width > 0
        a, b, width = a[inside], b[inside], width[inside]
        out[inside] = width / 6.0 * (self.psd(a) + 4.0 * self.psd(0.5 * (a + b)) + self.psd(b))
        return out

    def _measured(self, length: float) -> ProfileSample:
        """The measured profile, band-passed to the band (FFT), periodic over its own length."""
        prof = self.spectrum
        if length is not None and length > prof.length * (1 + 1e-9):
            raise ParameterError(f"the measured profile {prof.name!r} is {prof.length:.4g} m long: a run over "
                                 f"{length:g} m would need more of it")
        n = prof.z.size
        W = 2 * math.pi * np.fft.rfftfreq(n, prof.dx)
        lo, hi = self.band
        X = np.fft.rfft(prof.z) * ((W >= lo) & (W <= hi)) * self.params.level
        return ProfileSample(prof.dx, np.fft.irfft(X, n), np.fft.irfft(1j * W * X, n), None, prof.name)


def irregularity(spectrum: str = "german-low", *, level: float = 1.0, lambda_min: float = 1.0,
                 lambda_max: float = 100.0, profile: str | Path | None = None) -> Irregularity:
    """An :class:`Irregularity` from names: ``spectrum`` is ``german-low``, ``german-high`` or a PSD table's
    file; ``profile`` (a measured profile's file) replaces the spectrum when given."""
    p = IrregularityParams().replace(level=level, lambda_min=lambda_min, lambda_max=lambda_max)
    if profile is not None:
        return Irregularity(read_profile(profile), p)
    if spectrum in SPECTRA:
        return Irregularity(german(spectrum), p)
    if not Path(str(spectrum)).suffix:
        raise ParameterError(f"unknown spectrum {spectrum!r} (choose one of {', '.join(SPECTRA)} or a CSV file)")
    return Irregularity(read_psd_table(spectrum), p)


__all__ = [
    "GERMAN_SOURCE", "SPECTRA", "GermanConstants", "IrregularityParams", "Spectrum", "GermanSpectrum", "german",
    "TableSpectrum", "read_psd_table", "MeasuredProfile", "read_profile", "ProfileSample", "Irregularity",
    "rail_offsets", "irregularity",
]
