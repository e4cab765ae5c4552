"""The numerical kernels at start-up: compiled in another process while the dashboard answers at once.

On a first start after installing, numba's disk cache is empty and compiling every kernel takes about a
minute of CPU. :class:`KernelWarmup` then puts this process on the Python route
(:mod:`maglev.kernels.switch`: the same curves by the numpy paths, the shooting check deferred), builds
the cache in a separate process (its own GIL: the dashboard's callbacks are not slowed by the compiler),
loads the kernels here when it is done and switches to them. With a filled cache it only loads them, on
a background thread. Sessions listen to it to say what is happening and to trace again once it is done.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from maglev.kernels import switch

COMPILING, LOADING, READY, FAILED = "compiling", "loading", "ready", "failed"


class KernelWarmup:
    """Where the kernels are (:data:`COMPILING`, :data:`LOADING`, :data:`READY`, :data:`FAILED`) and who
    wants to know when they are ready."""

    def __init__(self, load: Callable[[], float], *, build: Callable[[], int] | None = None) -> None:
        self._load = load  # loads (or compiles) the kernels in this process; returns its seconds
        self._build = build or (lambda: switch.build_cache(wait=True))
        self._lock = threading.Lock()
        self._listeners: list[Callable[[KernelWarmup], None]] = []
        self.state = LOADING
        self.started = time.perf_counter()
        self.seconds: float | None = None  # from start() to ready (or failed)
        self.compiled_here = False  # True when this start compiled them (an empty cache)

    def start(self, *, filled: bool | None = None) -> KernelWarmup:
        """Begin on a background thread; ``filled`` (default: :func:`maglev.kernels.switch.cache_filled`)
        chooses between loading at once and compiling elsewhere first on the Python route."""
        filled = switch.cache_filled() if filled is None else filled
        self.started = time.perf_counter()
        if not filled:
            self.state, self.compiled_here = COMPILING, True
            switch.use_compiled(False)
        threading.Thread(target=self._run, name="maglev-kernels", daemon=True).start()
        return self

    def _run(self) -> None:
        ok = True
        if self.state == COMPILING:
            try:
                ok = self._build() == 0
            except OSError:
                ok = False
        if ok:
            self._set(LOADING)
            try:
                self._load()
            except Exception:  # noqa: BLE001 - a kernel that cannot be loaded keeps the Python route
                ok = False
        if ok:
            switch.use_compiled(True)
        self.seconds = time.perf_counter() - self.started
        self._set(READY if ok else FAILED)

    def _set(self, state: str) -> None:
        with self._lock:
            self.state = state
            listeners = list(self._listeners)
        for cb in listeners:
            cb(self)

    def listen(self, callback: Callable[[KernelWarmup], None]) -> Callable[[], None]:
        """Call ``callback(self)`` on each change (on the warm-up's thread); returns the unsubscribe."""
        with self._lock:
            self._listeners.append(callback)

        def drop() -> None:
            with self._lock:
                if callback in self._listeners:
                    self._listeners.remove(callback)

        return drop

    def notice(self) -> tuple[str, str] | None:
        """``(text, kind)`` for the page while the kernels matter to a user, or None once nothing is to say."""
        if self.state == COMPILING:
            return ("<b>Compiling the numerical kernels</b> in the background (about a minute of CPU, once "
                    "after installing). Meanwhile the curves come from the slower Python "
                    "route and the shooting check waits; both switch over by themselves.", "info")
        if self.state == LOADING and self.compiled_here:
            return "<b>Loading the compiled kernels</b> …", "busy"
        if self.state == READY and self.compiled_here:
            return (f"Compiled kernels ready after {self.seconds:.0f} s: curves are traced again with them, "
                    "with the shooting check.", "ok")
        if self.state == FAILED:
            return ("<b>The numerical kernels could not be compiled</b>; the dashboard keeps the slower Python "
                    "route (see the terminal).", "error")
        return None
