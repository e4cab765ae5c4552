"""Compile every numba kernel with the signatures the studies really call (what
:func:`maglev.kernels.switch.build_cache`'s separate process runs).

A kernel is compiled once per signature (argument types, array layouts), and numba's cache keeps each. The
small calls of :func:`maglev.kernels.warm_up` give one signature per kernel; the studies' own calls may
differ, and a signature missing from the cache would be compiled in the interactive process after all. So
this traces the opening curves of Studies A and C and the Duffing curve as well, with every check on.
"""

from __future__ import annotations

import os


def build_here() -> None:
    """Compile (or load) every kernel in this process, with the studies' own signatures."""
    from ..kernels import warm_up
    from ..models.coupled import CoupledParams
    from ..models.duffing import DuffingParams
    from ..models.lift import LiftParams
    from ..timedomain.travel import warm
    from . import coupled, duffing, lift

    if hasattr(os, "nice"):
        os.nice(19)  # the lowest CPU priority: the interactive process that waits for this comes first
    warm_up()
    warm()
    lift.frequency_response(LiftParams(), 0.2, 30.0)  # the dashboard's opening curve, with the shooting check
    coupled.frequency_response(CoupledParams(), 0.2, 30.0)
    duffing.frequency_response(DuffingParams())
