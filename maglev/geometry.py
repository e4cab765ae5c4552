"""Geometry of the 3D picture shared by the dashboard scene and the rerun recordings.

Pure numbers, no GUI: where the guideway beam, piers, electromagnet, magnet
frame (bogie) and car body sit, with the papers' downward-positive
displacements turned into the z-up world of viser and rerun and exaggerated
by a user-chosen factor. Sizes are schematic but to scale in span (25 m, the
Study B pier spacing) and plausible for a high-speed EMS vehicle section; they
carry no physics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# world frame: x along the track, y across, z up (metres)
SPAN = 25.0  # m, pier spacing (Study B paper, Sec. 1: "piers about 25 m apart")
BEAM_DEPTH = 2.0  # m, assumed: box-girder depth for the picture
BEAM_WIDTH = 2.8  # m, assumed: guideway width ~3 m (Study B paper, Sec. 1)
BEAM_TOP = 0.0  # z of the beam's top surface at rest
PIER_HEIGHT = 6.0  # m, assumed
PIER_WIDTH = 1.6  # m, assumed
NOMINAL_GAP = 0.010  # m, drawn gap between beam underside and magnet at rest (delta0)
MAGNET_HALF = (1.5, 0.25, 0.12)  # half sizes (x, y, z) of the electromagnet, m
FRAME_HALF = (1.6, 0.35, 0.15)  # magnet frame (bogie)
CAR_HALF = (3.0, 1.85, 1.5)  # car-body section (1/8 of a car)
MAGNET_Y = BEAM_WIDTH / 2 - 0.1  # magnets run under the beam's side overhang
FRAME_DROP = 0.45  # m, frame centre below the magnet centre
CAR_CLEARANCE = 0.35  # m, car floor above the beam top

# beam cross-section: a deck slab on a narrower web (drawn by the dashboard and the recordings)
DECK_DEPTH = BEAM_DEPTH * 0.35  # m, the deck slab reaches down to the magnets' reaction rail
WEB_HALF_WIDTH = 0.65  # m, assumed: the web is narrower than the deck so magnets and frames fit under it
BEAM_COLOR = (176, 182, 190)

# exaggeration of the drawn displacements (dashboard and recordings)
DRAWN_DISPLACEMENT = 0.4  # m: the automatic exaggeration draws the largest displacement about this large
EXAGGERATION_MIN, EXAGGERATION_MAX = 1.0, 500.0
ROUND_EXAGGERATIONS = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0)


@dataclass(frozen=True)
class Box:
    """A box body: centre (x, y, z) and half sizes, metres, world frame."""

    name: str
    center: tuple[float, float, float]
    half_size: tuple[float, float, float]
    color: tuple[int, int, int]


def beam_section() -> np.ndarray:
    """The beam's cross-section (8, 2): (y, z) offsets from the top centre, counter-clockwise.

    A deck slab ``BEAM_WIDTH`` wide and ``DECK_DEPTH`` deep on a web
    ``2 * WEB_HALF_WIDTH`` wide, ``BEAM_DEPTH`` deep in all.
    """
    hd, hw = BEAM_WIDTH / 2, WEB_HALF_WIDTH
    return np.array([
        (-hd, 0.0), (hd, 0.0), (hd, -DECK_DEPTH), (hw, -DECK_DEPTH),
        (hw, -BEAM_DEPTH), (-hw, -BEAM_DEPTH), (-hw, -DECK_DEPTH), (-hd, -DECK_DEPTH),
    ])


def auto_exaggeration(displacements) -> float:
    """The round factor that draws the largest displacement about :data:`DRAWN_DISPLACEMENT` large.

    ``displacements`` is an iterable of arrays (m, any sign; non-finite values
    are ignored). The factor is the largest of :data:`ROUND_EXAGGERATIONS` that
    draws the peak ``|displacement|`` at most ``DRAWN_DISPLACEMENT``, so never
    below :data:`EXAGGERATION_MIN`; all-zero displacements give 1 (true scale).
    """
    peak = 0.0
    for arr in displacements:
        a = np.asarray(arr, dtype=float)
        a = a[np.isfinite(a)]
        if a.size:
            peak = max(peak, float(np.max(np.abs(a))))
    if peak <= 0:
        return 1.0
    fits = [x for x in ROUND_EXAGGERATIONS if x * peak <= DRAWN_DISPLACEMENT]
    return float(np.clip(max(fits, default=EXAGGERATION_MIN), EXAGGERATION_MIN, EXAGGERATION_MAX))


def _up(displacement_down: float, exaggeration: float) -> float:
    """Papers' downward-positive displacement (m) to an exaggerated z-up offset."""
    return -float(displacement_down) * float(exaggeration)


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
    z = BEAM_TOP + np.array([_up(d, exaggeration) for d in beam_deflection(x, z_g_at_a, a, span)])
    return np.column_stack([x, np.zeros(n), z])


def piers(span: float = SPAN) -> list[Box]:
    hz = PIER_HEIGHT / 2
    zc = BEAM_TOP - BEAM_DEPTH - hz
    return [
        Box(f"pier_{i}", (x, 0.0, zc), (PIER_WIDTH / 2, PIER_WIDTH / 2, hz), (150, 150, 150))
        for i, x in enumerate((0.0, span))
    ]


def bodies(
    z_c: float = 0.0,
    z_f: float = 0.0,
    z_e: float = 0.0,
    z_g: float = 0.0,
    a: float = SPAN / 2,
    exaggeration: float = 1.0,
) -> dict[str, Box]:
    """Moving bodies for the given displacements (downward positive, m).

    ``z_e`` is the magnet's absolute displacement and ``z_g`` the beam's at
    the magnet position ``a`` (Study A: rigid guideway, so ``z_g = 0`` and
    ``z_e = s``). Each body's drawn offset is its displacement times
    ``exaggeration``; the drawn gap is therefore ``NOMINAL_GAP + (z_e - z_g)
    * exaggeration``.
    """
    ex = exaggeration
    beam_under = BEAM_TOP - DECK_DEPTH  # underside of the side overhang
    magnet_z0 = beam_under - NOMINAL_GAP - MAGNET_HALF[2]
    frame_z0 = magnet_z0 - FRAME_DROP
    car_z0 = BEAM_TOP + CAR_CLEARANCE + CAR_HALF[2]
    out = {}
    for side, y in (("left", MAGNET_Y), ("right", -MAGNET_Y)):
        out[f"magnet_{side}"] = Box(f"magnet_{side}", (a, y, magnet_z0 + _up(z_e, ex)), MAGNET_HALF, (200, 60, 50))
        out[f"frame_{side}"] = Box(f"frame_{side}", (a, y, frame_z0 + _up(z_f, ex)), FRAME_HALF, (70, 110, 190))
    out["car"] = Box("car", (a, 0.0, car_z0 + _up(z_c, ex)), CAR_HALF, (235, 235, 240))
    return out


def suspension_lines(boxes: dict[str, Box]) -> list[tuple[str, np.ndarray]]:
    """Spring polylines: primary (magnet-frame) and secondary (frame-car body).

    Returns ``(name, points (k, 3))`` zig-zags between the bodies' faces.
    """
    out = []
    car = boxes["car"]
    for side in ("left", "right"):
        mag = boxes[f"magnet_{side}"]
        frm = boxes[f"frame_{side}"]
        x, y = mag.center[0], mag.center[1]
        top = mag.center[2] - mag.half_size[2]
        bot = frm.center[2] + frm.half_size[2]
        out.append((f"primary_{side}", zigzag(x, y, bot, top, 0.08)))
        car_bottom = car.center[2] - car.half_size[2]
        # secondary spring runs from the frame's outer end up to the car floor
        ys = y + np.sign(y) * 0.25
        out.append((f"secondary_{side}", zigzag(x, ys, frm.center[2], car_bottom, 0.12)))
    return out


def zigzag(x: float, y: float, z0: float, z1: float, width: float, turns: int = 6) -> np.ndarray:
    """A spring drawn as a zig-zag from ``z0`` to ``z1`` at (x, y)."""
    n = 2 * turns + 1
    z = np.linspace(z0, z1, n + 2)
    dx = np.zeros(n + 2)
    dx[1:-1] = width * np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    return np.column_stack([x + dx, np.full(n + 2, y), z])
