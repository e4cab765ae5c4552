"""Background computation for the dashboard: the latest request wins.

A GUI callback must never run a harmonic-balance continuation or a
simulation on its own thread (viser runs plain callbacks on a shared pool and
they overlap when slow). Instead each panel owns one :class:`LatestWorker`
per kind of computation: ``submit()`` returns at once, the worker thread runs
only the newest request, and a request that is overtaken while running is
cancelled through the engines' ``callback(point, progress) -> bool`` hook
(returning ``False`` stops the continuation) and its result is dropped.

Progressive answers: a job may hand a first answer to ``on_partial`` through
:meth:`Ticket.partial` (a curve before its checks) and go on; when
:attr:`Ticket.superseded` says a newer request waits, it returns
:data:`SUPERSEDED` and nothing more is delivered for it. A dragged slider is so
followed by first answers, and only the value it rests on gets its checks.

Errors raised on purpose by :mod:`maglev` (:class:`~maglev.errors.MaglevError`,
one-line messages) reach ``on_error`` as text; the panel shows them in words and
keeps its previous good result. Anything else (a plain ``ValueError`` from a
numpy shape mismatch included) is a defect: the panel shows one line labelled
"internal error" and the traceback is logged at WARNING, as is a callback that
fails: nothing fails silently.

Delivery: a result (or error) is handed to ``on_result`` (``on_error``) only if
its request was still the newest when the delivery began, and outside the
worker's state lock, so a ``submit`` from a GUI callback never waits for a
delivery (a panel's ``on_result`` may log runs to the rerun writer, which can
block on its bounded queue). A request submitted during a delivery is delivered
after it, on the same thread, so the newest result is always drawn last. After
:meth:`LatestWorker.close` returns no callback runs (``close`` waits for a
delivery in progress, unless called from inside one).
"""

from __future__ import annotations

import contextvars
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from maglev.errors import MaglevError

from .connection import connection_open

log = logging.getLogger(__name__)
#: the browser (a viser client) whose session is being built: a worker made meanwhile belongs to it and
#: delivers nothing once that browser has left (a reload, a closed tab), while its session still closes
OWNER: contextvars.ContextVar[Any] = contextvars.ContextVar("maglev_worker_owner", default=None)


@dataclass
class Ticket:
    """Handed to the job function: progress reporting and cancellation."""

    generation: int
    _worker: LatestWorker = field(repr=False)

    @property
    def cancelled(self) -> bool:
        """True once a newer request is waiting (or the worker is closing)."""
        return self._worker._is_stale(self.generation)

    def progress(self, fraction: float) -> None:
        if not self.cancelled:
            self._worker._report_progress(self.generation, fraction)

    @property
    def superseded(self) -> bool:
        """True once a newer request is waiting, even while a young job is followed (``follow``): the job's
        draft was worth drawing, its remaining checks are not."""
        return self._worker._is_newer(self.generation)

    def rest(self, seconds: float) -> bool:
        """Wait ``seconds`` unless a newer request comes first; whether this one is still wanted. A view that
        nobody watches while a slider moves (the loop analysis under the curve) so computes once the slider
        rests, instead of competing with the curve at every step of a drag."""
        deadline = time.perf_counter() + seconds
        while time.perf_counter() < deadline:
            if self.cancelled:
                return False
            time.sleep(min(0.01, max(deadline - time.perf_counter(), 0.0)))
        return not self.cancelled

    def partial(self, result: Any) -> bool:
        """Deliver a first answer (``on_partial``) now, before the job ends; whether it was delivered."""
        return self._worker._deliver_partial(self, result)

    def callback(self, point: Any = None, progress: float | None = None) -> bool:
        """The engines' ``callback(point, progress)``: ``False`` cancels the run."""
        if progress is not None:
            self.progress(float(progress))
        return not self.cancelled


JobFn = Callable[[Ticket], Any]

#: returned by a job that has nothing to deliver because a newer request follows (its draft was shown)
SUPERSEDED = object()


def expected(exc: BaseException) -> bool:
    """Whether ``exc`` was raised on purpose by the library (a message for the user, not a defect)."""
    return isinstance(exc, MaglevError)


def describe_error(exc: BaseException) -> str:
    """One line for the panel: the library's own message, or a labelled internal error."""
    if expected(exc):
        text = str(exc).strip() or type(exc).__name__
    else:
        text = f"internal error ({type(exc).__name__}): {str(exc).strip()}"
    return text.splitlines()[0] if text else type(exc).__name__


class LatestWorker:
    """One thread that runs the newest submitted job and drops stale ones.

    ``on_result(result, seconds)``, ``on_error(message)``,
    ``on_progress(fraction)`` and ``on_busy(bool)`` are called from the
    worker thread; they must only touch GUI handles (cheap, thread-safe in
    viser).
    """

    def __init__(
        self,
        name: str,
        on_result: Callable[[Any, float], None],
        on_error: Callable[[str], None],
        on_progress: Callable[[float], None] | None = None,
        on_busy: Callable[[bool], None] | None = None,
        *,
        follow: float = 0.0,
        on_partial: Callable[[Any], None] | None = None,
    ) -> None:
        self.name = name
        #: [s] a running job younger than this is neither cancelled nor dropped when a newer request
        #: comes: it finishes and is delivered, then the newest runs. A dragged slider is so followed
        #: (every job that fits is drawn, the latest value last) instead of starving until it stops.
        self.follow = float(follow)
        self._run_t0 = 0.0
        self._on_result = on_result
        self._owner = OWNER.get()  # the browser this worker draws for (None: no browser, always delivered)
        self._on_error = on_error
        self._on_progress = on_progress
        self._on_busy = on_busy
        self._on_partial = on_partial  # a job's first answer (Ticket.partial), drawn before its checks end
        self._cond = threading.Condition()
        self._pending: tuple[int, JobFn] | None = None
        self._generation = 0
        self._running: int | None = None
        self._closed = False
        self._delivery = threading.RLock()  # held while a callback runs: close() waits for it
        self.completed = 0  # results delivered
        self.dropped = 0  # requests overtaken (never started, or cancelled/discarded)
        self._thread = threading.Thread(target=self._loop, name=f"maglev-{name}", daemon=True)
        self._thread.start()

    # -- public --------------------------------------------------------------
    def submit(self, fn: JobFn) -> int:
        """Queue ``fn(ticket)``; any older request not yet delivered becomes stale."""
        with self._cond:
            if self._closed:
                return self._generation
            self._generation += 1
            if self._pending is not None:
                self.dropped += 1
            self._pending = (self._generation, fn)
            self._cond.notify_all()
            return self._generation

    def wait_idle(self, timeout: float = 30.0) -> bool:
        """Block until nothing is pending or running (for tests and scripts)."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._pending is not None or self._running is not None:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(left)
            return True

    @property
    def busy(self) -> bool:
        with self._cond:
            return self._pending is not None or self._running is not None

    def close(self, timeout: float = 5.0) -> None:
        """Stop the thread; a running job is asked to cancel through its ticket."""
        with self._cond:
            self._closed = True
            self._pending = None
            self._cond.notify_all()
        if threading.current_thread() is not self._thread:
            if self._delivery.acquire(timeout=timeout):  # a delivery in progress ends before close returns
                self._delivery.release()
            self._thread.join(timeout)

    # -- internals -------------------------------------------------------------
    def _is_stale(self, generation: int) -> bool:
        with self._cond:
            if self._closed or generation == self._generation:
                return self._closed
            return not (self.follow > 0.0 and generation == self._running
                        and time.perf_counter() - self._run_t0 < self.follow)

    def _is_newer(self, generation: int) -> bool:
        with self._cond:
            return self._closed or generation != self._generation

    def _deliver_partial(self, ticket: Ticket, result: Any) -> bool:
        if self._on_partial is None:
            return False
        with self._delivery:
            if ticket.cancelled:
                return False
            self._on_partial(result)
            return True

    def _report_progress(self, generation: int, fraction: float) -> None:
        if self._on_progress is not None:
            try:
                self._on_progress(min(max(fraction, 0.0), 1.0))
            except Exception:  # must not kill the worker, but is a bug to see
                log.warning("job %s: progress callback failed", self.name, exc_info=True)

    def _set_busy(self, busy: bool) -> None:
        if self._on_busy is not None:
            try:
                self._on_busy(busy)
            except Exception:
                log.warning("job %s: busy callback failed", self.name, exc_info=True)

    def _current(self, ticket: Ticket) -> bool:
        """Under the delivery lock: whether ``ticket`` is still the newest request (else counted as dropped)."""
        with self._cond:
            if ticket.cancelled or (self._owner is not None and not connection_open(self._owner)):
                self.dropped += 1
                return False
            return True

    def _deliver(self, ticket: Ticket, result: Any, seconds: float) -> None:
        """Hand ``result`` to ``on_result`` unless a newer request came first (the state lock is not held)."""
        if result is SUPERSEDED:  # the job's draft was drawn; the newer request's answer follows
            with self._cond:
                self.dropped += 1
            return
        with self._delivery:
            if not self._current(ticket):
                return
            self._on_result(result, seconds)
            with self._cond:
                self.completed += 1

    def _fail(self, ticket: Ticket, exc: Exception) -> None:
        """Show ``exc`` through ``on_error`` (and log an unexpected one) unless a newer request came first."""
        if not expected(exc):
            log.warning("job %s failed: %s", self.name, describe_error(exc), exc_info=exc)
        with self._delivery:
            if ticket.cancelled:
                return
            try:
                self._on_error(describe_error(exc))
            except Exception:
                log.warning("job %s: error callback failed", self.name, exc_info=True)

    def _loop(self) -> None:
        while True:
            with self._cond:
                while self._pending is None and not self._closed:
                    self._cond.wait()
                if self._closed:
                    self._running = None
                    self._cond.notify_all()
                    return
                generation, fn = self._pending
                self._pending = None
                self._running = generation
                self._run_t0 = time.perf_counter()
            self._set_busy(True)
            ticket = Ticket(generation, self)
            t0 = time.perf_counter()
            try:
                self._deliver(ticket, fn(ticket), time.perf_counter() - t0)
            except Exception as exc:  # noqa: BLE001 - shown in the panel in words (a failing on_result too)
                self._fail(ticket, exc)
            finally:
                with self._cond:
                    self._running = None
                    idle = self._pending is None
                    self._cond.notify_all()
                if idle:
                    self._set_busy(False)


class Throttle:
    """Call ``fn()`` at most once every ``period`` seconds; calls within the period run once at its end.

    A single change is drawn at once; a rapid series of them (playback moving the time cursor, a slider
    stepping through gains) at most once a period, its latest state last. Thread-safe: the animation
    thread, GUI callbacks and workers call it at the same time, so the check of the last call and of a
    pending timer, and the start of that timer, are under one lock (at most one timer is ever pending).
    ``fn`` itself runs outside the lock (a failure on the timer's thread is logged).
    """

    def __init__(self, period: float, fn: Callable[[], None], *, timer=threading.Timer) -> None:
        self.period = period
        self._fn = fn
        self._timer_factory = timer
        self._lock = threading.Lock()
        self._last = -float("inf")
        self._timer = None
        self._closed = False

    def __call__(self) -> None:
        with self._lock:
            if self._closed:
                return
            now = time.monotonic()
            if now - self._last < self.period:  # too soon: draw the latest state a little later, once
                if self._timer is None:
                    self._timer = self._timer_factory(self.period, self._later)
                    self._timer.daemon = True
                    self._timer.start()
                return
            self._last = now
        self._fn()

    @property
    def pending(self) -> bool:
        """Whether a call waits for the end of the period."""
        with self._lock:
            return self._timer is not None

    def _later(self) -> None:
        with self._lock:
            self._timer = None
            self._last = -float("inf")
        try:
            self()
        except Exception:  # a timer thread has nobody to tell
            log.exception("throttled call %r failed", self._fn)

    def reset(self) -> None:
        """Forget the last call: the next one runs at once."""
        with self._lock:
            self._last = -float("inf")

    def now(self) -> None:
        """Run a pending call at once (nothing when none is pending)."""
        with self._lock:
            timer, self._timer = self._timer, None
        if timer is not None:
            timer.cancel()
            with self._lock:
                self._last = -float("inf")
            self()

    def close(self) -> None:
        with self._lock:
            self._closed = True
            timer, self._timer = self._timer, None
        if timer is not None:
            timer.cancel()
