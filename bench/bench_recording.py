"""Recording benchmark: ``maglev.recording`` (bulk ``send_columns``) against one ``rr.log`` per sample.

Run from the repository root::

    python bench/bench_recording.py           # about 10 s
    python bench/bench_recording.py --quick   # a smoke run

Cases, each the median of repeated runs in this process:

1. ``guideway_recording`` of the default Study B lift-off (K1, 3 s, 3001
   samples, 301 3D frames).
2. ``lift_recording`` of a Study A periodic solution at 2 Hz with the default
   0.2-30 Hz amplitude-frequency curve.
3. **baseline**: the Study B run's six time series alone, logged the naive
   way (``set_time`` + ``rr.log`` per sample) into a private stream.

The ratio baseline / case 1 says how much the bulk logging saves even though
case 1 also logs the 3D animation, the texts and the blueprint. Absolute
times depend on the machine; the first call in a process pays rerun's
start-up (~0.5 s) and is excluded by a warm-up run.
"""

from __future__ import annotations

import argparse

import numpy as np
from _common import machine_line, median_time  # noqa: E402  (also puts the checkout on sys.path)


def naive_series(sim) -> bytes:
    import rerun as rr

    rec = rr.RecordingStream("maglev-bench", send_properties=False)
    stream = rec.binary_stream()
    series = {"series/gap/gap": sim.gap, "series/displacement/z_e": sim.z_e, "series/displacement/z_g": sim.z_g,
              "series/current/i": sim.current, "series/force/F_e": sim.force,
              "series/gap/reference": np.full(sim.t.size, sim.reference)}
    for j, t in enumerate(sim.t):
        rec.set_time("t", duration=float(t))
        for path, y in series.items():
            rec.log(path, rr.Scalars(float(y[j])))
    return stream.read(flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few repetitions, short run")
    args = ap.parse_args(argv)
    repeat = 2 if args.quick else 7

    from maglev import recording
    from maglev.models.guideway import GuidewayParams
    from maglev.models.lift import LiftParams
    from maglev.studies import guideway, lift

    print(machine_line())
    gp = GuidewayParams()
    sim = guideway.simulate(gp, "K1", t_end=1.0 if args.quick else 3.0)
    rows = []
    t_gw = median_time(lambda: recording.guideway_recording(sim, gp), repeat)
    rows.append((f"guideway_recording ({sim.t.size} samples)", t_gw, len(recording.guideway_recording(sim, gp))))

    lp = LiftParams()
    sol = lift.periodic_solution(lp, 2.0)
    curve = lift.frequency_response(lp)
    t_lift = median_time(lambda: recording.lift_recording(sol, lp, curve=curve), repeat)
    rows.append((f"lift_recording (3 periods, curve of {len(curve.points)} points)", t_lift,
                 len(recording.lift_recording(sol, lp, curve=curve))))

    t_naive = median_time(lambda: naive_series(sim), max(1, repeat // 2))
    rows.append(("baseline: 6 series, one rr.log per sample", t_naive, len(naive_series(sim))))

    print(f"{'case':<58} {'median':>10} {'size':>10}")
    for name, t, size in rows:
        print(f"{name:<58} {t * 1e3:8.1f} ms {size / 1024:7.0f} KiB")
    print(f"ratio baseline / guideway_recording: {t_naive / t_gw:.1f}x")


if __name__ == "__main__":
    main()
