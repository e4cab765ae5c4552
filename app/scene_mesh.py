"""Triangle meshes of the 3D picture: pure numpy, no viser (the scene in :mod:`app.scene` sends them).

Every mesh is closed and wound outward (counter-clockwise seen from outside),
because the scene culls back faces: a face wound the wrong way is invisible
from outside and shows whatever lies behind it (the deck's underside and the
rails through the deck's top, as dark streaks, before the beam's outline was
made counter-clockwise).
"""

from __future__ import annotations

import numpy as np

from maglev import geometry as geo

from .assets import read_asset

BEAM_SECTIONS = 49  # cross-sections along one span (mesh resolution)


def polygon_triangles(poly: np.ndarray) -> list[tuple[int, int, int]]:
    """Counter-clockwise triangles of a simple counter-clockwise polygon (k, 2), by ear clipping.

    Works for the T-shaped beam outline, where a fan from one corner would
    cover area outside the outline.
    """
    idx = list(range(len(poly)))
    out = []

    def cross(o, a, b) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    while len(idx) > 3:
        for n in range(len(idx)):
            i, j, k = idx[n - 1], idx[n], idx[(n + 1) % len(idx)]
            a, b, c = poly[i], poly[j], poly[k]
            if cross(a, b, c) <= 1e-12:  # reflex or flat corner: not an ear
                continue
            others = [poly[m] for m in idx if m not in (i, j, k)]
            if any(cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0 for p in others):
                continue
            out.append((i, j, k))
            del idx[n]
            break
        else:  # degenerate outline: fan the rest
            break
    out += [(idx[0], idx[m], idx[m + 1]) for m in range(1, len(idx) - 1)]
    return out


def prism_faces(n: int, section: np.ndarray) -> np.ndarray:
    """Outward faces of a prism swept along +x: ``n`` copies of the counter-clockwise ``section`` (k, 2)."""
    k = len(section)
    faces = []
    for i in range(n - 1):
        for j in range(k):
            a, b = i * k + j, i * k + (j + 1) % k
            c, d = (i + 1) * k + (j + 1) % k, (i + 1) * k + j
            faces += [(a, b, c), (a, c, d)]
    last = (n - 1) * k
    for t in polygon_triangles(section):  # the caps: the far one as seen from +x, the near one reversed
        faces.append((last + t[0], last + t[1], last + t[2]))
        faces.append((t[0], t[2], t[1]))
    return np.asarray(faces, dtype=np.uint32)


SECTION = geo.beam_section()
RAILS = geo.rail_sections()
BEAM_FACES = prism_faces(BEAM_SECTIONS, SECTION)
_RAIL_FACES = prism_faces(BEAM_SECTIONS, RAILS[0])
RAIL_FACES = np.vstack([_RAIL_FACES, _RAIL_FACES + BEAM_SECTIONS * 4]).astype(np.uint32)


def sweep(section: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Vertices (len(line) * len(section), 3) of ``section`` (y, z) swept along a centre line (x, _, z)."""
    k = len(section)
    verts = np.empty((len(line) * k, 3), dtype=np.float32)
    verts[:, 0] = np.repeat(line[:, 0], k)
    verts[:, 1] = np.tile(section[:, 0], len(line))
    verts[:, 2] = np.repeat(line[:, 2], k) + np.tile(section[:, 1], len(line))
    return verts


def beam_vertices(z_g: float, a: float, exaggeration: float, span: float = geo.SPAN) -> np.ndarray:
    """Vertices (sections * 8, 3) of one span bent in its first mode through ``z_g`` at ``a`` (z up, exaggerated)."""
    return sweep(SECTION, geo.beam_centerline(z_g, a, exaggeration, span=span, n=BEAM_SECTIONS))


def rail_vertices(z_g: float, a: float, exaggeration: float, span: float = geo.SPAN, x0: float = 0.0) -> np.ndarray:
    """Vertices of both reaction rails under the overhangs, bent with the beam."""
    line = geo.beam_centerline(z_g, a, exaggeration, span=span, n=BEAM_SECTIONS)
    line[:, 0] += x0
    return np.vstack([sweep(r, line) for r in RAILS])


def span_line(s: geo.DrawnSpan, exaggeration: float, span: float = geo.SPAN) -> np.ndarray:
    """The top-centre line (sections, 3) of one drawn span (:func:`maglev.geometry.span_shape`), world frame."""
    xs = np.linspace(0.0, span, BEAM_SECTIONS)
    z = geo.BEAM_TOP - float(exaggeration) * geo.span_shape(xs, s.midspan, span, s.at)
    return np.column_stack([s.x0 + xs, np.zeros_like(xs), z])


def guideway_vertices(spans: list[geo.DrawnSpan], exaggeration: float, span: float = geo.SPAN, *,
                      rough=None) -> tuple[np.ndarray, np.ndarray]:
    """Beam and rail vertices of every drawn span, merged in order (faces: :func:`guideway_faces`).

    ``rough(x)``: the rail's roughness (m, downward) at world ``x``, drawn in the rails only, times
    ``exaggeration`` (the beam stays smooth).
    """
    lines = [span_line(s, exaggeration, span) for s in spans]
    beam = np.vstack([sweep(SECTION, ln) for ln in lines])
    if rough is not None:
        lines = [np.column_stack([ln[:, 0], ln[:, 1], ln[:, 2] - float(exaggeration) * rough(ln[:, 0])])
                 for ln in lines]
    rails = np.vstack([sweep(r, ln) for ln in lines for r in RAILS])
    return beam, rails


def guideway_faces(n_spans: int) -> tuple[np.ndarray, np.ndarray]:
    """Faces of :func:`guideway_vertices` for ``n_spans`` spans (beam, rails)."""
    nb, nr = BEAM_SECTIONS * len(SECTION), BEAM_SECTIONS * 4
    beam = np.vstack([BEAM_FACES + i * nb for i in range(n_spans)])
    rails = np.vstack([_RAIL_FACES + i * nr for i in range(2 * n_spans)])
    return beam.astype(np.uint32), rails.astype(np.uint32)


_BOX_FACES = np.array(
    [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
     (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)],
    dtype=np.uint32,
)
_CORNERS = np.array(
    [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)],
    dtype=float,
)


def box_mesh(boxes: list[geo.Box]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and outward-facing triangles of several boxes merged into one mesh."""
    return merge_meshes([(np.asarray(b.center) + _CORNERS * np.asarray(b.half_size), _BOX_FACES) for b in boxes])


def merge_meshes(items) -> tuple[np.ndarray, np.ndarray]:
    """One mesh from ``(vertices, faces)`` pairs (faces re-indexed)."""
    verts, faces, n = [], [], 0
    for v, f in items:
        verts.append(np.asarray(v, dtype=np.float32))
        faces.append(np.asarray(f, dtype=np.uint32) + n)
        n += len(v)
    return np.vstack(verts), np.vstack(faces).astype(np.uint32)


def load_obj(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) and triangles (m, 3) of a triangulated OBJ asset (``v`` and ``f`` lines only)."""
    verts, faces = [], []
    for line in read_asset(name).decode("utf-8").splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append([float(p) for p in parts[1:4]])
        elif parts[0] == "f":
            idx = [int(p.split("/")[0]) - 1 for p in parts[1:]]
            faces += [(idx[0], idx[i], idx[i + 1]) for i in range(1, len(idx) - 1)]
    return np.asarray(verts, dtype=np.float32), np.asarray(faces, dtype=np.uint32)


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The signed volume (m^3) enclosed by a closed mesh: its true volume when every face is wound outward,
    less when any face is flipped (``sum(v0 . (v1 x v2)) / 6`` over the triangles)."""
    v = np.asarray(vertices, dtype=float)[np.asarray(faces, dtype=np.int64)]
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)
