"""What the "Whole car" view draws (pure functions, tested without a GUI): the rail-to-body transfer functions,
the ride at the body's front, centre and rear, and the 3D picture of the car on the bending guideway.

3D: world ``x`` along the track, ``z`` up. Every displacement is drawn :data:`maglev.geometry.SCALE` (20)
times larger, the one exaggeration policy of the dashboard; the car's pitch is drawn with the same factor
on its ends' displacements.
"""

from __future__ import annotations

import math

import numpy as np

from maglev import geometry as geo
from maglev.studies.vehicle import POSITIONS, VehicleLinear
from maglev.studies.vehicle.travel import VehicleTravel

from .. import plots
from .common import fmt, table_html

COLOURS = {"front": plots.RED, "centre": plots.BLUE, "rear": plots.GREEN}
TF_POINTS = 600  # frequencies of the transfer-function chart
PSD_POINTS = 300  # points of each drawn PSD
BODY_Z, FRAME_Z, MAGNET_Z = 1.9, -0.35, -0.85  # [m] drawn heights of the body's centre, frames, magnets at rest
BODY_HALF_Y, BODY_HALF_Z = 1.9, 1.3
MODULE_HALF = (0.25, 1.2, 0.12)  # a frame's drawn half sizes beyond its magnets' extent
MAGNET_HALF_YZ = (0.25, 0.12)
BEAM_POINTS = 40  # points per span of the drawn guideway line


def transfer_layers(lin: VehicleLinear, f: np.ndarray) -> list[plots.Layer]:
    """``log10`` of the body's bounce ``|z_b|`` and its ends' pitch motion ``|L/2 theta|`` per unit rail [-]."""
    R = lin.rail_response(2 * math.pi * f)["q"]
    half = 0.5 * float(lin.params.body_length)
    out = [plots.Layer(f, np.log10(np.maximum(np.abs(R[:, 0]), 1e-12)), color=plots.BLUE, label="bounce z_b")]
    if lin.dofs.theta is not None:
        out.append(plots.Layer(f, np.log10(np.maximum(np.abs(half * R[:, lin.dofs.theta]), 1e-12)),
                               color=plots.ORANGE, label="pitch at the ends"))
    return out


def zeros(v: float, spacing: float, f_max: float) -> tuple[list[float], list[float]]:
    """The two-module filter's zeros below ``f_max``: bounce ``(2k+1) v / (2 L)``, pitch ``k v / L`` [Hz]."""
    b = [(2 * k + 1) * v / (2 * spacing) for k in range(100) if (2 * k + 1) * v / (2 * spacing) <= f_max]
    p = [k * v / spacing for k in range(1, 100) if k * v / spacing <= f_max]
    return b, p


def psd_layers(ride) -> list[plots.Layer]:
    """``log10`` of the body's acceleration PSD at the front, centre and rear, on :data:`PSD_POINTS` frequencies
    (interpolated in ``log f``: a smooth curve on the log axis)."""
    f = np.asarray(ride.f, dtype=float)
    fd = np.geomspace(f[0], f[-1], PSD_POINTS)
    return [plots.Layer(fd, np.interp(np.log(fd), np.log(f), np.log10(np.maximum(ride.acc_psd[k], 1e-30))),
                        color=COLOURS[k], label=k) for k in POSITIONS]


def ride_table(ride, modes) -> str:
    """Bounce and pitch, then the Wk-weighted acceleration and Sperling's Wz at the three positions."""
    rows = []
    for kind in ("bounce", "pitch"):
        found = modes.of_kind(kind)
        if found:
            rows.append((kind, f"{fmt(found[0].f_hz, 3, 'Hz')}, damping {fmt(found[0].damping, 2)}"))
    for k in POSITIONS:
        ind = ride.positions[k]
        rows.append((k, f"{fmt(ind.acc_wk_rms, 3, 'm/s²')} Wk, Wz {fmt(ind.sperling_wz, 3)}"))
    w = max(ride.margins, key=lambda m: m.gap_rms)
    rows.append(("worst magnet", f"gap {fmt(w.gap_rms * 1e3, 3, 'mm')} RMS, current ≥ {fmt(w.min_current, 3, 'A')}"))
    return table_html(rows)


def snapshot_index(run: VehicleTravel) -> int:
    """The step at which the car's centre is nearest the middle of the middle span."""
    S = run.modal.shape[1]
    return int(np.argmin(np.abs(run.x - (S // 2 + 0.5) * run.span)))


def car_boxes(run: VehicleTravel, k: int, p) -> list[geo.Box]:
    """The body, every module's frame and every magnet at step ``k`` (drawn with the ×20 policy)."""
    lay, X = p.layout, float(run.x[k])
    from maglev.models.vehicle import DofMap

    dm, q, ex = DofMap(p.replace(guideway="rigid").layout), run.car[k], geo.SCALE
    theta = float(q[dm.theta]) if dm.theta is not None else 0.0
    out = [geo.Box("body", (X, 0.0, BODY_Z - ex * float(q[0])), (0.5 * p.body_length, BODY_HALF_Y, BODY_HALF_Z),
               geo.CAR_COLOR, pitch=ex * theta)]
    M = lay.x_magnets.shape[1]
    reach = 0.5 * (M - 1) * p.magnet_spacing + 0.5 * p.magnet_length
    for i, xm in enumerate(lay.x_modules):
        out.append(geo.Box(f"module_{i + 1}", (X + float(xm), 0.0, FRAME_Z - ex * float(q[dm.frame(i)])),
                       (reach + MODULE_HALF[0], MODULE_HALF[1], MODULE_HALF[2]), geo.FRAME_COLOR))
    for j, xj in enumerate(lay.x_magnets.ravel()):
        for side in (-1.0, 1.0):
            out.append(geo.Box(f"magnet_{lay.label(j)}_{'lr'[side > 0]}",
                           (X + float(xj), side * geo.MAGNET_Y, MAGNET_Z - ex * float(q[dm.magnet(j)])),
                           (0.5 * p.magnet_length, *MAGNET_HALF_YZ), geo.MAGNET_COLOR))
    return out


def beam_points(run: VehicleTravel, k: int, spans: tuple[int, int]) -> np.ndarray:
    """``(n, 3)`` points of the guideway's top along spans ``spans[0]..spans[1]-1`` at step ``k`` (×20)."""
    X = np.linspace(spans[0] * run.span, spans[1] * run.span, (spans[1] - spans[0]) * BEAM_POINTS + 1)
    z = geo.BEAM_TOP - geo.SCALE * run.beam(k, X)
    return np.stack([X, np.zeros_like(X), z], axis=1)


__all__ = ["COLOURS", "TF_POINTS", "transfer_layers", "zeros", "psd_layers", "ride_table", "snapshot_index",
           "car_boxes", "beam_points"]


def lift_layers(curve, linear) -> list[plots.Layer]:
    """The reported magnet's first-harmonic gap amplitude [mm] against the lift's frequency: the nonlinear curve
    (every magnet's own force, by the periodic-orbit layer) and the linearised car's, for comparison."""
    out = []
    if linear is not None:
        out.append(plots.Layer(linear.f, 1e3 * linear.gap[:, curve_magnet(curve)], color=plots.GREY,
                               label="linearised"))
    if curve is not None and curve.points:
        out.append(plots.Layer(curve.values, 1e3 * curve.gap_amplitude1, color=plots.BLUE,
                               label=f"nonlinear ({curve.force})"))
    return out


def curve_magnet(curve) -> int:
    """The magnet whose gap the curve reports (0 without a curve)."""
    return 0 if curve is None or not curve.points else int(curve.points[0].model.reported_magnet)


def lift_words(curve) -> str:
    """What the nonlinear curve says, in words: where a magnet's current clips or a magnet touches the rail or
    sets down, and where an orbit leaves the model (its warnings)."""
    if curve is None or not curve.points:
        return "no nonlinear lift response"
    from maglev.periodic import PHASE_WORDS

    f = curve.values
    parts = []
    for key, words in PHASE_WORDS.items():
        hit = [x for x, p in zip(f, curve.points, strict=True) if p.validity.fractions.get(key, 0) > 0]
        if hit:
            parts.append(f"{words} at {min(hit):.3g}–{max(hit):.3g} Hz")
    if parts:  # harmonic balance through a clipped current or a contact: shooting is the exact answer there
        parts.append("harmonic balance there is approximate (maglev vehicle frc --method auto solves it by shooting)")
    bad = [x for x, p in zip(f, curve.points, strict=True) if p.validity.warnings]
    if bad:
        parts.append(f"orbits outside the model at {min(bad):.3g}–{max(bad):.3g} Hz")
    label = curve.points[0].model.params.layout.label(curve_magnet(curve))
    head = f"lift response: {curve.message}; magnet {label}'s gap shown"
    return head + ("; on some magnet: " + "; ".join(parts) if parts else "; no magnet clips or touches the rail")
