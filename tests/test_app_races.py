"""The dashboard's shared state under threads: each test forces the interleaving that used to go wrong
(a hook pauses one thread at the racy point while another acts) and checks the outcome."""

from __future__ import annotations

import queue
import threading
import types

import pytest


def _gated_queue(paused: threading.Event, gate: threading.Event):
    class GatedQueue(queue.Queue):
        """A queue whose first run waits at ``put`` until ``gate`` opens (a log paused before its put)."""

        def put(self, item, *args, **kwargs):
            if item is not None and not paused.is_set():
                paused.set()
                gate.wait(10)
            super().put(item, *args, **kwargs)

    return types.SimpleNamespace(Queue=GatedQueue, Empty=queue.Empty)


def test_a_run_logged_while_the_session_closes_is_written_and_wait_returns(tmp_path, monkeypatch):
    """``log`` checked ``_closed`` and then put: a ``close`` in between queued the stop first, the run after it
    was never marked done, and ``export`` (which waits for every queued run) hung."""
    from app import rerun_session

    paused, gate = threading.Event(), threading.Event()
    monkeypatch.setattr(rerun_session, "queue", _gated_queue(paused, gate))
    session = rerun_session.SessionLog(None, 7, folder=str(tmp_path))
    logger = threading.Thread(target=session.log, args=("ride-run", None, None), daemon=True)
    logger.start()
    assert paused.wait(10)  # the log is between its closed check and its put
    closer = threading.Thread(target=session.close, daemon=True)
    closer.start()
    closer.join(0.5)
    gate.set()
    logger.join(10)
    closer.join(30)
    assert not closer.is_alive()
    waited = threading.Event()
    threading.Thread(target=lambda: (session.wait(), waited.set()), daemon=True).start()
    assert waited.wait(10), "a run queued after the stop is never marked done: export() would hang"
    assert session.failures == 1  # the run (a junk payload) was taken by the writer, not left in the queue


class _StillJob:
    """A map job that does not compute: its (empty) state is the map, ``on_read`` runs when it is read."""

    def __init__(self, spec, on_read=None):
        from maglev.maps.engine import MapState

        self.spec, self.state, self.on_read = spec, MapState(spec), on_read
        self.progress = self.result = self.error = None
        self.done = True

    def dataset(self):
        if self.on_read is not None:
            self.on_read()
        return self.state.dataset()

    def wait(self, timeout=None):
        return None

    def cancel(self):
        pass


@pytest.fixture
def map_view(server):
    from app.panels.map import MapPanel

    gui = server.gui
    view = MapPanel(gui, gui.add_folder("plots map"), types.SimpleNamespace(), cluster=object())
    yield view
    view._closed = True
    view.folder.remove()


def test_a_map_whose_first_task_reports_before_start_map_returns(map_view, monkeypatch):
    """The progress callback named ``job`` before ``self.job = job = start_map(...)`` finished: a first task
    that reports at once raised ``NameError`` on the map's thread."""
    from app.panels import map as map_module
    from maglev.models.lift import LiftParams

    def fast_start(spec, client=None, on_progress=None):
        on_progress(None)  # the first task finishes before start_map returns
        return _StillJob(spec)

    monkeypatch.setattr(map_module, "start_map", fast_start)
    monkeypatch.setattr(map_view, "base", lambda: (LiftParams(), {}))
    job = map_view.request(client=object())
    assert job is not None and map_view.current() is job


def test_a_redraw_pairs_a_map_with_its_own_spec(map_view):
    """``_redraw`` read ``self.job`` twice: a new map landing between the reads drew one map's values under the
    other's axes."""
    from maglev.maps import make_spec

    other = _StillJob(make_spec("lift", ["kp=1000:2000:4", "C_L=0:1:5"]))

    def replaced():  # another browser thread's request lands while this map is read
        map_view.job = other

    map_view.job = _StillJob(make_spec("lift", ["kp=1000:3000:3", "kd=40,70"]), on_read=replaced)
    map_view.redraw()
    assert "kd = " in map_view.cell_info.content and "C_L" not in map_view.cell_info.content


class _Client:
    def __init__(self, server):
        self.gui, self.scene, self.atomic = server.gui, server.scene, server.atomic


@pytest.fixture
def animator(server):
    from app.animation import Animator
    from app.scene import VehicleScene

    scene = VehicleScene(server.scene, root="/test_races")
    anim = Animator(_Client(server), scene, autoplay=False)
    yield anim
    anim.close()


def _track(n: int = 40):
    import numpy as np

    from app.animation import Track

    t = np.linspace(0.0, 1.0, n)
    return Track(t=t, z_c=0.004 * np.sin(6 * t), z_f=0 * t, z_e=0 * t, z_g=0 * t, periodic=False)


def test_a_track_removed_while_its_exaggeration_is_applied(animator, monkeypatch):
    """The track was read under one lock and its factors under a second: a ``set_track(study, None)`` in
    between left the track without its factors, a ``KeyError``."""
    animator.set_track("lift", _track())
    real = animator.scene.set_rigid_guideway
    removed = []

    def meanwhile(rigid, **kwargs):  # runs between the two reads: another thread removes the track
        real(rigid, **kwargs)
        if not removed:
            removed.append(True)
            animator.set_track("lift", None)

    monkeypatch.setattr(animator.scene, "set_rigid_guideway", meanwhile)
    animator._apply_exaggeration()
    assert removed and animator.track("lift") is None


def test_the_car_offset_reads_the_pose_and_its_exaggeration_as_one_frame(animator):
    """``_car_offset`` read ``scene.pose`` outside the scene lock: a frame half drawn (the pose set, its
    exaggeration not yet) gave the camera an offset no frame ever had."""
    from app.scene import Pose
    from maglev import geometry as geo

    scene = animator.scene
    new_pose, new_ex = Pose(z_c=0.004, z_f=0.002, z_e=0.001), geo.Exaggeration.uniform(5.0)
    seen = []
    with scene.lock:  # a frame being drawn: the pose first, then its exaggeration
        scene.pose = new_pose
        reader = threading.Thread(target=lambda: seen.append(animator._car_offset()), daemon=True)
        reader.start()
        reader.join(0.3)
        scene.exaggeration = new_ex
    reader.join(10)
    expected = geo.drawn_offsets(new_pose.z_c, new_pose.z_f, new_pose.z_e, new_pose.z_g, new_ex)["car"]
    assert seen == [expected]


def _ride(server):
    from app.panels.ride import RidePanel

    p = RidePanel(server.gui, server.gui.add_folder("plots ride races"))
    return p, lambda: p.set_values(kp=p.kp.value + 100.0), p.kp, p.kd, p.live_worker, p.close


def _coupled(server):
    from app.panels.coupled import CoupledPanel

    p = CoupledPanel(server.gui, server.gui.add_folder("plots C races"))
    return p, lambda: p.set_values(kp=p.kp.value + 100.0), p.kp, p.kd, p.curve_worker, p.close


def _guideway(server):
    import numpy as np

    from app.panels.guideway import GuidewayPanel

    p = GuidewayPanel(server.gui, server.gui.add_folder("plots B races"))
    first, second = list(p.gains.values())[:2]
    return p, lambda: p.set_gains(np.asarray(p.K, dtype=float) * 1.01), first, second, p.sim_worker, p.close


def _lift(server):
    from app.panels.lift import LiftPanel

    p = LiftPanel(server.gui, server.gui.add_folder("plots A races"))
    c = p.controls
    return p, lambda: c.set_values(kp=c.kp.value + 100.0), c.kp, c.kd, p.curve.worker, p.close


@pytest.mark.parametrize("build", [_ride, _coupled, _guideway, _lift], ids=["ride", "coupled", "guideway", "lift"])
def test_a_users_change_while_a_panel_sets_its_own_values_still_runs(server, build, monkeypatch):
    """Four panels shared one "values being set are ours" flag across threads: a user's slider change on
    another thread while a lesson or a map cell set the sliders was taken for the panel's own and dropped."""
    panel, set_own, own_handle, user_handle, worker, close = build(server)
    paused, gate, submitted = threading.Event(), threading.Event(), []
    monkeypatch.setattr(worker, "submit", lambda fn: submitted.append(threading.current_thread()))
    setter = threading.Thread(target=set_own, daemon=True)

    @own_handle.on_update
    def _(_e) -> None:  # the panel's own update pauses half-way, still inside its set_values
        if threading.current_thread() is setter:
            paused.set()
            gate.wait(10)

    try:
        setter.start()
        assert paused.wait(10)
        user_handle.value = float(user_handle.value) + 1.0  # the user, on a callback thread
        assert threading.current_thread() in submitted, "the user's change was dropped as the panel's own"
    finally:
        gate.set()
        setter.join(10)
        close()
    assert submitted.count(setter) == 1  # the panel's own values: one computation, not one per slider


def test_the_ride_psd_pairs_a_monte_carlo_run_with_the_live_result_it_was_checked_against(server, monkeypatch):
    """``_draw_psd`` read the live result and the run, then ``_run_matches`` read them again: a live result
    landing in between (another worker) put the spectral PSD where the matching run's belonged."""
    import numpy as np

    from app.panels import ride

    panel = ride.RidePanel(server.gui, server.gui.add_folder("plots ride psd"))
    drawn = []
    monkeypatch.setattr(ride.view, "psd_layers", lambda main, spectral=None, f_range=None: drawn.append(main) or [])
    monkeypatch.setattr(ride.plots, "compose", lambda *a, **k: None)
    monkeypatch.setattr(panel.psd_plot, "show", lambda *a, **k: None)

    def live_at(v):
        return types.SimpleNamespace(point=types.SimpleNamespace(f=np.array([1.0, 2.0])),
                                     request=types.SimpleNamespace(v_kmh=v))

    class Run:
        v_kmh = 100.0

        @property
        def f(self):  # read after the first look at the results: the live view moves to another speed
            panel.live_result = live_at(200.0)
            return np.array([1.0, 2.0, 3.0])

    run = Run()
    try:
        panel.live_result, panel.run_result = live_at(100.0), run
        panel._draw_psd()
        assert drawn == [run]  # the run matched the live result it was drawn with
    finally:
        panel.close()
