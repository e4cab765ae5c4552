"""The shared 3D scene of both studies: world, guideway beam, bodies and springs.

The picture is :mod:`maglev.geometry`, the one the dashboard draws: static
``Boxes3D`` at the bodies' rest places moved by animated ``Transform3D``
translations, the beam as solid deck and web boxes bent in its first mode,
and the springs as line strips. Displacements are the papers' (positive
downward, m); the world is z-up and drawn displacements are multiplied by the
exaggeration.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np
import rerun as rr

from .. import geometry
from .stream import Stream, time_column

#: boxes along the span per layer (deck and web)
BEAM_SEGMENTS = 25
BEAM_LINE_COLOR = (90, 90, 100)
SPRING_COLOR = (60, 60, 60)


def log_scene(out: Stream, t: np.ndarray, *, z_c: np.ndarray, z_f: np.ndarray, z_e: np.ndarray,
              z_g: np.ndarray | None, a: float, exaggeration: float, span: float = geometry.SPAN) -> None:
    """The world below ``out``: piers and beam (``world/guideway``), bodies and springs (``world/vehicle``).

    One 3D frame per time ``t`` (s) with the displacements (m, downward) of
    the car body, magnet frame and magnet, and of the beam at the magnet
    (``z_g``; ``None``: a rigid guideway, drawn static).
    """
    rest = geometry.bodies(a=a, exaggeration=exaggeration)
    zg = np.zeros(len(t)) if z_g is None else z_g
    frames = [geometry.bodies(z_c=z_c[j], z_f=z_f[j], z_e=z_e[j], z_g=zg[j], a=a, exaggeration=exaggeration)
              for j in range(len(t))]
    _log_world_static(out, rest, span)
    if z_g is None:
        _log_rigid_beam(out, a, exaggeration, span)
    else:
        _log_moving_beam(out, t, z_g, a, exaggeration, span)
    _log_bodies(out, t, rest, frames)


def _solid(boxes_half, centers, color) -> rr.Boxes3D:
    return rr.Boxes3D(half_sizes=boxes_half, centers=centers, colors=[color], fill_mode="solid")


def _log_world_static(out: Stream, rest: Mapping[str, geometry.Box], span: float) -> None:
    out.static("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP)
    for p in geometry.piers(span):
        out.static(f"world/guideway/{p.name}", _solid([p.half_size], [p.center], p.color))
    for name, box in rest.items():
        # boxes sit at their rest place; the animated Transform3D carries the displacement
        out.static(f"world/vehicle/{name}", _solid([box.half_size], [box.center], box.color))


def beam_boxes(z_g: float, a: float, ex: float, span: float) -> np.ndarray:
    """Centres (2 * BEAM_SEGMENTS, 3) of the deck and web boxes of the beam bent in its first mode."""
    x = (np.arange(BEAM_SEGMENTS) + 0.5) * span / BEAM_SEGMENTS
    top = geometry.BEAM_TOP - ex * geometry.beam_deflection(x, z_g, a, span)
    deck = np.column_stack([x, np.zeros_like(x), top - geometry.DECK_DEPTH / 2])
    web_h = geometry.BEAM_DEPTH - geometry.DECK_DEPTH
    web = np.column_stack([x, np.zeros_like(x), top - geometry.DECK_DEPTH - web_h / 2])
    return np.vstack([deck, web])


def beam_half_sizes(span: float) -> np.ndarray:
    """Half sizes (2 * BEAM_SEGMENTS, 3) of the deck and web boxes."""
    hx = span / BEAM_SEGMENTS / 2
    deck = np.tile([hx, geometry.BEAM_WIDTH / 2, geometry.DECK_DEPTH / 2], (BEAM_SEGMENTS, 1))
    web = np.tile([hx, geometry.WEB_HALF_WIDTH, (geometry.BEAM_DEPTH - geometry.DECK_DEPTH) / 2], (BEAM_SEGMENTS, 1))
    return np.vstack([deck, web])


def _log_rigid_beam(out: Stream, a: float, ex: float, span: float) -> None:
    out.static("world/guideway/beam", _solid(beam_half_sizes(span), beam_boxes(0.0, a, ex, span), geometry.BEAM_COLOR))
    line = geometry.beam_centerline(0.0, a, ex, span=span)
    out.static("world/guideway/beam_line", rr.LineStrips3D([line], colors=[BEAM_LINE_COLOR]))


def _log_moving_beam(out: Stream, t: np.ndarray, z_g: np.ndarray, a: float, ex: float, span: float) -> None:
    idx = [time_column(t)]
    centers = np.vstack([beam_boxes(float(zg), a, ex, span) for zg in z_g])
    cols = rr.Boxes3D.columns(centers=centers).partition([2 * BEAM_SEGMENTS] * len(t))
    out.columns("world/guideway/beam", idx, cols)
    out.static("world/guideway/beam", rr.Boxes3D.from_fields(half_sizes=beam_half_sizes(span),
                                                             colors=[geometry.BEAM_COLOR], fill_mode="solid"))
    lines = [geometry.beam_centerline(float(zg), a, ex, span=span) for zg in z_g]
    out.columns("world/guideway/beam_line", idx, rr.LineStrips3D.columns(strips=lines))
    out.static("world/guideway/beam_line", rr.LineStrips3D.from_fields(colors=[BEAM_LINE_COLOR]))


def _log_bodies(out: Stream, t: np.ndarray, rest: Mapping[str, geometry.Box],
                frames: list[Mapping[str, geometry.Box]]) -> None:
    idx = [time_column(t)]
    for name, box in rest.items():
        c0 = np.asarray(box.center)
        offs = np.array([np.asarray(fr[name].center) - c0 for fr in frames])
        out.columns(f"world/vehicle/{name}", idx, rr.Transform3D.columns(translation=offs))
    strips = spring_frames(rest, frames)
    per_frame = strips.shape[1]
    strips = strips.reshape(-1, strips.shape[2], 3)
    cols = rr.LineStrips3D.columns(strips=strips).partition([per_frame] * len(frames))
    out.columns("world/vehicle/springs", idx, cols)
    out.static("world/vehicle/springs", rr.LineStrips3D.from_fields(colors=[SPRING_COLOR], radii=[0.02]))


def spring_frames(rest: Mapping[str, geometry.Box], frames: list[Mapping[str, geometry.Box]]) -> np.ndarray:
    """The springs of :func:`geometry.suspension_lines` for every frame, shape (frames, springs, points, 3).

    The spring polylines are affine in the bodies' vertical positions (a
    zig-zag between two faces), so they are the rest springs plus each body's
    vertical offset times the springs' derivative with respect to it, computed
    once from the geometry itself by moving that body by 1 m.
    """
    def lines(boxes):
        return np.array([pts for _, pts in geometry.suspension_lines(boxes)], dtype=float)

    base = lines(rest)
    out = np.broadcast_to(base, (len(frames),) + base.shape).copy()
    for name, box in rest.items():
        moved = dict(rest)
        moved[name] = dataclasses.replace(box, center=(box.center[0], box.center[1], box.center[2] + 1.0))
        d = lines(moved) - base
        if not np.any(d):
            continue
        off = np.array([fr[name].center[2] - box.center[2] for fr in frames])
        out += off[:, None, None, None] * d[None]
    return out
