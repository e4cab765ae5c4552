"""Generic pseudo-arclength continuation (:mod:`.curve`) and Newton at a fixed parameter (:mod:`.newton`),
zeros of a test function along a curve (:mod:`.locate`).

Knows nothing of maglev; see :func:`continue_curve`.
"""

from .curve import Check, ContinuationPoint, ContinuationResult, Fold, continue_curve
from .locate import Located, locate_zero, sign_changes
from .newton import Fun, NewtonResult, Scaling, Settings, chord_at, newton, solve_at

__all__ = ["Check", "ContinuationPoint", "ContinuationResult", "Fold", "continue_curve", "Fun", "NewtonResult",
           "chord_at", "Scaling", "Settings", "newton", "solve_at", "Located", "locate_zero",
           "sign_changes"]
