"""The flow of a forced system over part of a forcing period, from the compiled integrator.

:class:`Flow` holds the system as the kernel (:mod:`maglev.kernels.shooting`)
wants it (``M^-1 K``, ``M^-1 C``, the forcing, the law's rows and switching
surfaces in the state) and integrates from a state at ``tau0 = omega t0`` to
``tau1``, with the variational matrix ``Phi`` and the sensitivity to
``omega`` on request, dense samples on a grid and the quadratures of the
offset and first harmonic. The shooting method builds on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kernels import codes
from ..kernels import shooting as kernel
from ..kernels.magnet import KIND_EXACT, KIND_TAYLOR3, N_SURFACES, P_D0, surfaces
from ..kernels.switch import pick
from ..models.system import ForcedSystem, GapLaw, GapLaws
from ..status import Status

RTOL = 1e-11  # the integrator's relative tolerance; absolute tolerances follow the state's scale
MAX_STEPS = 2_000_000
EVENTS_KEPT = 256

#: the kernel's status codes as result codes (the one table of :mod:`maglev.kernels.codes`)
KERNEL_STATUS, KERNEL_MESSAGES = codes.STATUS, codes.MESSAGES


@dataclass
class FlowResult:
    """The end of one integration: ``y`` (2n), and when asked ``Phi`` (2n x 2n), ``z = dy/domega`` (2n)."""

    status: int  # the kernel's code (0: reached tau1)
    y: np.ndarray
    Phi: np.ndarray | None
    z: np.ndarray | None
    samples: np.ndarray | None  # (len(grid), 2n) states on the grid
    quad: np.ndarray | None  # (3, n): int q, q cos tau, q sin tau dtau over the run
    steps: int
    events: int
    event_taus: np.ndarray  # (up to EVENTS_KEPT) tau of the switching-surface crossings, in order

    @property
    def ok(self) -> bool:
        return self.status == kernel.OK

    @property
    def code(self) -> Status:
        return codes.status_of(self.status)

    @property
    def message(self) -> str:
        return codes.message_of(self.status)


class Flow:
    """The compiled flow of ``system`` (which must carry a :class:`~maglev.models.system.GapLaw`, or several:
    :class:`~maglev.models.system.GapLaws`)."""

    def __init__(self, system: ForcedSystem, state_scale: np.ndarray, rtol: float = RTOL):
        law = system.law if system.law is not None else system.laws
        if law is None:
            raise ValueError("shooting needs the system's force as a GapLaw (or GapLaws)")
        self.system, self.law = system, law
        n = self.n = system.n
        Minv = np.linalg.inv(system.M)
        args = (Minv @ system.K, Minv @ system.C, Minv @ system.f_cos, Minv @ system.f_sin)
        if isinstance(law, GapLaws):
            self.P = kernel.pack_laws(*args, Minv @ law.b.T, law.b.T, law.cq.T, law.cv.T)
            self.term = np.stack([_terminal(x, n) for x in law.laws])
        else:
            self.P = kernel.pack(*args, Minv @ law.b, law.b, law.cq, law.cv)
            self.term = _terminal(law, n)
        self.SA, self.S0, self.surf_mode = state_surfaces(law)
        self.scale = np.asarray(state_scale, dtype=float)  # (n,) positions; velocities scale with omega
        self.rtol = rtol

    def atol(self, omega: float) -> np.ndarray:
        return self.rtol * np.concatenate([self.scale, self.scale * max(omega, 1e-3)])

    def run(self, y0: np.ndarray, omega: float, tau0: float = 0.0, tau1: float = 2 * math.pi, *,
            mu: float = 1.0, variational: bool = True, grid: np.ndarray | None = None,
            quadrature: bool = False) -> FlowResult:
        """Integrate from state ``y0`` (``q``, ``q'``) at ``tau0`` to ``tau1`` (``tau = omega t``)."""
        m = 2 * self.n
        ncol = m + 2 if variational else 1
        Y0 = np.zeros((m, m + 2))
        Y0[:, 0] = y0
        if variational:
            Y0[:, 1:1 + m] = np.eye(m)
        grid = np.zeros(0) if grid is None else np.ascontiguousarray(grid, dtype=float)
        samples = np.zeros((grid.size, m))
        quad = np.zeros((3, self.n))
        taus = np.zeros(EVENTS_KEPT)
        h0 = (tau1 - tau0) / 200.0
        if isinstance(self.law, GapLaws):
            run, kind, prm = pick(kernel.integrate_laws), self.law.kinds, self.law.prms
        else:
            run, kind, prm = pick(kernel.integrate), self.law.kind, self.law.prm
        status, Y, steps, events, _ = run(
            Y0, ncol, float(tau0), float(tau1), self.P, kind, prm, self.SA, self.S0, self.surf_mode, self.term,
            float(omega), float(mu), self.rtol, self.atol(omega), h0, MAX_STEPS, grid, samples, quad, quadrature,
            taus)
        return FlowResult(int(status), Y[:, 0].copy(), Y[:, 1:1 + m].copy() if variational else None,
                          Y[:, 1 + m].copy() if variational else None, samples if grid.size else None,
                          quad if quadrature else None, int(steps), int(events), taus[:min(events, EVENTS_KEPT)])


def state_surfaces(law: GapLaw | GapLaws) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The law's switching surfaces as ``h = SA y + S0`` in the state ``y = (q, q')``, and their mode index
    (of several laws: every law's, law ``l``'s indices shifted by ``l N_SURFACES``)."""
    if isinstance(law, GapLaws):
        parts = [_state_surfaces(x) for x in law.laws]
        return (np.ascontiguousarray(np.concatenate([p[0] for p in parts])), np.concatenate([p[1] for p in parts]),
                np.concatenate([p[2] + k * N_SURFACES for k, p in enumerate(parts)]).astype(np.int64))
    return _state_surfaces(law)


def _state_surfaces(law: GapLaw) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One law's switching surfaces as ``h = SA y + S0`` in the state ``y = (q, q')``, and their mode index."""
    A, h0 = surfaces(law.kind, law.prm)
    n = law.b.size
    rows = np.zeros((3, 2 * n))  # (s, sd, i) as rows over the state
    rows[0, :n] = law.b
    rows[1, n:] = law.b
    rows[2, :n], rows[2, n:] = law.cq, law.cv
    return np.ascontiguousarray(A @ rows), h0.astype(float), np.arange(h0.size, dtype=np.int64)


def _terminal(law: GapLaw, n: int) -> np.ndarray:
    """``(gradient, offset)`` of the gap ``delta0 + s`` for the laws without a contact (it must stay open)."""
    term = np.zeros(2 * n + 1)
    if law.kind in (KIND_TAYLOR3, KIND_EXACT):
        term[:n] = law.b
        term[2 * n] = law.prm[P_D0]
    return term
