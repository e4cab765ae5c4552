"""The 3D scene, the animation tracks and the dashboard assets."""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
import viser

from app import assets
from app.animation import Animator, Track, auto_exaggeration
from app.scene import BEAM_SECTIONS, Pose, VehicleScene, beam_vertices
from maglev import geometry as geo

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
    # the magnets hang a nominal gap below the deck's underside
    mag = geo.bodies()["magnet_left"]
    assert mag.center[2] + mag.half_size[2] == pytest.approx(-geo.DECK_DEPTH - geo.NOMINAL_GAP)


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


@pytest.fixture(scope="module")
def server():
    s = viser.ViserServer(host="127.0.0.1", port=0)
    yield s
    s.stop()


def test_scene_moves_bodies_by_the_exaggerated_displacements(server):
    scene = VehicleScene(server.scene, root="/test_scene")
    rest = {k: b.center for k, b in geo.bodies(a=scene.a).items()}
    scene.show(Pose(z_c=0.01, z_f=0.002, z_e=0.001, z_g=0.0), 100.0)
    # downward-positive displacements become negative z offsets, scaled by the factor
    assert scene.boxes["car"].position[2] == pytest.approx(rest["car"][2] - 1.0)
    assert scene.boxes["frame_left"].position[2] == pytest.approx(rest["frame_left"][2] - 0.2)
    assert scene.boxes["magnet_right"].position[2] == pytest.approx(rest["magnet_right"][2] - 0.1)
    assert "x100" in scene.label.text


def test_animator_plays_the_active_track_and_stops_on_close(server):
    scene = VehicleScene(server.scene, root="/test_anim")
    anim = Animator(_FakeClient(server), scene)
    t = np.linspace(0, 1, 50)
    anim.set_track("lift", Track(t=t, z_c=0.01 * np.sin(2 * np.pi * t), z_f=t * 0, z_e=0.002 * np.sin(2 * np.pi * t), z_g=t * 0, periodic=True, title="test"))
    assert anim.exaggeration.value == 20.0  # 0.4 m / 20 mm peak-to-peak
    done = threading.Event()

    def wait_frames():
        while anim.frames < 5:
            if done.wait(0.02):
                return
        done.set()

    th = threading.Thread(target=wait_frames)
    th.start()
    assert done.wait(20), "the animation thread draws frames"
    th.join()
    # the time slider follows the track's duration; pausing stops the clock
    assert anim.time.max == pytest.approx(1.0)
    anim.exaggeration.value = 7.0  # the user's choice wins over the automatic one
    anim.set_track("lift", anim.track("lift"))
    assert anim.exaggeration.value == 7.0
    anim.close()
    assert not anim._thread.is_alive()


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
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env={"PYTHONPATH": str(site)}, capture_output=True, text=True, check=True)
    where, size = out.stdout.split()
    assert Path(where).resolve() == (site / "app" / "static").resolve()
    assert int(size) == len((ROOT / "static" / "logo.svg").read_bytes())


def test_car_section_mesh_fits_the_car_box_and_reaches_around_the_beam():
    from app.scene import CAR_MESH, load_obj

    v, f = load_obj(CAR_MESH)
    hx, hy, hz = geo.CAR_HALF
    assert f.max() < len(v) and f.shape[1] == 3
    assert np.abs(v[:, 0]).max() <= hx + 1e-4 and np.abs(v[:, 1]).max() <= hy + 1e-4
    assert v[:, 2].max() == pytest.approx(hz, abs=0.01)  # the roof (a sampled arc) reaches the box top
    # the skirts reach below the magnet frames (drawn relative to the car centre)
    rest = geo.bodies()
    frame_bottom = rest["frame_left"].center[2] - rest["frame_left"].half_size[2]
    assert rest["car"].center[2] + v[:, 2].min() < frame_bottom
    # and the regenerating script reproduces the checked-in asset
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "make_car_mesh.py")], capture_output=True, text=True, check=True)
    assert Path(out.stdout.strip()).read_bytes() == (ROOT / "static" / CAR_MESH).read_bytes()
