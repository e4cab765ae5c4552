"""CPU time of three harmonic-balance curves in this process: for before/after pairs of two checkouts.

The machine's speed drifts (2x within an hour on the 2-core reference machine), so a change is judged by
running this script alternately on the two trees, each in a fresh process::

    git worktree add /tmp/before <commit>
    for i in 1 2 3 4 5; do
        PYTHONPATH=/tmp/before python bench/pair_curves.py 7
        PYTHONPATH=.           python bench/pair_curves.py 7
    done

and taking the ratio of each pair. The curves: Study A's default 0.2-30 Hz curve and Study C's (Floquet
stability and the second method's check on, the check in H off, as ``bench_lift.py`` and
``bench_coupled.py`` time them) and the Duffing curve without stability (pyHarm's problem in
``bench_lift.py``). Prints the tree it imported and the medians of ``N`` runs (default 7) after a warm-up.
"""

from __future__ import annotations

import statistics
import sys
import time


def main(argv: list[str]) -> int:
    import maglev
    from maglev.models.coupled import CoupledParams
    from maglev.models.duffing import DuffingParams
    from maglev.models.lift import LiftParams
    from maglev.studies import coupled, duffing, lift

    n = int(argv[0]) if argv else 7
    cases = {
        "A": lambda: lift.frequency_response(LiftParams(), 0.2, 30.0, stability=True, h_check=False),
        "C": lambda: coupled.frequency_response(CoupledParams(), 0.2, 30.0, stability=True, h_check=False),
        "D": lambda: duffing.frequency_response(DuffingParams(), 0.5, 3.0, harmonics=5, stability=False),
    }
    out = {}
    for name, fn in cases.items():
        fn()
        times = []
        for _ in range(n):
            c0 = time.process_time()
            fn()
            times.append(time.process_time() - c0)
        out[name] = statistics.median(times)
    print(f"{maglev.__file__.rsplit('/maglev/', 1)[0]}: " + " ".join(f"{k}={v * 1e3:.2f} ms" for k, v in out.items()),
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
