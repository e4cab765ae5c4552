"""Stability boundaries in two parameters, by continuation: where the forced periodic orbit folds (a
saddle-node of cycles), doubles its period or loses stability to a torus (Neimark-Sacker), and where the
equilibrium loses stability; with the codimension-two points on those curves (cusps, branch junctions,
isolas, fold-flip points, strong resonances) and their turning points. Generic over every model of the
periodic-orbit layer (:class:`maglev.periodic.OrbitModel`); see ``docs/boundaries.md``.

- :mod:`.systems`: the two-parameter harmonic balance and the systems continued (the extended system of a
  fold, the minimally augmented systems of period doubling and Neimark-Sacker on the monodromy);
- :mod:`.orbits`: starting points from one-parameter curves, and the curves traced from them;
- :mod:`.codim2`: the special points on the curves;
- :mod:`.equilibrium`: the equilibrium's boundary (an eigenvalue on the imaginary axis);
- :mod:`.driver`: one request (:func:`stability_boundary`); :mod:`.results`: the result types.
"""

from .driver import ORBIT_KINDS, kinds_of, stability_boundary
from .equilibrium import EquilibriumSystem, equilibrium_boundary
from .results import KIND_WORDS, KINDS, Boundary, BoundaryCurve, Codim2Point
from .systems import FoldSystem, MonodromySystem, TwoParameters, ns_test, pd_test

__all__ = ["stability_boundary", "kinds_of", "ORBIT_KINDS", "Boundary", "BoundaryCurve", "Codim2Point", "KINDS",
           "KIND_WORDS", "TwoParameters", "FoldSystem", "MonodromySystem", "pd_test", "ns_test", "EquilibriumSystem",
           "equilibrium_boundary"]
