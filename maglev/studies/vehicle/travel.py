"""The whole car travelling over Study C's multi-span guideway: every magnet on the span under it.

Each of ``n_spans`` simply supported spans carries its first ``n_modes`` bending modes ``sin(k pi xi / L)``
(modal mass ``m_b``, frequency ``k^2 omega1``, damping ratio ``eta``: Study C2's spans,
:class:`maglev.studies.coupled.stepping.Guideway`). Magnet ``j`` at ``X_j = X_c(t) + x_j`` loads the span it
is on with ``F0_j + dF_j`` at ``xi_j`` and sees its deflection ``w_j = phi(xi_j) . Q`` (and, on a rough rail,
the rail ``z_r(X_j)``): its gap change ``s_j = z_e,j - w_j - z_r`` and rate with the convective term
``v dphi/dx . Q``. Off the spans (before the first, after the last) the magnet is on rigid ground.

All spans' modes and the car's DOFs are integrated together by the trapezoidal rule on the first-order
form ``y' = A(t) y + f(t)``, implicit in the linearised magnet forces ``mu1 s + mu2 r`` (every magnet's
own). The car starts at rest with its front magnet at the first span's start; the step is fitted so that
a span passage has a whole number of steps (Study C2's rule). The magnets' forces are linearised here
(``force = linear`` of Study C's travel run).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...models.irregularity import ProfileSample, rail_offsets
from ...models.vehicle import DofMap, VehicleParams, magnet_forces, passive_matrices, require_stable_equilibrium
from ...parameters import positive_number
from ...results import Column, Table
from ...status import Status
from .linear import POSITIONS

KMH = 1.0 / 3.6
DT = 1e-3  # [s] largest time step (Study C2's default)
MAX_STEPS = 400_000


@dataclass
class VehicleTravel:
    """One passage (SI, positions downward positive, from the rigid-guideway equilibrium)."""

    v: float  # [m/s]
    t: np.ndarray  # [s]
    x: np.ndarray  # the body's centre along the guideway [m]
    acc: dict  # position -> body acceleration [m/s^2]
    gap: np.ndarray  # (n_magnets, nt) gap change [m]
    deflection: np.ndarray  # (n_magnets, nt) beam under each magnet [m]
    current: np.ndarray  # (n_magnets, nt) current deviation [A]
    midspan: np.ndarray  # (n_spans, nt) [m]
    max_gap: float
    max_midspan: float
    status: Status
    success: bool
    message: str
    seconds: float = 0.0
    car: np.ndarray | None = None  # (nt, car DOFs) the car's displacements (:class:`DofMap` order, rigid) [m, rad]
    modal: np.ndarray | None = None  # (nt, n_spans, n_modes) every span's modal displacements [m]
    span: float = 0.0  # [m]

    def beam(self, k: int, X: np.ndarray) -> np.ndarray:
        """The guideway's deflection at positions ``X`` [m] at step ``k`` (zero off the spans) [m]."""
        S, nm = self.modal.shape[1:]
        s = np.floor(X / self.span).astype(int)
        on = (s >= 0) & (s < S)
        xi = X - s * self.span
        shapes = np.sin(np.outer(xi, np.arange(1, nm + 1)) * np.pi / self.span)
        return np.where(on, np.einsum("pm,pm->p", shapes, self.modal[k, np.clip(s, 0, S - 1)]), 0.0)

    def to_dict(self) -> dict:
        return {"v": self.v, "v_kmh": self.v / KMH, "max_gap": self.max_gap, "max_midspan": self.max_midspan,
                "max_gap_per_magnet": np.abs(self.gap).max(axis=1),
                "acc_rms": {k: float(np.sqrt(np.mean(a**2))) for k, a in self.acc.items()},
                "units": {"max_gap": "m", "max_midspan": "m", "acc_rms": "m/s^2"}, "samples": int(self.t.size),
                "status": self.status.value, "success": self.success, "message": self.message,
                "seconds": self.seconds}

    def table(self) -> Table:
        cols = [Column("t", "s", self.t), Column("x", "m", self.x)]
        cols += [Column(f"{k} acceleration", "m/s^2", a) for k, a in self.acc.items()]
        cols += [Column(f"s {j + 1}", "m", g) for j, g in enumerate(self.gap)]
        cols += [Column(f"midspan {k + 1}", "m", m) for k, m in enumerate(self.midspan)]
        return Table(tuple(cols))


class _Run:
    """The time-varying matrices of one passage."""

    def __init__(self, p: VehicleParams):
        self.p = p
        car = p.replace(guideway="rigid")
        self.dm = DofMap(car.layout)
        Mc, Cc, Kc = passive_matrices(car)
        self.nc = nc = Mc.shape[0]
        bd = p.beam()
        self.L, self.nm, self.S = p.span, int(p.n_modes), int(p.n_spans)
        k = np.arange(1, self.nm + 1)
        self.kpi = k * math.pi / self.L
        m_b = bd.mass_per_length * self.L / 2.0
        w = np.tile(k**2 * p.omega1, self.S)
        n = nc + self.S * self.nm
        self.n = n
        self.M = np.zeros((n, n))
        self.C0, self.K0 = np.zeros((n, n)), np.zeros((n, n))
        self.M[:nc, :nc], self.C0[:nc, :nc], self.K0[:nc, :nc] = Mc, Cc, Kc
        ib = np.arange(nc, n)
        self.M[ib, ib], self.C0[ib, ib], self.K0[ib, ib] = m_b, 2 * p.eta * w * m_b, w**2 * m_b
        self.Minv = np.linalg.inv(self.M)
        mfs = magnet_forces(p, "linear")
        self.mu1 = np.array([m.mu[0] for m in mfs])
        self.mu2 = np.array([m.mu[1] for m in mfs])
        self.F0 = np.array([m.G * m.I0**2 / m.delta0**2 for m in mfs])
        self.x = p.layout.x_magnets.ravel()
        self.e = np.array([self.dm.magnet(j) for j in range(self.x.size)])

    def spans(self, X: np.ndarray) -> np.ndarray:
        """The span each magnet is on at ``X`` (-1 off the spans)."""
        s = np.floor(X / self.L).astype(int)
        return np.where((s >= 0) & (s < self.S), s, -1)

    def rows(self, X: np.ndarray, spans: np.ndarray):
        """``(b, cq, cv, phi_rows)`` for the magnets at ``X`` on ``spans`` (each ``(n_magnets, n)``)."""
        p, nk, nc, nm = self.p, self.x.size, self.nc, self.nm
        phi, dphi = np.zeros((nk, self.n)), np.zeros((nk, self.n))
        for j in np.flatnonzero(spans >= 0):
            s = int(spans[j])
            xi = X[j] - s * self.L
            cols = slice(nc + s * nm, nc + (s + 1) * nm)
            phi[j, cols] = np.sin(self.kpi * xi)
            dphi[j, cols] = self.kpi * np.cos(self.kpi * xi)
        E = np.zeros((nk, self.n))
        E[np.arange(nk), self.e] = 1.0
        b = E - phi
        v = float(p.v)
        if p.controller == "pd":
            return b, -v * dphi, b, phi
        return b, -p.f3 * E - p.f1 * phi - p.f2 * v * dphi, -p.f4 * E - p.f2 * phi, phi

    def system(self, X: np.ndarray, spans: np.ndarray, rail: ProfileSample | None):
        """``(A, f, (b, cq, cv, phi, s_r, r_r))`` with the magnets at ``X`` on ``spans``, on the ``rail``."""
        s_r, r_r = _rail(self, rail, X)
        b, cq, cv, phi = self.rows(X, spans)
        K = self.K0 + b.T @ (self.mu1[:, None] * b + self.mu2[:, None] * cq)
        C = self.C0 + b.T @ (self.mu2[:, None] * cv)
        force = phi.T @ self.F0 - b.T @ (self.mu1 * s_r + self.mu2 * r_r)
        n = self.n
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -self.Minv @ K
        A[n:, n:] = -self.Minv @ C
        return A, np.concatenate([np.zeros(n), self.Minv @ force]), (b, cq, cv, phi, s_r, r_r)


def _rail(run: _Run, rail: ProfileSample | None, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if rail is None:
        z = np.zeros(X.shape)
        return z, z
    return rail_offsets(run.p, *rail.at(X))


def travel(params: VehicleParams, v_kmh: float, *, dt: float = DT, rail: ProfileSample | None = None
           ) -> VehicleTravel:
    """One passage of the car at ``v_kmh`` [km/h] over ``n_spans`` spans (``guideway=flexible``)."""
    t0 = time.perf_counter()
    v = positive_number(v_kmh, "v", "km/h") * KMH
    dt = positive_number(dt, "dt", "s")
    if not params.flexible:
        raise ParameterError("a travel run needs guideway=flexible")
    p = params.replace(v=v)
    require_stable_equilibrium(p.replace(guideway="rigid"))
    run = _Run(p)
    sps = max(4, math.ceil(p.span / (v * dt)))
    h = p.span / (v * sps)
    x0 = -float(run.x.max())
    length = run.S * p.span + float(run.x.max() - run.x.min())
    steps = math.ceil(length / (v * h))
    if steps > MAX_STEPS:
        raise ParameterError(f"v = {v_kmh:g} km/h with dt = {dt:g} s needs {steps} steps (at most {MAX_STEPS})")
    return _integrate(run, p, x0, h, steps, rail, t0)


def _integrate(run: _Run, p: VehicleParams, x0: float, h: float, steps: int, rail, t0: float) -> VehicleTravel:
    """The trapezoidal steps. A step belongs to the span each magnet is on at its middle (both ends' rows on
    that span, as in Study C2): at a pier the slope of the span left behind ends the one step, the span
    ahead starts the next."""
    v, n, nk = float(p.v), run.n, run.x.size
    t = h * np.arange(steps + 1)
    y = np.zeros(2 * n)
    body = np.array([run.dm.body_row(pos, p.layout) for pos in _positions(p)])
    out = {k: np.full((steps + 1, m), np.nan) for k, m in (("acc", 3), ("gap", nk), ("w", nk), ("i", nk),
                                                          ("Q", run.S * run.nm), ("car", run.nc))}

    def record(k, A, f, rows) -> bool:
        b, cq, cv, phi, s_r, r_r = rows
        out["acc"][k] = body @ (A @ y + f)[n:n + run.nc]
        out["gap"][k] = b @ y[:n] + s_r
        out["w"][k] = phi @ y[:n]
        r = cq @ y[:n] + cv @ y[n:] + r_r
        out["i"][k] = p.kp * out["gap"][k] + p.kd * r if p.controller == "pd" else r
        out["Q"][k] = y[run.nc:n]
        out["car"][k] = y[:run.nc]
        return bool(np.all(np.isfinite(y))) and float(np.max(np.abs(out["gap"][k]))) < p.delta0

    eye = np.eye(2 * n)
    status, last, start, spans = Status.COMPLETE, steps, None, None
    for k in range(steps):
        X0, X1 = x0 + v * t[k] + run.x, x0 + v * t[k + 1] + run.x
        mid = run.spans(0.5 * (X0 + X1))
        if start is None or not np.array_equal(mid, spans):
            start = run.system(X0, mid, rail)
        spans = mid
        if k == 0:
            record(0, *start)
        A, f, _ = start
        end = run.system(X1, mid, rail)
        y = np.linalg.solve(eye - 0.5 * h * end[0], y + 0.5 * h * (A @ y + f + end[1]))
        if not record(k + 1, *end):
            status, last = (Status.GAP_CLOSED if np.all(np.isfinite(y)) else Status.DIVERGED), k + 1
            break
        start = end
    return _result(run, p, x0, t, out, status, last, t0)


def _positions(p: VehicleParams) -> list[float]:
    half = 0.5 * p.body_length
    return [{"front": half, "centre": 0.0, "rear": -half}[k] for k in POSITIONS]


def _result(run: _Run, p, x0, t, out, status, last, t0) -> VehicleTravel:
    sl = slice(0, last + 1)
    t = t[sl]
    Q = out["Q"][sl].reshape(t.size, run.S, run.nm)
    mid = np.einsum("tsm,m->st", Q, np.sin(run.kpi * run.L / 2))
    gap = out["gap"][sl].T
    v = float(p.v)
    msg = {Status.COMPLETE: f"the car travelled {run.S} spans at {v / KMH:g} km/h (linearised magnets)",
           Status.GAP_CLOSED: f"an air gap closed with the car's centre at x = {x0 + v * t[-1]:.4g} m",
           Status.DIVERGED: f"the integration failed at x = {x0 + v * t[-1]:.4g} m"}[status]
    acc = {k: out["acc"][sl, j] for j, k in enumerate(POSITIONS)}
    return VehicleTravel(v, t, x0 + v * t, acc, gap, out["w"][sl].T, out["i"][sl].T, mid,
                         float(np.abs(gap).max()), float(np.abs(mid).max()), status, status == Status.COMPLETE,
                         msg, time.perf_counter() - t0, out["car"][sl], Q, run.L)


__all__ = ["DT", "VehicleTravel", "travel"]
