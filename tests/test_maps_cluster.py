"""Design maps on a real multi-process Dask cluster (``dask scheduler`` + two ``dask worker`` on 127.0.0.1).

A worker killed mid-run loses only its task in flight; the map completes with
every cell equal to the serial result. ``maglev map`` interrupted by Ctrl-C
leaves a store that the same command resumes without recomputing its cells.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from maglev.cli import main
from maglev.maps import make_spec, open_map, run_map, serial_map

ROOT = Path(__file__).resolve().parents[1]
DASK = Path(sys.executable).parent / "dask"
pytestmark = pytest.mark.skipif(not DASK.exists(), reason="the dask command line is not installed")


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)


def _wait_workers(address: str, n: int) -> None:
    from dask.distributed import Client

    with Client(address, timeout=20) as c:
        c.wait_for_workers(n, timeout=60)


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two single-threaded workers, each its own process group (killable as a whole)."""
    sched_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "cluster.log", "w")  # noqa: SIM115 - closed below
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(sched_file)], env=_env(), cwd=ROOT,
                              stdout=log, stderr=log, start_new_session=True)]
    try:
        for _ in range(300):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for _ in range(2):
            procs.append(subprocess.Popen(
                [str(DASK), "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                 "--host", "127.0.0.1"], env=_env(), cwd=ROOT, stdout=log, stderr=log, start_new_session=True))
        _wait_workers(address, 2)
        yield address, procs[1:]
    finally:
        for p in reversed(procs):
            _stop(p)
        log.close()


def lift_spec(n_kp: int):
    return make_spec("lift", [f"kp=1000:4000:{n_kp}", "kd=10,70"], params={"A0": 5000.0},
                     settings={"harmonics": 3, "fmin": 0.5, "fmax": 5.0}, metrics=["amp1_s", "offset_s", "folds"])


def test_map_completes_when_a_worker_is_killed(cluster, tmp_path):
    from dask.distributed import Client

    address, workers = cluster
    spec = lift_spec(8)
    killed = []

    def kill_first_worker(progress):
        if not killed:
            os.killpg(workers[0].pid, signal.SIGKILL)  # worker and its nanny, mid-run
            killed.append(progress.done)

    run = run_map(spec, tmp_path / "k.zarr", scheduler=address, chunk=1, on_progress=kill_first_worker)
    assert killed and killed[0] < spec.grid.size  # it died with cells still to do
    assert workers[0].wait(10) is not None
    assert run.status.value == "complete" and run.cells_computed == spec.grid.size
    ref = serial_map(spec)
    ds = open_map(tmp_path / "k.zarr")
    for m in spec.metrics:
        assert np.array_equal(ds[m].values, ref[m], equal_nan=True), m
    assert (ds["status"].values == ref["status"]).all()
    with Client(address, timeout=20) as c:  # the scheduler has seen the worker go (it may take a moment)
        for _ in range(200):
            if len(c.scheduler_info()["workers"]) == 1:
                break
            time.sleep(0.05)
        assert len(c.scheduler_info()["workers"]) == 1


def _done_cells(store: Path) -> int:
    import zarr

    try:
        return int((zarr.open_group(str(store), mode="r")["status"][...] != "").sum())
    except Exception:  # noqa: BLE001 - not there yet, or being created
        return 0


def test_ctrl_c_leaves_a_store_that_resumes(cluster, tmp_path, capsys):
    address, _ = cluster
    store = tmp_path / "i.zarr"
    argv = ["map", "lift", "--grid", "kp=1000:4000:30", "--grid", "kd=10,40,70", "--set", "A0=5000",
            "--harmonics", "3", "--fmin", "0.5", "--fmax", "5", "--metrics", "amp1_s,offset_s,folds",
            "--scheduler", address, "--chunk", "1", "--out", str(store)]
    proc = subprocess.Popen([sys.executable, "-m", "maglev", *argv], env=_env(), cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(600):
            if _done_cells(store) >= 1 or proc.poll() is not None:
                break
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    done = _done_cells(store)
    assert 1 <= done < 90
    assert main([*argv, "--json", "-"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert (summary["cells_reused"], summary["cells_computed"]) == (done, 90 - done)
    assert summary["status"] == "complete" and summary["failed"] == {}
    ref = serial_map(make_spec("lift", ["kp=1000:4000:30", "kd=10,40,70"], params={"A0": 5000.0},
                               settings={"harmonics": 3, "fmin": 0.5, "fmax": 5.0},
                               metrics=["amp1_s", "offset_s", "folds"]))
    ds = open_map(store)
    for m in ("amp1_s", "offset_s", "folds"):
        assert np.array_equal(ds[m].values, ref[m], equal_nan=True), m
