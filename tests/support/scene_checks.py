"""Checks of the 3D scene as sent to the browser: one consistent frame of the scene's handles, and whether
every body, spring and damper sits where the geometry puts it over a drawn rail (tests only, not shipped).

The same checks serve the server-side tests (tests/test_app_scene_geometry.py) and the browser tests
(tests/browser/test_scene_geometry_browser.py), so both hold the picture to one standard.
"""

from __future__ import annotations

import numpy as np

from maglev import geometry as geo

TOL = 1e-3  # m: springs, dampers and bodies agree to a millimetre in the drawn world
GAP_TOL = 0.02  # m: the drawn gap (20 cm nominal) to 2 cm, through the rail mesh's sections 0.52 m apart
SECTIONS = 49  # cross-sections per drawn span (app.scene_mesh.BEAM_SECTIONS)
RAIL_CORNERS = 4  # vertices of one rail cross-section


def sample(scene) -> dict:
    """One consistent frame of the scene's handles (read under the scene's lock)."""
    with scene.lock:
        return {
            "a": scene.a,
            "x": None if scene.travel is None else scene.travel[0],
            "car": np.array(scene.groups["car"].position, dtype=float),
            "frame": np.array(scene.groups["frame"].position, dtype=float),
            "magnet": np.array(scene.groups["magnet"].position, dtype=float),
            "secondary": np.asarray(scene.springs["secondary"].points, dtype=float),
            "primary": np.asarray(scene.springs["primary"].points, dtype=float),
            "rods": np.asarray(scene.dampers["rod"].points, dtype=float),
            "trails": {k: np.asarray(t.handle.points, dtype=float) for k, t in scene.trails.items()},
            "beam": np.asarray(scene.beam.vertices, dtype=float),
            "rails": np.asarray(scene.rails.vertices, dtype=float),
            "piers": np.asarray(scene.piers.vertices, dtype=float) + np.asarray(scene.piers.position, dtype=float),
            "gap_drawn": geo.DRAWN_GAP - scene.exaggeration.gap * (scene.pose.z_e - scene.pose.z_g),
        }


def rail_underside(rails: np.ndarray, x: float, side: float = -1.0) -> float | None:
    """The drawn underside (z) of the rail on ``side`` (-1: the camera's, y < 0) at world ``x``, from the rail
    mesh sent (each span's two rails, :data:`SECTIONS` sections of :data:`RAIL_CORNERS` corners); ``None``
    where no rail is drawn."""
    sec = rails.reshape(-1, SECTIONS, RAIL_CORNERS, 3)  # (spans * 2 rails, sections, corners, xyz)
    for rail in sec:
        if np.sign(rail[0, :, 1].mean()) != side:
            continue
        xs = rail[:, 0, 0]
        if xs.min() - 1e-9 <= x <= xs.max() + 1e-9:
            return float(np.interp(x, xs, rail[:, :, 2].min(axis=1)))
    return None


def rail_cover(rails: np.ndarray, side: float = -1.0) -> list[tuple[float, float]]:
    """The x ranges the rail on ``side`` is drawn over, merged."""
    sec = rails.reshape(-1, SECTIONS, RAIL_CORNERS, 3)
    spans = sorted((float(r[:, 0, 0].min()), float(r[:, 0, 0].max())) for r in sec
                   if np.sign(r[0, :, 1].mean()) == side)
    out: list[list[float]] = []
    for lo, hi in spans:
        if out and lo <= out[-1][1] + 1e-6:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return [(lo, hi) for lo, hi in out]


def check_rail_under_the_vehicle(s: dict) -> None:
    """The rail is drawn along the whole vehicle and well beyond it, and the magnet hangs under it."""
    a = s["a"]
    need = (a - geo.CAR_HALF[0] - 10.0, a + geo.CAR_HALF[0] + 10.0)
    cover = rail_cover(s["rails"])
    assert any(lo <= need[0] and hi >= need[1] for lo, hi in cover), (
        f"no rail drawn over x = {need[0]:.1f}..{need[1]:.1f} m around the vehicle at {a:.1f} m (rail: {cover})")
    under = rail_underside(s["rails"], a)
    magnet_top = geo.MAGNET_Z0 + geo.MAGNET_HALF[2] + s["magnet"][2]
    assert under is not None, "no rail above the magnet"
    assert under - magnet_top == _approx(s["gap_drawn"], GAP_TOL), "the magnet is not the drawn gap under its rail"


def check_attached(s: dict) -> None:
    """Every body at one x, every spring and damper from the body below to the body above, trails behind."""
    car_z, frame_z, magnet_z = s["car"][2], s["frame"][2], s["magnet"][2]
    assert s["car"][0] == s["frame"][0] == s["magnet"][0] == s["a"], "the bodies are not one vehicle"
    car_floor = car_z - geo.CAR_HALF[2]
    arm_top = geo.ARM_TOP + frame_z
    spring, rods = s["secondary"], s["rods"]  # a damper's rod reaches from inside its body to the car floor
    assert spring[:, :, 2].min() == _approx(arm_top, TOL), "a secondary spring left its frame arm"
    assert spring[:, :, 2].max() == _approx(car_floor, TOL), "a secondary spring left the car body"
    assert rods[:, :, 2].max() == _approx(car_floor, TOL), "a damper left the car body"
    assert rods[:, :, 2].min() > arm_top, "a damper left its frame arm"
    for seg in (spring, rods, s["primary"]):
        assert np.all(np.abs(seg[:, :, 0] - s["a"]) <= geo.CAR_HALF[0] + TOL), "a spring outside the car's length"
    bar_top = geo.FRAME_Z0 + geo.FRAME_HALF[2] + frame_z
    magnet_under = geo.MAGNET_Z0 - geo.MAGNET_HALF[2] + magnet_z
    assert s["primary"][:, :, 2].min() == _approx(bar_top, TOL), "a primary spring left the frame"
    assert s["primary"][:, :, 2].max() == _approx(magnet_under, TOL), "a primary spring left the magnet"
    assert car_z + car_mesh_bottom() > arm_top + TOL, "the car body's skirts reach into the frames"
    for key, half in (("car", geo.CAR_HALF[0]), ("magnet", geo.MAGNET_HALF[0])):
        assert s["trails"][key][:, :, 0].max() <= s["a"] - half + TOL, f"the {key}'s trail cuts through it"


def car_mesh_bottom() -> float:
    """The car section mesh's lowest point (its skirts) relative to the car node's position (m)."""
    from app.scene_mesh import load_obj

    return float(load_obj("car_section.obj")[0][:, 2].min())


def web_underside(beam: np.ndarray, x: float) -> float | None:
    """The drawn web's underside (z) at world ``x`` from the beam mesh sent (8-corner sections)."""
    sec = beam.reshape(-1, SECTIONS, 8, 3)
    for span in sec:
        xs = span[:, 0, 0]
        if xs.min() - 1e-9 <= x <= xs.max() + 1e-9:
            return float(np.interp(x, xs, span[:, :, 2].min(axis=1)))
    return None


PIER_CLEAR = 0.1  # m: a pier part wider than the web keeps at least this far below the web's underside


def check_piers_under_the_beam(s: dict) -> None:
    """No pier part is drawn over the beam's side face. A part wider than the web is seen beside the web from
    every camera, so it stays :data:`PIER_CLEAR` below the web's drawn underside over its whole length (flush
    with it, its top face reads as a ledge of the web, and the beam's exaggerated sag puts it over the web's
    side face); only parts narrower than the web, hidden behind its side faces, may carry the beam. The piers
    mesh is boxes of 8 corners each."""
    for box in s["piers"].reshape(-1, 8, 3):
        lo, hi = box.min(axis=0), box.max(axis=0)
        if max(abs(lo[1]), abs(hi[1])) <= geo.WEB_HALF_WIDTH + TOL:
            continue  # behind the web's side faces, seen from either side
        for x in np.linspace(lo[0], hi[0], 9):
            web = web_underside(s["beam"], float(x))
            if web is not None:
                assert hi[2] <= web - PIER_CLEAR + TOL, (
                    f"a pier part wider than the web (x {lo[0]:.2f}..{hi[0]:.2f} m, top {hi[2]:.3f} m) reaches the "
                    f"web's underside ({web:.3f} m) at x = {x:.2f} m")


def _approx(value: float, tol: float):
    import pytest

    return pytest.approx(value, abs=tol)


__all__ = ["sample", "check_attached", "check_rail_under_the_vehicle", "check_piers_under_the_beam",
           "rail_underside", "rail_cover", "web_underside", "TOL", "GAP_TOL"]
