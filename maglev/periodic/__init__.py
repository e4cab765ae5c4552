"""Periodic orbits of forced models, one layer for every study: harmonic balance and shooting behind one
interface, with continuation in the frequency or a parameter, stability, validity and trust checks.

A study supplies its model (:class:`OrbitModel`: the forced system with its force law, the DOF names, the
parameters a sweep may continue in); the layer does the rest:

- :mod:`.methods`: the method protocol (``Method``) and the one place a method's name is checked;
- :mod:`.hb` and :mod:`.shooting`: the two methods (unknowns, residual with its Jacobians, the orbit and
  its Floquet multipliers); :mod:`.flow`: the compiled integration shooting stands on;
- :mod:`.families`: what a curve continues (frequency, a parameter, the forcing amplitude);
- :mod:`.solve`: one orbit at one frequency (Newton, integration towards the orbit, homotopy in A0);
  :mod:`.orbit`: that orbit as a ``PeriodicSolution``, by the method asked for (``periodic_solution``);
- :mod:`.branch` and :mod:`.curves`: curves from both ends, with ``method = "auto"`` handing over between
  the methods where the orbit starts or stops switching;
- :mod:`.checks`: the check in H, the methods' agreement, the orbits at an exact frequency;
- :mod:`.results` and :mod:`.validity`: the one ``PeriodicSolution``, ``Curve`` and ``Validity``.
"""

from .checks import TOLERANCE, chart_difference, h_convergence, h_difference, method_agreement, solutions_at
from .curves import frequency_response, judge, parameter_sweep
from .families import OMEGA_REF, MethodSpec
from .hb import HarmonicBalance
from .methods import METHOD_NAMES, Method, check_method
from .model import OrbitModel
from .orbit import periodic_solution
from .results import (
    INSTABILITIES,
    METHODS,
    PHASE_WORDS,
    Curve,
    HConvergence,
    MethodAgreement,
    PeriodicSolution,
    Validity,
    loss_of_stability,
)
from .shooting import Shooting

__all__ = [
    "OrbitModel", "PeriodicSolution", "Curve", "Validity", "HConvergence", "MethodAgreement", "METHODS",
    "METHOD_NAMES", "Method", "check_method", "MethodSpec", "HarmonicBalance", "Shooting", "OMEGA_REF",
    "periodic_solution",
    "frequency_response", "parameter_sweep", "judge", "h_convergence", "h_difference", "method_agreement",
    "solutions_at", "chart_difference", "TOLERANCE", "loss_of_stability", "INSTABILITIES", "PHASE_WORDS",
]
