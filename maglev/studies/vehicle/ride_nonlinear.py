"""One Monte Carlo ride sample of the whole car with every magnet's own nonlinear force (rigid guideway).

The linearised car of :mod:`.ride_quality` plus, for every magnet, the remainder ``g_k(s_k, sd_k, i_k)`` of its
own force model beyond the linear part (:class:`.travel._Remainder`, the travel run's), on the rail sampled at
the magnet's own position: ``s_k = b_k.q - z_r,k``, ``sd_k = b_k.q' - v dz_r,k/dx`` and the current ``kp s + kd
sd`` (PD) or ``cq_k.q + cv_k.q' + r_r,k`` (state feedback). The trapezoidal rule, implicit in the linear part
and (by Newton, :func:`.travel._nonlinear_step`) in every ``g_k``, steps the first-order form on the ride's
grid (:data:`.ride_quality.STEPS_PER_PERIOD` steps per period of the shortest wavelength), the rail fading in
over the first half of the lead the indices leave out. Plain Python: about
0.15 ms a step, so kilometres at speed take minutes; a step that does not settle makes the sample fail.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import NotConvergedError
from ...models.irregularity import rail_offsets
from ...models.vehicle import current_rows, gap_rows
from .linear import POSITIONS
from .travel import _nonlinear_force, _nonlinear_step, _Remainder


@dataclass
class _Car:
    """What the travel run's Newton step reads: the state size and ``M^-1``."""

    n: int
    Minv: np.ndarray


def nonlinear_record(lin, irr, length: float, seed: int, force: str, dt: float, lead: float):
    """``(dt, acc (N, 3), gap (N, K), current (N, K))`` of one sample after the ``lead`` [m] (the record's rows
    at ``x >= 0``); raises :class:`NotConvergedError` where a step does not settle."""
    p = lin.params
    v = float(p.v)
    M, Cm, K = lin.matrices
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ Cm]])
    B = gap_rows(p)
    Cq, Cv = current_rows(p)
    pd = p.controller == "pd"
    rows_q, rows_v = (np.zeros_like(B), B) if pd else (Cq, Cv)
    mu1, mu2 = lin.mu[:, 0], lin.mu[:, 1]
    rem, car = _Remainder(p, force), _Car(n, Minv)
    body = np.array([lin.dofs.body_row(lin.position(k), p.layout) for k in POSITIONS])
    smp = irr.sample(length + lead + p.body_length, seed, repeat=True)
    t = np.arange(int(math.ceil((length + lead) / (v * dt))) + 1) * dt
    x = v * t - lead
    z, dz = smp.at(x[:, None] + lin.x_magnets[None, :])
    # the rail fades in over the lead's first half ((1 - cos)/2 in x): a car set down at rest on a rail
    # millimetres off its gap would start with a blow the linear run absorbs but a magnet's law need not
    u = np.clip((x + lead) / (0.5 * lead), 0.0, 1.0)
    ramp = 0.5 * (1 - np.cos(math.pi * u))
    slope = np.where(u < 1, math.pi * np.sin(math.pi * u) / lead, 0.0)  # d ramp / dx
    z, dz = z * ramp[:, None], dz * ramp[:, None] + z * slope[:, None]

    def at(k: int):
        s_r, r_r = rail_offsets(p, z[k], dz[k])
        rows = (B, rows_q, rows_v, None, s_r, r_r, np.zeros_like(B), -v * dz[k])
        force_lin = -B.T @ (mu1 * s_r + mu2 * r_r)  # the linear force's rail part (both controllers)
        return A, np.concatenate([np.zeros(n), Minv @ force_lin]), rows

    keep = x >= 0
    out_acc, out_gap, out_cur = [], [], []
    y = np.zeros(2 * n)
    start = at(0)
    for k in range(t.size):
        if k:
            end = at(k)
            A0, f0, r0 = start
            rhs = y + 0.5 * dt * (A0 @ y + f0 + _nonlinear_force(car, rem, y, r0) + end[1])
            y, ok = _nonlinear_step(car, rem, y, start, end, dt, rhs)
            if not ok or not np.all(np.isfinite(y)):
                raise NotConvergedError(f"the nonlinear ride sample's step did not settle at x = {x[k]:.4g} m")
            start = end
        if keep[k]:
            _, f, rows = start
            a = (A @ y + f + _nonlinear_force(car, rem, y, rows))[n:]
            s = B @ y[:n] + rows[4]
            sd = B @ y[n:] + rows[7]
            out_acc.append(body @ a)
            out_gap.append(s)
            out_cur.append(p.kp * s + p.kd * sd if pd else Cq @ y[:n] + Cv @ y[n:] + rows[5])
    return dt, np.array(out_acc), np.array(out_gap), np.array(out_cur)


__all__ = ["nonlinear_record"]
