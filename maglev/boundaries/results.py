"""The result types of a stability boundary: :class:`BoundaryCurve` (one continued curve of one kind),
:class:`Codim2Point` (a point where two conditions meet, or where a boundary turns or leaves the model's
range) and :class:`Boundary` (everything one request found, with its status and message).

Points carry the P1 value under its own key (``f`` [Hz], ``omega`` [rad/s] for the Duffing study, or the
parameter's name) and the P2 value under its own key, as the command line's JSON does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..results import Column, Table
from ..status import Status, is_good

KINDS = ("fold", "pd", "ns", "equilibrium", "period2")
ASKED = KINDS[:4]  # the kinds a request names (a period-2 orbit comes with its period-doubling curve)
#: special points that are listed but neither named in the message nor marked in the plane
QUIET = ("leaves_validity", "enters_validity", "contact_begins", "contact_ends")
KIND_WORDS = {"fold": "fold (saddle-node of cycles)", "pd": "period doubling", "ns": "Neimark-Sacker",
              "equilibrium": "equilibrium stability boundary", "period2": "period-2 orbit"}


@dataclass
class BoundaryCurve:
    """One boundary curve in the (P1, P2) plane: ``p1``, ``p2`` (values in the parameters' units) and per point
    ``extra`` columns (``amplitude1`` per DOF [m], ``gap_amplitude1`` [m], ``validity_ok``; ``theta`` [rad] of
    a Neimark-Sacker pair; ``crossing`` and ``omega`` [rad/s] of the equilibrium's eigenvalue)."""

    kind: str
    p1: np.ndarray
    p2: np.ndarray
    extra: dict = field(default_factory=dict)
    status: Status = Status.COMPLETE
    message: str = ""
    seed: float | None = None  # the P2 value the curve was started from
    orbits: list | None = field(default=None, repr=False)  # per point the orbit's unknowns (period-2 curves)

    def __len__(self) -> int:
        return int(np.size(self.p1))

    def point(self, i: int, key1: str, key2: str, scale1: float = 1.0) -> dict:
        d = {key1: float(self.p1[i]) * scale1, key2: float(self.p2[i])}
        for k, v in self.extra.items():
            x = v[i]
            d[k] = x.tolist() if isinstance(x, np.ndarray) else x
        return d

    def to_dict(self, key1: str, key2: str, scale1: float = 1.0) -> dict:
        return {"kind": self.kind, "status": self.status.value, "message": self.message, "seed": self.seed,
                "points": [self.point(i, key1, key2, scale1) for i in range(len(self))]}


@dataclass
class Codim2Point:
    """A special point of a boundary: ``kind`` (``cusp``, ``branches_join``, ``isola``, ``turning_point``,
    ``fold_flip``, ``resonance_1_2`` ..., ``leaves_validity``, ``bogdanov_takens``-like crossings of the
    equilibrium boundary), where it is, on which curve, and what it means in words."""

    kind: str
    p1: float
    p2: float
    curve: int
    message: str = ""
    details: dict = field(default_factory=dict)

    def to_dict(self, key1: str, key2: str, scale1: float = 1.0) -> dict:
        return {"kind": self.kind, key1: self.p1 * scale1, key2: self.p2, "curve": self.curve,
                "message": self.message, **self.details}


@dataclass
class Boundary:
    """What one boundary request found: the curves of each kind asked for, their codimension-two points, a
    status (``COMPLETE`` also when the range holds no such bifurcation: the message says so) and a message."""

    kinds: tuple
    param1: str
    param2: str
    units: tuple
    range1: tuple
    range2: tuple
    curves: list = field(default_factory=list)
    codim2: list = field(default_factory=list)
    status: Status = Status.COMPLETE
    message: str = ""
    seconds: float = 0.0
    study: str = ""
    key1: str = ""  # the P1 key of the JSON (``f``, ``omega`` or the parameter's name)
    scale1: float = 1.0  # P1 in the JSON = p1 * scale1 (2 pi for omega)
    notes: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.key1 = self.key1 or self.param1

    @property
    def success(self) -> bool:
        return is_good(self.status)

    def of_kind(self, kind: str) -> list:
        return [c for c in self.curves if c.kind == kind]

    def table(self) -> Table:
        """Every curve's points, one row each: curve index, kind (0 fold, 1 pd, 2 ns, 3 equilibrium, 4 period2),
        P1, P2."""
        idx, kind, p1, p2 = [], [], [], []
        for i, c in enumerate(self.curves):
            idx += [i] * len(c)
            kind += [KINDS.index(c.kind)] * len(c)
            p1 += list(np.asarray(c.p1) * self.scale1)
            p2 += list(c.p2)
        return Table((Column("curve", "", np.array(idx, float)), Column("kind", "", np.array(kind, float)),
                      Column(self.key1, self.units[0], np.array(p1)), Column(self.param2, self.units[1],
                                                                             np.array(p2))))

    def to_dict(self) -> dict:
        k1, k2, s = self.key1, self.param2, self.scale1
        return {
            "study": self.study, "kinds": list(self.kinds), "param": k1, "vary": k2,
            "units": {k1: self.units[0], k2: self.units[1]},
            "range": {k1: [self.range1[0] * s, self.range1[1] * s], k2: list(self.range2)},
            "curves": [c.to_dict(k1, k2, s) for c in self.curves],
            "codim2": [p.to_dict(k1, k2, s) for p in self.codim2],
            "status": self.status.value, "success": self.success, "message": self.message,
            "seconds": self.seconds, "notes": list(self.notes),
        }


__all__ = ["BoundaryCurve", "Codim2Point", "Boundary", "KINDS", "ASKED", "KIND_WORDS", "QUIET"]
