"""Status codes shared by every result.

Every result object (curves, periodic solutions, time runs, guideway runs,
sweeps, maps) carries ``status: Status`` beside ``success: bool`` and a human
``message: str``. Programs (the CLI, the dashboard, the tests) branch on the
code, never on the message text. JSON carries ``status`` as its string value.

A status is *good* when the result can be believed as it stands
(:func:`is_good`, :func:`good_cells` for a map's array of codes); every other
code says why not. This is the one definition: the CLI's exit code, the
dashboard's colours, a map's count of cells that are not good, the range of
its metrics and which of its cells are drawn in colour (the others hatched)
all use it, so ``h_not_converged`` (more harmonics move the answer) is
counted, ranged and drawn alike: not good.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np


class Status(StrEnum):
    """Why a computation ended, or how far its result can be trusted."""

    # --- success ---------------------------------------------------------
    COMPLETE = "complete"            # ran to the requested end; nothing doubtful
    # --- partial / doubtful ----------------------------------------------
    GAP = "gap"                      # two-sided curve: both ends reached, a stretch between them has no orbit
    LEFT_GAP = "left_gap"            # two-sided curve: the run from the start could not reach the end
    TURNED_BACK = "turned_back"      # a branch turned back (fold) and the run stopped there
    STEP_COLLAPSE = "step_collapse"  # continuation step shrank below its minimum
    POINT_LIMIT = "point_limit"      # the point limit was reached before the end of the range
    START_FAILED = "start_failed"    # no solution at the starting value
    STOPPED = "stopped"              # a physical check stopped the run (e.g. current reversal)
    NOT_CONVERGED = "not_converged"  # a Newton solve did not converge
    H_NOT_CONVERGED = "h_not_converged"  # harmonic-convergence check failed (more harmonics differ)
    METHODS_DISAGREE = "methods_disagree"  # harmonic balance and shooting give different orbits where both apply
    SPURIOUS = "spurious"            # a branch wandered through many folds while invalid and unstable
    INVALID = "invalid"              # converged, but outside the model's range of validity
    # --- failures ---------------------------------------------------------
    DIVERGED = "diverged"            # a time integration blew up
    GAP_CLOSED = "gap_closed"        # the air gap closed (magnet met the rail)
    UNSTABLE = "unstable"            # the equilibrium / closed loop is unstable
    FAILED = "failed"                # the solver failed for another reason (see message)
    CANCELLED = "cancelled"          # a newer request or the user cancelled it

    def __str__(self) -> str:  # JSON/CLI text is the value
        return self.value


GOOD = frozenset({Status.COMPLETE})


def is_good(status: Status) -> bool:
    """True when a result with this status can be shown as a plain success."""
    return Status(status) in GOOD


def good_cells(statuses) -> np.ndarray:
    """Element-wise :func:`is_good` of an array of status codes as text ("" is a cell not computed yet)."""
    return np.isin(np.asarray(statuses).astype(str), sorted(s.value for s in GOOD))
