"""Quick timing of a full lift frequency-response curve (for tuning; the real benchmark is bench_lift.py)."""

from __future__ import annotations

import statistics
import sys
import time

from _common import ROOT  # noqa: F401  (puts the checkout on sys.path when run as a script)

from maglev.models.lift import LiftParams
from maglev.studies.lift import frequency_response


def main(argv=None) -> None:
    force = (argv or sys.argv[1:] or ["taylor3"])[0]
    p = LiftParams()
    frequency_response(p, force=force)  # warm-up
    times = []
    for _ in range(5):
        t = time.perf_counter()
        c = frequency_response(p, 0.2, 30.0, force=force, harmonics=5, stability=True)
        times.append(time.perf_counter() - t)
    print(f"{force}: {len(c.points)} points, folds {len(c.folds)}, complete {c.complete}: {c.message}")
    print(f"median {1e3 * statistics.median(times):.1f} ms  (min {1e3 * min(times):.1f} ms)")


if __name__ == "__main__":
    main()
