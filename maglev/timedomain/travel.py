"""The travel engine of the time-domain layer: vehicle passages over simply supported spans, many speeds at
once (Study C's travel runs and the ride on the flexible guideway both drive it).

State per speed: the vehicle DOFs ``(z_c, z_f, z_e)`` (none for a constant
force) and the modes of the span under the vehicle, with their rates::

    y' = A y + u(x) dF + F0 u_b(x)

``u`` carries the magnet force into the magnet's equation (``-1/m_e``) and
the span's modal equations (``phi_k(x) / m_b``), ``u_b`` is its beam part.
``dF = c(x) . y + g`` is the linearised force (``mu1 s + mu2 r``, with
``s = c_s . y`` and ``r = c_r . y`` the force model's second argument:
``s'`` under PD, the current under state feedback) plus the small nonlinear
remainder ``g`` of the force model. The trapezoidal rule treats the linear
part implicitly (Sherman-Morrison on the constant ``(I - h A)^-1``) and
``g`` by predictor-corrector passes. Every speed takes the same number of
steps per span (its own step ``h = L / (v steps)``), so all speeds share the
mode shapes of each step and advance together. The steps run in compiled loops
(:mod:`maglev.kernels.trapezoid`, numba): the state is a dozen numbers, so array calls
per step cost far more than the arithmetic (a 10-span run at 500 km/h: about
5 ms against 0.2 s for the same steps as numpy calls, which are kept in
``bench/_stepping_numpy.py`` as the benchmark's baseline and the tests' reference).

A rough rail (:meth:`Guideway.set_rail`) adds known offsets to the force
model's arguments at every step, ``s = c_s . y + s_r`` and ``r = c_r . y + r_r``
(``s_r = -z_r``, ``r_r = -v z_r'`` under PD or ``-(f1 z_r + f2 v z_r')`` under
state feedback: the rail profile adds to the bending beam under the magnet);
the linearised force then carries ``mu1 s_r + mu2 r_r`` as a known term.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..kernels import codes
from ..kernels.gap_force import KINDS, force_parameters
from ..kernels.trapezoid import passage
from ..models.coupled import CoupledParams, force_model, passive_matrices
from ..models.system import companion_matrix

SWEEP_STEPS = 450  # steps per span of a speed sweep (and the least of a ride run on the flexible guideway)


class Guideway:
    """Modal data of one span and the vehicle's matrices, for a batch of speeds ``v`` [m/s]."""

    def __init__(self, params: CoupledParams, force: str, load: str, v: np.ndarray):
        bd = params.beam()
        self.L, self.nm = params.span, int(params.n_modes)
        k = np.arange(1, self.nm + 1)
        self.kpi = k * math.pi / self.L
        self.m_b = bd.mass_per_length * self.L / 2.0
        self.w = k**2 * params.omega1
        self.zeta = np.full(self.nm, params.eta)
        self.vehicle = load == "vehicle"
        nv = 3 if self.vehicle else 0
        n = nv + self.nm
        self.nv, self.n = nv, n
        M, C, K = np.eye(n), np.zeros((n, n)), np.zeros((n, n))
        if self.vehicle:
            M[:3, :3], C[:3, :3], K[:3, :3] = passive_matrices(params.replace(guideway="rigid"))
        C[nv:, nv:] = np.diag(2 * self.zeta * self.w)  # the span's modes, each of modal mass 1
        K[nv:, nv:] = np.diag(self.w**2)
        A = companion_matrix(M, C, K)
        self.A = A
        self.v = np.asarray(v, dtype=float)
        per = [params.replace(v=float(vi)) for vi in self.v]  # the steady lift follows the speed
        self.F0 = np.array([p.derived().F0 for p in per])
        self.models = [force_model(p, force) for p in per]  # one per speed
        self.mf = self.models[0]
        self.mu1 = np.array([m.mu[0] for m in self.models])
        self.mu2 = np.array([m.mu[1] for m in self.models])
        self.I0 = np.array([m.I0 for m in self.models])
        self.m_e = params.m_e
        self.pd = params.controller == "pd"
        self.kp, self.kd = params.kp, params.kd
        self.gains = tuple(float(x) for x in params.gains)
        self.rail: tuple[np.ndarray, np.ndarray] | None = None  # (s_r, r_r), each (steps + 1, S)

    def set_rail(self, s_r: np.ndarray, r_r: np.ndarray) -> None:
        """A rough rail: the offsets ``s_r, r_r`` of the force's arguments at every step ``(steps + 1, S)``."""
        self.rail = (np.asarray(s_r, dtype=float), np.asarray(r_r, dtype=float))

    def offsets(self, k: int) -> tuple[np.ndarray, np.ndarray] | None:
        """``(s_r, r_r)`` at step ``k`` (``None`` on a smooth rail)."""
        return None if self.rail is None else (self.rail[0][k], self.rail[1][k])

    def static_sag(self) -> np.ndarray:
        """Midspan sag of one span under ``F0`` at midspan (all modes), per speed [m]."""
        phi = np.sin(self.kpi * self.L / 2)
        return self.F0 * float(np.sum(phi**2 / (self.m_b * self.w**2)))

    def shapes(self, xi: float) -> tuple[np.ndarray, np.ndarray]:
        return np.sin(self.kpi * xi), self.kpi * np.cos(self.kpi * xi)

    def rows(self, phi: np.ndarray, dphi: np.ndarray):
        """``(c_s (2n,), c_r (S, 2n), u (2n,), u_b (2n,))`` at the vehicle (see the module doc)."""
        n, nv = self.n, self.nv
        u = np.zeros(2 * n)
        u[n + nv:] = phi * (1.0 / self.m_b)
        ub = u.copy()
        cs = np.zeros(2 * n)
        cr = np.zeros((self.v.size, 2 * n))
        if not self.vehicle:
            return cs, cr, u, ub
        u[n + 2] = -1.0 / self.m_e
        cs[2], cs[nv:n] = 1.0, -phi  # s = z_e - phi.Q
        if self.pd:  # s' = z_e' - phi.Q' - v dphi.Q
            cr[:, n + 2], cr[:, n + nv:] = 1.0, -phi
            cr[:, nv:n] = -self.v[:, None] * dphi
        else:  # i = -(f1 w + f2 w' + f3 z_e + f4 z_e')
            f1, f2, f3, f4 = self.gains
            cr[:, 2], cr[:, n + 2] = -f3, -f4
            cr[:, nv:n] = -(f1 * phi + f2 * self.v[:, None] * dphi)
            cr[:, n + nv:] = -f2 * phi
        return cs, cr, u, ub


@dataclass
class Passage:
    """Records of a batch of passages: per step and speed."""

    rec: np.ndarray  # (steps + 1, S, 4 + nv): dF, s, w (beam under the vehicle), i, vehicle DOFs
    modal: np.ndarray  # (steps + 1, S, 2 n_modes): the loaded span's modal state
    exits: np.ndarray  # (S, n_spans, 2 n_modes): each span's state when the vehicle leaves it
    status: list  # per speed
    last: np.ndarray  # (S,) index of the last valid step
    acc: np.ndarray | None = None  # (steps + 1, S) car-body acceleration [m/s^2] (a vehicle's passage)


def _inputs(g: Guideway, n_spans: int, sps: int):
    """The kernel's inputs that do not change along the run: ``(P, h, fp, PHI, DPHI, SR, RR, lay, cfg)``."""
    S, n = g.v.size, g.n
    h = 0.5 * g.L / (g.v * sps)
    P = np.linalg.inv(np.eye(2 * n)[None] - h[:, None, None] * g.A[None])
    fp = np.array([force_parameters(m) for m in g.models])
    xi = np.arange(sps + 1) * g.L / sps  # every span has the same positions x = j L / sps
    PHI = np.sin(np.outer(xi, g.kpi))
    DPHI = g.kpi * np.cos(np.outer(xi, g.kpi))
    N = n_spans * sps
    if g.rail is None:
        SR = RR = np.zeros((N + 1, S))
    else:
        SR, RR = (np.ascontiguousarray(a[:N + 1], dtype=float) for a in g.rail)
        if SR.shape != (N + 1, S) or RR.shape != (N + 1, S):
            raise ParameterError(f"the rail's offsets must have {N + 1} steps for {S} speeds, "
                                 f"not {g.rail[0].shape}")
    lay = np.array([g.nv, n, int(g.vehicle), int(g.pd)], dtype=np.int64)
    cfg = np.array([g.m_b, g.m_e, *g.gains], dtype=float)
    return P, h, fp, PHI, DPHI, SR, RR, lay, cfg


def run(g: Guideway, n_spans: int, sps: int) -> Passage:
    """All speeds over ``n_spans`` spans in ``sps`` steps per span (``h = L / (v sps)``), by the compiled kernel
    of :mod:`maglev.kernels.trapezoid` (the same algorithm as the module doc says, in compiled loops)."""
    S, nv, nm = g.v.size, g.nv, g.nm
    N = n_spans * sps
    P, h, fp, PHI, DPHI, SR, RR, lay, cfg = _inputs(g, n_spans, sps)
    rec = np.full((N + 1, S, 4 + nv), np.nan)
    modal = np.zeros((N + 1, S, 2 * nm))
    exits = np.zeros((S, n_spans, 2 * nm))
    acc = np.full((N + 1, S), np.nan)
    code = np.zeros(S, dtype=np.int64)
    last = np.full(S, N, dtype=np.int64)
    mu = np.ascontiguousarray(np.stack([g.mu1, g.mu2], axis=1))
    A, F0, v = (np.ascontiguousarray(a, dtype=float) for a in (g.A, g.F0, g.v))
    passage(A, P, h, F0, mu, fp, KINDS[g.mf.kind], v, PHI, DPHI, SR, RR, lay, cfg, float(g.mf.delta0), rec, modal,
            exits, acc, code, last)
    status = [codes.status_of(c) for c in code]
    return Passage(rec, modal, exits, status, last, acc if g.vehicle else None)


def warm() -> float:
    """Compile the travel kernel (the first time in an environment: seconds) or load it from numba's cache;
    returns this call's seconds. Call it off any GUI thread before the first run that must be quick."""
    t0 = time.perf_counter()
    run(Guideway(CoupledParams(n_spans=1.0), "taylor3", "vehicle", np.array([10.0])), 1, 4)
    return time.perf_counter() - t0


def free_vibration(g: Guideway, state: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Modal displacements ``(n_modes, len(tau))`` of damped free vibration from ``state = (q, q')``."""
    q0, v0 = state[:g.nm, None], state[g.nm:, None]
    w, z = g.w[:, None], g.zeta[:, None]
    wd = w * np.sqrt(np.maximum(1.0 - z**2, 1e-12))
    e = np.exp(-z * w * tau[None, :])
    return e * (q0 * np.cos(wd * tau) + (v0 + z * w * q0) / wd * np.sin(wd * tau))


def midspans(g: Guideway, modal: np.ndarray, exits: np.ndarray, t: np.ndarray, sps: int) -> np.ndarray:
    """Midspan deflection of every span over ``t`` for one speed: zero before the vehicle, modal while
    loaded, damped free vibration after (``modal`` (steps, 2 nm), ``exits`` (n_spans, 2 nm))."""
    n_spans = exits.shape[0]
    phim = np.sin(g.kpi * g.L / 2)
    out = np.zeros((n_spans, t.size))
    for s in range(n_spans):
        a, b = s * sps, (s + 1) * sps
        if a >= t.size:
            break
        seg = modal[a:min(b, t.size - 1) + 1, :g.nm] @ phim
        if b < t.size:
            seg[-1] = float(exits[s, :g.nm] @ phim)
        out[s, a:a + seg.size] = seg
        if b < t.size - 1:
            out[s, b + 1:] = phim @ free_vibration(g, exits[s], t[b + 1:] - t[b])
    return out


__all__ = ["SWEEP_STEPS", "Guideway", "Passage", "run", "warm", "free_vibration", "midspans"]
