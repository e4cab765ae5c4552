"""Stability boundaries: a fold curve by continuation against the one-parameter curves and the grid map it replaces.

Run from the repository root::

    python bench/bench_boundary.py            # about a minute on 2 cores
    python bench/bench_boundary.py --quick    # smoke run
    python bench/bench_boundary.py --json out.json

Study A at kp 5000, kd 40 (taylor3, H = 5), f 0.5-2 Hz, A0 15-30 kN (the researcher's question of issue 23),
timed in one process (CPU seconds, medians):

1. **the whole fold boundary** (``stability_boundary``: the frequency curves at five A0 values that find the
   starting points, the fold curve continued both ways, its special points located and classified, the
   frequency curves either side of the junction) and **the fold curve alone** (its continuation from a
   solved start), with its number of points;
2. **one frequency curve at 25 kN**, by harmonic balance without the checks (what the boundary calls) and with
   the command line's defaults (``auto``, the check in H, the methods' agreement);
3. **the grid map that resolves the same boundary as finely**: one frequency curve per A0 value at the fold
   curve's own spacing in A0 over the same range (the map's cells, serially), whose folds give the same
   points; and how many cells a grid needs to place the junction A0 as exactly as the continuation does;
4. **the grid in both parameters**: the (f, A0) plane in cells of the fold curve's own median point spacing
   in f and in A0, each row swept up and down in f by one Newton solve per cell from its neighbour (a cell is
   inside the fold region where the two sweeps land on different orbits). One row (at 25 kN) is computed, up
   and down; the grid's cost is that row's times the number of rows.

Targets of issue 23: the whole boundary <= 25 frequency curves' cost; >= 20x cheaper than that grid map.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from _common import machine_info, median_time

from maglev.boundaries import stability_boundary
from maglev.boundaries.orbits import OrbitRequest, make_system, seed_curve, settings, starts, trace
from maglev.boundaries.systems import TwoParameters
from maglev.continuation import solve_at
from maglev.maps.spec import make_spec, serial_map
from maglev.models.lift import LiftParams
from maglev.studies.lift import LiftModel, frequency_response

CPU = time.process_time
P = {"kp": 5000.0, "kd": 40.0}
RANGE1, RANGE2 = (0.5, 2.0), (15e3, 30e3)


def _fold_curve_alone(model):
    """The continuation of the fold curve from a start solved at 25 kN (the seeding curve outside the timing)."""
    req = OrbitRequest(model, "fold", "f", RANGE1, "A0", RANGE2)
    tp = TwoParameters(model, "f", "A0", 5)
    system = make_system(tp, "fold")
    curve, _ = seed_curve(req, 25e3)
    y = starts(req, tp, system, curve, 25e3)[0]
    y = solve_at(system.fun, y, tp.lam2(25e3), scaling=system.scaling(), settings=settings(req, tp)).y
    return lambda: trace(req, tp, system, y, 25e3)


def _row_sweeps(A0: float, df: float) -> tuple[float, int, int]:
    """CPU seconds of sweeping one row of the (f, A0) grid up and down in f at spacing ``df`` (one Newton solve a
    cell from its neighbour's orbit), the cells in the row, and the cells where the two sweeps differ."""
    from maglev.periodic import MethodSpec
    from maglev.periodic.families import FrequencyFamily

    fam = FrequencyFamily(LiftModel(LiftParams(**P, A0=A0)), MethodSpec(harmonics=5))
    fun, sc = fam.fun("hb"), fam.scaling("hb")
    fs = np.arange(RANGE1[0], RANGE1[1] + 0.5 * df, df)
    amps = {}
    t0 = CPU()
    for order in (fs, fs[::-1]):
        a = fam.method("hb").guess(fam.omega(fam.lam(float(order[0]))))
        row = []
        for f in order:
            r = solve_at(fun, a, fam.lam(float(f)), scaling=sc)
            a = r.y if r.converged else a
            row.append(float(np.linalg.norm(r.y)) if r.converged else np.nan)
        amps[len(amps)] = row if order[0] == fs[0] else row[::-1]
    t = CPU() - t0
    differ = int(np.sum(~np.isclose(amps[0], amps[1], rtol=1e-6)))
    return t, fs.size, differ


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one repeat, a coarse map")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", dest="json_path")
    args = ap.parse_args(argv)
    rep = 1 if args.quick else args.repeats
    print(json.dumps(machine_info()))
    model = LiftModel(LiftParams(**P))
    holder = {}

    def whole():
        holder["b"] = stability_boundary(model, "fold", "A0", *RANGE2, range1=RANGE1, study="lift")

    t_whole = median_time(whole, rep, CPU)
    b = holder["b"]
    c = b.curves[0]
    alone = _fold_curve_alone(model)
    t_alone = median_time(alone, rep, CPU)
    n_alone = len(alone()[0])
    p25 = LiftParams(**P, A0=25e3)
    t_hb = median_time(lambda: frequency_response(p25, *RANGE1, method="hb", stability=False, h_check=False,
                                                  agreement=False), rep, CPU)
    t_cli = median_time(lambda: frequency_response(p25, *RANGE1), rep, CPU)
    # the grid map at the fold curve's own spacing in A0 (median over its points on one side of the junction)
    spacing = float(np.median(np.abs(np.diff(c.p2))))
    cells = int(np.ceil((RANGE2[1] - RANGE2[0]) / spacing)) + 1
    if args.quick:
        cells = min(cells, 8)
    spec = make_spec("lift", [f"A0={RANGE2[0]}:{RANGE2[1]}:{cells}"], params=P,
                     settings={"fmin": RANGE1[0], "fmax": RANGE1[1], "method": "hb"}, metrics=["folds"])
    t0 = CPU()
    serial_map(spec)
    t_map = CPU() - t0
    df = float(np.median(np.abs(np.diff(c.p1))))
    t_row, n_f, differ = _row_sweeps(25e3, df)
    rows = int(np.ceil((RANGE2[1] - RANGE2[0]) / spacing)) + 1
    t_grid2 = t_row * rows
    junction = [q for q in b.codim2 if q.kind == "branches_join"]
    exact = abs(junction[0].p2) * 1e-6 if junction else float("nan")
    out = {
        "boundary_s": t_whole, "fold_curve_s": t_alone, "fold_curve_points": n_alone, "points": len(c),
        "frc_hb_s": t_hb, "frc_cli_s": t_cli, "map_cells": cells, "map_s": t_map, "A0_spacing": spacing,
        "junction_A0": junction[0].p2 if junction else None, "junction_f": junction[0].p1 if junction else None,
        "boundary_over_frc_hb": t_whole / t_hb, "boundary_over_frc_cli": t_whole / t_cli,
        "map_over_boundary": t_map / t_whole, "cells_for_junction_to_1e-6": (RANGE2[1] - RANGE2[0]) / exact,
        "f_spacing": df, "grid2_rows": rows, "grid2_cells_per_row": n_f, "grid2_row_s": t_row,
        "grid2_s": t_grid2, "grid2_over_boundary": t_grid2 / t_whole, "grid2_row_cells_differing": differ,
    }
    print(f"whole fold boundary: {t_whole:.3f} s CPU ({len(c)} points; {b.status.value}: {b.message})")
    print(f"the fold curve alone: {t_alone:.3f} s CPU for {n_alone} points ({1e3 * t_alone / n_alone:.2f} ms a point)")
    print(f"one frequency curve at 25 kN: {t_hb:.4f} s (hb, no checks), {t_cli:.4f} s (command-line defaults)")
    print(f"  boundary = {out['boundary_over_frc_hb']:.1f} hb curves = {out['boundary_over_frc_cli']:.1f} default "
          f"curves (target <= 25)")
    print(f"grid map at the curve's spacing ({spacing:.0f} N, {cells} cells): {t_map:.3f} s CPU = "
          f"{out['map_over_boundary']:.1f}x the whole boundary (target >= 20x)")
    print(f"grid in both parameters ({df:.4g} Hz x {spacing:.0f} N: {rows} rows x {n_f} cells, swept up and down): "
          f"one row {t_row:.3f} s CPU ({differ} cells inside the fold region at 25 kN), the grid {t_grid2:.2f} s = "
          f"{out['grid2_over_boundary']:.1f}x the whole boundary (target >= 20x)")
    print(f"junction (folds born) at A0 = {out['junction_A0']:.6g} N, f = {out['junction_f']:.6g} Hz; a grid "
          f"placing it to 1e-6 needs {out['cells_for_junction_to_1e-6']:.3g} cells")
    if args.json_path:
        with open(args.json_path, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
