"""Design maps on a local Dask cluster: equal to the cells computed one by one, resumable, with holes explained."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from maglev.maps import StoreError, make_spec, open_map, run_map, serial_map, start_map
from maglev.models.guideway import GuidewayParams
from maglev.models.lift import LiftParams
from maglev.status import Status
from maglev.studies.guideway import PRESETS, closed_loop, simulate
from maglev.studies.lift import frequency_response

LIFT_SETTINGS = {"harmonics": 3, "fmin": 0.5, "fmax": 5.0}


def lift_spec(**kw):
    # kp = 400 A/m is below kp_min = I0/delta0 = 519 A/m at C_L = 0: no stable equilibrium
    grid = kw.pop("grid", ["kp=400,1000,3000", "kd=10,70"])
    return make_spec("lift", grid, params={"A0": 5000.0}, settings=LIFT_SETTINGS, **kw)


def guideway_spec():
    # f3 >= 0 leaves the closed loop unstable (checked against closed_loop below)
    return make_spec("guideway", ["f3=-6000,-3000,0", "f1=3000,6000"], settings={"t_end": 1.0})


@pytest.fixture
def client(dask_client):
    return dask_client  # the run's local cluster with two workers (conftest.py)


def assert_same_map(ds, ref, metrics):
    for m in metrics:
        assert np.array_equal(ds[m].values, ref[m], equal_nan=True), m
    assert (ds["status"].values == ref["status"]).all()


def test_lift_map_on_two_workers_equals_serial_cells(client, tmp_path):
    spec = lift_spec()
    ref = serial_map(spec)
    run = run_map(spec, tmp_path / "m.zarr", client=client, chunk=2)
    assert run.status is Status.COMPLETE and run.cells_computed == 6 and run.cells_reused == 0
    assert run.workers == 2
    ds = open_map(tmp_path / "m.zarr")
    assert ds["status"].dims == ("kp", "kd") and ds["kp"].attrs["units"] == "A/m"
    assert_same_map(ds, ref, spec.metrics)
    assert_same_map(run.dataset, ref, spec.metrics)
    # the unstable gain is an explained hole, the others are real curves
    assert list(ds["status"].sel(kp=400.0).values) == ["unstable", "unstable"]
    assert np.isnan(ds["amp1_s"].sel(kp=400.0).values).all()
    assert run.failed == {"unstable": 2} and not run.success


def test_map_cell_is_the_study_result(client):
    """One cell against the study API called directly (metric extraction checked independently)."""
    spec = lift_spec(grid=["kp=1000", "kd=40"])
    ds = run_map(spec, client=client).dataset
    curve = frequency_response(LiftParams(A0=5000.0, kp=1000.0, kd=40.0), 0.5, 5.0, harmonics=3, stability=True)
    amp = np.array([p.amplitude[2, 0] for p in curve.points])
    cell = ds.isel(kp=0, kd=0)
    assert float(cell["amp1_s"]) == amp.max()
    assert float(cell["f_peak_s"]) == curve.points[int(np.argmax(amp))].f
    assert float(cell["points"]) == len(curve.points) and float(cell["folds"]) == len(curve.folds)
    assert str(cell["status"].values) == "complete" and curve.complete
    # the harmonic check really is small for a converged H = 3 curve at 5 kN
    assert 0.0 <= float(cell["h_check"]) < 0.02


def test_guideway_map_equals_serial_and_marks_unstable_gains(client):
    spec = guideway_spec()
    ref = serial_map(spec)
    run = run_map(spec, client=client, chunk=1)
    assert_same_map(run.dataset, ref, spec.metrics)
    p = GuidewayParams()
    for f3 in (-6000.0, -3000.0, 0.0):
        for f1 in (3000.0, 6000.0):
            K = PRESETS["K"].copy()
            K[0], K[2] = f1, f3
            cell = run.dataset.sel(f3=f3, f1=f1)
            cl = closed_loop(p, K)
            assert float(cell["stability_margin"]) == cl.stability_margin
            if cl.stable:
                sim = simulate(p, K, t_end=1.0)
                assert str(cell["status"].values) == "complete"
                assert float(cell["alpha"]) == sim.indices["alpha"]
                assert float(cell["ripple_gap"]) == sim.ripple["gap"]
            else:
                assert str(cell["status"].values) == "unstable"
                assert np.isnan(float(cell["alpha"]))
    assert run.failed == {"unstable": 2}


def test_interrupted_map_resumes_without_recomputing(client, tmp_path):
    spec = lift_spec()
    store = tmp_path / "r.zarr"
    cancel = threading.Event()
    first = run_map(spec, store, serial=True, chunk=1, cancel=cancel, on_progress=lambda p: cancel.set())
    assert first.status is Status.CANCELLED and first.cells_computed == 1
    assert (open_map(store)["status"].values != "").sum() == 1  # the store holds exactly the finished cell
    second = run_map(spec, store, client=client, chunk=1)
    assert (second.cells_reused, second.cells_computed) == (1, 5)
    assert second.status is Status.COMPLETE
    third = run_map(spec, store, client=client)
    assert (third.cells_reused, third.cells_computed) == (6, 0)
    assert_same_map(open_map(store), serial_map(spec), spec.metrics)


def test_store_of_another_map_is_refused_before_work(tmp_path):
    store = tmp_path / "s.zarr"
    run_map(lift_spec(grid=["kp=1000", "kd=40"], metrics=["amp1_s"]), store, serial=True)
    other = lift_spec(grid=["kp=2000", "kd=40"], metrics=["amp1_s"])
    with pytest.raises(StoreError):
        run_map(other, store, serial=True)
    run = run_map(other, store, serial=True, resume=False)  # --no-resume overwrites
    assert run.cells_computed == 1 and float(open_map(store)["kp"][0]) == 2000.0
    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "notes.txt").write_text("not a map")
    with pytest.raises(StoreError):
        run_map(other, tmp_path / "plain", serial=True, resume=False)
    assert (tmp_path / "plain" / "notes.txt").exists()


def test_background_job_reports_cells_and_cancels(client):
    spec = lift_spec(grid=["kp=1000,2000", "kd=10,40,70"], metrics=["amp1_s"])
    seen = []
    job = start_map(spec, client=client, chunk=1, on_cell=lambda index, values, status: seen.append(index))
    run = job.wait(120)
    assert run is not None and run.status is Status.COMPLETE
    assert sorted(seen) == sorted(np.ndindex(2, 3))
    assert (job.dataset()["status"].values == "complete").all()
    jobs = []
    started = threading.Event()

    def cancel_after_first(p):
        started.wait(10)
        jobs[0].cancel()

    jobs.append(start_map(spec, serial=True, chunk=1, on_progress=cancel_after_first))
    started.set()
    run2 = jobs[0].wait(120)
    assert run2.status is Status.CANCELLED and run2.cells_computed < 6


def test_a_costly_store_is_written_less_often_and_still_completely(tmp_path):
    """Each flush writes every array's chunks; when that is slow the next one waits longer (the store takes
    at most FLUSH_SHARE of the client's time), and the run's end still writes every finished cell."""
    import time

    from maglev.maps import engine

    spec = lift_spec()

    class SlowWriter:
        dirty = True

        def __init__(self):
            self.flushes = 0

        def mark(self, index):
            pass

        def flush(self, buffers):
            time.sleep(0.02)
            self.flushes += 1

    w = SlowWriter()
    run = engine._Run(spec, engine.MapState(spec), w, None, None, reused=0, t0=time.perf_counter())
    run.flush()
    assert run.interval >= 0.9 * 0.02 / engine.FLUSH_SHARE > engine.FLUSH_SECONDS
    fast = engine._Run(spec, engine.MapState(spec), None, None, None, reused=0, t0=time.perf_counter())
    fast.flush()
    assert fast.interval == engine.FLUSH_SECONDS
    r = run_map(spec, tmp_path / "m.zarr", serial=True)  # the real store: every cell there at the end
    ds = open_map(tmp_path / "m.zarr")
    assert r.cells_computed == spec.grid.size
    assert np.all(ds["status"].values != "")
