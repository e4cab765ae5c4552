"""The status of a ride run: of one Monte Carlo sample from its record, of a run from its samples, of a
curve from its speeds (one rule for the last two, :func:`overall`).

Both sample sources (the rigid guideway's TR-BDF2 runs in :mod:`.montecarlo` and the flexible guideway's
travel runs in :mod:`.flexible`) judge their samples here, so neither imports the other.
"""

from __future__ import annotations

import numpy as np

from ...models.coupled import CoupledParams
from ...status import Status
from ...validity import beyond_small_gap, reversal


def overall(bad: list[Status]) -> Status:
    """The status of a group whose members ``bad`` are not complete: ``invalid`` when every one is only
    invalid, else the one failure they share, else ``failed`` (``complete`` for an empty list)."""
    if not bad:
        return Status.COMPLETE
    failed = {s for s in bad if s != Status.INVALID}
    return Status.INVALID if not failed else (failed.pop() if len(failed) == 1 else Status.FAILED)


def sample_verdict(p: CoupledParams, force: str, end: Status, last: int, steps: int, rec: np.ndarray, h: float,
                   x0: float) -> tuple[Status, str]:
    """One sample's status: how the integration ended (``end``), then the model's range along the record
    ``rec`` (from the position ``x0``)."""
    v = p.v
    if end != Status.COMPLETE:
        where = v * h * last
        if end == Status.GAP_CLOSED:
            return Status.GAP_CLOSED, f"the air gap closed at x = {where:.4g} m"
        return Status.DIVERGED, f"the integration failed at x = {where:.4g} m"
    gap, cur = rec[:, 1], p.derived().I0 + rec[:, 2]
    words, note = [], ""
    if force == "bounded":
        contact = np.mean(p.delta0 + gap < p.skid_gap)
        down = np.mean(p.delta0 + gap > p.gap_max)
        if contact > 0 or down > 0:
            words.append(f"the magnet touched the rail ({contact:.2g} of the time) or set down ({down:.2g}): "
                         "the assumed contact law decides the result")
    else:
        if beyond_small_gap(float(np.max(np.abs(gap))) / p.delta0):
            words.append(f"the gap changes by up to {float(np.max(np.abs(gap))) / p.delta0:.2f} delta0, beyond the "
                         "small-gap model")
        rev = reversal(cur)
        note = rev.words(f"x = {x0 + v * h * rev.index:.4g} m")
        if rev.outside:
            words.append(note)
    if words:
        return Status.INVALID, "; ".join(words)
    return Status.COMPLETE, f"travelled {v * h * steps:.4g} m" + (f"; {note}" if note else "")


def summarise(statuses: list[Status], messages: list[str]) -> tuple[Status, str]:
    """The run's status from its samples' (complete only if every sample is) and the reasons in words."""
    bad = [(i, s, m) for i, (s, m) in enumerate(zip(statuses, messages, strict=True)) if s != Status.COMPLETE]
    if not bad:
        noted = [(i, m.split("; ", 1)[1]) for i, m in enumerate(messages) if "; " in m]
        return Status.COMPLETE, f"all {len(statuses)} samples complete" + (
            f"; sample {noted[0][0]}: {noted[0][1]}" if noted else "")
    status = overall([s for _, s, _ in bad])
    first = bad[0]
    kinds = ", ".join(sorted({s.value for _, s, _ in bad}))
    return status, f"{len(bad)} of {len(statuses)} samples not complete ({kinds}); sample {first[0]}: {first[2]}"


__all__ = ["overall", "sample_verdict", "summarise"]
