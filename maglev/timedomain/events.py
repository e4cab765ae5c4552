"""The events of a time-domain run, typed: what ended a member's run, when, and its status."""

from __future__ import annotations

from dataclasses import dataclass

from ..status import Status


@dataclass(frozen=True)
class Ended:
    """A member's run ended before the grid's end: ``name`` in words, at time ``t`` [s]."""

    name: str
    t: float
    member: int
    status: Status

    def words(self) -> str:
        return f"member {self.member}: {self.name} at t = {self.t:.4g} s ({self.status.value})"


__all__ = ["Ended"]
