"""The systems a boundary of the forced periodic orbit is continued on, by harmonic balance.

:class:`TwoParameters` is an orbit model's harmonic-balance residual ``R(a, lam1, lam2)`` in two parameters:
P1 (the frequency, ``lam1 = ln(omega / OMEGA_REF)``, or a parameter at a fixed frequency, ``lam1 = value /
scale``) and P2 (``lam2 = value / scale``), with the model rebuilt at each parameter value (a few kept).

:class:`FoldSystem` is the *extended system* of a fold of the orbit in P1 (a saddle-node of cycles),
continued in P2: unknowns ``(a, lam1, v)``, equations ``R = 0``, ``J v = 0`` and ``|v|^2 = 1`` with ``J =
dR/da`` in the continuation's scaled unknowns and residual. It is a plain function of its unknowns (no
border vectors to update between steps); its Jacobian needs ``J``'s derivative along ``v``, which is one
pair of Jacobian evaluations (``d(J v)/da_k`` is ``J``'s column ``k`` differentiated along ``v``).

:class:`MonodromySystem` is the *minimally augmented* system of a period doubling or a Neimark-Sacker point:
unknowns ``(a, lam1)``, equations ``R = 0`` and one scalar test function of the orbit's Floquet multipliers
(the harmonic-balance orbit's Magnus monodromy on the fine grid its stability is judged on near the unit
circle), whose derivatives are forward differences (one monodromy per coefficient: these curves cost
about a second per point, a fold curve a few milliseconds).
"""

from __future__ import annotations

import math

import numpy as np

from ..continuation import Scaling
from ..errors import MaglevError
from ..hb.stability import REFINE_STEPS, monodromy_matrix
from ..periodic.families import OMEGA_REF
from ..periodic.hb import HarmonicBalance
from ..periodic.model import OrbitModel
from ..periodic.shooting import Shooting

CACHE = 12  # harmonic-balance methods kept (the base point and its finite-difference neighbours)
EPS_V = 1e-5  # scaled step of the central difference of J along v
EPS_LAM = 1e-7  # step of the forward differences in lam1, lam2
EPS_A = 1e-7  # scaled step of the forward differences of a test function in the coefficients


class TwoParameters:
    """Harmonic balance of ``model`` with ``harmonics`` harmonics (or, with ``method = "shooting"``, single
    shooting with its saltation monodromy, the section at ``tau0``) in P1 (``"f"`` or a parameter; then the
    frequency ``f`` [Hz] is fixed) and P2 (a parameter)."""

    def __init__(self, model: OrbitModel, p1: str, p2: str, harmonics: int, f: float | None = None, *,
                 method: str = "hb", tau0: float = 0.0):
        self.model, self.p1, self.p2, self.H = model, p1, p2, int(harmonics)
        self.kind, self.tau0 = method, float(tau0)
        self.frequency = p1 == "f"
        self.scale1 = 1.0 if self.frequency else float(model.sweep_scales[p1])
        self.scale2 = float(model.sweep_scales[p2])
        self.omega_fixed = None if self.frequency else 2 * math.pi * float(f)
        self._methods: dict[tuple, HarmonicBalance | Shooting] = {}
        ref = self._make(model)
        self.size = ref.size
        self._scaling = ref.scaling()

    def set_section(self, tau0: float) -> None:
        """Shooting's section (the phase its period starts at) for the curves traced from now on."""
        if float(tau0) != self.tau0:
            self.tau0 = float(tau0)
            self._methods.clear()

    def _make(self, model: OrbitModel):
        if self.kind == "shooting":
            return Shooting(model, 1, tau0=self.tau0, reported_harmonics=self.H)
        return HarmonicBalance(model, self.H)

    # --- the parameters ------------------------------------------------------------------------------
    def lam1(self, v: float) -> float:
        return math.log(2 * math.pi * v / OMEGA_REF) if self.frequency else v / self.scale1

    def value1(self, lam1: float) -> float:
        return OMEGA_REF * math.exp(lam1) / (2 * math.pi) if self.frequency else lam1 * self.scale1

    def lam2(self, v: float) -> float:
        return v / self.scale2

    def value2(self, lam2: float) -> float:
        return lam2 * self.scale2

    def omega(self, lam1: float) -> float:
        return OMEGA_REF * math.exp(lam1) if self.frequency else self.omega_fixed

    def scaling(self) -> Scaling:
        """The orbit's scaling (the model's at the start: one scaling for the whole curve)."""
        return self._scaling

    def method(self, lam1: float, lam2: float) -> HarmonicBalance | Shooting:
        """The method on the model at these parameter values (raises the model's error for a value it
        refuses)."""
        key = (None if self.frequency else lam1, lam2)
        m = self._methods.get(key)
        if m is None:
            if len(self._methods) >= CACHE:
                self._methods.clear()
            changes = {self.p2: self.value2(lam2)}
            if not self.frequency:
                changes[self.p1] = self.value1(lam1)
            m = self._methods[key] = self._make(self.model.replace(**changes))
        return m

    def model_at(self, lam1: float, lam2: float) -> OrbitModel:
        return self.method(lam1, lam2).model

    # --- the residual and its derivatives ------------------------------------------------------------
    def residual(self, a: np.ndarray, lam1: float, lam2: float, jacobian: bool = True):
        """``R`` [N] (and ``dR/da``) at the coefficients ``a``."""
        out = self.method(lam1, lam2).evaluate(a, self.omega(lam1), jacobian=jacobian)
        return out[:2] if jacobian else out

    def first_derivatives(self, a: np.ndarray, lam1: float, lam2: float):
        """``R, dR/da, dR/dlam1`` (no model at another P2 needed)."""
        m = self.method(lam1, lam2)
        w = self.omega(lam1)
        R, J, Jw = m.evaluate(a, w)
        if self.frequency:
            return R, J, Jw * w
        d1 = EPS_LAM * max(1.0, abs(lam1))
        return R, J, (self.method(lam1 + d1, lam2).evaluate(a, w, jacobian=False) - R) / d1

    def derivatives(self, a: np.ndarray, lam1: float, lam2: float):
        """``R, dR/da, dR/dlam1, dR/dlam2`` and the Jacobians at ``lam1 + d1`` and ``lam2 + d2`` with the steps
        ``(d1, d2)`` (for the derivatives of ``J`` in the parameters)."""
        m = self.method(lam1, lam2)
        w = self.omega(lam1)
        R, J, Jw = m.evaluate(a, w)
        d1 = EPS_LAM * max(1.0, abs(lam1))
        if self.frequency:
            R1, J1, _ = m.evaluate(a, self.omega(lam1 + d1))
            Rl1 = Jw * w
        else:
            R1, J1, _ = self.method(lam1 + d1, lam2).evaluate(a, w)
            Rl1 = (R1 - R) / d1
        d2 = EPS_LAM * max(1.0, abs(lam2))
        R2, J2, _ = self.method(lam1, lam2 + d2).evaluate(a, w)
        return R, J, Rl1, (R2 - R) / d2, (J1, d1), (J2, d2)

    def jacobian_along(self, a: np.ndarray, lam1: float, lam2: float, direction: np.ndarray,
                       eps: float = EPS_V) -> np.ndarray:
        """``d J / d eps`` of ``J(a + eps direction)`` (physical ``direction``), by central differences."""
        m = self.method(lam1, lam2)
        w = self.omega(lam1)
        Jp = m.evaluate(a + eps * direction, w)[1]
        Jm = m.evaluate(a - eps * direction, w)[1]
        return (Jp - Jm) / (2 * eps)

    def multipliers(self, a: np.ndarray, lam1: float, lam2: float, steps: int = REFINE_STEPS) -> np.ndarray | None:
        """The orbit's Floquet multipliers from its Magnus monodromy (``steps`` steps; by shooting: its monodromy
        with the saltation matrices), or None."""
        m = self.method(lam1, lam2)
        if self.kind == "shooting":
            J = m.evaluate(a, self.omega(lam1))[1]
            phi = m._monodromy(J, self.omega(lam1)) if np.all(np.isfinite(J)) else None
        else:
            phi = monodromy_matrix(m.res, a, self.omega(lam1), steps, cache=m.stability_cache)
        if phi is None or not np.all(np.isfinite(phi)):
            return None
        return np.linalg.eigvals(phi)


def _nan(n: int, m: int | None = None):
    m = n if m is None else m
    return np.full(n, np.nan), np.full((n, m), np.nan), np.full(n, np.nan)


class _OrbitSystem:
    """What every system on the orbit holds: the two-parameter harmonic balance, the number of coefficients
    ``N`` and their scales (``su`` of the unknowns, ``sr`` of the residual rows, one entry each)."""

    def __init__(self, tp: TwoParameters):
        self.tp = tp
        sc = tp.scaling()
        self.N = tp.size
        self.su = np.broadcast_to(np.asarray(sc.unknowns, dtype=float), (self.N,)).copy()
        self.sr = np.broadcast_to(np.asarray(sc.residual, dtype=float), (self.N,)).copy()


class FoldSystem(_OrbitSystem):
    """The extended system of a fold in P1, continued in P2 (see the module doc); ``fun(y, lam2)`` with
    ``y = (a [physical], lam1, v [scaled])``."""

    kind = "fold"

    @property
    def size(self) -> int:
        return 2 * self.N + 1

    def scaling(self) -> Scaling:
        N = self.N
        return Scaling(np.concatenate([self.su, [1.0], np.ones(N)]), np.concatenate([self.sr, np.ones(N + 1)]))

    def split(self, y: np.ndarray):
        N = self.N
        return y[:N], float(y[N]), y[N + 1:]

    def start(self, a: np.ndarray, lam1: float, lam2: float) -> np.ndarray:
        """Unknowns at a point near a fold: ``v`` the right singular vector of the smallest singular value."""
        J = self.tp.residual(a, lam1, lam2)[1]
        Js = J * self.su[None, :] / self.sr[:, None]
        v = np.linalg.svd(Js)[2][-1]
        return np.concatenate([a, [lam1], v])

    def fun(self, y: np.ndarray, lam2: float):
        N = self.N
        a, lam1, v = self.split(y)
        try:
            R, J, Rl1, Rl2, (J1, d1), (J2, d2) = self.tp.derivatives(a, lam1, lam2)
            DvJ = self.tp.jacobian_along(a, lam1, lam2, self.su * v)
        except MaglevError:  # a parameter value the model refuses
            return _nan(2 * N + 1)
        sv = self.su * v
        Jv = (J @ sv) / self.sr
        F = np.concatenate([R, Jv, [0.5 * (float(v @ v) - 1.0)]])
        D = np.zeros((2 * N + 1, 2 * N + 1))
        D[:N, :N] = J
        D[:N, N] = Rl1
        D[N:2 * N, :N] = DvJ / self.sr[:, None]
        D[N:2 * N, N] = ((J1 @ sv) / self.sr - Jv) / d1
        D[N:2 * N, N + 1:] = J * self.su[None, :] / self.sr[:, None]
        D[2 * N, N + 1:] = v
        Fl = np.concatenate([Rl2, ((J2 @ sv) / self.sr - Jv) / d2, [0.0]])
        return F, D, Fl

    # --- what the fold's normal form says (for the codimension-two points) ----------------------------
    def coefficients(self, y: np.ndarray, lam2: float, w_prev: np.ndarray | None = None):
        """``(c, b, w)`` at a fold point: ``c = w . D_vv R`` (the fold's quadratic coefficient: zero at a cusp),
        ``b = w . dR/dlam1`` (zero where the fold curve turns in P2 without a cusp: the frequency curve there
        has a singular point), both scaled, with ``w`` the left null vector oriented like ``w_prev``."""
        a, lam1, v = self.split(y)
        _, J, Rl1 = self.tp.first_derivatives(a, lam1, lam2)
        Js = J * self.su[None, :] / self.sr[:, None]
        w = np.linalg.svd(Js)[0][:, -1]
        if w_prev is not None and float(w @ w_prev) < 0:
            w = -w
        DvJ = self.tp.jacobian_along(a, lam1, lam2, self.su * v) * self.su[None, :] / self.sr[:, None]
        return float(w @ (DvJ @ v)), float(w @ (Rl1 / self.sr)), w


def _bounded(x: np.ndarray) -> float:
    """``prod x_k / sqrt(1 + |x_k|^2)`` (real for a conjugate-closed set): the sign and zeros of ``prod x_k``,
    smooth, without overflow for a strongly unstable orbit."""
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.real(np.prod(x / np.hypot(1.0, np.abs(x)))))


def pd_test(mu: np.ndarray) -> float:
    """``prod (1 + mu_i)``, each factor bounded (:func:`_bounded`): zero where a Floquet multiplier passes through
    -1 (real: the multipliers come in conjugate pairs)."""
    return _bounded(1.0 + np.asarray(mu, dtype=complex))


def ns_test(mu: np.ndarray) -> float:
    """``prod_{i<j} (mu_i mu_j - 1)`` (the bialternate product's determinant), each factor bounded: zero where two
    multipliers have product 1, a complex pair on the unit circle (Neimark-Sacker) or a real pair ``mu, 1/mu``
    (a neutral saddle, which :func:`ns_pair` tells apart)."""
    mu = np.asarray(mu, dtype=complex)
    i, j = np.triu_indices(mu.size, 1)
    with np.errstate(over="ignore", invalid="ignore"):
        x = mu[i] * mu[j] - 1.0
    return _bounded(x)


def ns_pair(mu: np.ndarray) -> complex | None:
    """The complex multiplier (upper half plane) nearest the unit circle, or None if none is complex."""
    c = mu[np.abs(mu.imag) > 1e-9 * np.maximum(1.0, np.abs(mu))]
    c = c[c.imag > 0]
    if c.size == 0:
        return None
    return complex(c[np.argmin(np.abs(np.abs(c) - 1.0))])


TESTS = {"pd": pd_test, "ns": ns_test}


class MonodromySystem(_OrbitSystem):
    """The minimally augmented system of a period doubling (``kind = "pd"``) or a Neimark-Sacker point
    (``"ns"``), continued in P2; ``fun(y, lam2)`` with ``y = (a [physical], lam1)``."""

    def __init__(self, tp: TwoParameters, kind: str):
        super().__init__(tp)
        self.kind, self.test = kind, TESTS[kind]

    @property
    def size(self) -> int:
        return self.N + 1

    def scaling(self) -> Scaling:
        return Scaling(np.concatenate([self.su, [1.0]]), np.concatenate([self.sr, [1.0]]))

    def split(self, y: np.ndarray):
        return y[:self.N], float(y[self.N])

    def start(self, a: np.ndarray, lam1: float, lam2: float) -> np.ndarray:
        return np.concatenate([a, [lam1]])

    def g(self, a: np.ndarray, lam1: float, lam2: float, steps: int = REFINE_STEPS) -> float:
        mu = self.tp.multipliers(a, lam1, lam2, steps)
        return math.nan if mu is None else self.test(mu)

    def fun(self, y: np.ndarray, lam2: float):
        N = self.N
        a, lam1 = self.split(y)
        try:
            R, J, Rl1, Rl2, _, _ = self.tp.derivatives(a, lam1, lam2)
            g0 = self.g(a, lam1, lam2)
            if not math.isfinite(g0):
                return _nan(N + 1)
            D = np.zeros((N + 1, N + 1))
            D[:N, :N], D[:N, N] = J, Rl1
            for k in range(N):  # forward differences of the test function in each scaled coefficient
                da = EPS_A * self.su[k]
                e = a.copy()
                e[k] += da
                D[N, k] = (self.g(e, lam1, lam2) - g0) / da
            d1 = EPS_LAM * max(1.0, abs(lam1))
            D[N, N] = (self.g(a, lam1 + d1, lam2) - g0) / d1
            d2 = EPS_LAM * max(1.0, abs(lam2))
            gl2 = (self.g(a, lam1, lam2 + d2) - g0) / d2
        except MaglevError:
            return _nan(N + 1)
        return np.concatenate([R, [g0]]), D, np.concatenate([Rl2, [gl2]])


__all__ = ["TwoParameters", "FoldSystem", "MonodromySystem", "pd_test", "ns_test", "ns_pair", "TESTS"]
