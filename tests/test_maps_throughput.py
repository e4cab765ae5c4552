"""How the engine splits a map into tasks and sets up its local workers (what its throughput rests on).

The numbers themselves are measured in ``bench/bench_maps.py``; here: the tasks cover every missing cell once,
in order, with the map's last blocks one cell a task; a map split that way equals its cells computed one by one;
the local workers run with Dask's malloc trimming off (it made every worker 25-40 % slower than this process)
and one BLAS thread.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from maglev.maps import make_spec, run_map, serial_map
from maglev.maps.engine import TAIL_TASKS_PER_WORKER, _chunk_size, _tasks
from maglev.status import Status

SETTINGS = {"harmonics": 3, "fmin": 0.5, "fmax": 5.0}


def _spec(grid):
    return make_spec("lift", grid, params={"A0": 5000.0}, settings=SETTINGS, metrics=["amp1_s", "folds"])


@pytest.mark.parametrize("tail", [0, 1, 4, 1000])
def test_tasks_cover_every_missing_cell_once_in_order_with_a_tail_of_single_cells(tail):
    spec = _spec(["kp=700:7000:9", "kd=10:70:7"])
    done = np.zeros(spec.grid.shape, bool)
    done[2, 3] = done[8, 6] = True
    blocks = _tasks(spec, done, 8)
    tasks = _tasks(spec, done, 8, tail)
    flat = [c[0] for t in tasks for c in t]
    assert flat == [c[0] for t in blocks for c in t]  # the same cells in the same order
    assert len(flat) == len(set(flat)) == spec.grid.size - 2
    split = min(tail, len(blocks))
    assert tasks[:len(blocks) - split] == blocks[:len(blocks) - split]
    assert all(len(t) == 1 for t in tasks[len(blocks) - split:])
    assert len(tasks) == len(blocks) - split + sum(len(t) for t in blocks[len(blocks) - split:])


@pytest.fixture
def client(dask_client):
    return dask_client  # the run's local cluster with two workers (conftest.py)


def test_the_local_workers_run_without_malloc_trimming_and_one_blas_thread(client):
    env = client.run(lambda: {k: os.environ.get(k) for k in ("MALLOC_TRIM_THRESHOLD_", "OPENBLAS_NUM_THREADS")})
    assert len(env) == 2
    assert all(e == {"MALLOC_TRIM_THRESHOLD_": None, "OPENBLAS_NUM_THREADS": "1"} for e in env.values()), env


def test_a_map_split_with_a_tail_of_single_cells_equals_its_serial_cells(client, tmp_path):
    spec = _spec(["kp=400,1000,2000,3000,5000", "kd=10:70:8"])
    tasks = _tasks(spec, np.zeros(spec.grid.shape, bool), _chunk_size(spec.grid.size, 2, None),
                   TAIL_TASKS_PER_WORKER * 2)
    assert any(len(t) > 1 for t in tasks) and len(tasks[-1]) == 1  # both kinds of task in this map
    ref = serial_map(spec)
    run = run_map(spec, tmp_path / "t.zarr", client=client)
    assert run.cells_computed == spec.grid.size and run.status is Status.COMPLETE
    for m in spec.metrics:
        assert np.array_equal(run.dataset[m].values, ref[m], equal_nan=True), m
    assert (run.dataset["status"].values == ref["status"]).all()
