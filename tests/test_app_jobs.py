"""app.jobs.LatestWorker: the newest request wins, stale ones are cancelled, errors become words."""

from __future__ import annotations

import threading

import pytest

from app.jobs import LatestWorker, describe_error
from maglev.errors import NotConvergedError, ParameterError


class Recorder:
    def __init__(self):
        self.results = []
        self.errors = []
        self.progress = []
        self.busy = []

    def worker(self, name="test"):
        return LatestWorker(
            name,
            lambda r, s: self.results.append(r),
            self.errors.append,
            self.progress.append,
            self.busy.append,
        )


def test_only_the_latest_of_a_burst_is_delivered():
    rec = Recorder()
    w = rec.worker()
    gate = threading.Event()
    started = threading.Event()
    cancelled_seen = []

    def slow(ticket):
        started.set()
        gate.wait(10)
        # a continuation asks through the callback; a stale run is told to stop
        cancelled_seen.append(ticket.callback(None, 0.5) is False)
        return "first"

    w.submit(slow)
    assert started.wait(10)
    for i in range(5):
        w.submit(lambda t, i=i: f"burst {i}")
    gate.set()
    assert w.wait_idle(10)
    assert rec.results == ["burst 4"]
    assert cancelled_seen == [True]
    assert w.dropped == 5  # the running one and four queued ones
    assert w.completed == 1
    assert rec.busy[0] is True and rec.busy[-1] is False
    w.close()


def test_progress_is_reported_while_current_and_clamped():
    rec = Recorder()
    w = rec.worker()

    def job(ticket):
        for p in (0.25, 0.5, 1.5):
            assert ticket.callback(None, p) is True
        return 42

    w.submit(job)
    assert w.wait_idle(10)
    assert rec.results == [42]
    assert rec.progress == [0.25, 0.5, 1.0]
    w.close()


@pytest.mark.parametrize(
    "exc, text",
    [
        (
            ParameterError("kp = -1 A/m is non-physical: it must be >= 0"),
            "kp = -1 A/m is non-physical: it must be >= 0",
        ),
        (
            NotConvergedError("Newton corrector did not converge at f = 3.1 Hz"),
            "Newton corrector did not converge at f = 3.1 Hz",
        ),
        (KeyError("x"), "internal error (KeyError): 'x'"),
    ],
)
def test_errors_reach_the_panel_as_one_line(exc, text):
    rec = Recorder()
    w = rec.worker()

    def job(_t):
        raise exc

    w.submit(job)
    assert w.wait_idle(10)
    assert rec.errors == [text]
    assert rec.results == []
    assert "\n" not in rec.errors[0]
    w.close()


def test_a_stale_error_is_dropped():
    rec = Recorder()
    w = rec.worker()
    gate = threading.Event()
    started = threading.Event()

    def failing(_t):
        started.set()
        gate.wait(10)
        raise ParameterError("old request")

    w.submit(failing)
    assert started.wait(10)
    w.submit(lambda t: "new")
    gate.set()
    assert w.wait_idle(10)
    assert rec.errors == [] and rec.results == ["new"]
    w.close()


def test_close_stops_the_thread_and_ignores_later_requests():
    rec = Recorder()
    w = rec.worker()
    w.close()
    assert not w._thread.is_alive()
    w.submit(lambda t: 1)
    assert w.wait_idle(1)
    assert rec.results == []


def test_describe_error_keeps_only_the_first_line():
    assert describe_error(ParameterError("one\ntwo")) == "one"


def test_a_submit_never_waits_for_a_delivery_and_the_newest_result_comes_last():
    """A slow ``on_result`` (a panel logging runs to the rerun writer) must not hold a GUI callback's ``submit``:
    the submit returns at once, and the newer request's result is delivered after the slow one."""
    in_delivery, release = threading.Event(), threading.Event()
    delivered = []

    def on_result(r, _s):
        delivered.append(r)
        if r == "first":
            in_delivery.set()
            release.wait(10)

    w = LatestWorker("slow-delivery", on_result, lambda m: None)
    try:
        w.submit(lambda t: "first")
        assert in_delivery.wait(10)
        submitted = threading.Event()
        threading.Thread(target=lambda: (w.submit(lambda t: "newer"), submitted.set()), daemon=True).start()
        assert submitted.wait(5), "submit waited for another request's on_result"
        release.set()
        assert w.wait_idle(10)
        assert delivered == ["first", "newer"] and w.completed == 2
    finally:
        release.set()
        w.close()


def test_close_waits_for_a_delivery_in_progress():
    in_delivery, release = threading.Event(), threading.Event()
    ended = []
    w = LatestWorker("closing", lambda r, s: (in_delivery.set(), release.wait(10), ended.append(r)), lambda m: None)
    w.submit(lambda t: 1)
    assert in_delivery.wait(10)
    threading.Timer(0.2, release.set).start()
    w.close()
    assert ended == [1]  # close returned only after the callback finished


def test_a_failing_callback_is_logged_not_swallowed(caplog):
    import logging

    def bad_progress(_f):
        raise RuntimeError("the GUI went away")

    w = LatestWorker("logged", lambda r, s: None, lambda m: None, bad_progress)
    with caplog.at_level(logging.WARNING, logger="app.jobs"):
        w.submit(lambda t: t.progress(0.5) or 1)
        assert w.wait_idle(10)
        w.submit(lambda t: {}["missing"])  # an unexpected error: shown in words and logged with its traceback
        assert w.wait_idle(10)
    w.close()
    warned = [r for r in caplog.records if r.levelno == logging.WARNING and "progress callback failed" in r.message]
    failed = [r for r in caplog.records if r.levelno == logging.WARNING and "job logged failed" in r.message]
    assert warned and warned[0].exc_info and failed and failed[0].exc_info[0] is KeyError


@pytest.mark.parametrize("exc", [ValueError("operands could not be broadcast together with shapes (3,) (4,)"),
                                 ZeroDivisionError("float division by zero")])
def test_a_plain_value_or_arithmetic_error_is_a_defect_logged_with_its_traceback(exc, caplog):
    """Only the library's own errors are the user's: a numpy shape bug is labelled internal and logged."""
    import logging

    rec = Recorder()
    w = rec.worker("defect")

    def job(_t):
        raise exc

    with caplog.at_level(logging.WARNING, logger="app.jobs"):
        w.submit(job)
        assert w.wait_idle(10)
    w.close()
    assert rec.errors == [f"internal error ({type(exc).__name__}): {exc}"]
    logged = [r for r in caplog.records if "job defect failed" in r.message]
    assert len(logged) == 1 and logged[0].levelno == logging.WARNING and logged[0].exc_info[1] is exc


def test_the_librarys_own_errors_are_not_logged_as_defects(caplog):
    import logging

    rec = Recorder()
    w = rec.worker("user")
    with caplog.at_level(logging.WARNING, logger="app.jobs"):
        w.submit(lambda t: (_ for _ in ()).throw(ParameterError("kp = -1 A/m is non-physical")))
        assert w.wait_idle(10)
    w.close()
    assert rec.errors == ["kp = -1 A/m is non-physical"] and not caplog.records
