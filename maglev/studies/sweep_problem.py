"""Parameter continuation of a scaled harmonic-balance residual (shared by Study A and Study C).

A parameter sweep at fixed ``omega`` continues ``R(a; p) = 0`` in one model
parameter ``p = lam * scale``. The model supplies how to build its scaled HB
problem for a parameter set (``build(params)``, an object with ``res``
(:class:`maglev.hb.residual.HBResidual`), ``xs`` (per-unknown scales) and
``F_ref`` (force scale)); this class caches those problems and gives
:func:`maglev.continuation.continue_curve` the scaled residual with its
Jacobians. The derivative in ``lam`` is a forward difference (the parameters
enter the model's matrices and force, not the HB residual itself).
"""

from __future__ import annotations

import numpy as np

from ..errors import MaglevError

CACHE = 8  # HB problems kept (the corrector asks for lam and lam + dl, a few steps at a time)


class ScaledSweep:
    """``fun(y, lam) -> (R, dR/dy, dR/dlam)`` of the scaled HB residual at fixed ``omega``."""

    def __init__(self, base, name: str, scale: float, omega: float, ref) -> None:
        self.base, self.name, self.scale, self.omega, self.ref = base, name, scale, omega, ref
        self._cache: dict[float, object] = {}

    def build(self, params):  # pragma: no cover - every study overrides it
        raise NotImplementedError

    def hb(self, lam: float):
        hb = self._cache.get(lam)
        if hb is None:
            if len(self._cache) > CACHE:
                self._cache.clear()
            hb = self._cache[lam] = self.build(self.base.replace(**{self.name: lam * self.scale}))
        return hb

    def fun(self, y: np.ndarray, lam: float):
        ref = self.ref
        a = y * ref.xs
        try:
            R, J, _ = self.hb(lam).res.evaluate(a, self.omega)
            dl = 1e-6 * max(1.0, abs(lam))
            R2 = self.hb(lam + dl).res.evaluate(a, self.omega, jacobian=False)
        except MaglevError:  # a parameter value without an equilibrium: no residual there
            n = y.size
            return np.full(n, np.nan), np.full((n, n), np.nan), np.full(n, np.nan)
        inv = 1.0 / ref.F_ref
        return R * inv, J * (ref.xs * inv), (R2 - R) / dl * inv
