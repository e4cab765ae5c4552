"""The dashboard's shared state under threads: each test forces the interleaving that used to go wrong
(a hook pauses one thread at the racy point while another acts) and checks the outcome."""

from __future__ import annotations

import queue
import threading
import types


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
