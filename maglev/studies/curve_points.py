"""The arrays every curve of periodic solutions offers (Study A and Study C curves share them).

A curve holds ``points`` (periodic solutions with ``f``, ``params``, ``a0``,
``amplitude`` and ``stable``), ``branch`` (0: traced from the start of the
range, 1: traced back from its end), ``parameter`` (``"f"`` or the swept name)
and ``dofs``; this mixin turns them into arrays, once.
"""

from __future__ import annotations

import numpy as np


class PointArrays:
    """``values``, ``amplitude1``, ``a0``, ``stable`` and ``segments()`` of a curve of periodic solutions."""

    def segments(self) -> list:
        """Index arrays of the branches (0 first), each in continuation order; empty branches omitted."""
        return [np.flatnonzero(self.branch == b) for b in np.unique(self.branch)]

    @property
    def values(self) -> np.ndarray:
        """The continuation parameter at each point (``f`` [Hz] or the swept parameter, in its unit)."""
        if self.parameter == "f":
            return np.array([p.f for p in self.points])
        return np.array([getattr(p.params, self.parameter) for p in self.points])

    @property
    def amplitude1(self) -> np.ndarray:
        """First-harmonic amplitudes, shape (points, DOFs) [m]."""
        return np.array([p.amplitude[:, 0] for p in self.points]).reshape(-1, len(self.dofs))

    @property
    def a0(self) -> np.ndarray:
        """Offsets of the vibration centre, shape (points, DOFs) [m]."""
        return np.array([p.a0 for p in self.points]).reshape(-1, len(self.dofs))

    @property
    def stable(self) -> np.ndarray:
        """Floquet stability per point (``None`` where not computed)."""
        return np.array([p.stable for p in self.points], dtype=object)
