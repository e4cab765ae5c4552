"""The equilibrium's stability boundary in two parameters: where the linearised closed loop has an eigenvalue on
the imaginary axis.

The boundary is the zero set of ``r(P1, P2) = Re lambda_max``, the largest real part of the loop's eigenvalues
(a real eigenvalue through zero, or a complex pair through ``+-i omega``): one equation in one unknown
(P1) continued in P2 by the generic continuation (so it is traced, not sampled), with forward differences
for its derivatives. Starting points are the sign changes of ``r`` on a scan of P1 at a few values of P2.
Each point records the kind of crossing (``real`` or ``complex``, with the pair's ``omega`` [rad/s]); where
the crossing changes kind along a curve, two boundaries meet (a double-zero or zero-Hopf point).
"""

from __future__ import annotations

import math

import numpy as np

from ..continuation import Scaling, Settings, continue_curve, sign_changes, solve_at
from ..errors import MaglevError
from ..periodic.model import OrbitModel
from ..status import Status
from .polyline import on_polylines
from .results import BoundaryCurve, Codim2Point

SCAN = 121  # samples of P1 per scan
EPS = 1e-7  # forward-difference step in the scaled parameters
REAL = 1e-7  # |Im lambda| / max(1, |lambda|) under which the crossing is real
SAME = 1e-3  # scaled distance under which a start lies on a curve already traced


class EquilibriumSystem:
    """``r(lam1; lam2) = Re lambda_max`` of ``model`` with P1 = ``lam1 * scale1``, P2 = ``lam2 * scale2``."""

    def __init__(self, model: OrbitModel, p1: str, p2: str):
        self.model, self.p1, self.p2 = model, p1, p2
        self.scale1, self.scale2 = float(model.sweep_scales[p1]), float(model.sweep_scales[p2])

    def model_at(self, lam1: float, lam2: float) -> OrbitModel:
        return self.model.replace(**{self.p1: lam1 * self.scale1, self.p2: lam2 * self.scale2})

    def rightmost(self, lam1: float, lam2: float) -> complex:
        """The eigenvalue with the largest real part (NaN where the model refuses the values)."""
        try:
            ev = self.model_at(lam1, lam2).equilibrium_eigenvalues()
        except MaglevError:
            return complex(math.nan, math.nan)
        return complex(ev[int(np.argmax(ev.real))])

    def r(self, lam1: float, lam2: float) -> float:
        return self.rightmost(lam1, lam2).real

    def fun(self, y: np.ndarray, lam2: float):
        lam1 = float(y[0])
        r0 = self.r(lam1, lam2)
        d1, d2 = EPS * max(1.0, abs(lam1)), EPS * max(1.0, abs(lam2))
        J = np.array([[(self.r(lam1 + d1, lam2) - r0) / d1]])
        return np.array([r0]), J, np.array([(self.r(lam1, lam2 + d2) - r0) / d2])


def _starts(es: EquilibriumSystem, range1: tuple, values) -> list:
    """``(lam1, lam2)`` brackets' interpolated zeros of ``r`` on a scan of P1 at each P2 value."""
    lam1s = np.linspace(range1[0], range1[1], SCAN) / es.scale1
    out = []
    for v in values:
        lam2 = float(v) / es.scale2
        r = [es.r(float(x), lam2) for x in lam1s]
        for i in sign_changes(r):
            s = r[i] / (r[i] - r[i + 1])
            out.append(((1 - s) * lam1s[i] + s * lam1s[i + 1], lam2))
    return out


def _check(es: EquilibriumSystem, range1: tuple, range2: tuple):
    def check(y, lam2):
        v1, v2 = float(y[0]) * es.scale1, lam2 * es.scale2
        tol1, tol2 = 1e-9 * (range1[1] - range1[0]), 1e-9 * (range2[1] - range2[0])
        if not range1[0] - tol1 <= v1 <= range1[1] + tol1:
            return Status.COMPLETE, f"left the range at {es.p1} = {v1:.5g}"
        if not range2[0] - tol2 <= v2 <= range2[1] + tol2:
            return Status.COMPLETE, f"left the range at {es.p2} = {v2:.5g}"
        return None

    return check


def equilibrium_boundary(model: OrbitModel, p1: str, range1: tuple, p2: str, range2: tuple, *, seeds: int = 3,
                         max_points: int = 2000) -> tuple[list, list, list]:
    """The curves where the equilibrium's stability changes in ``(p1, p2)``: ``(curves, codim2, notes)``."""
    es = EquilibriumSystem(model, p1, p2)
    span = abs(range2[1] - range2[0]) / es.scale2
    st = Settings(step=min(0.05, span / 20), min_step=1e-9, max_step=max(span / 20, 1e-3), max_points=max_points,
                  rtol=1e-11, xtol=1e-13)
    curves, codim2, traced = [], [], []
    check = _check(es, range1, range2)
    for lam1, lam2 in _starts(es, range1, np.linspace(range2[0], range2[1], max(2, seeds))):
        if on_polylines(lam1, lam2, traced, SAME):
            continue
        r = solve_at(es.fun, np.array([lam1]), lam2, scaling=Scaling(), settings=st)
        if not r.converged or on_polylines(float(r.y[0]), lam2, traced, SAME):
            continue
        runs = [continue_curve(es.fun, r.y, lam2, end / es.scale2, settings=st, check=check) for end in range2]
        pts = [(float(p.y[0]), p.lam) for p in reversed(runs[0].points)] + [(float(p.y[0]), p.lam)
                                                                           for p in runs[1].points[1:]]
        traced.append(pts)
        curves.append(_curve(es, pts, runs, lam2 * es.scale2))
        codim2 += _crossing_changes(es, curves[-1], len(curves) - 1)
    return curves, codim2, []


def _curve(es: EquilibriumSystem, pts: list, runs: list, seed: float) -> BoundaryCurve:
    lam = [es.rightmost(a, b) for a, b in pts]
    crossing = ["complex" if abs(x.imag) > REAL * max(1.0, abs(x)) else "real" for x in lam]
    extra = {"crossing": crossing, "omega": [abs(x.imag) if c == "complex" else 0.0 for x, c in zip(lam, crossing,
                                                                                                  strict=True)],
             "real_part": [x.real for x in lam]}
    bad = [(r, end) for r, end in zip(runs, (0, -1), strict=True) if r.status is not Status.COMPLETE]
    status = bad[0][0].status if bad else Status.COMPLETE
    message = "; ".join(r.message for r in runs)
    if bad:
        r, end = bad[0]
        a, b = pts[end]
        message = (f"could not go on past {es.p1} = {a * es.scale1:.5g}, {es.p2} = {b * es.scale2:.5g} "
                   f"({r.message}; where the rightmost eigenvalue changes, two boundaries cross)")
    return BoundaryCurve("equilibrium", np.array([a * es.scale1 for a, _ in pts]),
                         np.array([b * es.scale2 for _, b in pts]), extra, status, message, seed)


def _crossing_changes(es: EquilibriumSystem, curve: BoundaryCurve, index: int) -> list:
    out = []
    cr = curve.extra["crossing"]
    for i in range(len(cr) - 1):
        if cr[i] != cr[i + 1]:
            out.append(Codim2Point("crossing_changes", float(curve.p1[i + 1]), float(curve.p2[i + 1]), index,
                                   f"the crossing changes from {cr[i]} to {cr[i + 1]} near {es.p1} = "
                                   f"{curve.p1[i + 1]:.5g}, {es.p2} = {curve.p2[i + 1]:.5g}: two stability "
                                   "boundaries meet"))
    return out


__all__ = ["EquilibriumSystem", "equilibrium_boundary"]
