"""Harmonic balance as a method of the periodic-orbit layer.

Unknowns: the Fourier coefficients ``[a0, cos 1..H, sin 1..H]`` of every DOF [m], stacked DOF by DOF
(:class:`maglev.hb.residual.HBResidual`, alternating frequency-time with its analytic Jacobian); the
residual is in N. Stability: Floquet multipliers of the variational equations about the orbit (the
Magnus monodromy of :mod:`maglev.hb.stability`, with its caches in a :class:`StabilityCache` this
object owns). A force with switching surfaces (``bounded``) is sampled finely
(:func:`maglev.hb.basis.nonsmooth_samples`): harmonic balance converges slowly in ``H`` there, which
is why the layer has shooting beside it.
"""

from __future__ import annotations

import math

import numpy as np

from ..continuation import Scaling, Settings
from ..hb.basis import evaluate_series, evaluate_series_derivative, nonsmooth_samples, pad_harmonics
from ..hb.residual import HBResidual
from ..hb.stability import StabilityCache, floquet_stability, monodromy_matrix
from ..parameters import harmonics_count
from .model import OrbitModel
from .results import PeriodicSolution
from .validity import assess, highest_harmonic_share, samples_per_period

SETTINGS = {"rtol": 1e-9, "xtol": 1e-10}  # scaled residual (of F_ref) and Newton step
_SAMPLING: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}


def _sampling(H: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``[1, cos k tau, sin k tau]`` and its ``tau``-derivative on ``n`` samples, each ``(2H + 1, n)``."""
    g = _SAMPLING.get((H, n))
    if g is None:
        tau = 2 * math.pi * np.arange(n) / n
        kt = np.outer(np.arange(1, H + 1), tau)
        k = np.arange(1, H + 1)[:, None]
        G = np.vstack([np.ones((1, n)), np.cos(kt), np.sin(kt)])
        GD = np.vstack([np.zeros((1, n)), -k * np.sin(kt), k * np.cos(kt)])
        g = _SAMPLING[H, n] = (G, GD)
    return g


class HarmonicBalance:
    """Harmonic balance with ``harmonics`` harmonics on ``model``."""

    name = "hb"
    integrates = False  # (see maglev.periodic.methods.Method)

    def __init__(self, model: OrbitModel, harmonics: int = 5, n_samples: int | None = None):
        self.model = model
        self.H = harmonics_count(harmonics)
        if n_samples is None and not model.smooth:
            n_samples = nonsmooth_samples(self.H)
        self.res = HBResidual(model.system, self.H, n_samples)
        self.stability_cache = StabilityCache(self.res)

    def compiled_corrector(self, lam_kind: int, omega_ref: float):
        """The continuation's corrector compiled around this residual (a compiled gap law), as a factory
        ``(su, sr) -> corrector`` in the continuation parameter ``lam_kind`` (:mod:`maglev.kernels.corrector`).
        """
        return lambda su, sr: self.res.corrector(lam_kind, omega_ref, su, sr)

    @property
    def size(self) -> int:
        return self.res.size

    def scaling(self, dof_scale: np.ndarray | None = None, residual: float | None = None) -> Scaling:
        """Each DOF's coefficients scaled by its ``dof_scale`` [m], the residual by ``residual`` [N]."""
        ds = self.model.dof_scale if dof_scale is None else dof_scale
        return Scaling(np.repeat(ds, self.res.m), self.model.F_ref if residual is None else residual)

    @staticmethod
    def settings(**kw) -> Settings:
        return Settings(**{**SETTINGS, **kw})

    # --- the residual --------------------------------------------------------------------------------
    def evaluate(self, a: np.ndarray, omega: float, mu: float = 1.0, jacobian: bool = True):
        """``R`` [N] (and ``dR/da``, ``dR/domega``) with the forcing scaled by ``mu``."""
        out = self.res.evaluate(a, omega, jacobian)
        if mu == 1.0:
            return out
        shift = (1.0 - mu) * self.res.F
        return (out[0] + shift, out[1], out[2]) if jacobian else out + shift

    def forcing_derivative(self, a: np.ndarray, omega: float, mu: float) -> np.ndarray:
        """``dR/dmu``: the forcing enters as ``-mu F``."""
        return -self.res.F

    # --- unknowns from and to orbits -----------------------------------------------------------------
    def guess(self, omega: float) -> np.ndarray:
        """The linear part's steady response (the nonlinear force left out)."""
        return self.res.linear_solution(omega)

    def unknowns(self, sol: PeriodicSolution) -> np.ndarray:
        """The coefficients of any orbit ``sol`` (either method), cut or padded to this ``H``."""
        cos, sin = pad_harmonics(sol.cos, sol.sin, self.H)
        return self.res.pack(sol.a0, cos, sin)

    def state(self, a: np.ndarray, omega: float, tau: float = 0.0) -> np.ndarray:
        """The state ``(q, q')`` of the orbit ``a`` at ``tau = omega t``."""
        a0, c, s = self.res.unpack(a)
        t = tau / omega
        return np.concatenate([evaluate_series(a0, c, s, omega, t)[:, 0],
                               evaluate_series_derivative(c, s, omega, t)[:, 0]])

    def samples(self, a: np.ndarray, omega: float, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``q``, ``q'`` on ``n`` samples of one period, each ``(DOFs, n)``."""
        G, GD = _sampling(self.H, n)
        A = a.reshape(self.res.n, self.res.m)
        return A @ G, omega * (A @ GD)

    def _inputs(self, a: np.ndarray, omega: float, n: int):
        q, v = self.samples(a, omega, n)
        law = self.model.law
        return law.b @ q, law.b @ v, law.cq @ q + law.cv @ v

    def peak_gap(self, a: np.ndarray, omega: float) -> float:
        """Peak ``|s|`` [m] of the orbit ``a`` (128 samples a period)."""
        return float(np.max(np.abs(self._inputs(a, omega, 128)[0])))

    def current_reverses(self, a: np.ndarray, omega: float) -> bool:
        """Whether the coil current ``I0 + i`` becomes negative on the orbit ``a`` (never for ``bounded``, nor
        for a model without a magnet)."""
        mf = self.model.magnet
        if mf is None:
            return False
        return bool(np.min(mf.current_at(self._inputs(a, omega, 128)[2])) < 0)

    def switches(self, a: np.ndarray, omega: float) -> bool:
        """Whether the orbit ``a`` crosses a switching surface of the force (always False if it has none)."""
        if self.model.smooth:
            return False
        s, sd, i = self._inputs(a, omega, samples_per_period(self.model))
        return any(x > 0 for x in self.model.magnet.shares(s, sd, i).values())

    def monodromy(self, sol: PeriodicSolution) -> np.ndarray | None:
        """The monodromy matrix of the state ``(q, q')`` from ``t = 0`` along ``sol`` (its series cut or padded
        to this ``H``); ``None`` where the stability routines give none (see :func:`monodromy_matrix`)."""
        return monodromy_matrix(self.res, self.unknowns(sol), sol.omega, cache=self.stability_cache)

    # --- the result -----------------------------------------------------------------------------------
    def solution(self, a: np.ndarray, omega: float, *, stability: bool = True, converged: bool = True,
                 message: str = "", residual: float | None = None) -> PeriodicSolution:
        """The periodic solution of coefficients ``a`` at ``omega``: residual [N] (``max |R|``, evaluated
        unless the caller has it), validity, stability."""
        model = self.model
        a0, cos, sin = self.res.unpack(a)
        if residual is None:
            with np.errstate(all="ignore"):
                R = self.evaluate(a, omega, jacobian=False)
            residual = float(np.max(np.abs(R))) if R.size else 0.0
        exps, mult, stable = np.zeros(0, complex), np.zeros(0, complex), None
        if stability and converged:
            fr = floquet_stability(self.res, a, omega, cache=self.stability_cache)
            exps, mult, stable = fr.exponents, fr.multipliers, fr.stable
        q, v = self.samples(a, omega, samples_per_period(model))
        gc, gs = model.law.b @ cos, model.law.b @ sin
        val = assess(model, q, v, highest_harmonic_share(gc, gs))
        return PeriodicSolution(
            f=omega / (2 * math.pi), omega=omega, harmonics=self.H, force=model.force, a0=np.array(a0),
            cos=np.array(cos), sin=np.array(sin), stable=stable, multipliers=mult, validity=val,
            residual=residual, converged=converged,
            message=message or ("converged" if converged else "not converged"), params=model.params,
            exponents=exps, dofs=model.dofs, method=self.name, model=model)
