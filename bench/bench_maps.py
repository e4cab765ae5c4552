"""Design maps: throughput on 2 local Dask workers against the same cells serially in this process.

Run from the repository root::

    python bench/bench_maps.py            # about a minute on 2 cores
    python bench/bench_maps.py --quick    # a smoke run

Cases (each map's cells are computed serially in this process with
``serial_map``, the baseline, and the same map goes through ``run_map`` on a
local cluster of ``--workers`` single-threaded worker processes already
running, writing a Zarr store; best of ``--repeats``, the two alternated; the
results are compared cell by cell before any time is reported):

1. Study A, ``taylor3``: a kp x kd map at A0 = 5 kN, each cell the 0.2-30 Hz
   curve at H = 5 with Floquet stability and the H+2 check (every metric).
2. Study A, ``bounded`` magnet force.
3. Study B: an f1 x f3 gain map, each cell the default 3 s lift-off.
4. Study C: a kp x kd map of coupled curves, and a speed axis of travel runs.
5. Engine overhead per cell: cells that cost almost nothing (gains with no
   stable equilibrium, rejected before any continuation), through the whole
   engine with and without a store, per cell.

Printed: cells/s serial and on the cluster, the speed-up (target >= 1.7x on
2 workers), the time to start the local cluster, the overhead per cell, and
(``--scaling``, default 1..cores workers) the Study A map's cells/s against
the number of workers.
Exit code 1 if a map differs from its serial cells.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import machine_line  # noqa: E402  (also puts the checkout on sys.path)

TARGET_SPEEDUP = 1.7


def _same(run, ref, spec) -> bool:
    ds = run.dataset
    ok = all(np.array_equal(ds[m].values, ref[m], equal_nan=True) for m in spec.metrics)
    return ok and bool((ds["status"].values == ref["status"]).all())


def _warm(spec, client) -> None:
    """Import the study and fill its caches here and on every worker (first-call costs are not throughput)."""
    from maglev.maps import compute_chunk

    first = [(0, spec.grid.point((0,) * len(spec.grid.shape)))]
    args = (spec.study, spec.params.as_dict(), spec.settings, spec.metrics, first)
    compute_chunk(*args)
    client.run(compute_chunk, *args)


def _case(name, spec, client, tmp: Path, repeats: int) -> dict:
    """Best of ``repeats`` (serial and map alternated, so a busy moment of the machine hits both alike)."""
    from maglev.maps import run_map, serial_map

    _warm(spec, client)
    t_serial, t_map, same, failed = [], [], True, {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        ref = serial_map(spec)
        t_serial.append(time.perf_counter() - t0)
        run = run_map(spec, tmp / f"{name}.zarr", client=client, resume=False)
        t_map.append(run.seconds)
        same = same and _same(run, ref, spec)
        failed = run.failed
    n, ts, tm = spec.grid.size, min(t_serial), min(t_map)
    row = {"case": name, "cells": n, "serial_s": ts, "map_s": tm, "repeats": repeats,
           "serial_cells_per_s": n / ts, "map_cells_per_s": n / tm, "speedup": ts / tm, "same": same,
           "failed": failed}
    print(f"{name:<12} {n:5d} cells  serial {n / ts:8.2f} cells/s  map {n / tm:8.2f} cells/s  "
          f"speed-up {ts / tm:5.2f}x  {'same cells' if same else 'DIFFERENT'}"
          + (f"  (not good: {failed})" if failed else ""))
    return row


def _overhead(client, tmp: Path, n: int) -> dict:
    """Cells that cost ~nothing (kp below kp_min): the engine's fixed cost per map and its cost per cell.

    Maps of n and 4n tiny cells: per cell = (t(4n) - t(n)) / 3n, fixed = t(n) - n * per cell.
    """
    from maglev.maps import make_spec, run_map, serial_map

    def spec(k):
        return make_spec("lift", [f"kp=1:500:{k}"], metrics=["amp1_s"], confirm=True)

    _warm(spec(1), client)
    t0 = time.perf_counter()
    serial_map(spec(4 * n))
    cell_us = 1e6 * (time.perf_counter() - t0) / (4 * n)
    out = {"cell_compute_us": cell_us}
    for label, store in (("memory", None), ("store", tmp / "overhead.zarr")):
        t1 = run_map(spec(n), store, client=client, resume=False).seconds
        t4 = run_map(spec(4 * n), store, client=client, resume=False).seconds
        per = (t4 - t1) / (3 * n)
        out[f"{label}_us_per_cell"] = 1e6 * per
        out[f"{label}_fixed_s"] = t1 - n * per
    print(f"overhead: tiny cells cost {cell_us:.0f} us each in-process; the engine adds "
          f"{out['memory_us_per_cell']:.0f} us/cell + {out['memory_fixed_s']:.2f} s per map in memory, "
          f"{out['store_us_per_cell']:.0f} us/cell + {out['store_fixed_s']:.2f} s per map with the Zarr store")
    return out


def _specs(quick: bool) -> list:
    from maglev.maps import make_spec

    nkp, nkd, ng = (4, 2, 3) if quick else (20, 10, 16)
    kpkd = [f"kp=700:7000:{nkp}", f"kd=10:70:{nkd}"]
    out = [("A taylor3", make_spec("lift", kpkd, params={"A0": 5000.0}))]
    out.append(("A bounded", make_spec("lift", kpkd, params={"A0": 5000.0}, settings={"force": "bounded"})))
    out.append(("B lift-off", make_spec("guideway", [f"f1=3000:8000:{ng}", f"f3=-9000:-3000:{ng}"])))
    nc = (2, 2) if quick else (8, 5)
    out.append(("C curve", make_spec("coupled", [f"kp=700:7000:{nc[0]}", f"kd=10:70:{nc[1]}"],
                                     params={"A0": 5000.0})))
    out.append(("C travel", make_spec("coupled-travel", [f"v_kmh=100:500:{4 * nc[0]}"])))
    return out


def _scaling(spec, tmp: Path, counts: list[int]) -> list[dict]:
    """The Study A map on 1..N workers (a new local cluster each): cells/s against the worker count."""
    from maglev.maps import connect, run_map

    rows = []
    for n in counts:
        client, close, _ = connect(workers=n)
        try:
            client.wait_for_workers(n)
            _warm(spec, client)
            t = min(run_map(spec, tmp / "scaling.zarr", client=client, resume=False).seconds for _ in range(2))
        finally:
            close()
        rows.append({"workers": n, "map_s": t, "cells_per_s": spec.grid.size / t})
        print(f"scaling: {n} workers  {spec.grid.size / t:8.2f} cells/s  "
              f"({rows[-1]['cells_per_s'] / rows[0]['cells_per_s']:.2f}x the first)")
    return rows


def _run(args, specs, tmp: Path) -> dict:
    from maglev.maps import connect

    t0 = time.perf_counter()
    client, close, _ = connect(workers=args.workers)
    client.wait_for_workers(args.workers)
    t_start = time.perf_counter() - t0
    print(f"local cluster of {args.workers} workers started in {t_start:.2f} s")
    try:
        repeats = args.repeats or (1 if args.quick else 3)
        rows = [_case(name, spec, client, tmp, repeats) for name, spec in specs]
        overhead = _overhead(client, tmp, 20 if args.quick else 400)
    finally:
        close()
    return {"cluster_start_s": t_start, "cases": rows, "overhead": overhead}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny maps (a smoke run)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=None, help="best of N (default 3, 1 with --quick)")
    ap.add_argument("--scaling", default=None, metavar="N,N,...",
                    help="also run the Study A map on these worker counts (default 1..cores; 'none' to skip)")
    ap.add_argument("--json", dest="json_path", default=None, help="write the numbers as JSON")
    args = ap.parse_args(argv)
    import os

    import xarray  # noqa: F401 - imported once here: the first import (seconds) is not the engine's cost
    import zarr  # noqa: F401

    from maglev.maps.engine import _cores

    print(machine_line())
    load0 = os.getloadavg()[0]
    print(f"load average (1 min) at the start: {load0:.2f} (speed-ups need the cores free)")
    specs = _specs(args.quick)
    if args.scaling is None:
        counts = [] if args.quick else list(range(1, _cores() + 1))
    else:
        counts = [] if args.scaling == "none" else [int(v) for v in args.scaling.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        result = _run(args, specs, Path(tmp))
        result["scaling"] = _scaling(specs[0][1], Path(tmp), counts) if counts else []
    for r in result["cases"]:
        met = "met" if r["speedup"] >= TARGET_SPEEDUP else "NOT met"
        print(f"target speed-up >= {TARGET_SPEEDUP}x on {args.workers} workers, {r['case']}: {met}")
    load1 = os.getloadavg()[0]
    print(f"load average (1 min) at the end: {load1:.2f}")
    result.update({"machine": machine_line(), "workers": args.workers, "load_average": [load0, load1]})
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(result, indent=2))
    return 0 if all(r["same"] for r in result["cases"]) else 1


if __name__ == "__main__":
    sys.exit(main())
