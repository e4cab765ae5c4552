"""Write ``static/car_section.obj``: the car-body section drawn in the 3D scene.

A straight 1/8-car section of a high-speed EMS vehicle: a cabin with a
rounded roof over the guideway and two short aprons outside the magnet
frames' arms (the real vehicle's skirts wrap around the beam and hide the
suspension; here it stays visible). The cabin's bounding box is the car box of
:mod:`maglev.geometry` (centre at the origin, half sizes ``CAR_HALF``); the
skirts hang below it. Schematic, no physics.

    python scripts/make_car_mesh.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from maglev import geometry as geo  # noqa: E402

HX, HY, HZ = geo.CAR_HALF
SKIRT_IN = 1.74  # |y| of the skirts' inner face, m (outside the frames' arms, which end at |y| = 1.64)
SKIRT_DEPTH = 0.35  # m below the cabin floor: a short apron, so the springs, frames and magnets show below


def cabin_profile(n_arc: int = 14) -> np.ndarray:
    """(y, z) of the cabin cross-section, counter-clockwise, local frame."""
    shoulder = 0.35 * HZ
    pts = [(-HY, -HZ), (HY, -HZ), (HY, shoulder)]
    th = np.linspace(0.0, np.pi, n_arc + 2)[1:-1]
    pts += [(HY * np.cos(t), shoulder + (HZ - shoulder) * np.sin(t)) for t in th]
    pts.append((-HY, shoulder))
    return np.asarray(pts)


def prism(profile: np.ndarray, x0: float, x1: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a profile (y, z) extruded from x0 to x1, caps fanned from the centroid."""
    k = len(profile)
    v = np.vstack(
        [
            np.column_stack([np.full(k, x0), profile]),
            np.column_stack([np.full(k, x1), profile]),
            [[x0, *profile.mean(axis=0)], [x1, *profile.mean(axis=0)]],
        ]
    )
    f = []
    for j in range(k):
        a, b = j, (j + 1) % k
        f += [(a, b, k + b), (a, k + b, k + a)]
        f += [(2 * k, b, a), (2 * k + 1, k + a, k + b)]
    return v, np.asarray(f)


def main() -> int:
    parts = [prism(cabin_profile(), -HX, HX)]
    for s in (1.0, -1.0):
        y0, y1 = sorted((s * SKIRT_IN, s * HY))
        skirt = np.array([(y0, -HZ - SKIRT_DEPTH), (y1, -HZ - SKIRT_DEPTH), (y1, -HZ), (y0, -HZ)])
        parts.append(prism(skirt, -HX * 0.96, HX * 0.96))
    lines = [
        "# car-body section for the Maglev Studio scene (scripts/make_car_mesh.py); metres, x along the track, z up"
    ]
    off = 0
    for v, f in parts:
        lines += [f"v {a:.4f} {b:.4f} {c:.4f}" for a, b, c in v]
        lines += [f"f {i + 1 + off} {j + 1 + off} {k + 1 + off}" for i, j, k in f]
        off += len(v)
    out = ROOT / "static" / "car_section.obj"
    out.write_text("\n".join(lines) + "\n")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
