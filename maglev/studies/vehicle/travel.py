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
a span passage has a whole number of steps (Study C2's rule).

With a nonlinear force model (``force`` = ``taylor3``, ``exact``, ``bounded``) every magnet adds the remainder
``g_j(s_j, sd_j, i_j)`` of its own law beyond the linear part (the compiled law of Study A, at its own static
load), along its gap row: ``y' = A y + f - [0; M^-1 b^T g]``. The trapezoidal step is then implicit in ``g``
as well, solved by Newton with the law's partial derivatives (the gap ``s = b.q + s_r``, its rate
``sd = b.q' - v phi'.q - v dz_r/dx``, the current ``kp s + kd sd`` under PD or ``cq.q + cv.q' + r_r`` under
state feedback); a step whose Newton iteration does not settle ends the run as ``NOT_CONVERGED``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...kernels.magnet import LAW_KINDS, P_I0, law_samples
from ...kernels.switch import pick
from ...models.irregularity import ProfileSample, rail_offsets
from ...models.magnet_force import check_force_model
from ...models.vehicle import DofMap, VehicleParams, magnet_forces, passive_matrices, require_stable_equilibrium
from ...parameters import positive_number
from ...periodic.validity import reversal
from ...results import Column, Table
from ...status import Status
from .linear import POSITIONS

KMH = 1.0 / 3.6
DT = 1e-3  # [s] largest time step (Study C2's default)
MAX_STEPS = 400_000
NEWTON_TOL = 1e-12  # [m] the nonlinear step's Newton correction, in the car's and the spans' displacements
NEWTON_ITER = 20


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

    def rows(self, X: np.ndarray, spans: np.ndarray, pd: bool = False):
        """``(b, cq, cv, phi_rows)`` for the magnets at ``X`` on ``spans`` (each ``(n_magnets, n)``; ``pd``: the
        PD rows whatever the controller, whose ``cq`` is the gap rate's convective row)."""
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
        if p.controller == "pd" or pd:
            return b, -v * dphi, b, phi
        return b, -p.f3 * E - p.f1 * phi - p.f2 * v * dphi, -p.f4 * E - p.f2 * phi, phi

    def system(self, X: np.ndarray, spans: np.ndarray, rail: ProfileSample | None):
        """``(A, f, (b, cq, cv, phi, s_r, r_r, sd_q, sd_r))`` with the magnets at ``X`` on ``spans``, on the
        ``rail`` (``sd_q``, ``sd_r``: the gap rate's convective row and rail term, ``sd = b.q' + sd_q.q + sd_r``)."""
        s_r, r_r, sd_r = _rail(self, rail, X)
        b, cq, cv, phi = self.rows(X, spans)
        sd_q = cq if self.p.controller == "pd" else self.rows(X, spans, pd=True)[1]
        K = self.K0 + b.T @ (self.mu1[:, None] * b + self.mu2[:, None] * cq)
        C = self.C0 + b.T @ (self.mu2[:, None] * cv)
        force = phi.T @ self.F0 - b.T @ (self.mu1 * s_r + self.mu2 * r_r)
        n = self.n
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -self.Minv @ K
        A[n:, n:] = -self.Minv @ C
        return A, np.concatenate([np.zeros(n), self.Minv @ force]), (b, cq, cv, phi, s_r, r_r, sd_q, sd_r)


def _rail(run: _Run, rail: ProfileSample | None, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(s_r, r_r, sd_r)``: the rail's offsets of the force's arguments and of the gap rate."""
    if rail is None:
        z = np.zeros(X.shape)
        return z, z, z
    z, dz = rail.at(X)
    return (*rail_offsets(run.p, z, dz), -float(run.p.v) * np.asarray(dz, dtype=float))


class _Remainder:
    """Every magnet's force beyond its linear part, ``g_j(s_j, sd_j, i_j)``, and its derivatives in the state."""

    def __init__(self, p: VehicleParams, force: str):
        self.p, self.force = p, force
        self.laws = [(LAW_KINDS[m.kind], m.prm) for m in magnet_forces(p, force)]
        self.law = pick(law_samples)

    def __call__(self, y: np.ndarray, rows, n: int):
        """``(g (n_magnets,), dg/dy (n_magnets, 2n))`` at the state ``y`` with the magnets' ``rows``."""
        b, cq, cv, _, s_r, r_r, sd_q, sd_r = rows
        q, qd = y[:n], y[n:]
        s = b @ q + s_r
        sd = b @ qd + sd_q @ q + sd_r
        p = self.p
        Ds = np.hstack([b, np.zeros_like(b)])
        Dsd = np.hstack([sd_q, b])
        if p.controller == "pd":
            i, Di = p.kp * s + p.kd * sd, p.kp * Ds + p.kd * Dsd
        else:
            i, Di = cq @ q + cv @ qd + r_r, np.hstack([cq, cv])
        g = np.empty(s.size)
        D = np.empty((s.size, 2 * n))
        for j, (kind, prm) in enumerate(self.laws):
            gj, gs, gsd, gi = self.law(kind, prm, s[j:j + 1], sd[j:j + 1], i[j:j + 1])
            g[j] = gj[0]
            D[j] = gs[0] * Ds[j] + gsd[0] * Dsd[j] + gi[0] * Di[j]
        return g, D


def _nonlinear_step(run: _Run, rem: _Remainder, y: np.ndarray, start, end, h: float, rhs: np.ndarray):
    """Newton on ``F(y1) = y1 - h/2 (A1 y1 + N(y1)) - rhs = 0`` (``rhs`` holds everything known: the step's start
    and the forcing at both ends; ``N = -[0; M^-1 b^T g]``), from the linear step with ``N`` of the start, the
    Newton step halved while it does not reduce ``|F|``. Returns ``(y1, converged)``."""
    n = run.n
    A1, _, rows = end
    eye = np.eye(2 * n)
    Mb = run.Minv @ rows[0].T
    L = eye - 0.5 * h * A1

    def residual(x):
        g, D = rem(x, rows, n)
        return x - 0.5 * h * (A1 @ x) + np.concatenate([np.zeros(n), 0.5 * h * (Mb @ g)]) - rhs, D

    y1 = np.linalg.solve(L, rhs + 0.5 * h * _nonlinear_force(run, rem, y, rows))
    F, D = residual(y1)
    for _ in range(NEWTON_ITER):
        J = L.copy()
        J[n:] += 0.5 * h * (Mb @ D)
        dy = np.linalg.solve(J, -F)
        size = float(np.max(np.abs(F)))
        for _ in range(12):  # backtracking: the full step first
            F_new, D_new = residual(y1 + dy)
            if float(np.max(np.abs(F_new))) < size or float(np.max(np.abs(dy[:n]))) <= NEWTON_TOL:
                break
            dy *= 0.5
        y1, F, D = y1 + dy, F_new, D_new
        if float(np.max(np.abs(dy[:n]))) <= NEWTON_TOL:
            return y1, True
    return y1, False


def _nonlinear_force(run: _Run, rem: _Remainder | None, y: np.ndarray, rows) -> np.ndarray:
    """``N(y) = -[0; M^-1 b^T g(y)]`` (zero for the linear force)."""
    n = run.n
    if rem is None:
        return np.zeros(2 * n)
    return np.concatenate([np.zeros(n), -run.Minv @ (rows[0].T @ rem(y, rows, n)[0])])


def travel(params: VehicleParams, v_kmh: float, *, dt: float = DT, rail: ProfileSample | None = None,
           force: str = "linear") -> VehicleTravel:
    """One passage of the car at ``v_kmh`` [km/h] over ``n_spans`` spans (``guideway=flexible``), every magnet
    with the force model ``force`` (``linear`` by default)."""
    t0 = time.perf_counter()
    check_force_model(force)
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
    rem = None if force == "linear" else _Remainder(p, force)
    return _integrate(run, p, x0, h, steps, rail, t0, rem)


def _integrate(run: _Run, p: VehicleParams, x0: float, h: float, steps: int, rail, t0: float,
               rem: _Remainder | None = None) -> VehicleTravel:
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
        b, cq, cv, phi, s_r, r_r = rows[:6]
        out["acc"][k] = body @ (A @ y + f + _nonlinear_force(run, rem, y, rows))[n:n + run.nc]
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
        if rem is None:
            y = np.linalg.solve(eye - 0.5 * h * end[0], y + 0.5 * h * (A @ y + f + end[1]))
        else:
            y, ok = _nonlinear_step(run, rem, y, start, end, h,
                                    y + 0.5 * h * (A @ y + f + _nonlinear_force(run, rem, y, start[2]) + end[1]))
            if not ok:
                status, last = Status.NOT_CONVERGED, k + 1
                record(k + 1, *end)
                break
        if not record(k + 1, *end):
            status, last = (Status.GAP_CLOSED if np.all(np.isfinite(y)) else Status.DIVERGED), k + 1
            break
        start = end
    return _result(run, p, x0, t, out, status, last, t0, rem)


def _positions(p: VehicleParams) -> list[float]:
    half = 0.5 * p.body_length
    return [{"front": half, "centre": 0.0, "rear": -half}[k] for k in POSITIONS]


def _reversal_check(run: _Run, rem: _Remainder | None, current: np.ndarray, status: Status, msg: str):
    """A force model without clipping (the linearised magnets, ``taylor3``, ``exact``) is the model's answer
    only while every coil current ``I0 + i`` stays positive (the ride study's rule,
    :func:`maglev.periodic.validity.reversal`): longer below zero makes a complete run ``INVALID``; a run that
    stopped says the current had reversed."""
    if rem is not None and rem.force not in ("taylor3", "exact"):
        return status, msg
    laws = rem.laws if rem is not None else _Remainder(run.p, "taylor3").laws  # the operating currents I0
    I0 = np.array([prm[P_I0] for _, prm in laws])
    worst = max(((reversal(I0[j] + current[j]), j) for j in range(I0.size)), key=lambda r: r[0].share)
    rev, j = worst
    if rev.share <= 0:
        return status, msg
    words = rev.words(f"magnet {run.p.layout.label(j)}")
    if status is Status.COMPLETE and rev.outside:
        return Status.INVALID, f"{msg}; {words}"
    return status, f"{msg}; {words}" if status is Status.COMPLETE else f"{msg}, after {words}"


def _result(run: _Run, p, x0, t, out, status, last, t0, rem: _Remainder | None = None) -> VehicleTravel:
    how = "linearised magnets" if rem is None else f"every magnet's {rem.force} force"
    sl = slice(0, last + 1)
    t = t[sl]
    Q = out["Q"][sl].reshape(t.size, run.S, run.nm)
    mid = np.einsum("tsm,m->st", Q, np.sin(run.kpi * run.L / 2))
    gap = out["gap"][sl].T
    v = float(p.v)
    msg = {Status.COMPLETE: f"the car travelled {run.S} spans at {v / KMH:g} km/h ({how})",
           Status.NOT_CONVERGED: f"the implicit step in the magnets' {how.split()[-2]} forces did not settle with "
                                 f"the car's centre at x = {x0 + v * t[-1]:.4g} m",
           Status.GAP_CLOSED: f"an air gap closed with the car's centre at x = {x0 + v * t[-1]:.4g} m",
           Status.DIVERGED: f"the integration failed at x = {x0 + v * t[-1]:.4g} m"}[status]
    acc = {k: out["acc"][sl, j] for j, k in enumerate(POSITIONS)}
    status, msg = _reversal_check(run, rem, out["i"][sl].T, status, msg)
    return VehicleTravel(v, t, x0 + v * t, acc, gap, out["w"][sl].T, out["i"][sl].T, mid,
                         float(np.abs(gap).max()), float(np.abs(mid).max()), status, status == Status.COMPLETE,
                         msg, time.perf_counter() - t0, out["car"][sl], Q, run.L)


__all__ = ["DT", "VehicleTravel", "travel"]
