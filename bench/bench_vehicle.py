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
3. **nonlinear orbit, default car** (every magnet's own ``taylor3`` law, harmonic balance H = 5, 14 kN of lift per
   magnet split 0.7 to the front, 1 Hz, with Floquet stability), against **Study A's orbit** (one magnet, the
   compiled route) at the same lift. No target.
4. **nonlinear travel, default car** (``force=exact``, every magnet's law in the Newton step), 2 spans at
   100 km/h, against the **linearised car's** run of the same passage. No target.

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
from maglev.models.lift import LiftParams  # noqa: E402
from maglev.models.vehicle import VehicleParams  # noqa: E402
from maglev.studies.coupled.multispan import travel as study_c_travel  # noqa: E402
from maglev.studies.lift import periodic as study_a  # noqa: E402
from maglev.studies.ride import spectral_ride as study_c_ride  # noqa: E402
from maglev.studies.vehicle import periodic as car_periodic  # noqa: E402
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
    lift_car = VehicleParams(guideway="rigid", A0=14000.0, lift_front=0.7)
    o_a = cpu(lambda: study_a.periodic_solution(LiftParams(A0=14000.0), 1.0))
    o_car = cpu(lambda: car_periodic.periodic_solution(lift_car, 1.0, h_check=False))
    crawl = VehicleParams(n_spans=1.0 if quick else 2.0)
    n_lin = cpu(lambda: travel(crawl, 100.0))
    n_car = cpu(lambda: travel(crawl, 100.0, force="exact"))
    return [
        {"case": f"Study C travel, {spans:g} spans at 500 km/h (baseline)", "seconds": t_c, "ratio": 1.0},
        {"case": f"whole car travel, {spans:g} spans at 500 km/h", "seconds": t_car, "ratio": t_car / t_c,
         "target": TARGET_TRAVEL, "met": t_car <= TARGET_TRAVEL},
        {"case": "Study C spectral ride at 300 km/h (baseline)", "seconds": r_c, "ratio": 1.0},
        {"case": "whole car spectral ride at 300 km/h", "seconds": r_car, "ratio": r_car / r_c,
         "target": TARGET_RIDE, "met": r_car <= TARGET_RIDE},
        {"case": "Study A nonlinear orbit, 14 kN at 1 Hz (baseline)", "seconds": o_a, "ratio": 1.0},
        {"case": "whole car nonlinear orbit (8 laws), 14 kN at 1 Hz", "seconds": o_car, "ratio": o_car / o_a},
        {"case": "whole car linearised travel, 2 spans at 100 km/h (baseline)", "seconds": n_lin, "ratio": 1.0},
        {"case": "whole car nonlinear travel (exact), 2 spans at 100 km/h", "seconds": n_car,
         "ratio": n_car / n_lin},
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
