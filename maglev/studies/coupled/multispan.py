"""Study C2: the vehicle travelling at speed ``v`` over ``n_spans`` identical simply supported spans.

Each span carries its first ``n_modes`` bending modes ``sin(k pi x / L)``
(modal mass ``rho A L / 2 = m_b``, frequency ``k^2 omega1``, damping ratio
``eta``); piers are rigid and a span is at rest until the vehicle arrives.
The magnet force acts on the span under the vehicle at ``x = v t``; the
gap change is ``s = z_e - w(vt, t)`` with ``w = sum phi_k(x) q_k`` and its
rate includes the convective term ``v dphi/dx q``. The steady lift, and
so the equilibrium current, follows the speed (``LiftParams.v``).

Only the loaded span is coupled to the vehicle, so the integration carries
the three vehicle DOFs and the ``n_modes`` of that span (the trapezoidal
rule, A-stable: the linearised magnet force implicitly, its small
nonlinear remainder by predictor-corrector passes; the step is fitted so
that every span passage has a whole number of steps). A span the vehicle
has left vibrates freely; its motion is the closed-form damped free
vibration from its state at the exit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...models.coupled import (
    CoupledParams,
    force_model,
    passive_matrices,
    require_stable_equilibrium,
)
from ...models.magnet_force import check_force_model
from ...parameters import positive_number
from ...results import Column, Table
from ...status import Status

KMH = 1.0 / 3.6
DT = 1e-3  # default time step [s] (resolves the fast magnet modes excited at the pier kinks to a few per cent)
LOADS = ("vehicle", "constant")


@dataclass
class TravelResult:
    """Time histories of one passage over the guideway (positions positive downward, from equilibrium)."""

    v: float  # [m/s]
    t: np.ndarray  # [s]
    x: np.ndarray  # vehicle position along the guideway [m]
    q: np.ndarray  # (3, nt) z_c, z_f, z_e [m] (zeros for a constant force)
    gap: np.ndarray  # s = z_e - w [m]
    deflection: np.ndarray  # w: beam deflection under the vehicle [m]
    current: np.ndarray  # I0 + i [A]
    force: np.ndarray  # F0 + dF [N]
    midspan: np.ndarray  # (n_spans, nt) midspan deflection of every span [m]
    max_gap: float  # max |s| [m]
    max_deflection: float  # max |w| under the vehicle [m]
    max_midspan: float  # max midspan deflection over every span, loaded or vibrating freely [m]
    static_sag: float  # midspan sag of one span under F0 at rest, all modes [m]
    status: Status
    success: bool
    message: str
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"v": self.v, "v_kmh": self.v / KMH, "max_gap": self.max_gap, "max_deflection": self.max_deflection,
                "max_midspan": self.max_midspan, "static_sag": self.static_sag, "status": self.status.value,
                "success": self.success, "message": self.message, "seconds": self.seconds,
                "samples": int(self.t.size)}

    def table(self) -> Table:
        cols = [Column("t", "s", self.t), Column("x", "m", self.x)]
        cols += [Column(d, "m", self.q[j]) for j, d in enumerate(("z_c", "z_f", "z_e"))]
        cols += [Column("s", "m", self.gap), Column("w under vehicle", "m", self.deflection),
                 Column("current", "A", self.current), Column("force", "N", self.force)]
        cols += [Column(f"midspan {k + 1}", "m", self.midspan[k]) for k in range(self.midspan.shape[0])]
        return Table(tuple(cols))


@dataclass
class SpeedSweep:
    """Largest gap deviation and beam deflections of travel runs against the speed."""

    v_kmh: np.ndarray  # [km/h]
    max_gap: np.ndarray  # [m]
    max_deflection: np.ndarray  # under the vehicle [m]
    max_midspan: np.ndarray  # [m]
    statuses: list
    resonance_kmh: dict  # span-passing speeds v = f L of the car-body and beam modes [km/h]
    status: Status
    success: bool
    message: str
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"v_kmh": self.v_kmh, "max_gap": self.max_gap, "max_deflection": self.max_deflection,
                "max_midspan": self.max_midspan, "statuses": [s.value for s in self.statuses],
                "resonance_kmh": self.resonance_kmh, "status": self.status.value, "success": self.success,
                "message": self.message, "seconds": self.seconds}

    def table(self) -> Table:
        return Table((Column("v", "km/h", self.v_kmh), Column("max |s|", "m", self.max_gap),
                      Column("max |w| under vehicle", "m", self.max_deflection),
                      Column("max midspan", "m", self.max_midspan)))


class _Guideway:
    """Modal data of one span and the vehicle's matrices, as plain arrays for the stepping loop."""

    def __init__(self, p: CoupledParams, force: str, load: str):
        bd = p.beam()
        self.L = p.span
        self.nm = int(p.n_modes)
        k = np.arange(1, self.nm + 1)
        self.kpi = k * math.pi / self.L
        self.m_b = bd.mass_per_length * self.L / 2.0
        self.w = k**2 * p.omega1
        self.zeta = np.full(self.nm, p.eta)
        rp = p.replace(guideway="rigid")
        M, C, K = passive_matrices(rp)
        self.vehicle = load == "vehicle"
        nv = 3 if self.vehicle else 0
        n = nv + self.nm
        self.nv, self.n = nv, n
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        if self.vehicle:
            A[n:n + 3, :3] = -np.linalg.solve(M, K)
            A[n:n + 3, n:n + 3] = -np.linalg.solve(M, C)
        A[n + nv:, nv:n] = -np.diag(self.w**2)
        A[n + nv:, n + nv:] = -np.diag(2 * self.zeta * self.w)
        self.A = A
        self.mf = force_model(p, force)
        self.F0 = p.derived().F0
        self.m_e = p.m_e
        self.pd = p.controller == "pd"
        self.gains = tuple(float(k) for k in p.gains)
        self.s1, self.r1 = np.zeros(1), np.zeros(1)  # reused one-sample buffers for the force model

    def static_sag(self) -> float:
        """Midspan sag of one span under ``F0`` at midspan (all modes)."""
        phi = np.sin(self.kpi * self.L / 2)
        return float(np.sum(phi**2 * self.F0 / (self.m_b * self.w**2)))


def _rows(g: _Guideway, phi: np.ndarray, dphi: np.ndarray, v: float):
    """``(c_s, c_r, u, b)`` at the vehicle's position: ``s = c_s . y``, the force model's second argument
    ``r = c_r . y`` (``s'`` under PD, the current under state feedback), the force direction ``u`` and the
    static load ``b = F0 u_beam`` (``y' = A y + u dF + b``)."""
    n, nv = g.n, g.nv
    u = np.zeros(2 * n)
    u[n + nv:] = phi * (1.0 / g.m_b)
    bvec = g.F0 * u
    cs, cr = np.zeros(2 * n), np.zeros(2 * n)
    if not g.vehicle:
        return cs, cr, u, bvec
    u[n + 2] = -1.0 / g.m_e
    cs[2], cs[nv:n] = 1.0, -phi  # s = z_e - phi.Q
    if g.pd:  # s' = z_e' - phi.Q' - v dphi.Q
        cr[n + 2], cr[n + nv:], cr[nv:n] = 1.0, -phi, -v * dphi
    else:  # i = -(f1 w + f2 w' + f3 z_e + f4 z_e')
        f1, f2, f3, f4 = g.gains
        cr[2], cr[n + 2] = -f3, -f4
        cr[nv:n] = -(f1 * phi + f2 * v * dphi)
        cr[n + nv:] = -f2 * phi
    return cs, cr, u, bvec


def _remainder(g: _Guideway, y: np.ndarray, cs: np.ndarray, cr: np.ndarray):
    """``(g, s, r)``: the force model's nonlinear remainder (beyond ``mu1 s + mu2 r``) at state ``y``."""
    s, r = float(cs @ y), float(cr @ y)
    if not g.vehicle or g.mf.is_linear:
        return 0.0, s, r
    g.s1[0], g.r1[0] = s, r
    return float(g.mf.remainder(g.s1, g.r1)[0][0]), s, r


def _shapes(g: _Guideway, k: int, sps: int, end: bool):
    """Mode shapes and slopes at the vehicle after ``k`` steps (``end``: at the far pier of the span)."""
    xi = g.L if end else (k % sps) * (g.L / sps)
    return np.sin(g.kpi * xi), g.kpi * np.cos(g.kpi * xi)


class _Stepper:
    """Trapezoidal rule for ``y' = A y + u(t) (c(t).y + g(y)) + b(t)``: the linear force implicitly
    (Sherman-Morrison on the constant ``(I - h A)^-1``), the small remainder ``g`` by a predictor (its
    value at the step's start) and two corrector passes."""

    def __init__(self, g: _Guideway, h: float):
        self.g, self.h = g, h
        self.P = np.linalg.inv(np.eye(2 * g.n) - h * g.A)
        mu = g.mf.mu
        self.mu1, self.mu2 = mu[0], mu[1]

    def state(self, y, phi, dphi, v, rem: float | None = None):
        """Everything of the right-hand side at ``y``: ``(f, rows, outputs (dF, s, w, i), remainder)``."""
        g = self.g
        cs, cr, u, b = _rows(g, phi, dphi, v)
        c = self.mu1 * cs + self.mu2 * cr
        if rem is None:
            rem, s, r = _remainder(g, y, cs, cr)
        else:
            s, r = float(cs @ y), float(cr @ y)
        dF = float(c @ y) + rem
        f = g.A @ y + u * dF + b
        w = float(phi @ y[g.nv:g.n])
        i = (g.mf.kp * s + g.mf.kd * r) if g.pd else r
        return f, (cs, cr, u, b, c), (dF, s, w, i), rem

    def step(self, y, f, rem0, phi1, dphi1, v):
        g, h, P = self.g, self.h, self.P
        cs, cr, u, b = _rows(g, phi1, dphi1, v)
        c = self.mu1 * cs + self.mu2 * cr
        Pu = P @ u
        den = 1.0 - h * float(c @ Pu)
        base = y + h * (f + b)
        rem = rem0
        for _ in range(4):
            x = P @ (base + (h * rem) * u)
            z = x + Pu * (h * float(c @ x) / den)
            rem_new, _, _ = _remainder(g, z, cs, cr)
            if abs(rem_new - rem) <= 1e-7 * (abs(rem_new) + 1e-4 * g.F0):
                break
            rem = rem_new
        return z, rem_new  # (the remainder at z, for the next step)


def _step_loop(g: _Guideway, v: float, n_spans: int, sps: int, dt: float):
    """All spans in fixed steps; returns the records and the modal state at every span exit."""
    n, nv = g.n, g.nv
    N = n_spans * sps
    rec = np.full((N + 1, 4 + nv), np.nan)  # dF, s, w, i, vehicle DOFs
    modal = np.zeros((N + 1, 2 * g.nm))
    exits = np.zeros((n_spans, 2 * g.nm))
    st = _Stepper(g, 0.5 * dt)
    y = np.zeros(2 * n)
    f, _, out, rem = st.state(y, *_shapes(g, 0, sps, False), v)
    for k in range(N + 1):
        rec[k, :4] = out
        rec[k, 4:] = y[:nv]
        modal[k, :g.nm], modal[k, g.nm:] = y[nv:n], y[n + nv:]
        if g.vehicle and out[1] <= -0.999 * g.mf.delta0:
            return rec[:k + 1], modal[:k + 1], exits, Status.GAP_CLOSED
        if not math.isfinite(out[0]):
            return rec[:k + 1], modal[:k + 1], exits, Status.DIVERGED
        if k == N:
            break
        at_pier = (k + 1) % sps == 0
        phi1, dphi1 = _shapes(g, k + 1, sps, at_pier)
        y, rem = st.step(y, f, rem, phi1, dphi1, v)
        if at_pier:  # exit: store the span's state; the next span starts at rest
            exits[(k + 1) // sps - 1] = np.r_[y[nv:n], y[n + nv:]]
            y[nv:n] = 0.0
            y[n + nv:] = 0.0
            phi1, dphi1 = _shapes(g, k + 1, sps, False)
            rem = None
        f, _, out, rem = st.state(y, phi1, dphi1, v, rem)
    return rec, modal, exits, Status.COMPLETE


def free_vibration(g: _Guideway, state: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Modal displacements ``(n_modes, len(tau))`` of damped free vibration from ``state = (q, q')``."""
    q0, v0 = state[:g.nm, None], state[g.nm:, None]
    w, z = g.w[:, None], g.zeta[:, None]
    wd = w * np.sqrt(np.maximum(1.0 - z**2, 1e-12))
    e = np.exp(-z * w * tau[None, :])
    return e * (q0 * np.cos(wd * tau) + (v0 + z * w * q0) / wd * np.sin(wd * tau))


def _midspans(g: _Guideway, modal: np.ndarray, exits: np.ndarray, t: np.ndarray, sps: int, dt: float):
    """Midspan deflection of every span over ``t``: zero before the vehicle, modal while loaded, free after."""
    n_spans = exits.shape[0]
    phim = np.sin(g.kpi * g.L / 2)
    out = np.zeros((n_spans, t.size))
    for s in range(n_spans):
        a, b = s * sps, (s + 1) * sps
        if a >= modal.shape[0]:
            break
        seg = modal[a:min(b, modal.shape[0] - 1) + 1, :g.nm] @ phim
        if b < modal.shape[0]:
            seg[-1] = float(exits[s, :g.nm] @ phim)
        out[s, a:a + seg.size] = seg
        if b < t.size - 1:
            tau = t[b + 1:] - t[b]
            out[s, b + 1:] = phim @ free_vibration(g, exits[s], tau)
    return out


def travel(params: CoupledParams, v_kmh: float, *, force: str = "taylor3", dt: float = DT,
           load: str = "vehicle") -> TravelResult:
    """One passage at ``v_kmh`` [km/h] over ``n_spans`` spans; ``load="constant"`` replaces the vehicle by ``F0``."""
    t0 = time.perf_counter()
    v_kmh = positive_number(v_kmh, "v", "km/h")
    dt = positive_number(dt, "dt", "s")
    check_force_model(force)
    if load not in LOADS:
        raise ParameterError(f"load must be one of {', '.join(LOADS)}, not {load!r}")
    if not params.flexible:
        raise ParameterError("a travel run needs guideway=flexible")
    v = v_kmh * KMH
    p = params.replace(v=v)
    require_stable_equilibrium(p)  # the unit at midspan (C1) must be stable before anything is simulated
    g = _Guideway(p, force, load)
    n_spans = int(p.n_spans)
    sps = max(4, math.ceil(g.L / (v * dt)))
    if n_spans * sps > 2_000_000:
        raise ParameterError(f"v = {v_kmh:g} km/h with dt = {dt:g} s needs {n_spans * sps} steps (at most 2e6)")
    h = g.L / (v * sps)
    rec, modal, exits, status = _step_loop(g, v, n_spans, sps, h)
    t = h * np.arange(rec.shape[0])
    mid = _midspans(g, modal, exits, t, sps, h)
    q = rec[:, 4:].T if g.vehicle else np.zeros((3, t.size))
    gap, w = rec[:, 1], rec[:, 2]
    cur = g.mf.I0 + rec[:, 3]
    frc = g.F0 + rec[:, 0]
    msg = {Status.COMPLETE: f"travelled {n_spans} spans at {v_kmh:g} km/h",
           Status.GAP_CLOSED: f"the air gap closed at x = {v * t[-1]:.4g} m",
           Status.DIVERGED: f"the integration failed at x = {v * t[-1]:.4g} m"}[status]
    if status == Status.COMPLETE and g.vehicle:
        peak = float(np.abs(gap).max()) / p.delta0
        if peak > 0.5:
            status = Status.INVALID
            msg += f"; the gap changes by up to {peak:.2f} delta0, far outside the small-gap model"
        if float(cur.min()) < 0:
            status = Status.INVALID
            x_rev = float(v * t[int(np.argmin(cur))])
            msg += (f"; the coil current I0 + i becomes negative ({float(cur.min()):.3g} A at x = {x_rev:.4g} m), "
                    "which a real magnet cannot do")
    return TravelResult(v=v, t=t, x=v * t, q=q, gap=gap, deflection=w, current=cur, force=frc, midspan=mid,
                        max_gap=float(np.abs(gap).max()), max_deflection=float(np.abs(w).max()),
                        max_midspan=float(np.abs(mid).max()), static_sag=g.static_sag(), status=status,
                        success=status == Status.COMPLETE, message=msg, seconds=time.perf_counter() - t0)


def speed_sweep(params: CoupledParams, v_from: float = 50.0, v_to: float = 600.0, n: int = 50, *,
                force: str = "taylor3", dt: float = DT, callback=None) -> SpeedSweep:
    """Travel runs at ``n`` speeds from ``v_from`` to ``v_to`` [km/h]: the maxima against the speed."""
    t0 = time.perf_counter()
    v_from, v_to = positive_number(v_from, "from", "km/h"), positive_number(v_to, "to", "km/h")
    if isinstance(n, bool) or int(n) != n or not 1 <= n <= 2000:
        raise ParameterError(f"n must be a whole number between 1 and 2000, not {n!r}")
    speeds = np.linspace(v_from, v_to, int(n))
    mg, md, mm = (np.full(speeds.size, np.nan) for _ in range(3))
    sts: list[Status] = []
    for k, vk in enumerate(speeds):
        r = travel(params, vk, force=force, dt=dt)
        mg[k], md[k], mm[k] = r.max_gap, r.max_deflection, r.max_midspan
        sts.append(r.status)
        if callback is not None and callback(r, (k + 1) / speeds.size) is False:
            return _sweep(speeds[:k + 1], mg[:k + 1], md[:k + 1], mm[:k + 1], sts, params, Status.CANCELLED,
                          "cancelled", t0)
    bad = [s for s in sts if s != Status.COMPLETE]
    status = Status.COMPLETE if not bad else (Status.INVALID if all(s == Status.INVALID for s in bad)
                                              else Status.FAILED)
    msg = f"{speeds.size} speeds from {v_from:g} to {v_to:g} km/h"
    if bad:
        msg += f"; {len(bad)} runs were not complete ({', '.join(sorted({s.value for s in bad}))})"
    return _sweep(speeds, mg, md, mm, sts, params, status, msg, t0)


def _sweep(speeds, mg, md, mm, sts, params: CoupledParams, status: Status, msg: str, t0: float) -> SpeedSweep:
    from .linear import linear_modes

    modes = linear_modes(params)
    res = {}
    for f, lab, z in zip(modes.frequencies_hz, modes.labels, modes.damping_ratios):
        if z < 1 and lab in ("z_c", "z_g") and lab not in res:
            res[lab] = float(f * params.span / KMH)
    return SpeedSweep(speeds, mg, md, mm, sts, res, status, status == Status.COMPLETE, msg,
                      time.perf_counter() - t0)


def moving_force_response(params: CoupledParams, v_kmh: float, force: float, t) -> np.ndarray:
    """Classical first-mode midspan deflection of an undamped simply supported span under a constant moving force.

    ``w(L/2, t) = (P / k1) / (1 - a^2) (sin(W t) - a sin(w1 t))`` for
    ``0 <= t <= L/v`` with ``W = pi v / L``, ``a = W / w1`` and
    ``k1 = m_b w1^2`` (the textbook moving-load solution, e.g. Fryba,
    "Vibration of solids and structures under moving loads").
    """
    v = positive_number(v_kmh, "v", "km/h") * KMH
    bd = params.beam()
    m = bd.mass_per_length * params.span / 2.0
    W = math.pi * v / params.span
    a = W / params.omega1
    if abs(1.0 - a * a) < 1e-9:
        raise ParameterError("the speed is exactly the critical speed of the first mode")
    t = np.asarray(t, dtype=float)
    return force / (m * params.omega1**2) / (1.0 - a * a) * (np.sin(W * t) - a * np.sin(params.omega1 * t))
