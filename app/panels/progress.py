"""A progress bar that appears only for slow jobs."""

from __future__ import annotations

import threading


class DelayedProgress:
    """A progress bar that appears only when a job runs longer than ``delay`` seconds.

    Showing and hiding it re-lays out the whole panel in the browser, which
    costs more than a fast job itself.
    """

    def __init__(self, handle, delay: float = 0.25) -> None:
        self.handle = handle
        self.delay = delay
        self._lock = threading.Lock()
        self._busy = False
        self._shown = False
        self._last = -1.0
        self._timer: threading.Timer | None = None

    def busy(self, busy: bool) -> None:
        with self._lock:
            self._busy = busy
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
            if busy:
                self._last = -1.0
            if busy:
                self._timer = threading.Timer(self.delay, self._show)
                self._timer.daemon = True
                self._timer.start()
            hide = not busy and self._shown
            if hide:
                self._shown = False
        if hide:
            self.handle.visible = False

    def _show(self) -> None:
        with self._lock:
            if not self._busy:
                return
            self._shown = True
        self.handle.value = max(self._last, 2.0)
        self.handle.visible = True

    def progress(self, fraction: float) -> None:
        """Record progress; messages go out only while the bar is shown and in 2 % steps."""
        value = max(2.0, 100.0 * fraction)
        with self._lock:
            shown = self._shown
            step = abs(value - self._last) >= 2.0
            if step:
                self._last = value
        if shown and step:
            self.handle.value = value
