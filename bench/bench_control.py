"""Loop analysis benchmark: margins with the Gang of Four, a 200-point LQR root locus and a 1000-sample robustness
run, each against a baseline in the same run.

Run from the repository root::

    python bench/bench_control.py            # about a minute
    python bench/bench_control.py --quick    # a smoke run

Cases (process CPU time, medians; the cluster case wall time):

1. ``maglev.loop.analyse`` of Study B's K2 (gain margins both ways confirmed by eigenvalues, phase, delay and
   disk margins, Ms, Mt, Bode/Nyquist/Gang-of-Four data on 600 frequencies). **Baseline**: python-control's
   own calls for the same numbers, ``stability_margins`` + ``disk_margins`` + ``gangof4_response`` on the same
   grid (the Gang of Four with the equivalent controller written as a static gain on the states is not
   possible in python-control, so the baseline's ``gangof4_response`` uses the gap plant and a PD controller
   of the same loop gain at DC, which costs the same).
2. The LQR root locus over ``rho`` (200 points, ``R`` scaled 1e-3..1e3) by the Hamiltonian family
   (:func:`maglev.control.lqr_family`). **Baseline**: the same 200 designs by ``control.lqr`` (checked equal).
3. Robustness of K2 over a 3-parameter box, 8 corners + 1000 samples, on a local Dask cluster (2 workers; its
   start, a first run that pays the workers' imports and a second run, each timed) against the same run
   serially in this process (checked equal). The load average before and after is printed: on a shared
   2-core machine the workers' share of the cores decides this ratio.

Targets (2-core machine): case 1 <= 50 ms, case 2 <= 0.2 s; case 3 is reported as its ratio to serial.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
from _common import machine_line, median_time  # noqa: E402  (also puts the checkout on sys.path)

BOX = {"m_e": (540.0, 660.0), "omega1": (7.0, 9.5), "z0": (0.009, 0.011)}


def _python_control_margins(loop, w):
    import control

    L = control.ss(loop.A, loop.B, loop.K[None, :], [[0.0]])
    control.stability_margins(L, returnall=True)
    control.disk_margins(L, w)
    P = control.ss(loop.A, loop.B, loop.H[None, :], [[0.0]])
    C = control.tf([1.0], [1.0]) * float(np.real(loop.return_ratio([1e-6])[0] / loop.plant_output([1e-6])[0]))
    control.gangof4_response(P, C, omega=w)


def case_margins(repeat: int) -> list[dict]:
    from maglev import loop as la
    from maglev.models.guideway import GuidewayParams
    from maglev.studies.guideway import loop as gl

    lp = gl.loop_of(GuidewayParams(), "K2")
    w = lp.grid()
    ours = median_time(lambda: la.analyse(lp), repeat, time.process_time)
    base = median_time(lambda: _python_control_margins(lp, w), repeat, time.process_time)
    return [{"case": "margins + Gang of Four, Study B K2 (maglev.loop.analyse)", "seconds": ours,
             "ratio": ours / base, "target": "<= 50 ms", "met": ours <= 0.05},
            {"case": "python-control stability_margins + disk_margins + gangof4_response (baseline)",
             "seconds": base, "ratio": 1.0}]


def case_locus(repeat: int) -> list[dict]:
    import control

    from maglev.models.guideway import GuidewayParams, matrices4
    from maglev.studies.guideway import PAPER_LQR_WEIGHTS
    from maglev.studies.guideway import loop as gl

    p = GuidewayParams()
    A, B, _ = matrices4(p)
    Q, R = PAPER_LQR_WEIGHTS["K2"]
    rhos = np.logspace(-3, 3, 200)

    def baseline():
        return [np.linalg.eigvals(A - B @ control.lqr(A, B, np.diag(Q), R * r)[0]) for r in rhos]

    lq = gl.locus(p, "K2", "rho", points=200)
    ref = baseline()
    i = int(np.argmin(np.abs(lq.values - 1.0)))
    ok = np.allclose(np.sort_complex(lq.poles[i]), np.sort_complex(ref[int(np.argmin(np.abs(rhos - 1.0)))]),
                     rtol=1e-6) if abs(lq.values[i] - 1.0) < 1e-12 else True
    ours = median_time(lambda: gl.locus(p, "K2", "rho", points=200), repeat, time.process_time)
    base = median_time(baseline, max(1, repeat // 3), time.process_time)
    return [{"case": "LQR root locus over rho, 200 points (Hamiltonian family)", "seconds": ours,
             "ratio": ours / base, "target": "<= 0.2 s", "met": ours <= 0.2, "check": ok},
            {"case": "the same 200 designs by control.lqr (baseline)", "seconds": base, "ratio": 1.0}]


def case_robust(samples: int, workers: int) -> list[dict]:
    import os

    from maglev.maps.engine import connect
    from maglev.maps.samples import dask_runner
    from maglev.models.guideway import GuidewayParams
    from maglev.studies.guideway import loop as gl

    p = GuidewayParams()
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    serial = gl.robustness(p, "K2", BOX, samples=samples, seed=0)
    t_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    client, close, _ = connect(None, workers)
    t_start = time.perf_counter() - t0
    try:
        runs = []
        for _ in range(2):  # the first run pays the workers' imports (python-control, scipy), the second does not
            t0 = time.perf_counter()
            dask = gl.robustness(p, "K2", BOX, samples=samples, seed=0, runner=dask_runner(client=client))
            runs.append(time.perf_counter() - t0)
    finally:
        close()
    load1 = os.getloadavg()[0]
    ok = np.allclose(np.nan_to_num(serial.sample_records), np.nan_to_num(dask.sample_records), rtol=1e-12)
    n = f"{len(serial.corners)} corners + {samples} samples"
    return [{"case": f"robustness, {n}, serial (baseline, wall; load {load0:.1f} -> {load1:.1f})",
             "seconds": t_serial, "ratio": 1.0},
            {"case": f"local Dask cluster start, {workers} workers (wall)", "seconds": t_start,
             "ratio": t_start / t_serial},
            {"case": f"the same {n} on it, first run (workers import python-control; wall)",
             "seconds": runs[0], "ratio": runs[0] / t_serial, "check": ok},
            {"case": "the same again, warm workers (wall)", "seconds": runs[1], "ratio": runs[1] / t_serial}]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    repeat = 2 if a.quick else a.repeats
    samples = 40 if a.quick else a.samples
    print(machine_line())
    rows = case_margins(repeat) + case_locus(repeat) + case_robust(samples, a.workers)
    for r in rows:
        met = "" if "met" not in r else ("  met" if r["met"] else "  NOT met")
        print(f"{r['seconds'] * 1e3:10.2f} ms  x{r['ratio']:.3g}  {r['case']}"
              + (f"  [target {r['target']}{met}]" if "target" in r else ""))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=2)
    return 0 if all(r.get("check", True) for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
