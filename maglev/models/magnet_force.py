"""The electromagnet's force under PD current control, in four models.

With gap ``delta0 + s`` and current ``I0 + i``, ``i = kp s + kd s'``, the
attractive force is ``F = G (I0 + i)^2 / (delta0 + s)^2`` with
``G = mu0 A N^2 / 4``. The models of ``dF = F - F0``:

- ``linear``: ``mu1 s + mu2 s'`` (the paper's linear model);
- ``taylor3``: the third-order expansion, paper eq. 6/7 (``mu1..mu8``);
- ``exact``: the rational force itself (defined for ``delta0 + s > 0``);
- ``bounded``: a physical magnet (:class:`Limits`): the exact force with the
  coil current clipped to ``0 <= I0 + i <= i_max`` and evaluated at
  ``max(gap, skid_gap)``, plus a stiff rail contact below ``skid_gap``
  (``k_contact (skid_gap - gap) - c_contact min(s', 0)``, pushing the magnet
  away from the rail) and a set-down contact of the same law beyond
  ``gap_max`` (``k_contact (gap - gap_max) + c_contact max(s', 0)``). It is
  continuous with a piecewise Jacobian and equals ``exact`` wherever nothing
  clips or touches. ``dF`` of this model includes the contact forces.

The HB and time-integration code treat ``mu1 s + mu2 s'`` as part of the
linear system and ask this module only for the remainder
``g = dF - mu1 s - mu2 s'`` and its partial derivatives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

FORCE_MODELS = ("linear", "taylor3", "exact", "bounded")
PHASES = ("current_zero", "saturated", "rail_contact", "set_down")  # keys of MagnetForce.fractions


@dataclass(frozen=True)
class Limits:
    """What bounds a real magnet (the ``bounded`` model): amplifier, skids, set-down (SI)."""

    i_max: float  # largest coil current [A]
    skid_gap: float  # gap at which the magnet meets the rail [m]
    gap_max: float  # gap at which the vehicle sets down [m]
    k_contact: float  # contact stiffness [N/m]
    c_contact: float  # contact damping [N s/m]


def check_force_model(force: str) -> str:
    if force not in FORCE_MODELS:
        raise ParameterError(f"unknown force model {force!r} (choose one of {', '.join(FORCE_MODELS)})")
    return force


@dataclass(frozen=True)
class MagnetForce:
    """Force model ``kind`` for equilibrium current ``I0``, gap ``delta0`` and gains."""

    kind: str
    G: float  # mu0 A N^2 / 4  [N m^2 / A^2]
    I0: float  # [A]
    delta0: float  # [m]
    kp: float  # [A/m]
    kd: float  # [A s/m]
    mu: tuple  # (mu1..mu8)
    limits: Limits | None = None  # required by ``bounded``

    def __post_init__(self):
        check_force_model(self.kind)
        if self.kind == "bounded" and self.limits is None:
            raise ParameterError("the bounded force model needs its limits (i_max, skid_gap, gap_max, contact)")
        m1, m2, m3, m4, m5, m6, m7, m8 = self.mu
        # rows g, dg/ds, dg/dv of the taylor3 remainder over the monomials s, v, s^2, s v, v^2, s^3, s^2 v, v^2 s
        P = np.array([
            [0.0, 0.0, m3, m4, m5, m6, m7, m8],
            [2 * m3, m4, 3 * m6, 2 * m7, m8, 0.0, 0.0, 0.0],
            [m4, 2 * m5, m7, 2 * m8, 0.0, 0.0, 0.0, 0.0],
        ])
        object.__setattr__(self, "_poly", P)

    @property
    def F0(self) -> float:
        return self.G * self.I0**2 / self.delta0**2

    @property
    def degree(self) -> int | None:
        """Polynomial degree of the nonlinear remainder (``None`` if not polynomial)."""
        return {"linear": 1, "taylor3": 3, "exact": None, "bounded": None}[self.kind]

    @property
    def smooth(self) -> bool:
        """False for the ``bounded`` model (piecewise: its AFT needs more samples)."""
        return self.kind != "bounded"

    @property
    def is_linear(self) -> bool:
        return self.kind == "linear"

    def control_current(self, s, v):
        """The controller's current change ``i = kp s + kd s'`` [A] (the only place the PD law is written)."""
        return self.kp * np.asarray(s) + self.kd * np.asarray(v)

    def current(self, s, v):
        """Total coil current ``I0 + kp s + kd s'`` [A] (clipped to ``[0, i_max]`` by ``bounded``)."""
        u = self.I0 + self.control_current(s, v)
        if self.kind == "bounded":
            return np.clip(u, 0.0, self.limits.i_max)
        return u

    def current_reverses(self, s, v) -> bool:
        """Whether the coil current ``I0 + i`` becomes negative somewhere on the samples ``s, s'``."""
        return bool(np.min(self.current(s, v)) < 0)

    def fractions(self, s, v) -> dict[str, float]:
        """Shares of the samples ``s, s'`` (of a period) with the current at zero or saturated, in rail
        contact or set down (the :data:`PHASES`); the current shares use the PD demand, so a model
        that does not clip reports how often it would have to."""
        s = np.asarray(s, dtype=float)
        if s.size == 0:
            return dict.fromkeys(PHASES, 0.0)
        u = self.I0 + self.control_current(s, v)
        gap = self.delta0 + s
        L = self.limits
        i_max = L.i_max if L else math.inf
        return {
            "current_zero": float(np.mean(u <= 0.0)),
            "saturated": float(np.mean(u >= i_max)),
            "rail_contact": float(np.mean(gap < L.skid_gap)) if L else 0.0,
            "set_down": float(np.mean(gap > L.gap_max)) if L else 0.0,
        }

    def exact_delta(self, s, v):
        """``F - F0`` of the rational force [N] (NaN where the gap is closed; the current is not clipped)."""
        s = np.asarray(s, dtype=float)
        w = self.delta0 + s
        u = self.I0 + self.control_current(s, v)
        with np.errstate(divide="ignore", invalid="ignore"):
            F = np.where(w > 0, self.G * u * u / (w * w), np.nan)
        return F - self.F0

    def taylor_delta(self, s, v):
        """``F - F0`` of the third-order expansion [N] (paper eq. 6/7)."""
        s = np.asarray(s, dtype=float)
        v = np.asarray(v, dtype=float)
        m1, m2, m3, m4, m5, m6, m7, m8 = self.mu
        return m1 * s + m2 * v + (s * s) * (m3 + m6 * s) + (s * v) * (m4 + m7 * s) + (v * v) * (m5 + m8 * s)

    def taylor_error(self, s, v) -> float:
        """``max |dF_taylor - dF_exact| / max |dF_exact|`` on the samples ``s, s'`` (inf if the gap closes)."""
        s = np.asarray(s, dtype=float)
        v = np.asarray(v, dtype=float)
        return self._taylor_error(s, v, self.current(s, v)) if s.size else 0.0

    def _taylor_error(self, s: np.ndarray, v: np.ndarray, u: np.ndarray) -> float:
        if s.min() <= -self.delta0:
            return math.inf
        w = self.delta0 + s
        ex = self.G * (u / w) ** 2 - self.F0  # the rational force; the gap is open on every sample
        den = float(np.abs(ex).max())
        return float(np.abs(self.taylor_delta(s, v) - ex).max() / den) if den > 0 else 0.0

    def orbit_checks(self, s: np.ndarray, v: np.ndarray) -> tuple[float, bool, float | None]:
        """On samples of an orbit: ``(max |i|, current reverses, Taylor error)`` in one pass.

        ``i = kp s + kd s'``; the Taylor error (see :meth:`taylor_error`) only for ``taylor3``, else ``None``.
        """
        i = self.kp * s + self.kd * v
        u = self.I0 + i
        if self.kind == "bounded":
            ub = np.clip(u, 0.0, self.limits.i_max)
            return float(np.abs(ub - self.I0).max()), False, None
        terr = self._taylor_error(s, v, u) if self.kind == "taylor3" else None
        return float(np.abs(i).max()), bool(u.min() < 0), terr

    def delta(self, s, v):
        """``F - F0`` of this model [N]."""
        if self.kind == "linear":
            m = self.mu
            return m[0] * np.asarray(s, dtype=float) + m[1] * np.asarray(v, dtype=float)
        if self.kind == "taylor3":
            return self.taylor_delta(s, v)
        if self.kind == "bounded":
            return self._bounded(np.asarray(s, dtype=float), np.asarray(v, dtype=float))[0]
        return self.exact_delta(s, v)

    def total(self, s, v):
        """Total force ``F0 + dF`` of this model [N]."""
        return self.F0 + self.delta(s, v)

    def remainder(self, s: np.ndarray, v: np.ndarray):
        """``g = dF - mu1 s - mu2 s'`` and ``dg/ds``, ``dg/dv`` (arrays like ``s``)."""
        m1, m2, m3, m4, m5, m6, m7, m8 = self.mu
        if self.kind == "linear":
            z = np.zeros_like(s)
            return z, z, z
        if self.kind == "taylor3":
            # g = m3 s^2 + m4 s v + m5 v^2 + m6 s^3 + m7 s^2 v + m8 v^2 s and its partials, as one product
            s = np.asarray(s, dtype=float)
            v = np.asarray(v, dtype=float)
            if s.ndim == 0 or s.shape != v.shape:
                s0, v0 = np.broadcast_arrays(s, v)
                g, gs, gv = self.remainder(np.array(s0, ndmin=1), np.array(v0, ndmin=1))
                shape = s0.shape
                return g.reshape(shape), gs.reshape(shape), gv.reshape(shape)
            mon = np.empty((8,) + s.shape)
            mon[0], mon[1] = s, v
            np.multiply(s, s, out=mon[2])
            np.multiply(s, v, out=mon[3])
            np.multiply(v, v, out=mon[4])
            np.multiply(mon[2], s, out=mon[5])
            np.multiply(mon[2], v, out=mon[6])
            np.multiply(mon[4], s, out=mon[7])
            out = np.tensordot(self._poly, mon, axes=(1, 0)) if s.ndim != 1 else self._poly @ mon
            return out[0], out[1], out[2]
        if self.kind == "bounded":
            s = np.asarray(s, dtype=float)
            v = np.asarray(v, dtype=float)
            if s.shape == (1,) and v.shape == (1,):  # time integration: one state at a time, in plain floats
                x, y = float(s[0]), float(v[0])
                dF, dFs, dFv = self._bounded_scalar(x, y)
                return np.array([dF - m1 * x - m2 * y]), np.array([dFs - m1]), np.array([dFv - m2])
            dF, dFs, dFv = self._bounded(s, v)
            return dF - m1 * s - m2 * v, dFs - m1, dFv - m2
        w = self.delta0 + s
        u = self.current(s, v)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(w > 0, 1.0 / w, np.nan)
        inv2 = inv * inv
        F = self.G * u * u * inv2
        g = F - self.F0 - m1 * s - m2 * v
        gs = 2 * self.G * u * inv2 * (self.kp - u * inv) - m1
        gv = 2 * self.G * u * inv2 * self.kd - m2
        return g, gs, gv

    def _bounded(self, s: np.ndarray, v: np.ndarray):
        """``dF`` of the bounded model and its partials ``d/ds``, ``d/ds'`` (piecewise; see the module doc)."""
        L = self.limits
        gap = self.delta0 + s
        demand = self.I0 + self.kp * s + self.kd * v
        u = np.clip(demand, 0.0, L.i_max)
        free = (demand > 0.0) & (demand < L.i_max)  # the current follows the PD law
        away = gap > L.skid_gap  # the magnetic force sees the true gap
        inv = 1.0 / np.maximum(gap, L.skid_gap)
        Gu = self.G * u * inv * inv
        F = Gu * u
        dFs = 2.0 * Gu * np.where(free, self.kp, 0.0) - 2.0 * F * inv * away
        dFv = 2.0 * Gu * np.where(free, self.kd, 0.0)
        pen = L.skid_gap - gap  # rail contact: pushes the magnet away from the rail (+s), damped on approach
        rail = pen > 0.0
        closing = rail & (v < 0.0)
        over = gap - L.gap_max  # set-down: holds the magnet from dropping further (-s), damped while opening
        down = over > 0.0
        opening = down & (v > 0.0)
        k, c = L.k_contact, L.c_contact
        dF = (F - self.F0 - np.where(rail, k * pen, 0.0) + np.where(closing, c * v, 0.0)
              + np.where(down, k * over, 0.0) + np.where(opening, c * v, 0.0))
        dFs = dFs + k * (rail | down)
        dFv = dFv + c * (closing | opening)
        return dF, dFs, dFv

    def _bounded_scalar(self, s: float, v: float) -> tuple[float, float, float]:
        """:meth:`_bounded` for one state (the same law, without array overhead)."""
        L = self.limits
        gap = self.delta0 + s
        demand = self.I0 + self.kp * s + self.kd * v
        u = min(max(demand, 0.0), L.i_max)
        free = 0.0 < demand < L.i_max
        inv = 1.0 / max(gap, L.skid_gap)
        Gu = self.G * u * inv * inv
        F = Gu * u
        dF = F - self.F0
        dFs = (2.0 * Gu * self.kp if free else 0.0) - (2.0 * F * inv if gap > L.skid_gap else 0.0)
        dFv = 2.0 * Gu * self.kd if free else 0.0
        k, c = L.k_contact, L.c_contact
        if gap < L.skid_gap:
            dF -= k * (L.skid_gap - gap)
            dFs += k
            if v < 0.0:
                dF += c * v
                dFv += c
        elif gap > L.gap_max:
            dF += k * (gap - L.gap_max)
            dFs += k
            if v > 0.0:
                dF += c * v
                dFv += c
        return dF, dFs, dFv
