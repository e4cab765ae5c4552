"""Per-thread "these GUI updates are ours": set several widgets, then run one computation, not one per widget.

viser runs a handle's ``on_update`` on the thread that set its value. A panel
that sets several sliders at once (a lesson, a state file, a design-map cell)
marks that stretch with ``with panel._suspend():`` and its callbacks skip it
(``if panel._suspend: return``). The mark is per thread: a user's slider change
arriving on another thread in the meantime is not mistaken for the panel's own
and still runs. Nested marks are counted.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager


class Quiet:
    """True on a thread while it is inside ``with quiet():`` (and only there)."""

    def __init__(self) -> None:
        self._local = threading.local()

    @contextmanager
    def __call__(self) -> Iterator[None]:
        self._local.depth = getattr(self._local, "depth", 0) + 1
        try:
            yield
        finally:
            self._local.depth -= 1

    def __bool__(self) -> bool:
        return getattr(self._local, "depth", 0) > 0
