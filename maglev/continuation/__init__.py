"""Generic pseudo-arclength continuation (:mod:`.curve`) and Newton at a fixed parameter (:mod:`.newton`).

Knows nothing of maglev; see :func:`continue_curve`.
"""

from .curve import Check, ContinuationPoint, ContinuationResult, Fold, continue_curve
from .newton import Fun, NewtonResult, Scaling, Settings, chord_at, newton, solve_at

__all__ = ["Check", "ContinuationPoint", "ContinuationResult", "Fold", "continue_curve", "Fun", "NewtonResult",
           "chord_at", "Scaling", "Settings", "newton", "solve_at"]
