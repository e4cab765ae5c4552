"""Study C2: the vehicle travelling at speed ``v`` over ``n_spans`` identical simply supported spans.

Each span carries its first ``n_modes`` bending modes ``sin(k pi x / L)``
(modal mass ``rho A L / 2 = m_b``, frequency ``k^2 omega1``, damping ratio
``eta``); piers are rigid and a span is at rest until the vehicle arrives.
The magnet force acts on the span under the vehicle at ``x = v t``; the
gap change is ``s = z_e - w(vt, t)`` with ``w = sum phi_k(x) q_k`` and its
rate includes the convective term ``v dphi/dx q``. The steady lift, and
so the equilibrium current, follows the speed (``LiftParams.v``).

Only the loaded span is coupled to the vehicle, so the integration carries
the three vehicle DOFs and the ``n_modes`` of that span
(:mod:`.stepping`: the trapezoidal rule, the step fitted so that every span
passage has a whole number of steps; a speed sweep advances all speeds
together). A span the vehicle has left vibrates freely; its motion is the
closed-form damped free vibration from its state at the exit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ...errors import ParameterError
from ...models.coupled import CoupledParams, rail_offsets, require_stable_equilibrium
from ...models.irregularity import ProfileSample
from ...models.magnet_force import check_force_model
from ...parameters import positive_number, speed_kmh
from ...periodic.validity import reversal
from ...results import Column, Table
from ...status import Status
from ...timedomain import travel as stepping
from ...timedomain.travel import SWEEP_STEPS, Guideway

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
    acc: np.ndarray | None = None  # car-body vertical acceleration [m/s^2]
    rail: np.ndarray | None = None  # the rail profile z_r under the vehicle [m] (a rough rail; None: smooth)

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
        if self.rail is not None:
            cols.append(Column("rail z_r", "m", self.rail))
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
    messages: list = field(default_factory=list)  # each run's own message (why it is not complete)

    def to_dict(self) -> dict:
        return {"v_kmh": self.v_kmh, "max_gap": self.max_gap, "max_deflection": self.max_deflection,
                "max_midspan": self.max_midspan, "statuses": [s.value for s in self.statuses],
                "messages": list(self.messages), "resonance_kmh": self.resonance_kmh, "status": self.status.value,
                "success": self.success, "message": self.message, "seconds": self.seconds}

    def table(self) -> Table:
        return Table((Column("v", "km/h", self.v_kmh), Column("max |s|", "m", self.max_gap),
                      Column("max |w| under vehicle", "m", self.max_deflection),
                      Column("max midspan", "m", self.max_midspan)))


def travel(params: CoupledParams, v_kmh: float, *, force: str = "taylor3", dt: float = DT,
           load: str = "vehicle", rail: ProfileSample | None = None) -> TravelResult:
    """One passage at ``v_kmh`` [km/h] over ``n_spans`` spans; ``load="constant"`` replaces the vehicle by ``F0``.

    ``rail``: a rough rail (:class:`maglev.models.irregularity.ProfileSample`, from ``x = 0``), which adds to the
    bending beam under the magnet in the gap the magnet and the controller see.
    """
    t0 = time.perf_counter()
    v_kmh = speed_kmh(v_kmh, "v")
    dt = positive_number(dt, "dt", "s")
    check_force_model(force)
    if load not in LOADS:
        raise ParameterError(f"load must be one of {', '.join(LOADS)}, not {load!r}")
    if not params.flexible:
        raise ParameterError("a travel run needs guideway=flexible")
    v = v_kmh * KMH
    p = params.replace(v=v)
    require_stable_equilibrium(p)  # the unit at midspan (C1) must be stable before anything is simulated
    n_spans = int(p.n_spans)
    sps = max(4, math.ceil(p.span / (v * dt)))
    if n_spans * sps > 2_000_000:
        raise ParameterError(f"v = {v_kmh:g} km/h with dt = {dt:g} s needs {n_spans * sps} steps (at most 2e6)")
    g = Guideway(p, force, load, np.array([v]))
    if rail is not None:
        z, dz = rail.at(p.span / sps * np.arange(n_spans * sps + 1))
        s_r, r_r = rail_offsets(p, z, dz)
        g.set_rail(s_r[:, None], r_r[:, None])
    res = stepping.run(g, n_spans, sps)
    out = _result(g, res, 0, p, n_spans, sps, t0)
    if rail is not None:
        out.rail = z[:out.t.size]
    return out


def _result(g: Guideway, res: stepping.Passage, j: int, p: CoupledParams, n_spans: int, sps: int,
            t0: float) -> TravelResult:
    """The :class:`TravelResult` of speed ``j`` of a batch."""
    v = float(g.v[j])
    last = int(res.last[j])
    if res.status[j] == Status.GAP_CLOSED and last > 0:
        last -= 1  # the step that closed the gap is past the model (the magnet at the rail, the force's pole): the
        # run is reported up to the last step with the gap open, so no maximum below carries its overflow
    rec = res.rec[:last + 1, j]
    h = p.span / (v * sps)
    t = h * np.arange(last + 1)
    mid = stepping.midspans(g, res.modal[:last + 1, j], res.exits[j], t, sps)
    q = rec[:, 4:].T if g.vehicle else np.zeros((3, t.size))
    gap, w = rec[:, 1], rec[:, 2]
    cur = g.I0[j] + rec[:, 3]
    frc = g.F0[j] + rec[:, 0]
    status = res.status[j]
    msg = {Status.COMPLETE: f"travelled {n_spans} spans at {v / KMH:g} km/h",
           Status.GAP_CLOSED: f"the air gap closed at x = {v * t[-1]:.4g} m",
           Status.DIVERGED: f"the integration failed at x = {v * t[-1]:.4g} m"}[status]
    if status == Status.COMPLETE and g.vehicle:
        peak = float(np.abs(gap).max()) / p.delta0
        if peak > 0.5:
            status = Status.INVALID
            msg += f"; the gap changes by up to {peak:.2f} delta0, far outside the small-gap model"
        rev = reversal(cur)
        if rev.share > 0:
            status = Status.INVALID if rev.outside else status
            x_rev = float(v * t[rev.index])
            pier = abs(x_rev - p.span * round(x_rev / p.span)) <= 0.02 * p.span
            where = ", a pier, where the gap rate jumps with the rail's slope" if pier else ""
            msg += "; " + rev.words(f"x = {x_rev:.4g} m{where}")
    acc = None if res.acc is None else res.acc[:last + 1, j]
    return TravelResult(v=v, t=t, x=v * t, q=q, gap=gap, deflection=w, current=cur, force=frc, midspan=mid,
                        max_gap=float(np.abs(gap).max()), max_deflection=float(np.abs(w).max()),
                        max_midspan=float(np.abs(mid).max()), static_sag=float(g.static_sag()[j]), status=status,
                        success=status == Status.COMPLETE, message=msg, seconds=time.perf_counter() - t0, acc=acc)


def speed_sweep(params: CoupledParams, v_from: float = 50.0, v_to: float = 600.0, n: int = 50, *,
                force: str = "taylor3", steps_per_span: int = SWEEP_STEPS) -> SpeedSweep:
    """Travel runs at ``n`` speeds from ``v_from`` to ``v_to`` [km/h], all advanced together.

    Every speed takes ``steps_per_span`` steps per span (its step is
    ``L / (v steps_per_span)``: 1 ms at 200 km/h with the default 450,
    finer above, coarser below where the passage is slow and smooth).
    """
    t0 = time.perf_counter()
    v_from, v_to = speed_kmh(v_from, "from"), speed_kmh(v_to, "to")
    if isinstance(n, bool) or int(n) != n or not 1 <= n <= 2000:
        raise ParameterError(f"n must be a whole number between 1 and 2000, not {n!r}")
    if isinstance(steps_per_span, bool) or int(steps_per_span) != steps_per_span or not 4 <= steps_per_span <= 1e5:
        raise ParameterError(f"steps_per_span must be a whole number between 4 and 1e5, not {steps_per_span!r}")
    check_force_model(force)
    if not params.flexible:
        raise ParameterError("a speed sweep needs guideway=flexible")
    speeds = np.linspace(v_from, v_to, int(n))
    for vk in speeds:
        require_stable_equilibrium(params.replace(v=vk * KMH))
    n_spans = int(params.n_spans)
    g = Guideway(params, force, "vehicle", speeds * KMH)
    res = stepping.run(g, n_spans, int(steps_per_span))
    runs = [_result(g, res, j, params.replace(v=float(g.v[j])), n_spans, int(steps_per_span), t0)
            for j in range(speeds.size)]
    sts = [r.status for r in runs]
    bad = [s for s in sts if s != Status.COMPLETE]
    status = Status.COMPLETE if not bad else (Status.INVALID if all(s == Status.INVALID for s in bad)
                                              else Status.FAILED)
    msg = f"{speeds.size} speeds from {v_from:g} to {v_to:g} km/h"
    if bad:
        msg += "; " + _not_complete(runs, params)
    out = _sweep(speeds, np.array([r.max_gap for r in runs]), np.array([r.max_deflection for r in runs]),
                 np.array([r.max_midspan for r in runs]), sts, params, status, msg, t0)
    out.messages = [r.message for r in runs]
    return out


def _not_complete(runs: list[TravelResult], params: CoupledParams) -> str:
    """Why the runs that are not complete are not, in words: how many, at which speeds, for which reasons."""
    bad = [r for r in runs if r.status != Status.COMPLETE]
    reasons: dict[str, list[float]] = {}
    for r in bad:
        v = r.v / KMH
        if r.status == Status.GAP_CLOSED:
            reasons.setdefault("the air gap closed", []).append(v)
        elif r.status == Status.DIVERGED:
            reasons.setdefault("the integration failed", []).append(v)
        else:
            if reversal(r.current).outside:
                reasons.setdefault("the coil current I0 + i becomes negative, which a real magnet cannot do",
                                   []).append(v)
            if r.max_gap > 0.5 * params.delta0:
                reasons.setdefault("the gap changes by more than 0.5 delta0, outside the small-gap model",
                                   []).append(v)
    parts = [f"{why} at {len(vs)} speed{'s' if len(vs) > 1 else ''} ({min(vs):.4g}..{max(vs):.4g} km/h)"
             for why, vs in reasons.items()]
    return (f"{len(bad)} of {len(runs)} runs not complete ({', '.join(sorted({r.status.value for r in bad}))}): "
            + "; ".join(parts))


def _sweep(speeds, mg, md, mm, sts, params: CoupledParams, status: Status, msg: str, t0: float) -> SpeedSweep:
    from .linear import linear_modes

    modes = linear_modes(params)
    res = {}
    for f, lab, z in zip(modes.frequencies_hz, modes.labels, modes.damping_ratios, strict=True):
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
    v = speed_kmh(v_kmh, "v") * KMH
    bd = params.beam()
    m = bd.mass_per_length * params.span / 2.0
    W = math.pi * v / params.span
    a = W / params.omega1
    if abs(1.0 - a * a) < 1e-9:
        raise ParameterError("the speed is exactly the critical speed of the first mode")
    t = np.asarray(t, dtype=float)
    return force / (m * params.omega1**2) / (1.0 - a * a) * (np.sin(W * t) - a * np.sin(params.omega1 * t))
