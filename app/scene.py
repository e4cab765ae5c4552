"""The 3D picture: a Transrapid-style vehicle section on a T-girder guideway over three spans.

Positions come from :mod:`maglev.geometry` (shared with the rerun
recordings); this module only creates viser scene nodes for one client and
moves them. The middle span is elastic: a deformable mesh bent in its first
mode shape (``sin(pi x / span)`` scaled to the beam displacement at the
magnet), its reaction rails with it; the neighbouring spans are rigid. The
springs are drawn as coils and the dampers as cylinder and rod; labels beside
the bodies say each one's exaggeration, short trails behind the car body and
the magnet show their recent motion and the magnet turns red near contact.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from maglev import geometry as geo
from maglev.errors import ParameterError

from .assets import read_asset

BEAM_SECTIONS = 49  # cross-sections along the span (mesh resolution)
CAR_MESH = "car_section.obj"  # static/, written by scripts/make_car_mesh.py
SPRING_COLORS = {"primary": (214, 142, 36), "secondary": (40, 150, 90), "damper": (70, 72, 80)}
GROUND_COLOR = (168, 184, 150)
WINDOW_COLOR = (58, 72, 92)
STRIPE_COLOR = (31, 111, 209)
CONTACT_COLOR = (235, 30, 30)
CAR_TRAIL, MAGNET_TRAIL = (40, 90, 170), (200, 60, 40)
TRAIL_POINTS = 40  # frames kept in a trail
TRAIL_STEP = 0.09  # m per frame: trails stream backwards along the track like a pen recorder
LABEL_STEP = 0.03  # m: labels follow their bodies in steps of this size
NEAR_CONTACT = 0.25  # gap / nominal gap below which the magnet is drawn red
CAMERA_PRESETS = ("opening", "side", "section", "follow")
CAMERA_FOV = float(np.radians(40.0))  # vertical
# three.js toon shading is a fraction of the physically based material's cost per pixel in software
# WebGL, and with flat colours and flat shading it reads the same
MATERIAL = "toon5"
BEAM_SIDE = "front"  # closed, outward-wound meshes: back faces culled (half the raster work of "double")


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
_RAILS = geo.rail_sections()
_RAIL_FACES = _prism_faces(BEAM_SECTIONS, 4)
RAIL_FACES = np.vstack([_RAIL_FACES, _RAIL_FACES + BEAM_SECTIONS * 4]).astype(np.uint32)


def _sweep(section: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Vertices (len(line) * len(section), 3) of ``section`` (y, z) swept along a centre line (x, _, z)."""
    k = len(section)
    verts = np.empty((len(line) * k, 3), dtype=np.float32)
    verts[:, 0] = np.repeat(line[:, 0], k)
    verts[:, 1] = np.tile(section[:, 0], len(line))
    verts[:, 2] = np.repeat(line[:, 2], k) + np.tile(section[:, 1], len(line))
    return verts


def beam_vertices(z_g: float, a: float, exaggeration: float, span: float = geo.SPAN) -> np.ndarray:
    """Vertices (sections * 8, 3) of the beam bent in its first mode (z up, exaggerated)."""
    return _sweep(_SECTION, geo.beam_centerline(z_g, a, exaggeration, span=span, n=BEAM_SECTIONS))


def rail_vertices(z_g: float, a: float, exaggeration: float, span: float = geo.SPAN, x0: float = 0.0) -> np.ndarray:
    """Vertices of both reaction rails under the overhangs, bent with the beam."""
    line = geo.beam_centerline(z_g, a, exaggeration, span=span, n=BEAM_SECTIONS)
    line[:, 0] += x0
    return np.vstack([_sweep(r, line) for r in _RAILS])


_BOX_FACES = np.array(
    [
        (0, 2, 1),
        (0, 3, 2),
        (4, 5, 6),
        (4, 6, 7),
        (0, 1, 5),
        (0, 5, 4),
        (1, 2, 6),
        (1, 6, 5),
        (2, 3, 7),
        (2, 7, 6),
        (3, 0, 4),
        (3, 4, 7),
    ],
    dtype=np.uint32,
)


def box_mesh(boxes: list[geo.Box]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and outward-facing triangles of several boxes merged into one mesh."""
    items = []
    for b in boxes:
        c, h = np.asarray(b.center), np.asarray(b.half_size)
        corners = np.array(
            [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)],
            dtype=float,
        )
        items.append((c + corners * h, _BOX_FACES))
    return merge_meshes(items)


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


def _quat(axis: str, deg: float) -> np.ndarray:
    h = np.radians(deg) / 2
    v = {"x": (1, 0, 0), "z": (0, 0, 1)}[axis]
    return np.array([np.cos(h), *(np.sin(h) * np.array(v))])


def _qmul(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = q1
    w2, x2, y2, z2 = q2
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def _look_down() -> tuple[float, float, float, float]:
    """Orientation of the key light: from above, the camera side (-y) and the front.

    three.js directional lights shine along their local -z.
    """
    return tuple(float(v) for v in _qmul(_quat("z", -30.0), _quat("x", 50.0)))


def _segments(poly: np.ndarray) -> np.ndarray:
    return np.stack([poly[:-1], poly[1:]], axis=1).astype(np.float32)


def camera_view(preset: str, a: float, car_offset: float = 0.0) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Camera position and look-at point of a preset, framed on the vehicle at ``x = a``.

    ``opening``: three-quarter view from the front left; ``side``: along y,
    slightly from below the deck so the magnets show; ``section``: along the
    track; ``follow``: a close side view that moves with the car body.
    """
    zc = geo.BEAM_TOP + 0.4  # between the magnets and the roof
    views = {
        "opening": ((a + 17.5, -21.5, 3.2), (a - 1.2, 0.0, zc - 1.0)),
        "side": ((a, -24.0, -0.4), (a, 0.0, zc)),
        "section": ((a - 15.0, -8.5, -1.4), (a, 0.0, zc - 0.2)),
        "follow": ((a + 5.0, -15.0, 1.5 + car_offset), (a, 0.0, zc + car_offset)),
    }
    if preset not in views:
        raise ParameterError(f"camera preset {preset!r} is not one of {', '.join(CAMERA_PRESETS)}")
    return views[preset]


def frame_camera(camera, preset: str, a: float, car_offset: float = 0.0) -> None:
    """Point a viser camera (``client.camera``) at the vehicle from a preset."""
    pos, look = camera_view(preset, a, car_offset)
    camera.fov = CAMERA_FOV
    camera.up_direction = (0.0, 0.0, 1.0)
    camera.position = pos
    camera.look_at = look


class _Trail:
    """The last positions of one point, drawn streaming backwards along the track."""

    def __init__(self, scene, path: str, color) -> None:
        self.history: deque[tuple[float, float, float]] = deque(maxlen=TRAIL_POINTS)
        self.handle = scene.add_line_segments(
            path, points=np.zeros((1, 2, 3), np.float32), colors=color, thickness=2.5, thickness_units="screen"
        )

    def push(self, point) -> None:
        self.history.append(tuple(float(v) for v in point))
        if len(self.history) < 2 or len(self.history) % 2:  # redrawn every other frame: half the messages
            return
        pts = np.array(self.history)[::-1]
        pts[:, 0] -= TRAIL_STEP * np.arange(len(pts))
        self.handle.points = _segments(pts)

    def clear(self) -> None:
        self.history.clear()


class VehicleScene:
    """Scene nodes of one client; :meth:`show` moves them to a pose."""

    def __init__(self, scene, *, a: float = geo.SPAN / 2, span: float = geo.SPAN, root: str = "/maglev") -> None:
        self._scene = scene
        self.a = float(a)
        self.span = float(span)
        self.root = root
        self._lights_and_ground(scene)
        self._guideway(scene)
        self._vehicle(scene)
        self.pose = Pose()
        self.exaggeration = geo.Exaggeration()
        self.gap_ratio = 1.0  # drawn gap / nominal gap of the last frame
        self.rigid_guideway = False
        self._drawn_beam, self._drawn_a = None, None
        self.boxes: dict[str, geo.Box] = {}  # the bodies as last drawn (world frame)
        self.show(self.pose, 1.0)

    # -- building ------------------------------------------------------------------
    def _lights_and_ground(self, scene) -> None:
        root = self.root
        # shadows and an environment map each double the cost of a frame in software WebGL: plain lights
        scene.configure_environment_map(None)
        scene.configure_default_lights(enabled=False, cast_shadow=False)
        scene.add_light_hemisphere(
            f"{root}/sky", sky_color=(255, 255, 255), ground_color=(140, 136, 126), intensity=1.3
        )
        scene.add_light_directional(f"{root}/sun", intensity=2.0, wxyz=_look_down(), cast_shadow=False)
        ground_z = geo.BEAM_TOP - geo.BEAM_DEPTH - geo.PIER_HEIGHT
        # the ground is an unlit image plane: it covers half the view, and lighting every pixel of it
        # costs software WebGL more than the whole vehicle
        self.ground = scene.add_image(
            f"{root}/ground",
            np.full((4, 4, 3), GROUND_COLOR, dtype=np.uint8),
            render_width=200.0,
            render_height=90.0,
            format="png",
            position=(self.span / 2, 0.0, ground_z),
            cast_shadow=False,
            receive_shadow=False,
        )

    def _guideway(self, scene) -> None:
        root, span = self.root, self.span
        mesh = {
            "flat_shading": True,
            "side": BEAM_SIDE,
            "cast_shadow": False,
            "receive_shadow": False,
            "material": MATERIAL,
        }
        # static parts merged into one mesh per colour: software WebGL pays per draw call
        parts = []
        for pier in geo.piers(span, spans=3):
            parts += [
                pier,
                geo.Box(
                    pier.name,
                    (pier.center[0], 0.0, geo.BEAM_TOP - geo.BEAM_DEPTH - 0.2),
                    (pier.half_size[0] * 1.15, geo.WEB_HALF_WIDTH + 0.25, 0.2),
                    pier.color,
                ),
            ]
        v, f = box_mesh(parts)
        scene.add_mesh_simple(f"{root}/piers", vertices=v, faces=f, color=geo.PIER_COLOR, **mesh)
        beams, rails = [], []
        for x0 in (-span, span):  # the rigid neighbouring spans
            b = beam_vertices(0.0, self.a, 1.0, span)
            b[:, 0] += x0
            beams.append((b, BEAM_FACES))
            rails.append((rail_vertices(0.0, self.a, 1.0, span, x0), RAIL_FACES))
        for name, color, items in (("beams_fixed", geo.BEAM_COLOR, beams), ("rails_fixed", geo.RAIL_COLOR, rails)):
            v, f = merge_meshes(items)
            scene.add_mesh_simple(f"{root}/{name}", vertices=v, faces=f, color=color, **mesh)
        self.beam = scene.add_mesh_simple(
            f"{root}/beam",
            vertices=beam_vertices(0.0, self.a, 1.0, span),
            faces=BEAM_FACES,
            color=geo.BEAM_COLOR,
            **mesh,
        )
        self.rails = scene.add_mesh_simple(
            f"{root}/rails",
            vertices=rail_vertices(0.0, self.a, 1.0, span),
            faces=RAIL_FACES,
            color=geo.RAIL_COLOR,
            **mesh,
        )

    def _vehicle(self, scene) -> None:
        """The moving groups (magnets, frames, car body) as one mesh each, vertices relative to (a, 0, 0)."""
        root = self.root
        mesh = {"flat_shading": True, "cast_shadow": False, "receive_shadow": False, "material": MATERIAL}
        rest = geo.bodies(a=0.0)
        self.groups = {}
        for group, color in (("magnet", geo.MAGNET_COLOR), ("frame", geo.FRAME_COLOR)):
            v, f = box_mesh([b for name, b in rest.items() if name.startswith(group)])
            self.groups[group] = scene.add_mesh_simple(
                f"{root}/{group}s", vertices=v, faces=f, color=color, position=(self.a, 0.0, 0.0), **mesh
            )
        car = rest["car"]
        car_v, car_f = load_obj(CAR_MESH)
        # a section mesh (static/): cabin and short skirts, the suspension shows below
        self.groups["car"] = scene.add_mesh_simple(
            f"{root}/car",
            vertices=car_v,
            faces=car_f,
            color=car.color,
            position=(self.a, 0.0, car.center[2]),
            side="front",
            **mesh,
        )
        hx, hy, hz = car.half_size
        for name, color, zc, h in (
            ("windows", WINDOW_COLOR, 0.35 * hz, 0.5),
            ("stripes", STRIPE_COLOR, -0.35 * hz, 0.12),
        ):
            bands = [geo.Box(name, (0.0, s * (hy + 0.01), zc), (hx * 0.95, 0.01, h / 2), color) for s in (1.0, -1.0)]
            v, f = box_mesh(bands)  # children move with the car body
            scene.add_mesh_simple(f"{root}/car/{name}", vertices=v, faces=f, color=color, **mesh)
        self.springs = {
            kind: scene.add_line_segments(
                f"{root}/springs_{kind}",
                points=np.zeros((1, 2, 3), np.float32),
                colors=SPRING_COLORS[kind],
                thickness=2.5,
                thickness_units="screen",
            )
            for kind in ("primary", "secondary")
        }
        self.dampers = {
            part: scene.add_line_segments(
                f"{root}/dampers_{part}",
                points=np.zeros((1, 2, 3), np.float32),
                colors=SPRING_COLORS["damper"],
                thickness=w,
                thickness_units="screen",
            )
            for part, w in (("body", 9.0), ("rod", 3.5))
        }
        self.labels = {
            key: scene.add_label(
                f"{root}/label_{key}", text, position=(self.a, 0.0, 0.0), anchor="center-right", font_screen_scale=0.85
            )
            for key, text in geo.Exaggeration().labels().items()
        }
        self.trails = {
            "car": _Trail(scene, f"{root}/trail_car", CAR_TRAIL),
            "magnet": _Trail(scene, f"{root}/trail_magnet", MAGNET_TRAIL),
        }

    # -- moving ------------------------------------------------------------------------
    def show(self, pose: Pose, exaggeration: float | geo.Exaggeration, *, gap0: float = geo.NOMINAL_GAP) -> None:
        """Move every body to ``pose`` (call inside ``client.atomic()`` for one frame).

        ``exaggeration``: one factor for all or per body; ``gap0`` (m) the
        nominal gap the gap ratio and the red-near-contact colour refer to.
        """
        ex = geo.Exaggeration.of(exaggeration)
        boxes = geo.bodies(z_c=pose.z_c, z_f=pose.z_f, z_e=pose.z_e, z_g=pose.z_g, a=self.a, exaggeration=ex)
        off = geo.drawn_offsets(pose.z_c, pose.z_f, pose.z_e, pose.z_g, ex)
        for group in ("magnet", "frame"):
            self.groups[group].position = (self.a, 0.0, off[group])
        self.groups["car"].position = (self.a, 0.0, geo.CAR_Z0 + off["car"])
        if off["beam"] != self._drawn_beam or self.a != self._drawn_a:  # Study A's rigid beam: sent once
            self.beam.vertices = beam_vertices(pose.z_g, self.a, ex.beam, self.span)
            self.rails.vertices = rail_vertices(pose.z_g, self.a, ex.beam, self.span)
            self._drawn_beam, self._drawn_a = off["beam"], self.a
        self.boxes = boxes
        self._suspension(boxes)
        self._place_labels(boxes, ex)
        car, mag = boxes["car"], boxes["magnet_right"]  # the camera looks from the right (-y) side
        self.trails["car"].push((car.center[0] - car.half_size[0], -car.half_size[1] - 0.05, car.center[2] - 0.3))
        self.trails["magnet"].push((mag.center[0] - mag.half_size[0], mag.center[1], mag.center[2]))
        ratio = (gap0 + pose.z_e - pose.z_g) / gap0 if gap0 > 0 else 1.0
        near = ratio < NEAR_CONTACT
        if near != (self.gap_ratio < NEAR_CONTACT):
            self.groups["magnet"].color = CONTACT_COLOR if near else geo.MAGNET_COLOR
        self.gap_ratio = float(ratio)
        self.pose = pose
        self.exaggeration = ex

    def _suspension(self, boxes: dict[str, geo.Box]) -> None:
        coils = {"primary": [], "secondary": []}
        bodies, rods = [], []
        for s in geo.struts(boxes):
            if s.kind == "damper":
                b, t = np.asarray(s.bottom), np.asarray(s.top)
                mid = b + np.array([0.0, 0.0, 0.4])
                bodies.append((b, mid))
                rods.append((b + np.array([0.0, 0.0, 0.1]), t))
                continue
            r = 0.07 if s.kind == "primary" else 0.12
            coils[s.kind].append(_segments(geo.helix(s.bottom, s.top, r, turns=4 if s.kind == "primary" else 6)))
        for kind, segs in coils.items():
            self.springs[kind].points = np.concatenate(segs).astype(np.float32)
        self.dampers["body"].points = np.asarray(bodies, dtype=np.float32)
        self.dampers["rod"].points = np.asarray(rods, dtype=np.float32)

    def _place_labels(self, boxes: dict[str, geo.Box], ex: geo.Exaggeration) -> None:
        # labels to the left of each body (anchored at their right end), on the camera's (-y) side
        car, mag, frm = boxes["car"], boxes["magnet_right"], boxes["frame_right"]
        xb = self.a + 1.0  # in the air below the web, under the vehicle
        beam_z = (
            geo.BEAM_TOP - geo.BEAM_DEPTH - ex.beam * float(geo.beam_deflection(xb, self.pose.z_g, self.a, self.span))
        )
        where = {
            "car": (car.center[0] - car.half_size[0] - 0.2, -car.half_size[1], car.center[2] + 0.5),
            "magnet": (mag.center[0] - mag.half_size[0] - 0.2, mag.center[1], mag.center[2] + 0.15),
            "frame": (frm.center[0] - frm.half_size[0] - 0.2, frm.center[1], frm.center[2] - 0.35),
            "beam": (xb, -geo.WEB_HALF_WIDTH, beam_z - 1.1),
        }
        for key, pos in where.items():  # a label is re-sent only when it moved visibly
            if np.abs(np.subtract(self.labels[key].position, pos)).max() > LABEL_STEP:
                self.labels[key].position = pos
        if ex != self.exaggeration:
            self._label_texts(ex)

    def _label_texts(self, ex: geo.Exaggeration) -> None:
        texts = ex.labels()
        if self.rigid_guideway:
            texts["beam"] = "rigid guideway (no bending)"
        for key, text in texts.items():
            if self.labels[key].text != text:
                self.labels[key].text = text

    def set_rigid_guideway(self, rigid: bool) -> None:
        """Say "rigid guideway" beside the beam instead of its exaggeration (Study A)."""
        self.rigid_guideway = bool(rigid)
        self._label_texts(self.exaggeration)

    def clear_trails(self) -> None:
        for tr in self.trails.values():
            tr.clear()

    def set_magnet_position(self, a: float) -> None:
        self.a = float(a)
        self.clear_trails()
        self.show(self.pose, self.exaggeration)
