"""The 3D picture: guideway beam on two piers, electromagnets, magnet frame, car body, springs.

Positions come from :mod:`maglev.geometry` (shared with the rerun
recordings); this module only creates viser scene nodes for one client and
moves them. The beam is a deformable mesh bent in its first mode shape
(``sin(pi x / span)`` scaled to the beam displacement at the magnet).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maglev import geometry as geo

from .assets import read_asset

BEAM_SECTIONS = 49  # cross-sections along the span (mesh resolution)
CAR_MESH = "car_section.obj"  # static/, written by scripts/make_car_mesh.py
SPRING_COLORS = {"primary": (230, 140, 30), "secondary": (40, 160, 90)}


@dataclass(frozen=True)
class Pose:
    """Downward-positive displacements (m): car body, frame, magnet (absolute), beam at the magnet."""

    z_c: float = 0.0
    z_f: float = 0.0
    z_e: float = 0.0
    z_g: float = 0.0


def _prism_faces(n: int, k: int) -> np.ndarray:
    """Faces of a swept prism: ``n`` sections of a ``k``-vertex polygon, closed at both ends."""
    faces = []
    for i in range(n - 1):
        for j in range(k):
            a = i * k + j
            b = i * k + (j + 1) % k
            c = (i + 1) * k + (j + 1) % k
            d = (i + 1) * k + j
            faces += [(a, b, c), (a, c, d)]
    for j in range(1, k - 1):  # end caps (fan)
        faces.append((0, j + 1, j))
        last = (n - 1) * k
        faces.append((last, last + j, last + j + 1))
    return np.asarray(faces, dtype=np.uint32)


# cross-section of the beam: a deck slab on a web (y, z offsets from the top centre), counter-clockwise
_SECTION = geo.beam_section()
BEAM_FACES = _prism_faces(BEAM_SECTIONS, len(_SECTION))


def beam_vertices(z_g: float, a: float, exaggeration: float, span: float = geo.SPAN) -> np.ndarray:
    """Vertices (sections * 8, 3) of the beam bent in its first mode (z up, exaggerated)."""
    line = geo.beam_centerline(z_g, a, exaggeration, span=span, n=BEAM_SECTIONS)
    k = len(_SECTION)
    verts = np.empty((BEAM_SECTIONS * k, 3), dtype=np.float32)
    for i, (x, _, z) in enumerate(line):
        verts[i * k : (i + 1) * k, 0] = x
        verts[i * k : (i + 1) * k, 1] = _SECTION[:, 0]
        verts[i * k : (i + 1) * k, 2] = z + _SECTION[:, 1]
    return verts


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


def _look_down() -> tuple[float, float, float, float]:
    """Orientation of the key light: from the front-left, above (a rotation of -z towards the scene)."""
    # three.js directional lights shine along their local -z; tilt 40 deg about x and 25 deg about z
    ax, az = np.radians(-40.0), np.radians(25.0)
    qx = np.array([np.cos(ax / 2), np.sin(ax / 2), 0.0, 0.0])
    qz = np.array([np.cos(az / 2), 0.0, 0.0, np.sin(az / 2)])
    w1, x1, y1, z1 = qz
    w2, x2, y2, z2 = qx
    q = (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)
    return tuple(float(v) for v in q)


def _segments(poly: np.ndarray) -> np.ndarray:
    return np.stack([poly[:-1], poly[1:]], axis=1).astype(np.float32)


class VehicleScene:
    """Scene nodes of one client; :meth:`show` moves them to a pose."""

    def __init__(self, scene, *, a: float = geo.SPAN / 2, span: float = geo.SPAN, root: str = "/maglev") -> None:
        self._scene = scene
        self.a = float(a)
        self.span = float(span)
        self.root = root
        # shadows double the cost of every frame (and software WebGL is common on servers)
        # and an environment map costs ~2x per frame: plain lights instead
        scene.configure_environment_map(None)
        scene.configure_default_lights(enabled=False, cast_shadow=False)
        scene.add_light_hemisphere(f"{root}/sky", sky_color=(255, 255, 255), ground_color=(110, 115, 125), intensity=2.2)
        scene.add_light_directional(f"{root}/sun", intensity=2.0, wxyz=_look_down(), cast_shadow=False)
        ground_z = geo.BEAM_TOP - geo.BEAM_DEPTH - geo.PIER_HEIGHT
        scene.add_grid(
            f"{root}/ground",
            width=80.0,
            height=40.0,
            position=(span / 2, 0.0, ground_z),
            plane="xy",
            cell_color=(215, 220, 226),
            section_color=(180, 188, 196),
        )
        for pier in geo.piers(span):
            _add_box(scene, f"{root}/{pier.name}", pier)
        self.beam = scene.add_mesh_simple(
            f"{root}/beam",
            vertices=beam_vertices(0.0, self.a, 1.0, span),
            faces=BEAM_FACES,
            color=geo.BEAM_COLOR,
            flat_shading=True,
            side="double",
            cast_shadow=False,
            receive_shadow=False,
        )
        self.boxes = {}
        car_v, car_f = load_obj(CAR_MESH)
        for name, box in geo.bodies(a=self.a).items():
            if name == "car":  # a section mesh (static/) instead of a box, see-through to show the magnets
                self.boxes[name] = scene.add_mesh_simple(
                    f"{root}/{name}", vertices=car_v, faces=car_f, color=box.color, opacity=0.55,
                    flat_shading=True, side="double", position=box.center, cast_shadow=False, receive_shadow=False,
                )
                continue
            self.boxes[name] = _add_box(scene, f"{root}/{name}", box)
        self.springs = {}
        for name, poly in geo.suspension_lines(geo.bodies(a=self.a)):
            kind = name.split("_")[0]
            self.springs[name] = scene.add_line_segments(
                f"{root}/{name}",
                points=_segments(poly),
                colors=SPRING_COLORS[kind],
                thickness=3.0,
                thickness_units="screen",
            )
        car = geo.bodies(a=self.a)["car"]
        self.label = scene.add_label(
            f"{root}/exaggeration_label",
            "displacements x1",
            position=(self.a, 0.0, car.center[2] + car.half_size[2] + 0.6),
            anchor="bottom-center",
        )
        self.pose = Pose()
        self.exaggeration = 0.0  # forces the label text on the first show()
        self.show(self.pose, 1.0)

    def show(self, pose: Pose, exaggeration: float) -> None:
        """Move every body to ``pose`` (call inside ``client.atomic()`` for one frame)."""
        ex = float(exaggeration)
        boxes = geo.bodies(z_c=pose.z_c, z_f=pose.z_f, z_e=pose.z_e, z_g=pose.z_g, a=self.a, exaggeration=ex)
        for name, box in boxes.items():
            self.boxes[name].position = box.center
        self.beam.vertices = beam_vertices(pose.z_g, self.a, ex, self.span)
        for name, poly in geo.suspension_lines(boxes):
            self.springs[name].points = _segments(poly)
        car = boxes["car"]
        self.label.position = (self.a, 0.0, car.center[2] + car.half_size[2] + 0.6)
        if ex != self.exaggeration:
            self.label.text = "displacements at true scale" if ex == 1 else f"displacements x{ex:g} (exaggerated)"
        self.pose = pose
        self.exaggeration = ex

    def set_magnet_position(self, a: float) -> None:
        self.a = float(a)
        self.show(self.pose, self.exaggeration)


def _add_box(scene, path: str, box: geo.Box):
    """A ``maglev.geometry.Box`` as a viser box (no shadows: software WebGL is slow with them)."""
    return scene.add_box(
        path,
        color=box.color,
        dimensions=tuple(2 * h for h in box.half_size),
        position=box.center,
        cast_shadow=False,
        receive_shadow=False,
    )
