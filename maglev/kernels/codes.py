"""The end codes of every compiled time stepper, and their one table to :class:`~maglev.status.Status`.

A stepper returns a small integer per run (a numba kernel cannot return an enum); the Dormand-Prince
integrator (:mod:`.shooting`), the TR-BDF2 integrator (:mod:`.trbdf2`) and the trapezoidal travel stepper
(:mod:`.trapezoid`) all take their codes from here, and every caller reads them through :func:`status_of`
and :func:`message_of`.
"""

from __future__ import annotations

from ..status import Status

#: reached the end; too many steps; the step size underflowed; a terminal event (the air gap closed); the
#: state or the force became non-finite; the motion slides along a switching surface
OK, MAX_STEPS, UNDERFLOW, GAP_CLOSED, DIVERGED, CHATTER = 0, 1, 2, 3, 4, 5

STATUS = {OK: Status.COMPLETE, MAX_STEPS: Status.FAILED, UNDERFLOW: Status.FAILED, GAP_CLOSED: Status.GAP_CLOSED,
          DIVERGED: Status.DIVERGED, CHATTER: Status.FAILED}
MESSAGES = {OK: "", MAX_STEPS: "too many integration steps", UNDERFLOW: "the step size underflowed",
            GAP_CLOSED: "the air gap closed", DIVERGED: "the state became non-finite",
            CHATTER: "the motion slides along a switching surface (not handled)"}


def status_of(code: int) -> Status:
    """The result code of a stepper's end code."""
    return STATUS[int(code)]


def message_of(code: int) -> str:
    """The end code in words ("" for a run that reached its end)."""
    return MESSAGES[int(code)]


__all__ = ["OK", "MAX_STEPS", "UNDERFLOW", "GAP_CLOSED", "DIVERGED", "CHATTER", "STATUS", "MESSAGES", "status_of",
           "message_of"]
