"""A map computed in the background (for the dashboard): start, watch, cancel, read.

::

    job = start_map(spec, client=client, on_cell=lambda index, values, status: ...)
    job.dataset()      # the map so far (xarray.Dataset; status "" = not computed yet)
    job.progress       # the latest Progress (None before the first task finishes)
    job.cancel()       # stops after the tasks in flight; job.result.status is "cancelled"
    job.wait(timeout)  # the MapRun when finished, else None

Callbacks run on the job's thread. Pass a long-lived ``client`` (one
``dask.distributed.Client`` on a local cluster kept by the caller) so each
map does not pay for starting a cluster.
"""

from __future__ import annotations

import threading

from .engine import MapRun, MapState, Progress, run_map
from .spec import MapSpec


class MapJob:
    """One background run of :func:`maglev.maps.run_map`."""

    def __init__(self, spec: MapSpec, **kwargs):
        self.spec = spec
        self.state = MapState(spec)
        self.progress: Progress | None = None
        self.result: MapRun | None = None
        self.error: BaseException | None = None
        self._cancel = threading.Event()
        user_progress = kwargs.pop("on_progress", None)

        def on_progress(p: Progress) -> None:
            self.progress = p
            if user_progress is not None:
                user_progress(p)

        def target() -> None:
            try:
                self.result = run_map(spec, cancel=self._cancel, state=self.state, on_progress=on_progress,
                                      **kwargs)
            except BaseException as exc:  # noqa: BLE001 - handed to the caller by wait()/error
                self.error = exc

        self._thread = threading.Thread(target=target, name="maglev-map", daemon=True)
        self._thread.start()

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def done(self) -> bool:
        return not self._thread.is_alive()

    def wait(self, timeout: float | None = None) -> MapRun | None:
        """The result once finished (re-raises the run's error), or None after ``timeout``."""
        self._thread.join(timeout)
        if self._thread.is_alive():
            return None
        if self.error is not None:
            raise self.error
        return self.result

    def dataset(self):
        return self.state.dataset()


def start_map(spec: MapSpec, store=None, **kwargs) -> MapJob:
    """Start :func:`maglev.maps.run_map` on a thread; same keyword arguments (not ``cancel``/``state``)."""
    return MapJob(spec, store=store, **kwargs)
