"""Array forms of the force laws' sample loops, for the Python route (:mod:`maglev.kernels.switch`).

The laws themselves are not written again: the smooth ones (:func:`~maglev.kernels.magnet._taylor3`,
:func:`~maglev.kernels.magnet._exact_open`) are plain arithmetic, so their Python originals evaluate whole
arrays at once; a law with branches (bounded, cubic through ``law_value``, or an exact law past a closed
gap) runs the Python twin's loop sample by sample. ``tests/test_kernel_switch.py`` pins each to its
compiled kernel.
"""

from __future__ import annotations

import numpy as np

from . import magnet
from .magnet import KIND_EXACT, KIND_LINEAR, KIND_TAYLOR3, P_D0, P_GMAX, P_I0, P_IMAX, P_KI, P_KZ, P_SKID
from .twins import python_twin


def _twin(name: str):
    return python_twin(getattr(magnet, name))


def law_samples(kind, prm, s, sd, i):
    """:func:`maglev.kernels.magnet.law_samples` on arrays."""
    s, sd, i = (np.asarray(x, dtype=float) for x in (s, sd, i))
    zero = np.zeros_like(s)
    if kind == KIND_LINEAR:
        return zero, zero.copy(), zero.copy(), zero.copy()
    if kind == KIND_TAYLOR3:
        g, gs, _, gi = magnet._taylor3.py_func(prm, s, i)
        return g, gs, zero, gi
    if kind == KIND_EXACT and np.all(prm[P_D0] + s > 0.0):
        g, gs, _, gi = magnet._exact_open.py_func(prm, s, i)
        return g, gs, zero, gi
    return _twin("law_samples")(kind, prm, s, sd, i)


def taylor_error_terms(prm, s, i):
    """:func:`maglev.kernels.magnet.taylor_error_terms` on arrays (the gap open at every sample)."""
    s, i = np.asarray(s, dtype=float), np.asarray(i, dtype=float)
    if not np.all(prm[P_D0] + s > 0.0):
        return _twin("taylor_error_terms")(prm, s, i)
    ex = magnet._exact_open.py_func(prm, s, i)[0]
    ta = magnet._taylor3.py_func(prm, s, i)[0]
    return float(np.max(np.abs(ta - ex))), float(np.max(np.abs(ex + prm[P_KI] * i - prm[P_KZ] * s)))


def phase_counts(prm, s, i):
    """:func:`maglev.kernels.magnet.phase_counts` on arrays."""
    u, gap = prm[P_I0] + np.asarray(i, dtype=float), prm[P_D0] + np.asarray(s, dtype=float)
    return (int(np.count_nonzero(u <= 0.0)), int(np.count_nonzero(u >= prm[P_IMAX])),
            int(np.count_nonzero(gap < prm[P_SKID])), int(np.count_nonzero(gap > prm[P_GMAX])))
