"""Running a map on Dask (``dask.distributed``): local cluster by default, any cluster by address.

:func:`run_map` is the one entry point (the CLI and the dashboard call it):

1. the spec is already checked (:func:`maglev.maps.make_spec`); the store is
   checked next (a different map there is an error unless ``resume=False``);
2. the executor is connected: an existing ``client``, the scheduler at
   ``scheduler`` (or ``$MAGLEV_DASK_SCHEDULER``), or a new ``LocalCluster``
   with one single-threaded worker process per core and BLAS threads set to
   one (``serial=True`` computes in this process instead, for baselines);
3. the missing cells are grouped into tasks of neighbouring cells, submitted,
   and written to the store (and the in-memory buffers) as each task finishes.

A worker lost mid-run loses only its task in flight, which the scheduler
re-runs elsewhere. ``cancel`` (a ``threading.Event``) or Ctrl-C (when
``handle_sigint``) stops between tasks: what is written stays consistent and a
second run resumes it.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from ..errors import MaglevError
from ..status import Status, is_good
from .grid import block_shape, blocks
from .spec import MapSpec, compute_chunk
from .store import (
    StoreError,
    StoreWriter,
    create_store,
    empty_buffers,
    identity_difference,
    load_buffers,
    read_identity,
    to_dataset,
)

SCHEDULER_ENV = "MAGLEV_DASK_SCHEDULER"
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: Dask settings of a local cluster (scheduler, nannies, workers). No statistical profiler: it samples the computing
#: thread's stack every 10 ms. No ``MALLOC_TRIM_THRESHOLD_`` (Dask's nanny sets 65536 by default, before spawning a
#: worker): any fixed value turns off glibc's adaptive mmap threshold, so every array over 128 KiB of a cell is
#: mapped and unmapped again, page by page; a Study A cell then takes about 4000 page faults and 25-40 % more CPU
#: time in a worker than in this process. The event loops' tick (a check that a loop is not blocked) once a second
#: instead of every 20 ms and the host metrics (for Dask's own dashboard, which is off) every 10 s instead of
#: 0.5 s: an idle cluster then costs this process about 15 ms of CPU per second instead of 38 and each worker
#: 6 instead of 20, on two cores shared with the workers (bench/README.md, "Design maps").
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False,
                       "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                       "distributed.admin.tick.interval": "1s",
                       "distributed.admin.system-monitor.interval": "10s"}
CONNECT_TIMEOUT = 5.0  # s
LOCALHOST = "127.0.0.1"  # a local cluster listens on this machine only
POLL_SECONDS = 0.02  # how often the client looks for finished tasks (and for a cancel)
FLUSH_SECONDS = 0.5  # finished cells reach the store this long after they finish (or later, see FLUSH_SHARE)
#: The store may take at most this share of this process's time: writing every array's chunks takes 20-90 ms
#: (18 arrays, one file each), which every 0.5 s took 4-18 % of a core from the workers on a 2-core machine
#: (bench/README.md, "Design maps"); the interval stretches to the last flush's cost / FLUSH_SHARE.
FLUSH_SHARE = 0.03
MAX_TASK_CELLS = 16
TASKS_PER_WORKER = 16  # at least this many tasks per worker (a short tail when the map ends)
TAIL_TASKS_PER_WORKER = 2  # the map's last blocks, this many per worker, go out one cell per task
PREFETCH_TASKS_PER_WORKER = 2  # tasks per worker submitted before the store is created


class SchedulerError(MaglevError, ConnectionError):
    """The Dask scheduler given by address cannot be reached."""


class WorkerLostError(MaglevError, RuntimeError):
    """A task was lost with every worker that tried it (the scheduler gave up on it)."""


@dataclass
class Progress:
    """How far a map is: cells done (computed + reused) of total, rate of this run, ETA."""

    done: int
    total: int
    computed: int
    reused: int
    seconds: float

    @property
    def rate(self) -> float:
        """Cells computed per second in this run."""
        return self.computed / self.seconds if self.seconds > 0 else 0.0

    @property
    def eta(self) -> float:
        left = self.total - self.done
        return left / self.rate if self.rate > 0 else (0.0 if left == 0 else math.inf)

    def line(self) -> str:
        eta = "?" if math.isinf(self.eta) else f"{self.eta:.0f} s"
        return (f"map: {self.done}/{self.total} cells ({self.reused} reused), "
                f"{self.rate:.3g} cells/s, ETA {eta}")


@dataclass
class MapRun:
    """Summary of one run of :func:`run_map` (``status``: complete or cancelled)."""

    study: str
    store: str | None
    dims: tuple[str, ...]
    shape: tuple[int, ...]
    cells_total: int
    cells_computed: int
    cells_reused: int
    failed: dict[str, int]  # cells whose status is not good, by status code
    status: Status
    success: bool
    message: str
    seconds: float
    workers: int
    scheduler: str
    dataset: object = field(default=None, repr=False)  # xarray.Dataset of the whole map

    def to_dict(self) -> dict:
        return {
            "study": self.study, "store": self.store, "dims": list(self.dims),
            "shape": dict(zip(self.dims, self.shape, strict=True)), "cells_total": self.cells_total,
            "cells_computed": self.cells_computed, "cells_reused": self.cells_reused,
            "failed": dict(self.failed), "status": self.status.value, "success": self.success,
            "message": self.message, "seconds": self.seconds, "workers": self.workers,
            "scheduler": self.scheduler,
        }


class MapState:
    """The map's arrays while it is computed (shared with a background job)."""

    def __init__(self, spec: MapSpec):
        self.spec = spec
        self.buffers = empty_buffers(spec)
        self.lock = threading.Lock()

    def dataset(self):
        with self.lock:
            return to_dataset(self.spec, {k: v.copy() for k, v in self.buffers.items()})

    def done_mask(self) -> np.ndarray:
        return self.buffers["status"] != ""


# --------------------------------------------------------------------------- executors

def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextlib.contextmanager
def _workers_ignore_ctrl_c():
    """Start local workers with SIGINT ignored (inherited): Ctrl-C in a terminal reaches the whole
    process group, and only this process should act on it (stop between tasks, close the cluster)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def connect(scheduler: str | None = None, workers: int | None = None):
    """``(client, closer, address)``: a client on ``scheduler`` or on a new local cluster."""
    import logging

    import dask
    from dask.distributed import Client, LocalCluster

    address = scheduler or os.environ.get(SCHEDULER_ENV) or None
    if address:
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerError(f"cannot reach the Dask scheduler at {address}: "
                                 f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
        return client, client.close, address
    n = int(workers or _cores())
    # LOCAL_WORKER_CONFIG: no profiler, glibc's own malloc trimming, slow ticks (see there).
    # This machine only, and quiet: no Bokeh dashboard, and the scheduler's small HTTP server (which it starts
    # even without one, on port 8787 by default, warning "Port 8787 is already in use" when a dashboard's cluster
    # holds it) on any free port
    with _workers_ignore_ctrl_c(), dask.config.set(LOCAL_WORKER_CONFIG):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host=LOCALHOST,
                               dashboard_address=None, scheduler_kwargs={"dashboard_address": f"{LOCALHOST}:0"},
                               env=dict(WORKER_ENV), silence_logs=logging.CRITICAL)
        client = Client(cluster)

    def close() -> None:
        client.close()
        cluster.close()

    return client, close, "local"


def _serial_results(tasks, args, cancel) -> Iterator[tuple[int, list]]:
    for i, cells in enumerate(tasks):
        if cancel.is_set():
            return
        yield i, compute_chunk(*args, cells)


def _submit(client, tasks, args, first: int = 0) -> dict:
    """``tasks`` submitted at once (the scheduler hands them out in this order): ``{future: task index}``
    (``first``: the index of ``tasks[0]``)."""
    return {client.submit(compute_chunk, *args, cells, pure=False): first + i for i, cells in enumerate(tasks)}


def _dask_results(client, futures: dict, cancel) -> Iterator[tuple[int, list]]:
    """Results of the submitted tasks as they finish (gathered in the background); stops when ``cancel`` is set."""
    from dask.distributed import KilledWorker, as_completed

    ac = as_completed(futures, with_results=True)
    try:
        while not ac.is_empty() and not cancel.is_set():
            try:
                batch = ac.next_batch(block=False)
            except KilledWorker as exc:
                raise WorkerLostError(f"a task killed every worker that ran it ({exc}); "
                                      "the finished cells are in the store") from None
            if not batch:
                time.sleep(POLL_SECONDS)
            for f, res in batch:
                yield futures[f], res
    finally:
        _cancel_left(client, futures)


def _cancel_left(client, futures: dict) -> None:
    left = [f for f in futures if not f.done()]
    if left:
        client.cancel(left)


# --------------------------------------------------------------------------- the run

def _open_store(spec: MapSpec, store, resume: bool) -> bool:
    """Check the store before any work; True when it holds this map and will be resumed."""
    if store is None:
        return False
    stored = read_identity(store)
    if stored is None:
        return False
    diff = identity_difference(stored, spec.identity())
    if diff is None:
        return bool(resume)
    if resume:
        raise StoreError(
            f"{store!s} holds a different map ({diff}); pass --no-resume to overwrite it or choose another --out")
    return False


def _tasks(spec: MapSpec, done: np.ndarray, cells_per_task: int, tail: int = 0) -> list:
    """Tasks of missing neighbouring cells (each a list of ``(flat index, axis values)``).

    The last ``tail`` blocks are split into tasks of one cell each, so that at the end of a map no worker
    waits long for another's last task (the cells are independent: a map is the same however it is split).
    """
    shape = spec.grid.shape
    tasks = []
    for region in blocks(shape, block_shape(shape, cells_per_task)):
        cells = []
        for local in np.ndindex(*[s.stop - s.start for s in region]):
            index = tuple(s.start + k for s, k in zip(region, local, strict=True))
            if not done[index]:
                cells.append((int(np.ravel_multi_index(index, shape)), spec.grid.point(index)))
        if cells:
            tasks.append(cells)
    tail = min(len(tasks), max(0, int(tail)))
    return tasks[:len(tasks) - tail] + [[cell] for task in tasks[len(tasks) - tail:] for cell in task]


def _chunk_size(todo: int, workers: int, chunk: int | None) -> int:
    if chunk:
        return max(1, int(chunk))
    return max(1, min(MAX_TASK_CELLS, math.ceil(todo / (TASKS_PER_WORKER * max(1, workers)))))


@contextlib.contextmanager
def _sigint_sets(cancel: threading.Event, enabled: bool):
    """Ctrl-C sets ``cancel`` (the second one interrupts at once) while the map runs."""
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        cancel.set()
        signal.signal(signal.SIGINT, signal.default_int_handler)

    old = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@dataclass
class _Run:
    spec: MapSpec
    state: MapState
    writer: StoreWriter | None
    on_progress: Callable[[Progress], None] | None
    on_cell: Callable[[tuple, dict, Status], None] | None
    reused: int
    t0: float  # start of the run (for its total seconds)
    computed: int = 0
    t_tasks: float = field(default_factory=time.perf_counter)  # start of the tasks (for the rate)
    flushed: float = -math.inf  # the first finished task is written at once
    interval: float = FLUSH_SECONDS  # until the next flush: FLUSH_SECONDS, or longer when a flush is costly

    def flush(self) -> None:
        t = time.perf_counter()
        if self.writer is not None and self.writer.dirty:
            with self.state.lock:
                self.writer.flush(self.state.buffers)
        self.flushed = time.perf_counter()
        self.interval = max(FLUSH_SECONDS, (self.flushed - t) / FLUSH_SHARE)

    def progress(self) -> Progress:
        done = self.reused + self.computed
        return Progress(done, self.spec.grid.size, self.computed, self.reused, time.perf_counter() - self.t_tasks)

    def take(self, results: list) -> None:
        """Keep one finished task's cells (buffers; the store within ``interval``), then report them."""
        b = self.state.buffers
        shape = self.spec.grid.shape
        with self.state.lock:
            for flat, values, status, seconds in results:
                index = np.unravel_index(flat, shape)
                for m, v in zip(self.spec.metrics, values, strict=True):
                    b[m][index] = v
                b["seconds"][index] = seconds
                b["status"][index] = status
                if self.writer is not None:
                    self.writer.mark(index)
        self.computed += len(results)
        if time.perf_counter() - self.flushed >= self.interval:
            self.flush()
        if self.on_cell is not None:
            for flat, values, status, _ in results:
                index = tuple(int(i) for i in np.unravel_index(flat, shape))
                self.on_cell(index, dict(zip(self.spec.metrics, values, strict=True)), Status(status))
        if self.on_progress is not None:
            self.on_progress(self.progress())


def _summary(run: _Run, store, cancelled: bool, workers: int, address: str) -> MapRun:
    spec = run.spec
    status_arr = run.state.buffers["status"]
    codes, counts = np.unique(status_arr[status_arr != ""], return_counts=True)
    failed = {str(c): int(n) for c, n in zip(codes, counts, strict=True) if not is_good(Status(str(c)))}
    done = int(np.count_nonzero(status_arr != ""))
    status = Status.CANCELLED if cancelled else Status.COMPLETE
    bad = ", ".join(f"{n} {c}" for c, n in failed.items())
    message = (f"{'stopped' if cancelled else 'done'}: {done} of {spec.grid.size} cells "
               f"({run.computed} computed, {run.reused} reused)" + (f"; not good: {bad}" if bad else ""))
    return MapRun(
        study=spec.study, store=None if store is None else str(store), dims=spec.grid.names,
        shape=spec.grid.shape, cells_total=spec.grid.size, cells_computed=run.computed,
        cells_reused=run.reused, failed=failed, status=status, success=not cancelled and not failed,
        message=message, seconds=time.perf_counter() - run.t0, workers=workers, scheduler=address,
        dataset=run.state.dataset())


def run_map(spec: MapSpec, store=None, *, resume: bool = True, client=None, scheduler: str | None = None,
            workers: int | None = None, chunk: int | None = None, serial: bool = False,
            on_progress: Callable[[Progress], None] | None = None,
            on_cell: Callable[[tuple, dict, Status], None] | None = None,
            cancel: threading.Event | None = None, handle_sigint: bool = False,
            state: MapState | None = None) -> MapRun:
    """Compute the cells of ``spec`` missing from ``store`` (None: in memory only); see the module doc.

    ``on_cell(index, {metric: value}, status)`` and ``on_progress(Progress)``
    are called in this thread after each finished task.
    """
    t0 = time.perf_counter()
    cancel = cancel or threading.Event()
    state = state or MapState(spec)
    resuming = _open_store(spec, store, resume)
    if resuming:
        state.buffers.update(load_buffers(spec, store))
    done = state.done_mask()
    reused = int(np.count_nonzero(done))
    closer, address, n_workers = None, "in-process", 1
    if not serial and reused < spec.grid.size:
        if client is None:
            client, closer, address = connect(scheduler, workers)
        else:
            address = str(client.scheduler.address)
        n_workers = max(1, len(client.scheduler_info()["workers"]))
    with _sigint_sets(cancel, handle_sigint):  # from here to the cluster's close, Ctrl-C only sets cancel
        try:
            return _compute(spec, store, state, resuming, client if not serial else None, chunk,
                            (on_progress, on_cell), cancel, t0, (n_workers, address))
        finally:
            if closer is not None:
                closer()


def _compute(spec, store, state, resuming, client, chunk, callbacks, cancel, t0, where) -> MapRun:
    """Run the missing cells (on ``client``, or here when None), create the store if new, summarise.

    On a cluster the first ``PREFETCH_TASKS_PER_WORKER`` tasks per worker are submitted first, so the workers
    compute while the store is created (and its libraries imported), the others once it exists.
    """
    n_workers, address = where
    done = state.done_mask()
    reused = int(np.count_nonzero(done))
    tail = 0 if chunk or client is None else TAIL_TASKS_PER_WORKER * n_workers  # --chunk N: N cells a task
    tasks = _tasks(spec, done, _chunk_size(spec.grid.size - reused, n_workers, chunk), tail)
    args = (spec.study, spec.params.as_dict(), spec.settings, spec.metrics)
    early = PREFETCH_TASKS_PER_WORKER * n_workers
    futures = _submit(client, tasks[:early], args) if client is not None and tasks else None
    try:
        if store is not None and not resuming:
            create_store(spec, store, state.buffers)
        if futures is not None:
            futures.update(_submit(client, tasks[early:], args, early))
        run = _Run(spec, state, None if store is None else StoreWriter(store, tuple(state.buffers)),
                   *callbacks, reused=reused, t0=t0)
        results = (_serial_results(tasks, args, cancel) if futures is None
                   else _dask_results(client, futures, cancel))
        try:
            for _, res in results:
                run.take(res)
        finally:
            run.flush()
    finally:
        if futures is not None:
            _cancel_left(client, futures)
    cancelled = run.reused + run.computed < spec.grid.size
    return _summary(run, store, cancelled, n_workers, address)
