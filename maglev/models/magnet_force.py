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
from ..kernels.magnet import LAW_KINDS, P_KI, P_KZ, law_samples, parameter_vector, phase_counts, taylor_error_terms
from ..kernels.switch import pick
from .system import GapLaw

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


def _flat_samples(s, i) -> tuple[np.ndarray, np.ndarray]:
    """Samples ``s`` and ``i`` (broadcast to the shape of ``s``) as contiguous 1-D float arrays (a compiled law's
    operands)."""
    s = np.asarray(s, dtype=float)
    i = np.asarray(i, dtype=float)
    if i.shape != s.shape:
        i = np.broadcast_to(i, s.shape)
    return np.ravel(s), np.ravel(i)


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
        return self.current_at(self.control_current(s, v))

    def current_at(self, i):
        """Total coil current ``I0 + i`` for a current deviation ``i`` [A] (clipped by ``bounded``)."""
        u = self.I0 + np.asarray(i, dtype=float) if np.ndim(i) else self.I0 + float(i)
        if self.kind == "bounded":
            return np.clip(u, 0.0, self.limits.i_max)
        return u

    def current_reverses(self, s, v) -> bool:
        """Whether the coil current ``I0 + i`` becomes negative somewhere on the samples ``s, s'``."""
        return bool(np.min(self.current(s, v)) < 0)

    def fractions(self, s, v) -> dict[str, float]:
        """:meth:`shares` under this PD law."""
        return self.shares(s, v, self.control_current(s, v))

    def shares(self, s, sd, i) -> dict[str, float]:
        """Shares of the samples (of a period) with the current at zero or saturated, in rail contact or set
        down (the :data:`PHASES`), for gap changes ``s`` and current deviations ``i``; the current shares use
        the controller's demand, so a model that does not clip reports how often it would have to."""
        s, i = _flat_samples(s, i)
        if s.size == 0:
            return dict.fromkeys(PHASES, 0.0)
        zero, sat, rail, down = pick(phase_counts)(self.prm, s, i)
        n, L = s.size, self.limits
        return {"current_zero": zero / n, "saturated": sat / n, "rail_contact": rail / n if L else 0.0,
                "set_down": down / n if L else 0.0}

    def delta_at(self, s, sd, i):
        """``F - F0`` of this model [N] at gap change ``s``, its rate ``sd`` and current deviation ``i``."""
        s, sd, i = (np.atleast_1d(np.asarray(x, dtype=float)) for x in np.broadcast_arrays(s, sd, i))
        g = pick(law_samples)(LAW_KINDS[self.kind], self.prm, np.ascontiguousarray(s), np.ascontiguousarray(sd),
                        np.ascontiguousarray(i))[0]
        Ki, Kz = self._linear_coefficients()
        return g + Ki * i - Kz * s

    def taylor_error_at(self, s, i) -> float:
        """``max |dF_taylor - dF_exact| / max |dF_exact|`` at gap changes ``s`` and current deviations ``i``."""
        s, i = _flat_samples(s, i)
        if not s.size:
            return 0.0
        if s.min() <= -self.delta0:
            return math.inf
        num, den = pick(taylor_error_terms)(self.prm, s, i)
        return float(num / den) if den > 0 else 0.0

    def _linear_coefficients(self) -> tuple[float, float]:
        """``(Ki, Kz)`` of the linear part ``Ki i - Kz s``."""
        prm = self.prm
        return float(prm[P_KI]), float(prm[P_KZ])

    @property
    def prm(self) -> np.ndarray:
        """The compiled law's parameter vector (:mod:`maglev.kernels.magnet`)."""
        L = self.limits
        if L is None:
            return parameter_vector(G=self.G, I0=self.I0, delta0=self.delta0)
        return parameter_vector(G=self.G, I0=self.I0, delta0=self.delta0, i_max=L.i_max, skid_gap=L.skid_gap,
                                gap_max=L.gap_max, k_contact=L.k_contact, c_contact=L.c_contact)

    def law(self, b: np.ndarray, cq: np.ndarray | None = None, cv: np.ndarray | None = None) -> GapLaw:
        """This force as the compiled law on the gap ``s = b.q`` with current ``i = cq.q + cv.q'``
        (default: this PD law, ``cq = kp b``, ``cv = kd b``)."""
        b = np.asarray(b, dtype=float)
        cq = self.kp * b if cq is None else np.asarray(cq, dtype=float)
        cv = self.kd * b if cv is None else np.asarray(cv, dtype=float)
        return GapLaw(LAW_KINDS[self.kind], self.prm, b, cq, cv)

    def _evaluate(self, kind: str, s, v):
        """``(g, g_s, g_v)`` of law ``kind`` under this PD law on arrays or numbers ``s``, ``s'``."""
        s0, v0 = np.broadcast_arrays(np.asarray(s, dtype=float), np.asarray(v, dtype=float))
        x, y = s0.reshape(-1), v0.reshape(-1)
        g, gs, gsd, gi = pick(law_samples)(LAW_KINDS[kind], self.prm, np.ascontiguousarray(x),
                                           np.ascontiguousarray(y), self.kp * x + self.kd * y)
        out = (g, gs + self.kp * gi, gsd + self.kd * gi)
        if s0.ndim == 0:
            return tuple(float(a[0]) for a in out)
        return tuple(a.reshape(s0.shape) for a in out)

    def _delta_of(self, kind: str, s, v):
        m1, m2 = self.mu[0], self.mu[1]
        return self._evaluate(kind, s, v)[0] + m1 * np.asarray(s, dtype=float) + m2 * np.asarray(v, dtype=float)

    def exact_delta(self, s, v):
        """``F - F0`` of the rational force [N] (NaN where the gap is closed; the current is not clipped)."""
        return self._delta_of("exact", s, v)

    def taylor_delta(self, s, v):
        """``F - F0`` of the third-order expansion [N] (paper eq. 6/7)."""
        return self._delta_of("taylor3", s, v)

    def taylor_error(self, s, v) -> float:
        """:meth:`taylor_error_at` on the samples ``s, s'`` under the PD law (inf if the gap closes)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        v = np.atleast_1d(np.asarray(v, dtype=float))
        return self.taylor_error_at(s, self.kp * s + self.kd * v)

    def orbit_checks(self, s: np.ndarray, v: np.ndarray) -> tuple[float, bool, float | None]:
        """On samples of an orbit: ``(max |i|, current reverses, Taylor error)`` in one pass.

        ``i = kp s + kd s'``; the Taylor error (see :meth:`taylor_error`) only for ``taylor3``, else ``None``.
        """
        i = self.kp * s + self.kd * v
        u = self.I0 + i
        if self.kind == "bounded":
            ub = np.clip(u, 0.0, self.limits.i_max)
            return float(np.abs(ub - self.I0).max()), False, None
        terr = self.taylor_error(s, v) if self.kind == "taylor3" else None
        return float(np.abs(i).max()), bool(u.min() < 0), terr

    def delta(self, s, v):
        """``F - F0`` of this model [N]."""
        return self._delta_of(self.kind, s, v)

    def total(self, s, v):
        """Total force ``F0 + dF`` of this model [N]."""
        return self.F0 + self.delta(s, v)

    def remainder(self, s, v):
        """``g = dF - mu1 s - mu2 s'`` and ``dg/ds``, ``dg/dv`` (like ``s``), from the compiled law."""
        return self._evaluate(self.kind, s, v)


@dataclass(frozen=True)
class MagnetSet:
    """Several magnets of one force model, each with its own equilibrium (a car's magnets at their own loads):
    the methods' questions of :class:`MagnetForce` answered on samples with one row per magnet (``(L, N)``
    arrays ``s``, ``sd``, ``i``, row ``k`` magnet ``k``'s). ``I0``, ``F0`` are columns ``(L, 1)``, so that
    ``I0 + i`` is every magnet's current; shares and errors are the worst magnet's."""

    magnets: tuple[MagnetForce, ...]

    def __post_init__(self):
        kinds = {m.kind for m in self.magnets}
        if len(kinds) != 1:
            raise ParameterError("a MagnetSet's magnets share one force model")

    def __len__(self) -> int:
        return len(self.magnets)

    @property
    def kind(self) -> str:
        return self.magnets[0].kind

    @property
    def smooth(self) -> bool:
        return self.magnets[0].smooth

    @property
    def delta0(self) -> float:
        return self.magnets[0].delta0

    @property
    def limits(self) -> Limits | None:
        return self.magnets[0].limits

    @property
    def I0(self) -> np.ndarray:
        return np.array([[m.I0] for m in self.magnets])

    @property
    def F0(self) -> np.ndarray:
        return np.array([[m.F0] for m in self.magnets])

    def _rows(self, x) -> np.ndarray:
        return np.asarray(x, dtype=float).reshape(len(self.magnets), -1)

    def current_at(self, i) -> np.ndarray:
        """Every magnet's total current ``I0_k + i_k`` [A] (clipped by ``bounded``), ``(L, N)``."""
        return np.stack([m.current_at(r) for m, r in zip(self.magnets, self._rows(i), strict=True)])

    def shares(self, s, sd, i) -> dict[str, float]:
        """:meth:`MagnetForce.shares` of the magnet that spends longest in each phase."""
        each = self.shares_each(s, sd, i)
        return {k: max(d[k] for d in each) for k in PHASES}

    def shares_each(self, s, sd, i) -> list[dict[str, float]]:
        """:meth:`MagnetForce.shares` of every magnet."""
        return [m.shares(a, b, c) for m, a, b, c in zip(self.magnets, self._rows(s), self._rows(sd), self._rows(i),
                                                        strict=True)]

    def taylor_error_at(self, s, i) -> float:
        """The largest :meth:`MagnetForce.taylor_error_at` over the magnets."""
        return max(m.taylor_error_at(a, b) for m, a, b in zip(self.magnets, self._rows(s), self._rows(i),
                                                              strict=True))

    def delta_at(self, s, sd, i) -> np.ndarray:
        """Every magnet's ``F - F0`` [N], ``(L, N)``."""
        return np.stack([m.delta_at(a, b, c) for m, a, b, c in zip(self.magnets, self._rows(s), self._rows(sd),
                                                                   self._rows(i), strict=True)])
