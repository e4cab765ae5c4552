"""Chunks of independent samples on the design maps' Dask cluster (a Monte Carlo, not a grid).

:func:`run_chunks` sends ``fn(chunk)`` for every chunk through the same connection as a map
(:func:`maglev.maps.engine.connect`: a new local cluster with its worker settings, or the scheduler at an
address) and returns the results in the chunks' order. ``fn`` must be importable by the workers: a module-level
function or a ``functools.partial`` of one (as :func:`maglev.loop.robust.evaluate`).
"""

from __future__ import annotations

from functools import partial


def run_chunks(fn, chunks: list, *, scheduler: str | None = None, workers: int | None = None, client=None) -> list:
    from .engine import connect

    close = None
    if client is None:
        client, close, _ = connect(scheduler, workers)
    try:
        futures = client.map(fn, chunks, pure=False)
        return client.gather(futures)
    finally:
        if close is not None:
            close()


def dask_runner(*, scheduler: str | None = None, workers: int | None = None, client=None):
    """A ``runner(fn, chunks)`` for :func:`maglev.loop.robustness` on Dask."""
    return partial(_run, scheduler=scheduler, workers=workers, client=client)


def _run(fn, chunks, *, scheduler, workers, client):
    return run_chunks(fn, chunks, scheduler=scheduler, workers=workers, client=client)
