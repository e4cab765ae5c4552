"""Whole-car benchmark: one travel run and the spectral ride, as ratios against Study C's in the same process.

Run from the repository root::

    python bench/bench_vehicle.py            # the rows below (about half a minute on 2 cores)
    python bench/bench_vehicle.py --quick    # tiny smoke run
    python bench/bench_vehicle.py --json out.json

Cases, each the median of repeated runs (process CPU time):

1. **travel, default car**: 4 modules of 2 magnets, 10 spans of 3 modes, 500 km/h, dt 1 ms (the car's DOFs and
   every span's modes together, trapezoidal steps), against **Study C's travel run** (one levitation point, the
   compiled stepping, ``force=linear`` as the car's) at the same speed. Target: <= 1 s.
2. **spectral ride, default car**, 300 km/h on german-low, rigid guideway (1200 frequencies, the delayed rail of
   8 magnets, indices at 3 positions and 8 magnets' margins), against **Study C's spectral ride** at the same
   speed. Target: <= 50 ms.

Only the ratios are meaningful across machines (the machine is printed first).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for path in (ROOT, ROOT / "bench"):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))

from _common import machine_line, median_time  # noqa: E402

from maglev.models.coupled import CoupledParams  # noqa: E402
from maglev.models.irregularity import irregularity  # noqa: E402
from maglev.models.vehicle import VehicleParams  # noqa: E402
from maglev.studies.coupled.multispan import travel as study_c_travel  # noqa: E402
from maglev.studies.ride import spectral_ride as study_c_ride  # noqa: E402
from maglev.studies.vehicle import spectral_ride, travel  # noqa: E402

TARGET_TRAVEL = 1.0  # [s]
TARGET_RIDE = 0.050  # [s]


def rows(quick: bool, repeats: int) -> list[dict]:
    spans = 2.0 if quick else 10.0
    car, point = VehicleParams(n_spans=spans), CoupledParams(n_spans=spans)
    irr = irregularity("german-low")
    rigid_car, rigid_point = VehicleParams(guideway="rigid"), CoupledParams(guideway="rigid")

    def cpu(fn):
        return median_time(fn, repeats, clock=time.process_time)

    t_c = cpu(lambda: study_c_travel(point, 500.0, force="linear"))
    t_car = cpu(lambda: travel(car, 500.0))
    r_c = cpu(lambda: study_c_ride(rigid_point, irr, 300.0))
    r_car = cpu(lambda: spectral_ride(rigid_car, irr, 300.0))
    return [
        {"case": f"Study C travel, {spans:g} spans at 500 km/h (baseline)", "seconds": t_c, "ratio": 1.0},
        {"case": f"whole car travel, {spans:g} spans at 500 km/h", "seconds": t_car, "ratio": t_car / t_c,
         "target": TARGET_TRAVEL, "met": t_car <= TARGET_TRAVEL},
        {"case": "Study C spectral ride at 300 km/h (baseline)", "seconds": r_c, "ratio": 1.0},
        {"case": "whole car spectral ride at 300 km/h", "seconds": r_car, "ratio": r_car / r_c,
         "target": TARGET_RIDE, "met": r_car <= TARGET_RIDE},
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny smoke run")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per case (default 5)")
    ap.add_argument("--json", dest="json_path", help="write the rows as JSON")
    args = ap.parse_args(argv)
    print(machine_line())
    out = rows(args.quick, 1 if args.quick else args.repeats)
    for r in out:
        target = f"  target <= {r['target']:g} s: {'met' if r['met'] else 'NOT met'}" if "target" in r else ""
        print(f"{r['case']:55s} {r['seconds'] * 1e3:9.2f} ms  x{r['ratio']:7.2f}{target}")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(out, indent=2), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
