"""The 3D scene, the animation tracks and the dashboard assets."""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
import time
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


def test_one_factor_is_the_policys_scale_reduced_only_without_room():
    t = np.linspace(0, 1, 11)
    small = Track(t=t, z_c=t * 0, z_f=t * 0, z_e=0.004 * t, z_g=t * 0, periodic=True)  # 4 mm: 8 cm drawn
    assert auto_exaggeration(small) == geo.SCALE == 20.0
    mid = Track(t=t, z_c=0.05 * t, z_f=t * 0, z_e=t * 0, z_g=t * 0, periodic=True)  # 50 mm: x20 = 1 m, no room
    assert auto_exaggeration(mid) == 5.0  # the largest of 10, 5, 2, 1 drawing it within 0.4 m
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
    assert scene.labels["scale"].text == "motion x100 (1 mm = 10 cm)" and not scene.labels["car"].visible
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
    # the gap's factor is the common one; the others differ and are labelled
    assert scene.labels["scale"].text == "motion x20 (1 mm = 2 cm)"
    assert scene.labels["beam"].text == "beam x200 (enlarged)"
    assert scene.labels["car"].text == "car body x1 (reduced to fit)"
    # the beam under the magnet moved by the same drawn amount as the magnet's reference (three spans drawn,
    # the elastic one in the middle)
    v = np.asarray(scene.beam.vertices).reshape(3, BEAM_SECTIONS, -1, 3)[1]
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


def test_the_exaggeration_policy_is_one_scale_reduced_only_for_a_body_without_room():
    t = np.linspace(0, 1, 101)
    w = np.sin(2 * np.pi * t)
    # Study A-like amplitudes: car 0.4 m, frame 2.5 mm and magnet 2.5 mm apart by 0.05 mm, rigid beam
    ex = geo.auto_exaggerations(0.4 * w, 0.00255 * w, 0.0025 * w, 0 * w)
    # the gap x20 (10 mm drawn 20 cm), frame vs magnet 0.05 mm x20 (1 mm drawn), car vs frame 0.397 m: no room
    # even at x1 (0.3 m, three quarters of the 0.4 m between the frame arms and the skirts), so x0.5, said with
    # the true stroke
    stroke = float(np.max(np.abs(0.4 * w - 0.00255 * w)))
    assert geo.CAR_ROOM == pytest.approx(0.4) and geo.ROOM["car"] == pytest.approx(0.3)
    assert ex == geo.Exaggeration(beam=20.0, gap=20.0, frame=20.0, car=0.5, strokes=(("car", stroke),))
    assert ex.labels() == {"scale": "motion x20 (1 mm = 2 cm)",
                           "car": "car body x0.5 (397 mm stroke: no room at x1)"}
    # drawn at x0.5 the car's skirts stay clear of the frame arms by at least a quarter of the room
    for k in range(w.size):
        boxes = geo.bodies(z_c=0.4 * w[k], z_f=0.00255 * w[k], z_e=0.0025 * w[k], exaggeration=ex)
        skirt = boxes["car"].center[2] - geo.CAR_HALF[2] - geo.CAR_SKIRT
        arm_top = boxes["frame_right_arm_0"].center[2] + boxes["frame_right_arm_0"].half_size[2]
        assert skirt - arm_top >= 0.25 * geo.CAR_ROOM - 1e-9
    # Study B-like: 1 mm beam bending, bodies riding on the magnet: every body x20, nothing to say
    ex = geo.auto_exaggerations(0.001 * w, 0.001 * w, 0.001 * w, 0.001 * w)
    assert ex == geo.Exaggeration.uniform(20.0) and set(ex.labels()) == {"scale"}
    # reduced factors are the largest that fit the body's room, never enlarged
    for peak in np.geomspace(1e-5, 2.0, 40):
        for key in ("beam", "frame", "car"):
            for clamp in (False, True):
                f = geo.fitting_factor(peak, geo.ROOM[key], clamp=clamp)
                assert f in geo.ROUND_EXAGGERATIONS and f <= geo.SCALE and (clamp or f >= 1.0)
                assert f * peak <= geo.ROOM[key] or f == (geo.CLAMPED[-1] if clamp else 1.0)
                bigger = [g for g in geo.ROUND_EXAGGERATIONS if f < g <= geo.SCALE]
                assert not bigger or bigger[0] * peak > geo.ROOM[key]


def test_animator_plays_the_active_track_and_stops_on_close(server):
    scene = VehicleScene(server.scene, root="/test_anim")
    anim = Animator(_FakeClient(server), scene, autoplay=False)
    t = np.linspace(2.0, 3.0, 50)  # a track whose own time starts at 2 s (the plots' x axis)
    w = np.sin(2 * np.pi * t)
    anim.set_track(
        "lift", Track(t=t, z_c=0.01 * w, z_f=0.002 * w, z_e=0.002 * w, z_g=t * 0, periodic=True, title="test")
    )
    # the policy: car 8 mm vs frame x20 = 16 cm fits its 40 cm; everything x20; one factor x20 too
    assert anim.factors() == geo.Exaggeration.uniform(20.0)
    assert anim.exaggeration.value == 20.0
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
    # one factor for all on request; the user's factor wins over the policy's for this study
    anim.ex_mode.value = "one factor (you choose)"
    assert anim.exaggeration.visible
    threading.Thread(target=lambda: setattr(anim.exaggeration, "value", 7.0)).start()  # a GUI callback thread
    assert wait_until(lambda: anim.factors() == geo.Exaggeration.uniform(7.0))
    anim.set_track("lift", anim.track("lift"))
    assert anim.exaggeration.value == 7.0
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


def test_every_mesh_is_closed_and_wound_outward():
    """Back faces are culled: a face wound inward is invisible and shows what lies behind it (the deck's
    underside and the rails through the deck's top were the dark streaks). The signed volume of a closed
    mesh equals its volume only when every face is wound outward."""
    from app import scene_mesh as M

    sec = M.SECTION
    area = 0.5 * np.sum(sec[:, 0] * np.roll(sec[:, 1], -1) - np.roll(sec[:, 0], -1) * sec[:, 1])
    assert area == pytest.approx(geo.BEAM_WIDTH * geo.DECK_DEPTH
                                 + 2 * geo.WEB_HALF_WIDTH * (geo.BEAM_DEPTH - geo.DECK_DEPTH))  # counter-clockwise
    caps = M.polygon_triangles(sec)
    tri = sec[np.array(caps)]
    d1, d2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    tri_area = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    assert np.all(tri_area > 0) and tri_area.sum() == pytest.approx(area)  # the T's cap, no triangle outside
    beam = beam_vertices(0.0, 12.5, 1.0)
    assert M.signed_volume(beam, M.BEAM_FACES) == pytest.approx(area * geo.SPAN, rel=1e-5)
    rails = M.rail_vertices(0.0, 12.5, 1.0)
    assert M.signed_volume(rails, M.RAIL_FACES) == pytest.approx(2 * 2 * geo.RAIL_HALF_WIDTH * geo.RAIL_DEPTH
                                                                 * geo.SPAN, rel=1e-5)
    spans, _ = geo.drawn_spans(3.0, 0.004, travel=(60.0, np.array([0.003, 0.005, 0.002, 0.001])))
    bv, rv = M.guideway_vertices(spans, 20.0)
    bf, rf = M.guideway_faces(len(spans))
    assert M.signed_volume(bv, bf) == pytest.approx(3 * area * geo.SPAN, rel=1e-3)  # bent, still closed
    assert M.signed_volume(rv, rf) > 0
    v, f = M.box_mesh(list(geo.bodies().values()))
    vol = sum(8 * np.prod(b.half_size) for b in geo.bodies().values())
    assert M.signed_volume(v, f) == pytest.approx(vol, rel=1e-5)


def test_travelling_vehicle_stands_still_and_the_guideway_moves_under_it(server):
    """The span under the vehicle passes through the deflection under it, so the magnet hangs the drawn gap
    under the drawn rail; the spans and piers move by the distance travelled; the vehicle never moves in x."""
    scene = VehicleScene(server.scene, root="/test_travel")
    ex = geo.Exaggeration.uniform(20.0)
    mids = np.array([0.004, 0.009, 0.006, 0.002])
    for x in (0.0, 3.0, 31.0, 49.9, 62.5, 99.9):
        k = min(int(x // geo.SPAN), 3)
        xi = x - k * geo.SPAN
        w = 0.009 * np.sin(np.pi * xi / geo.SPAN) + 0.002 * np.sin(2 * np.pi * xi / geo.SPAN)  # higher modes too
        pose = Pose(z_c=0.002, z_f=0.0015, z_e=w - 0.003, z_g=w)
        scene.show(pose, ex, travel=(x, mids))
        assert scene.groups["car"].position[0] == scene.groups["magnet"].position[0] == scene.a == geo.SPAN / 2
        rail_under = scene.beam_top_at(scene.a) - geo.DECK_DEPTH - geo.RAIL_DEPTH
        mag = scene.boxes["magnet_left"]
        assert scene.beam_top_at(scene.a) == pytest.approx(geo.BEAM_TOP - 20.0 * w, abs=1e-9)
        assert rail_under - (mag.center[2] + mag.half_size[2]) == pytest.approx(geo.DRAWN_GAP - 20.0 * 0.003)
        # the piers of the span under the vehicle are xi behind and span - xi ahead of it
        assert scene.piers.position[0] == pytest.approx(scene.a - xi)
        drawn = [s for s in scene.spans if s.at is not None][0]
        assert drawn.x0 == pytest.approx(scene.a - xi) and drawn.midspan == mids[k]
        beam = np.asarray(scene.beam.vertices)
        assert beam[:, 0].min() == pytest.approx(scene.a - xi - geo.SPAN, abs=1e-4)
    # standing again (another study): the elastic span in place, bent through z_g at a
    scene.show(Pose(z_g=0.002), ex)
    assert scene.piers.position[0] == 0.0 and scene.beam_top_at(scene.a) == pytest.approx(-0.04)


def test_a_users_update_is_never_taken_for_the_animators_own(server):
    """viser runs on_update on the thread that set the value; the animator's "this one is ours" flag is per
    thread, so a user's scrub while the animation thread is setting the slider is kept."""
    scene = VehicleScene(server.scene, root="/test_race")
    anim = Animator(_FakeClient(server), scene, autoplay=False)
    t = np.linspace(0.0, 2.0, 50)
    anim.set_track("lift", Track(t=t, z_c=0.01 * np.sin(t), z_f=t * 0, z_e=t * 0, z_g=t * 0, periodic=False))
    with anim._programmatic():  # this thread is inside one of the animator's own updates ...
        done = threading.Event()

        def user():
            anim.time.value = 1.25  # ... while a browser's scrub arrives on a GUI thread
            anim.exaggeration.value = 3.0
            done.set()

        threading.Thread(target=user).start()
        assert done.wait(10)
        anim.time.value = 0.5  # the animator's own write is not the user's
    assert anim.current_time == pytest.approx(1.25)
    assert anim._user_one == {"lift": 3.0}
    anim.close()


def test_drawing_errors_are_logged_and_shown(server, caplog):
    scene = VehicleScene(server.scene, root="/test_errors")

    def gone():
        raise RuntimeError("websocket gone")

    client = _FakeClient(server)
    client.atomic = gone
    anim = Animator(client, scene, autoplay=True)
    t = np.linspace(0.0, 1.0, 20)
    with caplog.at_level("WARNING", logger="app.animation"):
        anim.set_track("lift", Track(t=t, z_c=t * 0.01, z_f=t * 0, z_e=t * 0, z_g=t * 0, periodic=True))
        assert wait_until(lambda: anim.errors >= 3)
    anim.close()
    warnings = [r for r in caplog.records if "drawing a frame failed" in r.getMessage()]
    assert len(warnings) == 1 and warnings[0].exc_info is not None  # once, with the traceback, not per retry
    assert "drawing failed" in anim.info.content and "websocket gone" in anim.info.content


def test_the_duffing_panel_hides_the_vehicle_and_its_3d_controls(server):
    scene = VehicleScene(server.scene, root="/test_duffing")
    anim = Animator(_FakeClient(server), scene, autoplay=False)
    assert anim.folder.visible
    anim.set_active("duffing")
    assert not scene.frame.visible and not anim.folder.visible  # no play, camera or factor without a picture
    anim.set_active("lift")
    assert scene.frame.visible and anim.folder.visible
    anim.close()


def test_the_animation_stops_when_its_browser_has_left(server):
    """viser closes a client's buffer before it runs the disconnect callback that closes the animator; frames
    drawn in between would be queued on a dead connection (and viser warns, once per browser)."""
    import types

    class Buffer:
        done = False

    buffer = Buffer()
    client = _FakeClient(server)
    client._websock_connection = types.SimpleNamespace(get_message_buffer=lambda: buffer)
    scene = VehicleScene(server.scene, root="/test_left")
    anim = Animator(client, scene, autoplay=True)
    t = np.linspace(0.0, 1.0, 20)
    anim.set_track("lift", Track(t=t, z_c=t * 0.01, z_f=t * 0, z_e=t * 0, z_g=t * 0, periodic=True))
    assert wait_until(lambda: anim.frames > 3), "the animation plays while the browser is there"
    buffer.done = True  # the browser left: viser has closed its buffer, the disconnect callback is still to come
    anim._thread.join(2.0)
    assert not anim._thread.is_alive(), "the animation goes on drawing for a departed browser"
    frames = anim.frames
    anim.seek(0.5)
    time.sleep(0.3)
    assert anim.frames == frames  # not one frame more queued on the dead connection
    anim.close()
