"""The magnet force in the closed loop, compiled: the PD current ``i = kp s + kd r`` put into the library's
one force law (:func:`maglev.kernels.magnet.law_value`), for the time steppers.

A stepper sees the force change ``dF`` as a function of two linear functionals of its state, ``s`` (the
gap change) and ``r`` (``s'`` under PD; the current deviation itself under state feedback, with
``kp = 0, kd = 1``, so that ``i = r``: :func:`maglev.models.coupled.force_model`). :func:`current` is that
law, written once for every stepper. :func:`force` gives ``dF`` and its
derivatives for an implicit stage (TR-BDF2), :func:`remainder` the part beyond the linearised force for a
predictor-corrector (the trapezoidal travel stepper). :func:`force_values` exposes :func:`force` so a test
holds it equal to :class:`maglev.models.magnet_force.MagnetForce`.

The force vector ``fp`` is built from any force model with ``kp, kd, delta0, F0`` and ``prm`` (a
:class:`~maglev.models.magnet_force.MagnetForce`); this module imports no model.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .magnet import KIND_BOUNDED, KIND_EXACT, KIND_LINEAR, LAW_KINDS, N_SURFACES, P_KI, P_KZ, law_value

#: the force models a time stepper runs
KINDS = {name: LAW_KINDS[name] for name in ("linear", "taylor3", "exact", "bounded")}

#: layout of the kernel's force vector ``fp``: the PD gains, ``delta0`` and ``F0``, then the force law's own
#: parameter vector (:func:`maglev.kernels.magnet.parameter_vector`)
FP_KP, FP_KD, FP_D0, FP_F0, FP_LAW = range(5)
FREE = np.zeros(N_SURFACES, dtype=np.int64)  # every switching side taken from the state


def force_parameters(mf) -> np.ndarray:
    """The force model as the kernel's vector ``fp`` (``kp, kd, delta0, F0``, then the law's ``prm``)."""
    return np.concatenate([[mf.kp, mf.kd, mf.delta0, mf.F0], np.asarray(mf.prm, dtype=float)])


@numba.njit(cache=True)
def current(fp, s, r):
    """The loop's current deviation ``i = kp s + kd r`` (PD: ``r = s'``; state feedback: ``i = r``)."""
    return fp[FP_KP] * s + fp[FP_KD] * r


@numba.njit(cache=True)
def force(kind, fp, s, r):
    """``(dF, dF/ds, dF/dr, ok)`` at ``(s, r)``: the library's one force law (:func:`maglev.kernels.magnet.
    law_value`) with the current ``i = kp s + kd r`` and its linear part ``Ki i - Kz s`` added back."""
    kp, kd, d0 = fp[FP_KP], fp[FP_KD], fp[FP_D0]
    prm = fp[FP_LAW:]
    i = current(fp, s, r)
    g, gs, gsd, gi = law_value(kind, prm, s, r, i, FREE)
    Ki, Kz = prm[P_KI], prm[P_KZ]
    ok = kind == KIND_LINEAR or kind == KIND_BOUNDED or d0 + s > 0.001 * d0
    return g + Ki * i - Kz * s, gs - Kz + (gi + Ki) * kp, gsd + (gi + Ki) * kd, ok


@numba.njit(cache=True)
def remainder(kind, fp, s, r):
    """``g = dF - (Ki i - Kz s)``, ``i = kp s + kd r``: the force beyond its linear part (NaN where the exact
    model's gap is closed)."""
    g, _, _, _ = law_value(kind, fp[FP_LAW:], s, r, current(fp, s, r), FREE)
    if kind == KIND_EXACT and not fp[FP_D0] + s > 0.001 * fp[FP_D0]:
        return math.nan
    return g


def force_values(mf, s: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``(3, n)``: the compiled ``dF, dF/ds, dF/dr`` at the points ``(s, r)`` (for the test against the library)."""
    fp = force_parameters(mf)
    out = np.empty((3, np.size(s)))
    for i, (a, b) in enumerate(zip(np.ravel(s), np.ravel(r), strict=True)):
        dF, Fs, Fr, _ = force(KINDS[mf.kind], fp, float(a), float(b))
        out[:, i] = dF, Fs, Fr
    return out


__all__ = ["KINDS", "FP_KP", "FP_KD", "FP_D0", "FP_F0", "FP_LAW", "FREE", "force_parameters", "current", "force",
           "remainder",
           "force_values"]
