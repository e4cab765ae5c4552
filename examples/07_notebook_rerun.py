"""Explore in a notebook: a lift curve and a lift-off run in rerun's notebook viewer.

Shows:
- a Study A amplitude-frequency curve and a Study B lift-off computed in
  cells (marked ``# %%``: VS Code, PyCharm, Spyder and JupyterLab with
  jupytext run them one by one);
- the writers ``write_lift`` / ``write_guideway`` logging both runs into one
  rerun recording (``/runs/0``, ``/runs/1``), each with its layout, shown
  inline by ``rerun.notebook.Viewer``; the curve is drawn as 2D geometry, so
  it is visible the moment the viewer opens;
- without the notebook extra (``pip install "rerun-sdk[notebook]"``) or
  outside a notebook, the same recording is written to a file instead
  (``rerun FILE.rrd`` opens it).

Run: ``python examples/07_notebook_rerun.py [OUT.rrd]`` (a few seconds), or
open it as a notebook.
"""

# %% imports and settings
from __future__ import annotations

import os
import sys
import uuid

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from maglev.models.guideway import GuidewayParams
from maglev.models.lift import LiftParams
from maglev.recording import Stream, read_recording, save_recording, write_guideway, write_lift
from maglev.recording.guideway import guideway_blueprint
from maglev.recording.lift import lift_blueprint
from maglev.studies import guideway, lift

FAST = os.environ.get("MAGLEV_EXAMPLE_FAST") == "1"
HARMONICS = 3 if FAST else 5

# %% the recording, and the notebook viewer when there is one
rec = rr.RecordingStream("maglev-notebook", recording_id=uuid.uuid4())
layout = rrb.Blueprint(rrb.Tabs(rrb.Vertical(lift_blueprint("f_mHz", root="runs/0").root_container, name="lift curve"),
                                rrb.Vertical(guideway_blueprint(root="runs/1").root_container, name="lift-off")),
                       collapse_panels=False)
try:
    from rerun.notebook import Viewer

    viewer = Viewer(width="auto", height=720, recording=rec, blueprint=layout)
    viewer.display()
    memory = None
except Exception as exc:  # noqa: BLE001 - rerun-notebook missing, or not in a notebook
    print(f"no notebook viewer here ({type(exc).__name__}); the recording goes to a file")
    viewer = None
    memory = rec.memory_recording()
    rec.send_blueprint(layout, make_active=True, make_default=True)

# %% Study A: the magnet's amplitude-frequency curve, and the periodic solution near its peak
lp = LiftParams(kd=70.0)
curve = lift.frequency_response(lp, 0.2, 10.0, harmonics=HARMONICS)
peak = int(np.argmax(curve.amplitude1[:, 2]))
sol = curve.points[peak]
write_lift(Stream(rec, "runs/0"), sol, lp, curve=curve)
print(f"curve: {len(curve.points)} points, peak s amplitude {1e3 * curve.amplitude1[peak, 2]:.4f} mm "
      f"at f = {sol.f:.4f} Hz")

# %% Study B: lift-off under the elastic guideway with the paper's gain vector K1
gp = GuidewayParams()
run = guideway.simulate(gp, "K1", t_end=1.0 if FAST else 3.0)
write_guideway(Stream(rec, "runs/1"), run, gp)
print(f"lift-off: gap {1e3 * run.gap[-1]:.4f} mm at t = {run.t[-1]:g} s, {run.status.value}")

# %% without a notebook: the same recording as a file
if memory is not None:
    rec.flush()
    out = sys.argv[1] if len(sys.argv) > 1 else "maglev-notebook.rrd"
    save_recording(bytes(memory.drain_as_bytes()), out)
    ents = read_recording(out)
    print(f"wrote {out}: {sum(p.startswith('/runs/') for p in ents)} entities; open it with: rerun {out}")
