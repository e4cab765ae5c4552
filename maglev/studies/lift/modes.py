"""Linear analysis of the lift model about its equilibrium."""

from __future__ import annotations

import math

import numpy as np

from ...models.lift import LiftParams, equilibrium_eigenvalues
from ...status import Status
from .results import LiftModes


def linear_modes(params: LiftParams) -> LiftModes:
    """Eigenvalues, natural frequencies and damping ratios of the linearised closed loop."""
    ev = equilibrium_eigenvalues(params)
    ev = ev[np.argsort(np.abs(ev))]
    modes = ev[ev.imag >= 0]
    mag = np.abs(modes)
    freqs = mag / (2 * math.pi)
    zeta = np.where(mag > 0, -modes.real / np.where(mag > 0, mag, 1.0), 1.0)
    stable = bool(np.max(ev.real) < 0)
    d = params.derived()
    if stable:
        msg = f"stable equilibrium; first mode {freqs[0]:.4g} Hz (damping ratio {zeta[0]:.3g})"
    else:
        msg = f"unstable equilibrium (largest real part {np.max(ev.real):.3g} 1/s); kp must exceed {d.kp_min:.4g} A/m"
    return LiftModes(ev, freqs, zeta, stable, True, msg, d.kp_min, Status.COMPLETE if stable else Status.UNSTABLE)
