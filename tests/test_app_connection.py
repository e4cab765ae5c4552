"""A browser that left is sent nothing: the workers of its session drop their results (viser closes the
client's message buffer before the dashboard's disconnect callback closes the session, and a result
delivered in between was written to a connection that never delivers it, with viser's "Queued a ... on a
closed connection" warning)."""

from __future__ import annotations

import threading
import types

from app.connection import connection_open
from app.jobs import OWNER, LatestWorker


def fake_client():
    buffer = types.SimpleNamespace(done=False)
    conn = types.SimpleNamespace(get_message_buffer=lambda: buffer)
    return types.SimpleNamespace(_websock_connection=conn), buffer


def test_a_client_or_its_gui_is_open_until_its_buffer_is_done():
    client, buffer = fake_client()
    gui = types.SimpleNamespace(_websock_interface=client._websock_connection)
    assert connection_open(client) and connection_open(gui) and connection_open(object())
    buffer.done = True
    assert not connection_open(client) and not connection_open(gui)


def test_a_worker_of_a_browser_that_left_delivers_nothing():
    client, buffer = fake_client()
    started, release, delivered = threading.Event(), threading.Event(), []
    token = OWNER.set(client)  # as the dashboard does while it builds a browser's session
    try:
        worker = LatestWorker("test", lambda r, s: delivered.append(r), lambda m: delivered.append(m))
    finally:
        OWNER.reset(token)
    free = LatestWorker("free", lambda r, s: delivered.append(("free", r)), lambda m: None)  # no browser
    try:

        def job(_ticket):
            started.set()
            release.wait(10)
            return "late"

        worker.submit(job)
        assert started.wait(10)
        buffer.done = True  # the browser leaves while the job runs; its session is not closed yet
        release.set()
        assert worker.wait_idle(10)
        assert delivered == [] and worker.dropped == 1
        free.submit(lambda _t: 1)
        assert free.wait_idle(10) and delivered == [("free", 1)]
    finally:
        worker.close()
        free.close()
