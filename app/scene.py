"""The 3D picture: a Transrapid-style vehicle section on a T-girder guideway over three spans.

Positions come from :mod:`maglev.geometry` (shared with the rerun
recordings) and the meshes from :mod:`app.scene_mesh`; this module only
creates viser scene nodes for one client and moves them. A standing vehicle
(Studies A, B, one period of C) sits on an elastic middle span bent in its
first mode (scaled to the beam displacement at the magnet) between rigid
neighbours. A travelling vehicle (Study C's travel run) stays where it is and
the guideway moves under it, every span bending with its own deflection: so
nothing that belongs to the vehicle ever moves along the track, and a late
message in the browser cannot pull the springs, frame and car body apart. The
springs are drawn as coils and the dampers as cylinder and rod; labels say
the exaggeration, short trails behind the car body and the magnet show their
recent motion and the magnet turns red near contact.

Every change of the scene's state goes through :attr:`VehicleScene.lock`
(the animation thread and GUI callbacks both move it); tests read a
consistent frame with ``with scene.lock:``.
"""

from __future__ import annotations

import threading
from collections import deque
from dataclasses import dataclass

import numpy as np

from maglev import geometry as geo
from maglev.errors import ParameterError

from .scene_mesh import BEAM_SECTIONS, beam_vertices, box_mesh, guideway_faces, guideway_vertices, load_obj

__all__ = ["BEAM_SECTIONS", "CAMERA_PRESETS", "Pose", "VehicleScene", "beam_vertices", "camera_view", "frame_camera"]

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
CAMERA_NEAR, CAMERA_FAR = 0.3, 600.0  # m: a near plane far from the eye keeps the depth buffer's precision
# three.js toon shading is a fraction of the physically based material's cost per pixel in software
# WebGL, and with flat colours and flat shading it reads the same
MATERIAL = "toon5"
BEAM_SIDE = "front"  # closed, outward-wound meshes: back faces culled (half the raster work of "double")
DRAWN_SPANS = 3  # spans drawn around the vehicle
PIER_CAP = 0.4  # m: the cap (bearing block) on each pier, under the beam's end


@dataclass(frozen=True)
class Pose:
    """Downward-positive displacements (m): car body, frame, magnet (absolute), beam at the magnet."""

    z_c: float = 0.0
    z_f: float = 0.0
    z_e: float = 0.0
    z_g: float = 0.0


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
    """Orientation of the key light: from above, the camera side (-y) and the front (lights shine along -z)."""
    return tuple(float(v) for v in _qmul(_quat("z", -30.0), _quat("x", 50.0)))


def _segments(poly: np.ndarray) -> np.ndarray:
    return np.stack([poly[:-1], poly[1:]], axis=1).astype(np.float32)


def pier_parts(span: float = geo.SPAN) -> list[tuple[geo.Box, geo.Box]]:
    """Each drawn pier as its shaft and its cap (a bearing block) under the beam's ends.

    The cap is narrower than the web and the shaft ends under the cap: whatever the beam's drawn (exaggerated)
    sag next to a pier, the web's side face is in front of them, so no pier is drawn over the beam.
    """
    out = []
    beam_under = geo.BEAM_TOP - geo.BEAM_DEPTH
    for pier in geo.piers(span, spans=DRAWN_SPANS):
        (x, y, z), (hx, hy, hz) = pier.center, pier.half_size
        shaft = geo.Box(pier.name, (x, y, z - PIER_CAP / 2), (hx, hy, hz - PIER_CAP / 2), pier.color)
        cap = geo.Box(f"{pier.name}_cap", (x, 0.0, beam_under - PIER_CAP / 2),
                      (hx * 1.15, geo.WEB_HALF_WIDTH - 0.1, PIER_CAP / 2), pier.color)
        out.append((shaft, cap))
    return out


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
    if getattr(camera, "near", None) != CAMERA_NEAR:
        camera.near, camera.far = CAMERA_NEAR, CAMERA_FAR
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
        self.handle.points = _segments(self.points())

    def points(self) -> np.ndarray:
        """The trail as drawn (newest first, each older point TRAIL_STEP further back along -x)."""
        pts = np.array(self.history, dtype=float)[::-1].reshape(-1, 3)
        pts[:, 0] -= TRAIL_STEP * np.arange(len(pts))
        return pts

    def clear(self) -> None:
        self.history.clear()
        self.handle.points = np.zeros((1, 2, 3), np.float32)


class VehicleScene:
    """Scene nodes of one client; :meth:`show` moves them to a pose."""

    def __init__(self, scene, *, a: float = geo.SPAN / 2, span: float = geo.SPAN, root: str = "/maglev") -> None:
        self._scene = scene
        self.lock = threading.RLock()  # the animation thread and GUI callbacks both move the scene
        self._a = float(a)
        self.span = float(span)
        self.root = root
        self.frame = scene.add_frame(root, show_axes=False)  # hides everything below it at once
        self._lights_and_ground(scene)
        self._guideway(scene)
        self._vehicle(scene)
        self.pose = Pose()
        self.exaggeration = geo.Exaggeration()
        self.gap_ratio = 1.0  # drawn gap / nominal gap of the last frame
        self.rigid_guideway = False
        self.rough_rail = False  # the rails drawn with the track's roughness (the ride view)
        self.travel: tuple[float, np.ndarray] | None = None  # (x, midspans) of the last travelling frame
        self.spans: list[geo.DrawnSpan] = []  # the spans as last drawn
        self._drawn_guideway = None
        self.boxes: dict[str, geo.Box] = {}  # the bodies as last drawn (world frame)
        self.show(self.pose, 1.0)

    @property
    def a(self) -> float:
        """World x of the vehicle's centre (m)."""
        with self.lock:
            return self._a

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
        mesh = {"flat_shading": True, "side": BEAM_SIDE, "cast_shadow": False, "receive_shadow": False,
                "material": MATERIAL}
        parts = []  # static parts merged into one mesh per colour: software WebGL pays per draw call
        for pier, cap in pier_parts(span):
            parts += [pier, cap]
        v, f = box_mesh(parts)
        self.piers = scene.add_mesh_simple(f"{root}/piers", vertices=v, faces=f, color=geo.PIER_COLOR, **mesh)
        spans, _ = geo.drawn_spans(self._a, 0.0, span)
        beam_v, rail_v = guideway_vertices(spans, 1.0, span)
        beam_f, rail_f = guideway_faces(len(spans))
        self.beam = scene.add_mesh_simple(f"{root}/beam", vertices=beam_v, faces=beam_f, color=geo.BEAM_COLOR,
                                          **mesh)
        self.rails = scene.add_mesh_simple(f"{root}/rails", vertices=rail_v, faces=rail_f, color=geo.RAIL_COLOR,
                                           **mesh)

    def _vehicle(self, scene) -> None:
        """The moving groups (magnets, frames, car body) as one mesh each, vertices relative to (a, 0, 0)."""
        root = self.root
        mesh = {"flat_shading": True, "cast_shadow": False, "receive_shadow": False, "material": MATERIAL}
        rest = geo.bodies(a=0.0)
        self.groups = {}
        for group, color in (("magnet", geo.MAGNET_COLOR), ("frame", geo.FRAME_COLOR)):
            v, f = box_mesh([b for name, b in rest.items() if name.startswith(group)])
            self.groups[group] = scene.add_mesh_simple(
                f"{root}/{group}s", vertices=v, faces=f, color=color, position=(self._a, 0.0, 0.0), **mesh
            )
        car = rest["car"]
        car_v, car_f = load_obj(CAR_MESH)  # a section mesh (static/): cabin and short skirts
        self.groups["car"] = scene.add_mesh_simple(f"{root}/car", vertices=car_v, faces=car_f, color=car.color,
                                                   position=(self._a, 0.0, car.center[2]), side="front", **mesh)
        hx, hy, hz = car.half_size
        for name, color, zc, h in (("windows", WINDOW_COLOR, 0.35 * hz, 0.5), ("stripes", STRIPE_COLOR, -0.35 * hz,
                                                                                 0.12)):
            bands = [geo.Box(name, (0.0, s * (hy + 0.01), zc), (hx * 0.95, 0.01, h / 2), color) for s in (1.0, -1.0)]
            v, f = box_mesh(bands)  # children move with the car body
            scene.add_mesh_simple(f"{root}/car/{name}", vertices=v, faces=f, color=color, **mesh)
        lines = {"thickness_units": "screen", "points": np.zeros((1, 2, 3), np.float32)}
        self.springs = {kind: scene.add_line_segments(f"{root}/springs_{kind}", colors=SPRING_COLORS[kind],
                                                      thickness=2.5, **lines) for kind in ("primary", "secondary")}
        self.dampers = {part: scene.add_line_segments(f"{root}/dampers_{part}", colors=SPRING_COLORS["damper"],
                                                      thickness=w, **lines) for part, w in (("body", 9.0),
                                                                                            ("rod", 3.5))}
        # labels centred on what they name, inside the vehicle's outline: at 1024 x 768 the 3D view is
        # about 350 px wide, and a label beside the vehicle would run under the docked panels
        self.labels = {
            key: scene.add_label(f"{root}/label_{key}", "", position=(self._a, 0.0, 0.0), anchor=anchor,
                                 font_screen_scale=0.85, visible=False)
            for key, anchor in (("scale", "top-center"), ("beam", "top-center"), ("frame", "top-center"),
                                ("car", "bottom-center"))
        }
        self.trails = {"car": _Trail(scene, f"{root}/trail_car", CAR_TRAIL),
                       "magnet": _Trail(scene, f"{root}/trail_magnet", MAGNET_TRAIL)}

    # -- moving ------------------------------------------------------------------------
    def show(self, pose: Pose, exaggeration: float | geo.Exaggeration, *, gap0: float = geo.NOMINAL_GAP,
             travel: tuple[float, np.ndarray] | None = None,
             rail: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Move every body to ``pose`` (call inside ``client.atomic()`` for one frame).

        ``exaggeration``: one factor for all or per body; ``gap0`` (m) the
        nominal gap the gap ratio and the red-near-contact colour refer to;
        ``travel = (x, midspans)``: the vehicle has travelled ``x`` metres
        along spans whose mid-span deflections are ``midspans`` (the guideway
        moves under the vehicle, see :func:`maglev.geometry.drawn_spans`);
        ``rail = (x, z_r)``: the rail's roughness along the track (m, downward),
        drawn in the rails at the beam's factor. ``pose.z_g`` is then the rail
        under the magnet (beam plus roughness), so the magnet hangs the drawn
        gap under the rough rail and the beam bends by its own part only.
        """
        ex = geo.Exaggeration.of(exaggeration)
        with self.lock:
            a = self._a
            boxes = geo.bodies(z_c=pose.z_c, z_f=pose.z_f, z_e=pose.z_e, z_g=pose.z_g, a=a, exaggeration=ex)
            off = geo.drawn_offsets(pose.z_c, pose.z_f, pose.z_e, pose.z_g, ex)
            for group in ("magnet", "frame"):
                self.groups[group].position = (a, 0.0, off[group])
            self.groups["car"].position = (a, 0.0, geo.CAR_Z0 + off["car"])
            self._move_guideway(pose, ex, travel, rail)
            self.boxes = boxes
            self._suspension(boxes)
            self._place_labels(boxes, ex)
            car, mag = boxes["car"], boxes["magnet_right"]  # the camera looks from the right (-y) side
            self.trails["car"].push((car.center[0] - car.half_size[0], -car.half_size[1] - 0.05,
                                     car.center[2] - 0.3))
            self.trails["magnet"].push((mag.center[0] - mag.half_size[0], mag.center[1], mag.center[2]))
            ratio = (gap0 + pose.z_e - pose.z_g) / gap0 if gap0 > 0 else 1.0
            near = ratio < NEAR_CONTACT
            if near != (self.gap_ratio < NEAR_CONTACT):
                self.groups["magnet"].color = CONTACT_COLOR if near else geo.MAGNET_COLOR
            self.gap_ratio = float(ratio)
            self.pose = pose
            self.exaggeration = ex
            self.travel = travel

    def _move_guideway(self, pose: Pose, ex: geo.Exaggeration, travel, rail) -> None:
        rough = None
        if rail is not None and travel is not None:
            x_track, a = float(travel[0]), self._a
            xs, zs = (np.asarray(v, dtype=float) for v in rail)

            def rough(x_world, x_track=x_track, a=a, xs=xs, zs=zs):  # world x -> the roughness there [m]
                return np.interp(x_track + np.asarray(x_world) - a, xs, zs)

            pose = Pose(pose.z_c, pose.z_f, pose.z_e, pose.z_g - float(rough(a)))  # the beam's own part
        spans, pier_dx = geo.drawn_spans(self._a, pose.z_g, self.span, travel)
        key = (tuple(spans), ex.beam, None if rough is None else float(travel[0]))
        if key == self._drawn_guideway:  # Study A's rigid beam: sent once
            return
        beam_v, rail_v = guideway_vertices(spans, ex.beam, self.span, rough=rough)
        self.beam.vertices = beam_v
        self.rails.vertices = rail_v
        if self.piers.position[0] != pier_dx:
            self.piers.position = (pier_dx, 0.0, 0.0)
        self.spans = spans
        self._drawn_guideway = key

    def _suspension(self, boxes: dict[str, geo.Box]) -> None:
        coils = {"primary": [], "secondary": []}
        bodies, rods = [], []
        for s in geo.struts(boxes):
            if s.kind == "damper":
                b, t = np.asarray(s.bottom), np.asarray(s.top)
                bodies.append((b, b + np.array([0.0, 0.0, 0.4])))
                rods.append((b + np.array([0.0, 0.0, 0.1]), t))
                continue
            r = 0.07 if s.kind == "primary" else 0.12
            coils[s.kind].append(_segments(geo.helix(s.bottom, s.top, r, turns=4 if s.kind == "primary" else 6)))
        for kind, segs in coils.items():
            self.springs[kind].points = np.concatenate(segs).astype(np.float32)
        self.dampers["body"].points = np.asarray(bodies, dtype=np.float32)
        self.dampers["rod"].points = np.asarray(rods, dtype=np.float32)

    def beam_top_at(self, x: float) -> float:
        """The drawn deck top (world z, m) at world ``x`` on the spans as last drawn."""
        with self.lock:
            ex = self.exaggeration.beam
            for s in sorted(self.spans, key=lambda s: s.at is None):  # the loaded span first (at a pier)
                if s.x0 <= x <= s.x0 + self.span:
                    return geo.BEAM_TOP - ex * float(geo.span_shape(x - s.x0, s.midspan, self.span, s.at))
            return geo.BEAM_TOP

    def _place_labels(self, boxes: dict[str, geo.Box], ex: geo.Exaggeration) -> None:
        car, frm = boxes["car"], boxes["frame_right"]
        a = self._a
        under = self.beam_top_at(a + 1.0) - geo.BEAM_DEPTH  # in the air below the web, under the vehicle
        where = {
            "car": (a, -car.half_size[1], car.center[2] + car.half_size[2] + 0.25),
            "frame": (a, frm.center[1], frm.center[2] - frm.half_size[2] - 0.15),
            "scale": (a, -geo.WEB_HALF_WIDTH, under - 0.5),
            "beam": (a, -geo.WEB_HALF_WIDTH, under - 1.4),
        }
        for key, pos in where.items():  # a label is re-sent only when it moved visibly
            if np.abs(np.subtract(self.labels[key].position, pos)).max() > LABEL_STEP:
                self.labels[key].position = pos
        if ex != self.exaggeration or not self.labels["scale"].visible:
            self._label_texts(ex)

    def _label_texts(self, ex: geo.Exaggeration) -> None:
        texts = ex.labels()
        if self.rough_rail:
            texts["beam"] = f"rail roughness x{ex.beam:g}" + ("" if self.rigid_guideway else " (and the beam)")
        elif self.rigid_guideway:
            texts["beam"] = "rigid guideway (no bending)"
        for key, label in self.labels.items():
            text = texts.get(key, "")
            if label.text != text:
                label.text = text
            if label.visible != bool(text):
                label.visible = bool(text)

    def set_rigid_guideway(self, rigid: bool, *, rough_rail: bool = False) -> None:
        """Say "rigid guideway" under the beam instead of its exaggeration (Study A), or the rough rail's factor."""
        with self.lock:
            self.rigid_guideway, self.rough_rail = bool(rigid), bool(rough_rail)
            self._label_texts(self.exaggeration)

    def set_visible(self, visible: bool) -> None:
        """Show or hide the whole picture (the Duffing panel has no vehicle)."""
        with self.lock:
            if self.frame.visible != bool(visible):
                self.frame.visible = bool(visible)

    def clear_trails(self) -> None:
        with self.lock:
            for tr in self.trails.values():
                tr.clear()

    def set_magnet_position(self, a: float) -> None:
        """Put the standing vehicle at world ``x = a`` (m) and redraw it there."""
        with self.lock:
            self._a = float(a)
            for tr in self.trails.values():
                tr.clear()
            self.show(self.pose, self.exaggeration, travel=self.travel)
