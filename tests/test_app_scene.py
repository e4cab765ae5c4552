"""The 3D scene, the animation tracks and the dashboard assets."""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from app import assets
from app.animation import GAUGE_PX_PER_MM, Animator, Track, auto_exaggeration, gauge_html
from app.scene import BEAM_SECTIONS, CAMERA_PRESETS, Pose, VehicleScene, beam_vertices, camera_view
from maglev import geometry as geo
from tests.support.browser import wait_until

ROOT = Path(__file__).resolve().parent.parent


def test_beam_bends_in_the_first_mode_shape():
    z_g, a, ex, L = 0.002, 10.0, 50.0, geo.SPAN
    v = beam_vertices(z_g, a, ex, L).reshape(BEAM_SECTIONS, -1, 3)
    x = v[:, 0, 0]
    top = v[:, 0, 2]  # first section vertex is on the deck's top surface
    # closed form: sin(pi x / L) scaled so that the deflection at a is z_g (downward positive, z up)
    expected = geo.BEAM_TOP - ex * z_g * np.sin(np.pi * x / L) / np.sin(np.pi * a / L)
    np.testing.assert_allclose(top, expected, atol=1e-5)
    assert top[0] == pytest.approx(geo.BEAM_TOP) and top[-1] == pytest.approx(geo.BEAM_TOP)
    # the whole cross-section moves rigidly with the centre line
    depth = v[:, 0, 2] - v[:, 4, 2]
    np.testing.assert_allclose(depth, geo.BEAM_DEPTH, atol=1e-5)


def test_scene_and_recordings_draw_one_beam_section():
    """The dashboard's beam mesh and the recordings' deck and web boxes come from one section in geometry."""
    from maglev.recording.scene3d import beam_boxes, beam_half_sizes

    v = beam_vertices(0.0, 12.5, 1.0).reshape(BEAM_SECTIONS, -1, 3)
    np.testing.assert_allclose(v[0, :, 1:], geo.beam_section(), atol=1e-6)
    ys, zs = geo.beam_section().T
    assert zs.min() == -geo.BEAM_DEPTH and -geo.DECK_DEPTH in zs
    assert ys.max() == geo.BEAM_WIDTH / 2 and geo.WEB_HALF_WIDTH in ys
    # the recordings' boxes fill the same outline: deck and web half sizes and depths
    halves, centers = beam_half_sizes(geo.SPAN), beam_boxes(0.0, 12.5, 1.0, geo.SPAN)
    deck, web = halves[0], halves[-1]
    assert deck[1:] == pytest.approx([geo.BEAM_WIDTH / 2, geo.DECK_DEPTH / 2])
    assert web[1] == pytest.approx(geo.WEB_HALF_WIDTH)
    assert centers[-1, 2] - web[2] == pytest.approx(-geo.BEAM_DEPTH)
    # the magnets hang the drawn nominal gap below the reaction rails under the deck's overhang
    mag = geo.bodies()["magnet_left"]
    assert mag.center[2] + mag.half_size[2] == pytest.approx(-geo.DECK_DEPTH - geo.RAIL_DEPTH - geo.DRAWN_GAP)
    rail = geo.rail_sections()[0]
    assert rail[:, 0].min() <= mag.center[1] - mag.half_size[1] + 0.05 and rail[:, 0].max() >= mag.center[1]
    assert rail[:, 0].max() <= geo.BEAM_WIDTH / 2 and rail[:, 0].min() > geo.WEB_HALF_WIDTH  # under the overhang


def test_track_pose_interpolates_linearly():
    t = np.array([0.0, 1.0, 2.0])
    tr = Track(t=t, z_c=np.array([0.0, 1.0, 0.0]), z_f=t * 0, z_e=np.array([0.0, 2.0, 4.0]), z_g=t * 0, periodic=False)
    p = tr.pose(1.5)
    assert p.z_c == pytest.approx(0.5) and p.z_e == pytest.approx(3.0)
    assert tr.duration == 2.0


def test_auto_exaggeration_draws_the_largest_excursion_about_40_cm():
    t = np.linspace(0, 1, 11)
    small = Track(t=t, z_c=t * 0, z_f=t * 0, z_e=0.004 * t, z_g=t * 0, periodic=True)  # 4 mm
    assert auto_exaggeration(small) == 100.0  # 0.4 m / 4 mm
    big = Track(t=t, z_c=0.5 * t, z_f=t * 0, z_e=t * 0, z_g=t * 0, periodic=True)  # 0.5 m
    assert auto_exaggeration(big) == 1.0


class _FakeClient:
    """Enough of a viser client for the animator: the server's own GUI and scene."""

    def __init__(self, server):
        self.gui = server.gui
        self.scene = server.scene
        self.atomic = server.atomic



def test_scene_moves_bodies_by_the_exaggerated_displacements(server):
    scene = VehicleScene(server.scene, root="/test_scene")
    rest = {k: b.center for k, b in geo.bodies(a=scene.a).items()}
    scene.show(Pose(z_c=0.01, z_f=0.002, z_e=0.001, z_g=0.0), 100.0)
    # downward-positive displacements become negative z offsets, scaled by the factor
    assert scene.boxes["car"].center[2] == pytest.approx(rest["car"][2] - 1.0)
    assert scene.boxes["frame_left"].center[2] == pytest.approx(rest["frame_left"][2] - 0.2)
    assert scene.boxes["frame_left_arm_1"].center[2] == pytest.approx(rest["frame_left_arm_1"][2] - 0.2)
    assert scene.boxes["magnet_right"].center[2] == pytest.approx(rest["magnet_right"][2] - 0.1)
    assert scene.labels["car"].text == "car body x100 (vs frame)"
    # per body: each body rides on the one below it plus its own relative motion times its factor
    ex = geo.Exaggeration(beam=200.0, gap=20.0, frame=50.0, car=1.0)
    p = Pose(z_c=0.3, z_f=0.0021, z_e=0.002, z_g=0.001)
    scene.show(p, ex)
    beam = -200.0 * 0.001
    magnet = beam - 20.0 * (0.002 - 0.001)
    frame = magnet - 50.0 * (0.0021 - 0.002)
    car = frame - 1.0 * (0.3 - 0.0021)
    assert scene.boxes["magnet_left"].center[2] == pytest.approx(rest["magnet_left"][2] + magnet)
    assert scene.boxes["frame_right"].center[2] == pytest.approx(rest["frame_right"][2] + frame)
    assert scene.boxes["car"].center[2] == pytest.approx(rest["car"][2] + car)
    # the viser nodes (one mesh per moving group) sit where the bodies are
    assert scene.groups["magnet"].position[2] == pytest.approx(magnet)
    assert scene.groups["frame"].position[2] == pytest.approx(frame)
    assert scene.groups["car"].position[2] == pytest.approx(rest["car"][2] + car)
    assert scene.groups["car"].position[0] == pytest.approx(scene.a)
    assert scene.labels["beam"].text == "beam bending x200" and scene.labels["magnet"].text == "magnet: gap x20"
    # the beam under the magnet moved by the same drawn amount as the magnet's reference
    v = np.asarray(scene.beam.vertices).reshape(BEAM_SECTIONS, -1, 3)
    mid = np.argmin(np.abs(v[:, 0, 0] - scene.a))
    assert v[mid, 0, 2] == pytest.approx(beam, abs=0.01)
    # springs are drawn between the bodies' faces: every coil starts and ends on a body
    car_floor = scene.boxes["car"].center[2] - geo.CAR_HALF[2]
    seg = np.asarray(scene.springs["secondary"].points)
    assert seg[:, :, 2].max() == pytest.approx(car_floor, abs=1e-5)


def test_gap_exaggeration_makes_the_drawn_contact_the_real_one():
    """With the gap factor DRAWN_GAP / gap0 the magnet touches the rail exactly when the gap closes."""
    gap0 = 0.012
    ex = geo.Exaggeration(beam=100.0, gap=geo.gap_exaggeration(gap0), frame=1.0, car=1.0)
    for z_g in (0.0, 0.003):  # wherever the beam is
        closed = geo.bodies(z_e=z_g - gap0, z_g=z_g, exaggeration=ex)["magnet_left"]
        rail_under = geo.RAIL_UNDER - 100.0 * z_g
        assert closed.center[2] + closed.half_size[2] == pytest.approx(rail_under)
        half = geo.bodies(z_e=z_g - gap0 / 2, z_g=z_g, exaggeration=ex)["magnet_left"]
        assert rail_under - (half.center[2] + half.half_size[2]) == pytest.approx(geo.DRAWN_GAP / 2)


def test_auto_exaggerations_keep_each_body_readable():
    t = np.linspace(0, 1, 101)
    w = np.sin(2 * np.pi * t)
    # Study A-like amplitudes: car 0.4 m, frame 2.5 mm and magnet 2.5 mm apart by 0.05 mm, rigid beam
    ex = geo.auto_exaggerations(0.4 * w, 0.00255 * w, 0.0025 * w, 0 * w)
    # frame vs magnet 0.05 mm: 500 x 0.05 mm = 2.5 cm fits DRAWN_FRAME (8 cm); car vs frame 0.397 m: x1
    assert ex == geo.Exaggeration(beam=1.0, gap=geo.DRAWN_GAP / geo.NOMINAL_GAP, frame=500.0, car=1.0)
    # Study B-like: 1 mm beam bending, bodies riding on the magnet
    ex = geo.auto_exaggerations(0.001 * w, 0.001 * w, 0.001 * w, 0.001 * w)
    assert ex.beam == 200.0 and ex.frame == 1.0 and ex.car == 1.0
    for factor, peak, drawn in ((ex.beam, 0.001, geo.DRAWN_DISPLACEMENT),):
        assert factor * peak <= drawn < 2.5 * factor * peak  # the largest round factor that fits


def test_animator_plays_the_active_track_and_stops_on_close(server):
    scene = VehicleScene(server.scene, root="/test_anim")
    anim = Animator(_FakeClient(server), scene, autoplay=False)
    t = np.linspace(2.0, 3.0, 50)  # a track whose own time starts at 2 s (the plots' x axis)
    w = np.sin(2 * np.pi * t)
    anim.set_track(
        "lift", Track(t=t, z_c=0.01 * w, z_f=0.002 * w, z_e=0.002 * w, z_g=t * 0, periodic=True, title="test")
    )
    # per body by default: car 8 mm vs frame -> x50 (0.4 m / 8 mm), no frame-magnet motion -> x1
    assert (anim.ex_car.value, anim.ex_frame.value, anim.ex_beam.value) == (50.0, 1.0, 1.0)
    assert anim.factors().gap == pytest.approx(geo.DRAWN_GAP / geo.NOMINAL_GAP)
    assert anim.exaggeration.value == 20.0  # the one factor (recordings): 0.4 m / 10 mm peak -> 40 -> round 20
    seen: list[tuple[str, float]] = []
    got = threading.Event()

    @anim.on_time
    def _(study, tt):
        seen.append((study, tt))
        got.set()

    anim.time.value = 0.25  # scrubbing reports the instant at once, in the track's own time
    assert got.wait(20), "the time cursor reports the scrubbed instant"
    assert seen[-1] == ("lift", pytest.approx(2.25)) and anim.current_time == pytest.approx(2.25)
    anim.seek(2.5)
    assert anim.current_time == pytest.approx(2.5)
    # playing: frames are drawn and every reported instant lies in the looped period
    anim.toggle_play()
    assert anim.playing and anim.play.label == "Pause"
    start = anim.frames
    assert wait_until(lambda: anim.frames >= start + 5), "the animation thread draws frames"
    assert all(2.0 <= tt <= 3.0 for _, tt in seen)
    assert anim.time.max == pytest.approx(1.0)
    # the user's choice wins over the automatic one; one factor for all on request
    anim.ex_car.value = 7.0
    anim.set_track("lift", anim.track("lift"))
    assert anim.ex_car.value == 7.0 and anim.factors().car == 7.0
    anim.ex_mode.value = "one factor"
    assert anim.factors() == geo.Exaggeration.uniform(20.0) and anim.exaggeration.visible and not anim.ex_car.visible
    anim.set_camera("follow")  # a client without a camera (this fake) is fine, and frames go on
    n = anim.frames
    assert wait_until(lambda: anim.frames >= n + 3)
    with pytest.raises(ValueError, match="preset"):
        anim.set_camera("nope")
    anim.close()
    assert not anim._thread.is_alive()


def test_gauge_draws_the_gap_to_scale_and_warns_near_contact():
    nominal = gauge_html(0.010, 0.010)
    assert "air gap 10.00 mm" in nominal and "#2e8b57" in nominal
    near = gauge_html(0.002, 0.010)
    assert "#d21e1e" in near and "near contact" in near
    assert "CONTACT" in gauge_html(0.0, 0.010)
    # the magnet block sits GAUGE_PX_PER_MM px per mm of gap below the rail
    import re

    ys = [float(re.findall(r'<rect x="30" y="([0-9.]+)"', gauge_html(g, 0.010))[0]) for g in (0.004, 0.008)]
    assert ys[1] - ys[0] == pytest.approx(4 * GAUGE_PX_PER_MM)


def test_camera_presets_look_at_the_vehicle():
    a = 7.0
    for preset in CAMERA_PRESETS:
        pos, look = camera_view(preset, a)
        assert abs(look[0] - a) <= geo.CAR_HALF[0] and abs(look[1]) < 0.5  # aimed at the vehicle
        assert np.linalg.norm(np.subtract(pos, look)) > 8.0  # far enough to see it whole


def test_assets_load_from_the_source_tree():
    svg = assets.read_asset("logo.svg").decode()
    assert "<svg" in svg and "Maglev" in svg
    assert assets.data_url("logo.svg").startswith("data:image/svg+xml;base64,")
    with pytest.raises(FileNotFoundError, match="nope.png"):
        assets.read_asset("nope.png")


def test_assets_load_from_an_installed_layout(tmp_path):
    # the wheel layout: site-packages/app/... with static/ shipped as app/static
    site = tmp_path / "site"
    shutil.copytree(ROOT / "app", site / "app", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "static", site / "app" / "static", ignore=shutil.ignore_patterns("__pycache__"))
    code = "import app.assets as a; print(a.asset_dir()); print(len(a.read_asset('logo.svg')))"
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env={"PYTHONPATH": str(site)},
        capture_output=True,
        text=True,
        check=True,
    )
    where, size = out.stdout.split()
    assert Path(where).resolve() == (site / "app" / "static").resolve()
    assert int(size) == len((ROOT / "static" / "logo.svg").read_bytes())


def test_car_section_mesh_fits_the_car_box_and_clears_the_frames():
    from app.scene import CAR_MESH, load_obj

    v, f = load_obj(CAR_MESH)
    hx, hy, hz = geo.CAR_HALF
    assert f.max() < len(v) and f.shape[1] == 3
    assert np.abs(v[:, 0]).max() <= hx + 1e-4 and np.abs(v[:, 1]).max() <= hy + 1e-4
    assert v[:, 2].max() == pytest.approx(hz, abs=0.01)  # the roof (a sampled arc) reaches the box top
    # below the floor only the aprons, outside the frames' arms and above the deck
    rest = geo.bodies()
    arm = rest["frame_left_arm_0"]
    below = v[v[:, 2] < -hz - 1e-6]
    assert below.size and np.abs(below[:, 1]).min() > arm.center[1] + arm.half_size[1]
    assert rest["car"].center[2] + v[:, 2].min() > geo.BEAM_TOP
    # and the regenerating script reproduces the checked-in asset
    script = str(ROOT / "scripts" / "make_car_mesh.py")
    out = subprocess.run([sys.executable, script], capture_output=True, text=True, check=True)
    assert Path(out.stdout.strip()).read_bytes() == (ROOT / "static" / CAR_MESH).read_bytes()
