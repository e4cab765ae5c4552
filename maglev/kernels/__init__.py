"""Compiled kernels (numba): the one definition of each force law, the shooting integrator, the
harmonic-balance residual (:mod:`.aft`) and the continuation's corrector around it (:mod:`.corrector`), and the
Floquet monodromy product (:mod:`.floquet`).

Everything here is a plain function over numbers and arrays, compiled with
``numba.njit(cache=True)`` (the machine code is cached on disk beside the
module, or under ``NUMBA_CACHE_DIR``), so harmonic balance, time integration
and shooting evaluate the *same* force law. Each compiled function keeps its
Python original as ``.py_func``; the tests pin the two to each other.

The first call in a fresh environment compiles (a few seconds, see
``bench/README.md``); :func:`warm_up` pays that cost once, off any GUI thread.
"""

from __future__ import annotations

from .magnet import (
    KIND_BOUNDED,
    KIND_CUBIC,
    KIND_EXACT,
    KIND_LINEAR,
    KIND_TAYLOR3,
    LAW_KINDS,
    N_PRM,
    law_samples,
    law_value,
    phase_counts,
    taylor_error_terms,
)


def warm_up() -> float:
    """Compile (or load from the disk cache) every kernel; returns the seconds it took."""
    import time

    t0 = time.perf_counter()
    from .aft import warm_up as _warm_aft
    from .corrector import warm_up as _warm_corrector
    from .floquet import warm_up as _warm_floquet
    from .shooting import warm_up as _warm_shooting

    _warm_laws()
    _warm_shooting()
    _warm_aft()
    _warm_corrector()
    _warm_floquet()
    return time.perf_counter() - t0


def _warm_laws() -> None:
    """The force law's sample loop and the validity loops (the harmonic-balance kernels inline the law)."""
    import numpy as np

    s = np.zeros(2)
    prm = np.ones(N_PRM)
    law_samples(KIND_TAYLOR3, prm, s, s, s)
    taylor_error_terms(prm, s, s)
    phase_counts(prm, s, s)


__all__ = ["KIND_LINEAR", "KIND_TAYLOR3", "KIND_EXACT", "KIND_BOUNDED", "KIND_CUBIC", "LAW_KINDS", "N_PRM",
           "law_value", "law_samples", "warm_up"]
