"""Rerun recordings (``.rrd``) of study results.

:func:`lift_recording` turns a Study A periodic solution (optionally with its
amplitude-frequency curve and a time simulation) into the bytes of a rerun
recording; :func:`guideway_recording` does the same for a Study B simulation
and :func:`coupled_recording` for a Study C travel run or time integration.
:func:`save_recording` writes those bytes to a file and :func:`read_recording`
reads any ``.rrd`` back into numpy arrays with rerun's own reader.

The rooms:

- :mod:`.stream`: :class:`Stream` (a rerun stream plus an entity path
  prefix, where every writer logs), :class:`MemoryRecording` (one private
  stream held in memory) and :func:`save_recording`;
- :mod:`.lift` and :mod:`.guideway`: one writer per study
  (:func:`write_lift`, :func:`write_guideway`) with its layout and notes;
- :mod:`.curve2d`: a curve drawn as static 2D geometry (visible at once in a 2D view);
- :mod:`.scene3d`: the 3D world, beam, bodies and springs shared by both;
- :mod:`.live`: :func:`~.live.serve_viewer`, rerun's gRPC server (with its memory
  limit) and web viewer served from this process;
- :mod:`.session`: :class:`~.session.SessionRecording`, many runs in one recording
  (``/runs/{n}``, a ``run`` timeline), streamed live and kept in a file;
- :mod:`.params`: the parameter table and its JSON form;
- :mod:`.read`: :class:`EntityData` and :func:`read_recording`.

Every call builds its own private :class:`rerun.RecordingStream` (never the
global one) and logs with explicit time columns (``send_columns``), so it is
safe to call from several threads at once. The entity layout is documented in
``docs/recordings.md``; the 3D picture comes from :mod:`maglev.geometry`, the
same one the dashboard draws.

Units are SI throughout (m, s, A, N, Hz); displacements are positive
**downward**, as in the papers. The 3D world is z-up and its displacements are
multiplied by the exaggeration.
"""

from __future__ import annotations

from . import _logfilter  # noqa: F401 - before rerun is first imported (see there)
from .coupled import COUPLED_APP_ID, coupled_recording, write_coupled
from .guideway import GUIDEWAY_APP_ID, GUIDEWAY_FPS, MAX_FRAMES, guideway_recording, write_guideway
from .lift import LIFT_APP_ID, MAX_PERIODS, SAMPLES_PER_PERIOD, lift_recording, write_lift
from .read import EntityData, read_recording
from .ride import RIDE_APP_ID, ride_recording, write_ride
from .scene3d import BEAM_SEGMENTS
from .stream import MemoryRecording, Stream, save_recording

__all__ = [
    "BEAM_SEGMENTS",
    "COUPLED_APP_ID",
    "GUIDEWAY_APP_ID",
    "GUIDEWAY_FPS",
    "LIFT_APP_ID",
    "MAX_FRAMES",
    "MAX_PERIODS",
    "RIDE_APP_ID",
    "SAMPLES_PER_PERIOD",
    "EntityData",
    "MemoryRecording",
    "Stream",
    "coupled_recording",
    "guideway_recording",
    "lift_recording",
    "read_recording",
    "ride_recording",
    "save_recording",
    "write_coupled",
    "write_guideway",
    "write_lift",
    "write_ride",
]
