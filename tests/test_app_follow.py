"""A worker that follows (``LatestWorker(follow=...)``): a young running job finishes and is drawn when a
newer request comes, the newest last; an older one is still cancelled."""

from __future__ import annotations

import threading
import time

from app.jobs import LatestWorker


def _job(value, seconds, started):
    def fn(ticket):
        started.set()
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            if ticket.cancelled:
                return ("cancelled", value)
            time.sleep(0.005)
        return value

    return fn


def _run(follow: float, seconds: float):
    got = []
    w = LatestWorker("t", lambda r, _s: got.append(r), lambda m: got.append(("error", m)), follow=follow)
    try:
        started = threading.Event()
        w.submit(_job(1, seconds, started))
        assert started.wait(10)
        w.submit(_job(2, seconds, threading.Event()))
        w.submit(_job(3, seconds, threading.Event()))  # replaces 2 before it starts
        assert w.wait_idle(30)
    finally:
        w.close()
    return got, w


def test_a_young_job_finishes_and_is_delivered_then_the_newest():
    got, w = _run(follow=5.0, seconds=0.1)
    assert got == [1, 3] and w.dropped == 1  # 2 never started; nothing cancelled


def test_a_job_older_than_follow_is_still_cancelled():
    got, _ = _run(follow=0.02, seconds=0.5)
    assert got == [3]


def test_without_follow_a_newer_request_cancels_at_once():
    got, _ = _run(follow=0.0, seconds=0.1)
    assert got == [3]
