"""The scaled harmonic-balance problem of the lift model, and the validity of an orbit.

Scaling: unknowns are the Fourier coefficients divided by a per-DOF length
(the static deflection of that DOF under ``max(A0, 1 % F0)`` on the car body;
the car body moves ~60-100x more than the magnet), frequency curves continue
in ``ln(omega / OMEGA_REF)`` and the residual is divided by that force. Swept
parameters are divided by a typical magnitude (``SWEEP_SCALES``), and a
sweep's unknowns by the size of the linear response over the sweep.

Every physical quantity of an orbit (current, force, Taylor error) is asked of
the model's :class:`~maglev.models.magnet_force.MagnetForce`.
"""

from __future__ import annotations

import math

import numpy as np

from ...hb.basis import nonsmooth_samples
from ...hb.residual import HBResidual
from ...hb.stability import floquet_stability
from ...models.lift import LiftParams, lift_system
from ...models.magnet_force import MagnetForce, check_force_model
from ...parameters import harmonics_count
from ..sweep_problem import ScaledSweep
from .results import PeriodicSolution, Validity

OMEGA_REF = 2.0 * math.pi  # rad/s: frequency scale of the continuation (1 Hz)
SWEEP_SCALES = {"C_L": 1.0, "kp": 1000.0, "kd": 10.0, "A0": 1.0e4}
SWEEP_UNITS = {"C_L": "-", "kp": "A/m", "kd": "A s/m", "A0": "N"}
VALIDITY_SAMPLES = 128

FINE_SAMPLES = 1024  # the bounded model's validity grid: a contact lasting 1 % of a period spans 10 samples

_BASES: dict[tuple[int, int], np.ndarray] = {}


def _validity_basis(H: int, n: int = VALIDITY_SAMPLES) -> np.ndarray:
    """``[1, cos k tau, sin k tau]`` on ``n`` samples a period (128 unless asked), shape (n, 2H + 1)."""
    G = _BASES.get((H, n))
    if G is None:
        tau = 2 * math.pi * np.arange(n) / n
        kt = np.outer(tau, np.arange(1, H + 1))
        G = _BASES[H, n] = np.hstack([np.ones((n, 1)), np.cos(kt), np.sin(kt)])
    return G


def orbit_samples(a0: float, cos: np.ndarray, sin: np.ndarray, omega: float,
                  n: int = VALIDITY_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """``s`` and ``s'`` of one DOF's series on ``n`` samples a period, in one matrix product."""
    H = cos.shape[-1]
    k = np.arange(1, H + 1) * omega
    C = np.empty((2 * H + 1, 2))  # rows [a0, cos, sin] and [0, k sin, -k cos]
    C[0] = (a0, 0.0)
    C[1:H + 1, 0], C[H + 1:, 0] = cos, sin
    C[1:H + 1, 1], C[H + 1:, 1] = k * sin, -k * cos
    sv = _validity_basis(H, n) @ C
    return sv[:, 0], sv[:, 1]


def highest_harmonic_share(cos: np.ndarray, sin: np.ndarray) -> float:
    """``A_H / sqrt(sum_k A_k^2)`` of one DOF: the share of the highest harmonic kept (truncation indicator)."""
    amp = np.hypot(cos, sin)
    total = float(np.sqrt(np.sum(amp * amp)))
    return float(amp[-1] / total) if total > 0 and amp.size else 0.0


def assess_validity(params: LiftParams, mf: MagnetForce, a0, cos, sin, omega: float) -> Validity:
    """Validity indicators of an orbit (peak gap and current ratios, current reversal, Taylor error,
    shares of the period with the current clipped or in contact, share of the highest harmonic)."""
    s, v = orbit_samples(a0[2], cos[2], sin[2], omega, VALIDITY_SAMPLES if mf.smooth else FINE_SAMPLES)
    peak_i, rev, terr = mf.orbit_checks(s, v)
    gap = float(np.abs(s).max() / params.delta0)
    cur = peak_i / mf.I0 if mf.I0 > 0 else math.inf
    warns = []
    if mf.smooth and gap >= 1.0:
        warns.append(f"peak |s| is {gap:.2f} delta0: the orbit leaves the physical gap")
    elif mf.smooth and gap > 0.5:
        warns.append(f"peak |s| is {gap:.2f} delta0: far outside small-gap linearisation")
    if rev:
        warns.append("the coil current I0 + i becomes negative, which a real magnet cannot do")
    if terr is not None and terr > 0.1:
        warns.append(f"the third-order force differs from the exact one by {100 * min(terr, 99.99):.0f} % "
                     "on this orbit")
    return Validity(gap, cur, rev, terr, warns, fractions=mf.fractions(s, v),
                    highest_harmonic=highest_harmonic_share(cos[2], sin[2]))


class LiftHB:
    """Scaled HB problem of the lift model at fixed parameters (used by every HB function here).

    ``dof_scale`` (per DOF [m]) overrides the static-deflection scale of the unknowns.
    """

    def __init__(self, params: LiftParams, force: str, harmonics: int, n_samples: int | None = None,
                 dof_scale: np.ndarray | None = None):
        check_force_model(force)
        self.params = params
        self.force = force
        self.H = harmonics_count(harmonics)
        self.system, self.mf = lift_system(params, force)
        if n_samples is None and not self.mf.smooth:
            n_samples = nonsmooth_samples(self.H)
        self.res = HBResidual(self.system, self.H, n_samples)
        d = params.derived()
        self.F_ref = max(params.A0, 0.01 * d.F0)
        if dof_scale is None:
            static = np.abs(np.linalg.solve(self.system.K, np.array([self.F_ref, 0.0, 0.0])))
            dof_scale = np.maximum(static, 1e-12)
        self.dof_scale = np.asarray(dof_scale, dtype=float)
        self.xs = np.repeat(self.dof_scale, self.res.m)
        # |s| at which an orbit leaves the physical gap: delta0, except for the bounded model (it has contacts)
        self.gap_limit = params.delta0 if self.mf.smooth else math.inf

    def fun_omega(self, y: np.ndarray, lam: float):
        """Scaled residual with ``lam = omega / OMEGA_REF``."""
        R, J, Jw = self.res.evaluate(y * self.xs, lam * OMEGA_REF)
        inv = 1.0 / self.F_ref
        return R * inv, J * (self.xs * inv), Jw * (OMEGA_REF * inv)

    def fun_logomega(self, y: np.ndarray, lam: float):
        """Scaled residual with ``lam = ln(omega / OMEGA_REF)`` (the frequency-continuation parameter)."""
        if not -30.0 < lam < 30.0:  # a corrector that ran away: no frequency there
            n = y.size
            return np.full(n, np.nan), np.full((n, n), np.nan), np.full(n, np.nan)
        omega = OMEGA_REF * math.exp(lam)
        R, J, Jw = self.res.evaluate(y * self.xs, omega)
        inv = 1.0 / self.F_ref
        return R * inv, J * (self.xs * inv), Jw * (omega * inv)

    def _magnet_series(self, a: np.ndarray):
        c = a[self.res.sl]
        return c[0], c[1:self.H + 1], c[self.H + 1:]

    def gap_samples(self, y: np.ndarray) -> np.ndarray:
        """The gap change ``s`` on a fine grid (128 samples per period) for scaled unknowns ``y``."""
        return _validity_basis(self.H) @ (y * self.xs)[self.res.sl]  # the slice is [a0, cos, sin]

    def leaves_gap(self, y: np.ndarray) -> float | None:
        """Peak ``|s|`` [m] if the orbit of scaled unknowns ``y`` leaves the physical gap, else ``None``."""
        if not math.isfinite(self.gap_limit):
            return None
        peak = float(np.max(np.abs(self.gap_samples(y))))
        return peak if peak >= self.gap_limit else None

    def current_reverses(self, a: np.ndarray, omega: float) -> bool:
        """Whether the coil current becomes negative on the orbit of coefficients ``a`` [m] (asks the model)."""
        s, v = orbit_samples(*self._magnet_series(a), omega)
        return self.mf.current_reverses(s, v)

    def solution(self, a: np.ndarray, omega: float, *, stability: bool, residual: float,
                 converged: bool, message: str = "") -> PeriodicSolution:
        a0, cos, sin = self.res.unpack(a)
        exps = np.zeros(0, complex)
        mult = np.zeros(0, complex)
        stable = None
        if stability and converged:
            hr = floquet_stability(self.res, a, omega)
            exps, mult, stable = hr.exponents, hr.multipliers, hr.stable
        val = assess_validity(self.params, self.mf, a0, cos, sin, omega)
        return PeriodicSolution(
            f=omega / (2 * math.pi), omega=omega, harmonics=self.H, force=self.force,
            a0=np.array(a0), cos=np.array(cos), sin=np.array(sin), stable=stable,
            multipliers=mult, validity=val, residual=residual, converged=converged,
            message=message or ("converged" if converged else "not converged"),
            params=self.params, exponents=exps,
        )


class SweepProblem(ScaledSweep):
    """Residual of the lift HB at fixed omega as a function of one parameter (scaled by ``scale``).

    The unknowns are scaled by the response's size over the sweep, not by the
    static deflection: near a resonance the orbit is many times the static
    deflection, so with static scales the arclength is almost all coefficient
    change and the parameter advances by tiny steps (an A0 sweep at 1 Hz took
    ~1000 points). Per DOF, the largest coefficient of the linear response at
    the sweep's ends ``values`` (at least the static deflection) is used.
    """

    def __init__(self, params: LiftParams, name: str, force: str, H: int, omega: float, scale: float,
                 values: tuple[float, ...] = ()):
        self.force, self.H = force, H
        super().__init__(params, name, scale, omega, None)
        static = LiftHB(params, force, H)
        dof_scale = static.dof_scale.copy()
        for v in values:
            lin = np.abs(self.hb(v / scale).res.linear_solution(omega)).reshape(static.res.n, static.res.m)
            dof_scale = np.maximum(dof_scale, lin.max(axis=1))
        self.ref = LiftHB(params, force, H, dof_scale=dof_scale)

    def build(self, params: LiftParams) -> LiftHB:
        return LiftHB(params, self.force, self.H)
