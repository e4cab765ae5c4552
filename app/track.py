"""A track: what the 3D scene animates (sampled displacements over time), and the policy's factors for it.

Each study hands the animator (:mod:`app.animation`) one :class:`Track`; this module is pure data and numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maglev import geometry as geo

from .scene import Pose

__all__ = ["Track", "auto_exaggeration", "auto_exaggerations"]


def auto_exaggeration(track: Track) -> float:
    """The one factor of :func:`maglev.geometry.auto_exaggeration` for the track's displacements."""
    return geo.auto_exaggeration((track.z_c, track.z_f, track.z_e, track.z_g))


def auto_exaggerations(track: Track) -> geo.Exaggeration:
    """Per-body factors of :func:`maglev.geometry.auto_exaggerations` for the track (every span's bending too)."""
    z_g = np.asarray(track.z_g, dtype=float)
    if track.spans is not None:
        z_g = np.concatenate([z_g, np.asarray(track.spans, dtype=float).ravel()])
    return geo.auto_exaggerations(track.z_c, track.z_f, track.z_e, z_g, gap0=track.gap0)


@dataclass
class Track:
    """Displacements (m, downward positive) sampled at times ``t`` (s).

    ``gap0`` is the nominal air gap (m); the gap is ``gap0 + z_e - z_g``.
    """

    t: np.ndarray
    z_c: np.ndarray
    z_f: np.ndarray
    z_e: np.ndarray
    z_g: np.ndarray
    periodic: bool  # Study A: one period, looped seamlessly; Study B: a run, looped after its end
    title: str = ""
    gap0: float = geo.NOMINAL_GAP
    x: np.ndarray | None = None  # vehicle position along the guideway [m] (None: the vehicle stays put)
    spans: np.ndarray | None = None  # (n_spans, len(t)) midspan deflection of each span [m] (None: one span, z_g)
    #: the rail's own roughness (x along the track [m], z_r [m] downward) drawn in the rails (None: smooth);
    #: ``z_g`` then holds the rail under the magnet (beam plus roughness)
    rail: tuple[np.ndarray, np.ndarray] | None = None

    def position(self, t: float) -> float | None:
        """The vehicle's position along the guideway at track time ``t`` [m], or ``None`` if it stays put."""
        return None if self.x is None else float(np.interp(float(self.t[0]) + float(t), self.t, self.x))

    def span_deflections(self, t: float) -> np.ndarray | None:
        """Each span's midspan deflection at track time ``t`` [m] (``None``: a single span)."""
        if self.spans is None:
            return None
        tt = float(self.t[0]) + float(t)
        return np.array([np.interp(tt, self.t, w) for w in np.atleast_2d(self.spans)])

    def travel_state(self, t: float) -> tuple[float, np.ndarray] | None:
        """``(x, midspans)`` at track time ``t`` for :meth:`app.scene.VehicleScene.show` (``None``: standing)."""
        if self.spans is None or self.x is None:
            return None
        return self.position(t), self.span_deflections(t)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if self.t.size > 1 else 0.0

    def pose(self, t: float) -> Pose:
        tt = float(self.t[0]) + float(t)
        return Pose(*(float(np.interp(tt, self.t, arr)) for arr in (self.z_c, self.z_f, self.z_e, self.z_g)))

    def gap(self, t: float) -> float:
        """The air gap (m) at time ``t`` from the track's start."""
        p = self.pose(t)
        return self.gap0 + p.z_e - p.z_g
