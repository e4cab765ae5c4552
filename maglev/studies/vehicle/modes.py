"""The linearised car's modes, each named by what carries most of its kinetic energy.

For an eigenpair ``lambda, phi`` of the companion matrix (state ``(q, q')``) the kinetic energy of DOF
``j`` is ``M_jj |lambda phi_j|^2 / 2`` (``M`` is diagonal); the mode's kind is that of the group (the
body's bounce, its pitch, a module's frame, a magnet, the beam) with the largest share.
"""

from __future__ import annotations

import math

import numpy as np

from ...models.system import companion_matrix
from ...models.vehicle import KINDS, DofMap, VehicleParams, linear_matrices
from ...status import Status
from .results import Mode, VehicleModes


def _shares(M: np.ndarray, vec: np.ndarray, dm: DofMap) -> dict[str, float]:
    e = np.diag(M) * np.abs(vec) ** 2
    e = e / max(float(e.sum()), 1e-300)
    out = dict.fromkeys(KINDS, 0.0)
    for j, ej in enumerate(e):
        out[dm.kind(j)[0]] += float(ej)
    return out


def linear_modes(params: VehicleParams) -> VehicleModes:
    """Every mode of the linearised car: natural frequency, damping ratio, kind and energy shares."""
    M, C, K = linear_matrices(params)
    dm = DofMap(params.layout)
    ev, vec = np.linalg.eig(companion_matrix(M, C, K))
    order = np.argsort(np.abs(ev))
    modes, overdamped = [], []
    for j in order:
        lam = complex(ev[j])
        if lam.imag < 0:
            continue
        q = vec[: dm.n, j]
        shares = _shares(M, q, dm)
        weights = np.diag(M) * np.abs(q) ** 2
        kind, number = dm.kind(int(np.argmax(weights)))
        kind = max(shares, key=shares.get)
        if kind in ("module", "magnet"):
            idx = [i for i in range(dm.n) if dm.kind(i)[0] == kind]
            number = dm.kind(idx[int(np.argmax(weights[idx]))])[1]
        mag = abs(lam)
        mode = Mode(kind, int(number), mag / (2 * math.pi), -lam.real / mag if mag > 0 else 1.0, lam, shares)
        (modes if lam.imag > 0 else overdamped).append(mode)
    stable = bool(np.max(ev.real) < 0)
    bounce = next((m for m in modes if m.kind == "bounce"), None)
    pitch = next((m for m in modes if m.kind == "pitch"), None)
    words = "; ".join(f"{m.kind} {m.f_hz:.4g} Hz (damping {m.damping:.3g})" for m in (bounce, pitch) if m)
    if stable:
        status, msg = Status.COMPLETE, f"stable; {len(modes)} oscillating modes, {words}"
    else:
        status, msg = Status.UNSTABLE, f"unstable equilibrium (largest real part {float(np.max(ev.real)):.3g} 1/s)"
    return VehicleModes(modes, overdamped, dm.names(), stable, status, status == Status.COMPLETE, msg)


__all__ = ["linear_modes"]
