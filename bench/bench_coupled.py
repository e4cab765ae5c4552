"""Study C benchmark: the coupled amplitude-frequency curve against Study A's, and the travel runs.

Run from the repository root::

    python bench/bench_coupled.py            # full run (about half a minute on 2 cores)
    python bench/bench_coupled.py --quick    # tiny smoke run
    python bench/bench_coupled.py --json out.json

Cases, each the median of repeated runs in one process:

1. **Study A curve**: the full 0.2-30 Hz curve of the default ``LiftParams``
   (H = 5, Floquet stability on every point): the baseline.
2. **Study C, rigid guideway**: the same curve through the coupled model's
   vector-form force; it must agree with case 1 to round-off before any time
   is reported.
3. **Study C curves** on the flexible guideway: the paper's A0 = 25 kN (where
   the orbit near the car resonance needs a negative coil current and the curve
   is traced in two runs) and the default A0 = 5 kN (one complete run), each
   against Study A's curve at the same settings, the two timed in alternation.
   Target: <= 1.5x that Study A curve per point (the whole curves' ratio is
   printed too: at 25 kN the coupled curve folds twice near the car-body
   resonance and is traced from both ends, with about three times Study A's points).
4. **travel**: 10 spans at 500 km/h, 3 modes per span, by the compiled stepping
   against the same run by the plain-numpy stepping it replaced (the baseline,
   ``bench/_stepping_numpy.py``, checked equal first): target <= 0.25 s, judged as
   the same-run ratio <= 0.25 / 0.549 = 0.46 (0.549 s was the numpy stepping on the
   day the target was set); a 50-speed sweep from 50 to 600 km/h both ways (target
   <= 10 s, run once each); the first call's cost in a fresh process, with numba's
   cache filled and with an empty cache (the compile), each in a subprocess.

Times are process CPU times (medians), since wall time on a shared machine
measures the other processes. Only ratios measured in the same process are
meaningful; absolute numbers depend on the machine (printed first).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for path in (ROOT, ROOT / "bench"):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))

from _common import machine_line, median_time  # noqa: E402

from maglev.models.coupled import CoupledParams  # noqa: E402
from maglev.models.lift import LiftParams  # noqa: E402
from maglev.studies import lift as lift_study  # noqa: E402
from maglev.studies.coupled import frequency_response, speed_sweep, stepping, travel  # noqa: E402

TARGET_CURVE_RATIO = 1.5  # coupled curve / Study A curve
TARGET_TRAVEL_SECONDS = 0.25  # 10 spans at 500 km/h, 3 modes
TARGET_TRAVEL_RATIO = 0.25 / 0.549  # against the numpy stepping: 0.549 s on the day the 0.25 s target was set
TARGET_SWEEP_SECONDS = 10.0  # 50 speeds
FIRST_CALL = ("import time; t = time.perf_counter(); "
              "from maglev.models.coupled import CoupledParams; from maglev.studies.coupled import travel; "
              "t1 = time.perf_counter(); travel(CoupledParams(n_spans=1), 300.0); t2 = time.perf_counter(); "
              "travel(CoupledParams(n_spans=1), 300.0); print(t1 - t, t2 - t1, time.perf_counter() - t2)")


def cpu_time(fn, repeats: int) -> float:
    """Median process CPU time of ``fn()`` after one warm-up run [s].

    CPU time rather than wall time: on a shared 2-core machine the wall time of a
    single-threaded run mostly measures the other processes; the targets are about this code.
    """
    return median_time(fn, repeats, clock=time.process_time)


def alternated(fa, fb, repeats: int) -> tuple[float, float]:
    """Median process CPU times of ``fa()`` and ``fb()`` called in alternation, after one warm-up each [s]."""
    fa(), fb()
    ta, tb = [], []
    for _ in range(max(1, repeats)):
        for fn, out in ((fa, ta), (fb, tb)):
            c0 = time.process_time()
            fn()
            out.append(time.process_time() - c0)
    return float(np.median(ta)), float(np.median(tb))


def run(quick: bool = False, repeats: int = 5) -> dict:
    rows, checks = [], []
    fmax = 3.0 if quick else 30.0
    base = cpu_time(lambda: lift_study.frequency_response(LiftParams(), 0.2, fmax), repeats)
    a = lift_study.frequency_response(LiftParams(), 0.2, fmax)
    rows.append({"case": "Study A curve (baseline)", "seconds": base, "points": len(a.points), "ratio": 1.0})
    rigid = frequency_response(CoupledParams(guideway="rigid"), 0.2, fmax, h_check=False)
    same = len(rigid.points) == len(a.points) and np.allclose(rigid.amplitude1, a.amplitude1, rtol=1e-9,
                                                               atol=1e-12)
    checks.append({"check": "rigid guideway curve equals Study A's", "ok": bool(same)})
    t = cpu_time(lambda: frequency_response(CoupledParams(guideway="rigid"), 0.2, fmax, h_check=False), repeats)
    rows.append({"case": "Study C curve, rigid guideway", "seconds": t, "points": len(rigid.points),
                 "ratio": t / base})
    for label, a0 in (("the paper's A0 = 25 kN", 25000.0), ("default A0 = 5 kN", None)):
        # against Study A at the same settings, the two timed in alternation (a drifting machine hits both)
        p = CoupledParams() if a0 is None else CoupledParams(A0=a0)
        pa = LiftParams() if a0 is None else LiftParams(A0=a0)
        c = frequency_response(p, 0.2, fmax)
        ca = lift_study.frequency_response(pa, 0.2, fmax)
        ta, t = alternated(lambda pa=pa: lift_study.frequency_response(pa, 0.2, fmax),
                           lambda p=p: frequency_response(p, 0.2, fmax), repeats)
        rows.append({"case": f"Study A curve, {label} (baseline of the next row)", "seconds": ta,
                     "points": len(ca.points), "status": ca.status.value, "ratio": ta / base})
        per_point = (t / len(c.points)) / (ta / len(ca.points))
        rows.append({"case": f"Study C curve, flexible, {label}", "seconds": t, "points": len(c.points),
                     "ratio": t / ta, "per_point_ratio": per_point, "status": c.status.value,
                     "target": f"<= {TARGET_CURVE_RATIO:g}x Study A per point", "met": per_point <= TARGET_CURVE_RATIO})
    travel_rows(rows, checks, quick, repeats)
    return {"machine": machine_line(), "rows": rows, "checks": checks,
            "first_call": None if quick else first_call(), "load_average": os.getloadavg()}


@contextlib.contextmanager
def numpy_stepping():
    """The travel engine with its stepping replaced by the plain-numpy one it had before (the baseline)."""
    import _stepping_numpy

    compiled = stepping.run
    stepping.run = _stepping_numpy.run
    try:
        yield
    finally:
        stepping.run = compiled


def travel_rows(rows: list, checks: list, quick: bool, repeats: int) -> None:
    """The travel run and the speed sweep, compiled against the numpy stepping (checked equal first)."""
    p10 = CoupledParams(n_spans=2 if quick else 10)
    r = travel(p10, 500.0)
    with numpy_stepping():
        ref = travel(p10, 500.0)
        base = cpu_time(lambda: travel(p10, 500.0), repeats)
    same = r.status == ref.status and all(
        np.allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max())
        for a, b in ((r.gap, ref.gap), (r.current, ref.current), (r.midspan, ref.midspan)))
    checks.append({"check": "travel: the compiled stepping equals the numpy stepping (1e-9 of each peak)",
                   "ok": bool(same)})
    t = cpu_time(lambda: travel(p10, 500.0), repeats)
    case = f"travel, {int(p10.n_spans)} spans at 500 km/h, 3 modes"
    rows.append({"case": case + " (numpy stepping: baseline)", "seconds": base, "steps": int(ref.t.size),
                 "status": ref.status.value})
    target = f"<= {TARGET_TRAVEL_RATIO:.2f}x baseline (<= {TARGET_TRAVEL_SECONDS:g} s)"
    rows.append({"case": case, "seconds": t, "steps": int(r.t.size), "status": r.status.value,
                 "ratio": t / base, "target": target,
                 "met": t / base <= TARGET_TRAVEL_RATIO and t <= TARGET_TRAVEL_SECONDS})
    n = 3 if quick else 50
    with numpy_stepping():
        t0 = time.process_time()
        speed_sweep(p10, 50.0, 600.0, n)
        base = time.process_time() - t0
    t0 = time.process_time()
    sw = speed_sweep(p10, 50.0, 600.0, n)
    t = time.process_time() - t0
    rows.append({"case": f"speed sweep, {n} speeds 50-600 km/h (numpy stepping)", "seconds": base})
    rows.append({"case": f"speed sweep, {n} speeds 50-600 km/h", "seconds": t, "status": sw.status.value,
                 "ratio": t / base, "target": f"<= {TARGET_SWEEP_SECONDS:g} s", "met": t <= TARGET_SWEEP_SECONDS})


def first_call() -> dict:
    """A fresh process's import, first and second travel call [s], with numba's cache and with an empty one."""
    out = {}
    for label, cache in (("cached", None), ("cold", tempfile.mkdtemp())):
        env = dict(os.environ) if cache is None else {**os.environ, "NUMBA_CACHE_DIR": cache}
        proc = subprocess.run([sys.executable, "-c", FIRST_CALL], cwd=ROOT, env=env, capture_output=True,
                              text=True, timeout=600)
        vals = [float(v) for v in proc.stdout.split()] if proc.returncode == 0 else [float("nan")] * 3
        out[label] = dict(zip(("import", "first", "second"), vals, strict=True))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny smoke run")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", dest="json_path", metavar="PATH")
    args = ap.parse_args(argv)
    report = run(args.quick, max(1, args.repeats))
    print(report["machine"])
    for c in report["checks"]:
        print(f"check: {c['check']}: {'ok' if c['ok'] else 'FAILED'}")
    for r in report["rows"]:
        extra = f"  ratio {r['ratio']:.2f}" if "ratio" in r else ""
        if "points" in r:
            extra += f"  {r['points']} points"
        if "per_point_ratio" in r:
            extra += f", per point {r['per_point_ratio']:.2f}"
        tgt = f"  target {r['target']}: {'met' if r['met'] else 'NOT met'}" if "target" in r else ""
        st = f"  [{r['status']}]" if "status" in r else ""
        print(f"{r['case']:<64} {r['seconds'] * 1e3:9.1f} ms CPU{extra}{st}{tgt}")
    for label, fc in (report["first_call"] or {}).items():
        print(f"travel in a fresh process, numba cache {label}: import {fc['import']:.2f} s, first call "
              f"{fc['first']:.2f} s, second call {fc['second'] * 1e3:.1f} ms (wall)")
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in report['load_average'])}")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    return 0 if all(c["ok"] for c in report["checks"]) else 1


if __name__ == "__main__":
    sys.exit(main())
