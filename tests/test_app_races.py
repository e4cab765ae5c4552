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
