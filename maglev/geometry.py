"""Geometry of the 3D picture shared by the dashboard scene and the rerun recordings.

Pure numbers, no GUI: where the guideway beam, its reaction rails, piers,
electromagnets, magnet frames (bogies) and car body sit, with the papers'
downward-positive displacements turned into the z-up world of viser and rerun
and exaggerated. Sizes are schematic but to scale in span (25 m, the Study B
pier spacing) and plausible for a Transrapid-style section: a T-girder whose
deck overhangs carry the reaction rails, magnets hanging under the rails, a
C-shaped frame wrapping round the overhang's edge and the car body above the
deck on the secondary springs. They carry no physics.

**The exaggeration policy** (one for every study, the dashboard and the
recordings): every displacement is drawn :data:`SCALE` = 20 times larger, the
factor that draws the nominal 10 mm air gap :data:`DRAWN_GAP` = 20 cm high. So
the magnet touches the rail in the picture exactly when the gap closes, 1 mm
of motion is 2 cm on screen in every study, and the picture's proportions are
the model's. The one exception is a motion too large for the room the picture
leaves it (:data:`ROOM`: the car body on its 0.75 m secondary springs, whose
skirts leave 0.4 m above the frames, a quarter of it kept clear; the frame on
its short primaries; the beam above the ground): that body alone is drawn at
the largest of :data:`REDUCED` that fits, and its label says so. A stroke
with no room even at true scale (the car body's 0.4 m at the paper's 25 kN)
is drawn smaller still (:data:`CLAMPED`), its label naming the true stroke:
the picture stays whole and says what it does not show.

Exaggeration is either one factor for every displacement (``float``, the
recordings' form) or per body (:class:`Exaggeration`): the beam's deflection,
the air gap's change, the frame's motion relative to the magnet and the car
body's relative to the frame each get their own factor, and each body is
drawn at the drawn position of the one below it plus its own exaggerated
relative motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# world frame: x along the track, y across, z up (metres)
SPAN = 25.0  # m, pier spacing (Study B paper, Sec. 1: "piers about 25 m apart")
BEAM_DEPTH = 2.0  # m, assumed: T-girder depth for the picture
BEAM_WIDTH = 2.8  # m, assumed: guideway width ~3 m (Study B paper, Sec. 1)
BEAM_TOP = 0.0  # z of the beam's top surface at rest
PIER_HEIGHT = 6.0  # m, assumed
PIER_WIDTH = 1.6  # m, assumed
NOMINAL_GAP = 0.010  # m, the usual EMS air gap delta0
DRAWN_GAP = 0.20  # m, the nominal gap as drawn (between rail underside and magnet top)

# beam cross-section: a deck slab on a narrower web (drawn by the dashboard and the recordings)
DECK_DEPTH = 0.6  # m, the deck's overhangs carry the reaction rails on their underside
WEB_HALF_WIDTH = 0.6  # m, assumed: the web is narrower than the deck so magnets and frames fit under it
BEAM_COLOR = (214, 212, 204)  # concrete

# reaction rail (stator pack) under each overhang, bending with the beam
RAIL_Y = 1.08  # m, centre |y|
RAIL_HALF_WIDTH = 0.28
RAIL_DEPTH = 0.10
RAIL_COLOR = (72, 78, 90)
RAIL_UNDER = BEAM_TOP - DECK_DEPTH - RAIL_DEPTH  # z of the rails' underside at rest

MAGNET_Y = RAIL_Y  # magnets run under the rails
MAGNET_HALF = (1.5, 0.25, 0.12)  # half sizes (x, y, z) of the electromagnet, m
PRIMARY_LENGTH = 0.22  # m, magnet underside to frame bar top
FRAME_HALF = (1.6, 0.42, 0.08)  # magnet frame's lower bar (bogie), under the magnet
FRAME_Y = 1.20  # m, centre |y| of the lower bar
ARM_Y = 1.57  # m, |y| of the frame's vertical arm outside the deck edge
ARM_HALF_X, ARM_HALF_Y = 0.35, 0.07
ARM_TOP = BEAM_TOP + 0.15  # m, the arm reaches above the deck; the secondary springs sit on it
CAR_HALF = (3.0, 1.9, 1.3)  # car-body section (its cabin box; skirts hang below, see static/)
CAR_CLEARANCE = 0.9  # m, car floor above the beam top (the secondary springs' length at rest)
ARM_X = (-1.2, 1.2)  # x offsets of the frame's two C-arms per side; each carries a secondary spring and a damper
SPRING_DX, DAMPER_DX = -0.13, 0.16  # on each arm
PRIMARY_X = (-0.9, 0.9)

MAGNET_COLOR = (192, 78, 58)
FRAME_COLOR = (62, 102, 166)
CAR_COLOR = (236, 238, 242)
PIER_COLOR = (150, 150, 146)

# the exaggeration policy (module docstring): one scale, reduced only for a body without room
SCALE = DRAWN_GAP / NOMINAL_GAP  # 20: the nominal gap drawn DRAWN_GAP high; every displacement alike
CAR_SKIRT = 0.35  # m: the car section's skirts hang this far below its floor (static/car_section.obj)
CAR_ROOM = CAR_CLEARANCE - ARM_TOP - CAR_SKIRT  # 0.4 m: the frame arms' tops to the skirts' lower edge
#: m: the largest drawn motion each body has room for; the car body keeps a quarter of its room clear, so a
#: stroke drawn at its largest never looks as if the car sat on (or in) the frames
ROOM = {"beam": 1.0, "frame": 0.08, "car": 0.75 * CAR_ROOM}
DRAWN_DISPLACEMENT = 0.4  # m: the largest drawn absolute displacement with one factor for all (recordings)
REDUCED = (10.0, 5.0, 2.0, 1.0)  # factors below SCALE for a motion without room at SCALE
#: factors below true scale, for a body whose motion has no room even at x1 (the per-body policy only):
#: the picture then shows that stroke smaller than it is, and its label says so with the true stroke
CLAMPED = (0.5, 0.2, 0.1)
EXAGGERATION_MIN, EXAGGERATION_MAX = 1.0, 500.0  # the range a user may choose
ROUND_EXAGGERATIONS = tuple(sorted({*CLAMPED, *REDUCED, SCALE}))  # every factor the policy gives

MAGNET_Z0 = RAIL_UNDER - DRAWN_GAP - MAGNET_HALF[2]  # magnet centre at rest
FRAME_Z0 = MAGNET_Z0 - MAGNET_HALF[2] - PRIMARY_LENGTH - FRAME_HALF[2]
CAR_Z0 = BEAM_TOP + CAR_CLEARANCE + CAR_HALF[2]


@dataclass(frozen=True)
class Box:
    """A box body: centre (x, y, z) and half sizes, metres, world frame."""

    name: str
    center: tuple[float, float, float]
    half_size: tuple[float, float, float]
    color: tuple[int, int, int]
    pitch: float = 0.0  # [rad] about the y axis (the whole car's body and frames pitch; the quarter car's do not)


@dataclass(frozen=True)
class Exaggeration:
    """Per-body drawing factors (dimensionless).

    ``beam``: the beam's deflection; ``gap``: the air gap's change (the
    magnet relative to the rail); ``frame``: the frame relative to the
    magnet; ``car``: the car body relative to the frame. ``strokes``: the
    true peak motion (m) of each body drawn below true scale, named in its
    label.
    """

    beam: float = 1.0
    gap: float = 1.0
    frame: float = 1.0
    car: float = 1.0
    strokes: tuple[tuple[str, float], ...] = ()

    @classmethod
    def uniform(cls, factor: float) -> Exaggeration:
        f = float(factor)
        return cls(beam=f, gap=f, frame=f, car=f)

    @classmethod
    def of(cls, exaggeration: float | Exaggeration) -> Exaggeration:
        return exaggeration if isinstance(exaggeration, Exaggeration) else cls.uniform(exaggeration)

    @property
    def common(self) -> float:
        """The factor most bodies share: the gap's (the policy's :data:`SCALE`)."""
        return self.gap

    def labels(self) -> dict[str, str]:
        """Short texts for the picture: ``"scale"`` (the factor all share) and each body drawn otherwise.

        With the policy's factors: ``{"scale": "motion x20 (1 mm = 2 cm)"}``
        plus e.g. ``"car": "car body x5 (reduced to fit)"`` for a body whose
        motion has no room at the common factor.
        """
        c = self.common
        drawn = f"{c * 0.1:g} cm" if c >= 10 else f"{c:g} mm"
        out = {"scale": f"motion x{c:g} (1 mm = {drawn})" if c != 1 else "motion at true scale"}
        names = {"beam": "beam", "frame": "frame", "car": "car body"}
        strokes = dict(self.strokes)
        for key, name in names.items():
            f = getattr(self, key)
            if key in strokes:
                out[key] = f"{name} x{f:g} ({strokes[key] * 1e3:.0f} mm stroke: no room at x1)"
            elif f != c:
                out[key] = f"{name} x{f:g} ({'reduced to fit' if f < c else 'enlarged'})"
        return out


def beam_section() -> np.ndarray:
    """The beam's cross-section (8, 2): (y, z) offsets from the top centre, counter-clockwise (y right, z up).

    A deck slab ``BEAM_WIDTH`` wide and ``DECK_DEPTH`` deep on a web
    ``2 * WEB_HALF_WIDTH`` wide, ``BEAM_DEPTH`` deep in all. Counter-clockwise
    seen from +x, so a mesh swept along +x has outward-facing triangles (the
    renderers cull the back faces: a clockwise outline would show the deck's
    underside through its top).
    """
    hd, hw = BEAM_WIDTH / 2, WEB_HALF_WIDTH
    return np.array(
        [
            (hd, 0.0),
            (-hd, 0.0),
            (-hd, -DECK_DEPTH),
            (-hw, -DECK_DEPTH),
            (-hw, -BEAM_DEPTH),
            (hw, -BEAM_DEPTH),
            (hw, -DECK_DEPTH),
            (hd, -DECK_DEPTH),
        ]
    )


def rail_sections() -> list[np.ndarray]:
    """The two reaction rails' cross-sections (4, 2) each: (y, z) offsets from the beam's top centre."""
    out = []
    for side in (1.0, -1.0):
        y0, y1 = sorted((side * (RAIL_Y - RAIL_HALF_WIDTH), side * (RAIL_Y + RAIL_HALF_WIDTH)))
        z0, z1 = -DECK_DEPTH - RAIL_DEPTH, -DECK_DEPTH
        out.append(np.array([(y0, z1), (y0, z0), (y1, z0), (y1, z1)]))
    return out


def fitting_factor(peak: float, room: float, *, clamp: bool = False) -> float:
    """The policy's factor for a motion of ``peak`` metres with ``room`` metres to be drawn in.

    :data:`SCALE` when ``SCALE * peak`` fits ``room``, else the largest of
    :data:`REDUCED` that fits (1, true scale, when none does; with ``clamp``
    the largest of :data:`CLAMPED` that fits, or its smallest); no motion
    (zero or not finite) is drawn at :data:`SCALE`.
    """
    if not np.isfinite(peak) or peak <= 0 or SCALE * peak <= room:
        return float(SCALE)
    factors = (*REDUCED, *CLAMPED) if clamp else REDUCED
    return float(next((f for f in factors if f * peak <= room), factors[-1]))


def _peak(arrays) -> float:
    peak = 0.0
    for arr in arrays:
        a = np.asarray(arr, dtype=float)
        a = a[np.isfinite(a)]
        if a.size:
            peak = max(peak, float(np.max(np.abs(a))))
    return peak


def auto_exaggeration(displacements) -> float:
    """One factor for every displacement (the recordings): the policy's, with :data:`DRAWN_DISPLACEMENT` room.

    ``displacements`` is an iterable of arrays (m, any sign; non-finite values
    are ignored): :data:`SCALE` unless the largest ``|displacement|`` drawn that
    large exceeds ``DRAWN_DISPLACEMENT``, then the largest of :data:`REDUCED`
    that fits (:func:`fitting_factor`).
    """
    return fitting_factor(_peak(displacements), DRAWN_DISPLACEMENT)


def gap_exaggeration(gap0: float = NOMINAL_GAP) -> float:
    """The gap's factor: the nominal gap ``gap0`` (m) drawn :data:`DRAWN_GAP` large (contact is contact)."""
    return float(DRAWN_GAP / gap0) if gap0 > 0 else 1.0


def auto_exaggerations(z_c, z_f, z_e, z_g, gap0: float = NOMINAL_GAP) -> Exaggeration:
    """The policy's per-body factors (module docstring) for these displacement histories (m).

    The gap's factor is :func:`gap_exaggeration` (:data:`SCALE` for the
    nominal 10 mm gap); the beam's deflection, the frame's motion relative to
    the magnet and the car body's relative to the frame are drawn at
    :data:`SCALE` unless that leaves the body no room (:data:`ROOM`,
    :func:`fitting_factor`).
    """
    z_c, z_f, z_e, z_g = (np.asarray(v, dtype=float) for v in (z_c, z_f, z_e, z_g))
    peaks = {"beam": _peak([z_g]), "frame": _peak([z_f - z_e]), "car": _peak([z_c - z_f])}
    f = {key: fitting_factor(peak, ROOM[key], clamp=key != "beam") for key, peak in peaks.items()}
    return Exaggeration(beam=f["beam"], gap=gap_exaggeration(gap0), frame=f["frame"], car=f["car"],
                        strokes=tuple((key, peaks[key]) for key in ("frame", "car") if f[key] < 1.0))


def drawn_offsets(
    z_c: float, z_f: float, z_e: float, z_g: float, exaggeration: float | Exaggeration
) -> dict[str, float]:
    """Drawn upward offsets (m) of the beam at the magnet, magnet, frame and car body.

    Each body sits at the drawn place of the one below it plus its own
    relative motion times its factor: ``beam = -ex.beam z_g``, ``magnet =
    beam - ex.gap (z_e - z_g)``, ``frame = magnet - ex.frame (z_f - z_e)``,
    ``car = frame - ex.car (z_c - z_f)``. One factor for all gives each body
    its absolute displacement times that factor.
    """
    ex = Exaggeration.of(exaggeration)
    beam = -ex.beam * float(z_g)
    magnet = beam - ex.gap * (float(z_e) - float(z_g))
    frame = magnet - ex.frame * (float(z_f) - float(z_e))
    car = frame - ex.car * (float(z_c) - float(z_f))
    return {"beam": beam, "magnet": magnet, "frame": frame, "car": car}


def beam_deflection(x: np.ndarray, z_g_at_a: float, a: float, span: float = SPAN) -> np.ndarray:
    """First-mode deflection (downward positive, m) along the beam, scaled to ``z_g`` at ``a``.

    The mode shape is ``sin(pi x / span)`` (simply supported Euler-Bernoulli
    beam); outside ``[0, span]`` the deflection is zero.
    """
    x = np.asarray(x, dtype=float)
    sa = np.sin(np.pi * a / span)
    if abs(sa) < 1e-9:
        return np.zeros_like(x)
    shape = np.where((x >= 0) & (x <= span), np.sin(np.pi * x / span), 0.0)
    return z_g_at_a * shape / sa


def beam_centerline(z_g_at_a: float, a: float, exaggeration: float, span: float = SPAN, n: int = 41) -> np.ndarray:
    """Points (n, 3) of the beam's top-centre line, deflected and exaggerated."""
    x = np.linspace(0.0, span, n)
    z = BEAM_TOP - float(exaggeration) * beam_deflection(x, z_g_at_a, a, span)
    return np.column_stack([x, np.zeros(n), z])


def span_shape(x, midspan: float, span: float = SPAN, at: tuple[float, float] | None = None) -> np.ndarray:
    """Deflection (downward positive, m) of one simply supported span at local positions ``x`` (m).

    The first mode ``sin(pi x / span)`` with ``midspan`` at mid-span, zero
    outside ``[0, span]``. ``at = (xi, w)``, the load's place on the span and
    the deflection under it, adds a tent (1 at ``xi``, 0 at the piers) times
    the difference, so the drawn shape passes through ``w`` at ``xi`` exactly:
    the magnet then hangs under the drawn rail, whatever the higher modes do.
    """
    x = np.asarray(x, dtype=float)
    inside = (x >= 0) & (x <= span)
    w = np.where(inside, float(midspan) * np.sin(np.pi * x / span), 0.0)
    if at is not None:
        xi = float(np.clip(at[0], 0.0, span))
        diff = float(at[1]) - float(midspan) * np.sin(np.pi * xi / span)
        with np.errstate(divide="ignore", invalid="ignore"):
            tent = np.where(x <= xi, x / xi if xi > 0 else 0.0, (span - x) / (span - xi) if xi < span else 0.0)
        w = w + diff * np.where(inside, np.clip(tent, 0.0, 1.0), 0.0)
    return w


@dataclass(frozen=True)
class DrawnSpan:
    """One drawn span: its left pier at world ``x0``, its mid-span deflection and the load on it (see span_shape)."""

    x0: float
    midspan: float
    at: tuple[float, float] | None = None


def drawn_spans(a: float, z_g: float, span: float = SPAN, travel: tuple[float, np.ndarray] | None = None
                ) -> tuple[list[DrawnSpan], float]:
    """The three spans drawn around the vehicle at world ``x = a`` and the piers' x offset (m).

    Standing (``travel=None``): the elastic span ``[0, span]`` bent in its
    first mode through ``z_g`` at ``a``, rigid neighbours either side, piers
    in place. Travelling (``travel = (x, midspans)``: the vehicle's distance
    along a guideway of ``len(midspans)`` spans and each span's mid-span
    deflection): the vehicle stays at ``a`` and the guideway moves under it;
    the span it is on passes through ``z_g`` under it (:func:`span_shape`),
    its neighbours vibrate with their own mid-span deflection (spans before the
    first and after the last are rigid).
    """
    if travel is None:
        s = np.sin(np.pi * a / span)
        mid = float(z_g) / s if abs(s) > 1e-9 else 0.0
        return [DrawnSpan(-span, 0.0), DrawnSpan(0.0, mid), DrawnSpan(span, 0.0)], 0.0
    x, mids = float(travel[0]), np.atleast_1d(np.asarray(travel[1], dtype=float))
    n = mids.size
    k = int(np.clip(np.floor(x / span), 0, max(n - 1, 0)))
    xi = x - k * span
    out = []
    for j in (k - 1, k, k + 1):
        mid = float(mids[j]) if 0 <= j < n else 0.0
        out.append(DrawnSpan(a - xi + (j - k) * span, mid, (xi, float(z_g)) if j == k else None))
    return out, a - xi


def piers(span: float = SPAN, spans: int = 1) -> list[Box]:
    """Piers under ``spans`` spans: the elastic one ``[0, span]`` in the middle, rigid neighbours either side."""
    hz = PIER_HEIGHT / 2
    zc = BEAM_TOP - BEAM_DEPTH - hz
    first = -((spans - 1) // 2)
    xs = [(first + i) * span for i in range(spans + 1)]
    return [Box(f"pier_{i}", (x, 0.0, zc), (PIER_WIDTH / 2, PIER_WIDTH / 2, hz), PIER_COLOR) for i, x in enumerate(xs)]


def bodies(
    z_c: float = 0.0,
    z_f: float = 0.0,
    z_e: float = 0.0,
    z_g: float = 0.0,
    a: float = SPAN / 2,
    exaggeration: float | Exaggeration = 1.0,
) -> dict[str, Box]:
    """Moving bodies for the given displacements (downward positive, m).

    ``z_e`` is the magnet's absolute displacement and ``z_g`` the beam's at
    the magnet position ``a`` (Study A: rigid guideway, so ``z_g = 0`` and
    ``z_e = s``). Drawn offsets are :func:`drawn_offsets`; the drawn gap is
    ``DRAWN_GAP + magnet offset - beam offset``. Each side has a magnet, the
    frame's lower bar under it and the frame's arm outside the deck edge.
    """
    off = drawn_offsets(z_c, z_f, z_e, z_g, exaggeration)
    arm_bottom = FRAME_Z0 - FRAME_HALF[2]
    arm_zc, arm_hz = (arm_bottom + ARM_TOP) / 2, (ARM_TOP - arm_bottom) / 2
    out = {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        out[f"magnet_{side}"] = Box(
            f"magnet_{side}", (a, s * MAGNET_Y, MAGNET_Z0 + off["magnet"]), MAGNET_HALF, MAGNET_COLOR
        )
        out[f"frame_{side}"] = Box(f"frame_{side}", (a, s * FRAME_Y, FRAME_Z0 + off["frame"]), FRAME_HALF, FRAME_COLOR)
        for i, dx in enumerate(ARM_X):
            out[f"frame_{side}_arm_{i}"] = Box(
                f"frame_{side}_arm_{i}",
                (a + dx, s * ARM_Y, arm_zc + off["frame"]),
                (ARM_HALF_X, ARM_HALF_Y, arm_hz),
                FRAME_COLOR,
            )
    out["car"] = Box("car", (a, 0.0, CAR_Z0 + off["car"]), CAR_HALF, CAR_COLOR)
    return out


@dataclass(frozen=True)
class Strut:
    """One suspension element between two bodies: ``kind`` is "primary", "secondary" or "damper"."""

    name: str
    kind: str
    bottom: tuple[float, float, float]
    top: tuple[float, float, float]


def struts(boxes: dict[str, Box]) -> list[Strut]:
    """Primary springs (magnet to frame bar), secondary springs and dampers (frame arm to car floor)."""
    out = []
    car = boxes["car"]
    car_floor = car.center[2] - car.half_size[2]
    for side in ("left", "right"):
        mag, frm = boxes[f"magnet_{side}"], boxes[f"frame_{side}"]
        x, y = mag.center[0], mag.center[1]
        for i, dx in enumerate(PRIMARY_X):
            out.append(
                Strut(
                    f"primary_{side}_{i}",
                    "primary",
                    (x + dx, y, frm.center[2] + frm.half_size[2]),
                    (x + dx, y, mag.center[2] - mag.half_size[2]),
                )
            )
        for i in range(len(ARM_X)):
            arm = boxes[f"frame_{side}_arm_{i}"]
            xa, ya, top = arm.center[0], arm.center[1], arm.center[2] + arm.half_size[2]
            out.append(
                Strut(f"secondary_{side}_{i}", "secondary", (xa + SPRING_DX, ya, top), (xa + SPRING_DX, ya, car_floor))
            )
            out.append(
                Strut(f"damper_{side}_{i}", "damper", (xa + DAMPER_DX, ya, top), (xa + DAMPER_DX, ya, car_floor))
            )
    return out


def suspension_lines(boxes: dict[str, Box]) -> list[tuple[str, np.ndarray]]:
    """Spring polylines, one primary (magnet-frame) and one secondary (frame arm-car body) per side.

    Returns ``(name, points (k, 3))`` zig-zags of one length between the
    bodies' faces, named ``primary_left``, ``secondary_left``, ... (the
    recordings draw these; the dashboard draws every coil and damper of
    :func:`struts`).
    """
    out = []
    for s in struts(boxes):
        if s.kind != "damper" and s.name.endswith("_0"):
            width = 0.08 if s.kind == "primary" else 0.12
            out.append((s.name[:-2], zigzag(s.bottom[0], s.bottom[1], s.bottom[2], s.top[2], width)))
    return out


def zigzag(x: float, y: float, z0: float, z1: float, width: float, turns: int = 6) -> np.ndarray:
    """A spring drawn as a zig-zag from ``z0`` to ``z1`` at (x, y)."""
    n = 2 * turns + 1
    z = np.linspace(z0, z1, n + 2)
    dx = np.zeros(n + 2)
    dx[1:-1] = width * np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    return np.column_stack([x + dx, np.full(n + 2, y), z])


def helix(bottom, top, radius: float, turns: int = 5, per_turn: int = 10) -> np.ndarray:
    """A vertical coil spring (points (turns * per_turn + 3, 3)) from ``bottom`` to ``top``, straight ends."""
    x, y, z0 = (float(v) for v in bottom)
    z1 = float(top[2])
    n = turns * per_turn + 1
    th = np.linspace(0.0, 2 * np.pi * turns, n)
    zz = np.linspace(z0, z1, n + 2)[1:-1]
    coil = np.column_stack([x + radius * np.cos(th), y + radius * np.sin(th), zz])
    return np.vstack([[x + radius, y, z0], coil, [x + radius, y, z1]])
