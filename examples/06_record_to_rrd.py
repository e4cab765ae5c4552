"""Keep results as rerun recordings (``.rrd``) and read them back.

Shows:
- ``lift_recording``: a Study A periodic solution with its amplitude-frequency
  curve and a time integration on the same time line;
- ``guideway_recording``: a Study B lift-off;
- ``save_recording`` and ``read_recording`` (rerun's own ``RrdReader`` under
  the hood): entity paths, sample counts and values, as a script would use
  them. The entity layout is in ``docs/recordings.md``;
- ``MemoryRecording`` and the writers ``write_lift`` / ``write_guideway``:
  both runs in one recording, each below its own entity path prefix
  (``/runs/0/...``, ``/runs/1/...``).

Open the files with ``rerun maglev-lift.rrd`` (the viewer ships with
rerun-sdk). Run: ``python examples/06_record_to_rrd.py [OUT_DIR]`` (a few
seconds; default OUT_DIR is the current folder).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from maglev import recording
from maglev.models.guideway import GuidewayParams
from maglev.models.lift import LiftParams
from maglev.studies import guideway, lift


def main() -> None:
    out_dir = Path(sys.argv[1]) if len(sys.argv) > 1 else Path.cwd()
    fast = bool(os.environ.get("MAGLEV_EXAMPLE_FAST"))

    lp = LiftParams(kd=70.0)
    curve = lift.frequency_response(lp, 0.2, 5.0 if fast else 30.0)
    sol = lift.periodic_solution(lp, 2.0)
    sim = lift.time_simulation(lp, 2.0, periods=20 if fast else 60)
    data = recording.lift_recording(sol, lp, curve=curve, sim=sim, periods=3)
    lift_path = recording.save_recording(data, out_dir / "maglev-lift.rrd")

    gp = GuidewayParams()
    run = guideway.simulate(gp, "K1")
    gw_path = recording.save_recording(recording.guideway_recording(run, gp), out_dir / "maglev-guideway.rrd")

    for path in (lift_path, gw_path):
        entities = recording.read_recording(path)
        print(f"{path.name}: {path.stat().st_size / 1024:.0f} KiB, {len(entities)} entities")
        for name, ent in entities.items():
            if name.startswith("/series/") or name.startswith("/curve/amplitude1"):
                print(f"  {name:<42} {ent.rows:6d} rows")

    # values come back as they went in
    ents = recording.read_recording(gw_path)
    gap = ents["/series/gap/gap"]
    print(f"guideway: final gap {gap.scalars()[-1] * 1e3:.4f} mm at t = {gap.times['t'][-1]:.3f} s "
          f"(simulation: {run.gap[-1] * 1e3:.4f} mm)")
    s = recording.read_recording(lift_path)["/series/displacement/periodic/s"]
    print(f"lift: periodic s over t = {s.times['t'][0]:.3f}..{s.times['t'][-1]:.3f} s, "
          f"max |s - solution| = {np.max(np.abs(s.scalars() - sol.displacement(s.times['t'])[2])):.1e} m")


    # several runs in one recording: each writer logs below the prefix it is handed
    both = recording.MemoryRecording("maglev-runs", "Study A and Study B")
    recording.write_lift(both.stream.at("runs/0"), sol, lp, curve=curve)
    recording.write_guideway(both.stream.at("runs/1"), run, gp)
    runs_path = recording.save_recording(both.bytes(), out_dir / "maglev-runs.rrd")
    ents = recording.read_recording(runs_path)
    for n in (0, 1):
        print(f"{runs_path.name}: /runs/{n} holds {sum(p.startswith(f'/runs/{n}/') for p in ents)} entities")


if __name__ == "__main__":
    main()
