"""The Study B writer: one nonlinear closed-loop run under the elastic guideway.

:func:`write_guideway` logs below any :class:`~maglev.recording.stream.Stream`;
:func:`guideway_recording` is the one-result file with its name and layout.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import rerun.blueprint as rrb

from .. import geometry
from ..errors import ParameterError
from ..parameters import positive_number
from .params import fmt, log_parameters
from .scene3d import log_scene
from .stream import MemoryRecording, Stream, root_path

if TYPE_CHECKING:
    from ..models.guideway import GuidewayParams
    from ..studies.guideway import GuidewaySim

GUIDEWAY_APP_ID = "maglev-guideway"
#: frame rate of the Study B 3D animation (frames per simulated second)
GUIDEWAY_FPS = 100.0
#: most 3D frames a recording holds (the series keep their full resolution)
MAX_FRAMES = 2000
SERIES = ("gap", "z_e", "z_g", "current", "force")


def guideway_recording(sim: GuidewaySim, params: GuidewayParams, *, exaggeration: float | None = None) -> bytes:
    """The ``.rrd`` bytes of a Study B simulation (one recording, with its name and layout).

    Time series of the air gap (with its reference), the magnet and beam
    displacements, the coil current and the magnet force at full resolution;
    the 3D bodies and the deflected beam (first bending mode) replay the run
    at :data:`GUIDEWAY_FPS` frames per simulated second. The vehicle section
    rides rigidly on the magnet (Study B has one mass). ``exaggeration``
    multiplies the drawn displacements (``None``:
    :func:`maglev.geometry.auto_exaggeration`).
    """
    out = MemoryRecording(GUIDEWAY_APP_ID, guideway_title(sim))
    out.blueprint(guideway_blueprint())
    write_guideway(out.stream, sim, params, exaggeration=exaggeration)
    return out.bytes()


def guideway_title(sim: GuidewaySim) -> str:
    """The recording's name: the study, the scenario and the gains."""
    return f"Study B: {sim.scenario}, K = {fmt(sim.K)}"


def _columns(sim: GuidewaySim) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    t = np.asarray(sim.t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ParameterError("sim.t must hold at least two time samples")
    cols = {}
    for name in SERIES:
        v = np.asarray(getattr(sim, name), dtype=float)
        if v.shape != t.shape:
            raise ParameterError(f"sim.{name} must have the shape of sim.t {t.shape}, got {v.shape}")
        cols[name] = v
    return t, cols


def write_guideway(out: Stream, sim: GuidewaySim, params: GuidewayParams, *,
                   exaggeration: float | None = None) -> float:
    """Log a Study B run below ``out`` (entities of ``docs/recordings.md``); returns the exaggeration used."""
    t, cols = _columns(sim)
    a = min(max(float(params.a), 0.0), float(params.span))
    z_mag = cols["z_e"] - params.z0  # magnet displacement about its nominal place z0 below the unloaded beam
    ex = (positive_number(exaggeration, "exaggeration") if exaggeration is not None
          else geometry.auto_exaggeration([cols["z_g"], z_mag]))

    out.series("series/gap/gap", t, cols["gap"], "gap z = z_e − z_g [m]", (200, 60, 50))
    out.series("series/gap/reference", t, np.full(t.size, sim.reference), "gap reference [m]", (120, 120, 120))
    out.series("series/displacement/z_e", t, cols["z_e"], "z_e magnet [m]", (200, 60, 50))
    out.series("series/displacement/z_g", t, cols["z_g"], "z_g beam at a [m]", (120, 120, 120))
    out.series("series/displacement/z_e_ref", t, np.full(t.size, sim.z_e_ref), "z_e reference [m]", (230, 150, 140))
    out.series("series/current/i", t, cols["current"], "i coil current [A]", (200, 60, 50))
    out.series("series/force/F_e", t, cols["force"], "F_e magnet force [N]", (70, 110, 190))
    if sim.voltage is not None:
        out.series("series/voltage/u", t, sim.voltage, "u coil voltage [V]", (120, 60, 160))

    tf, zm, zg = _frames(t, z_mag, cols["z_g"])
    log_scene(out, tf, z_c=zm, z_f=zm, z_e=zm, z_g=zg, a=a, exaggeration=ex, span=float(params.span))
    log_parameters(out, params)
    out.text("info/notes", guideway_notes(sim, ex))
    return ex


def _frames(t: np.ndarray, z_mag: np.ndarray, z_g: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """3D frame times on a uniform grid (:data:`GUIDEWAY_FPS`, at most :data:`MAX_FRAMES`) and the
    magnet and beam displacements there, interpolated over the finite samples."""
    finite = np.isfinite(z_mag) & np.isfinite(z_g)
    tt = t[finite] if finite.any() else t
    n = max(2, min(int(round((float(tt[-1]) - float(tt[0])) * GUIDEWAY_FPS)) + 1, MAX_FRAMES))
    tf = np.linspace(float(tt[0]), float(tt[-1]), n)
    if not finite.any():
        return tf, np.zeros(n), np.zeros(n)
    return tf, np.interp(tf, t[finite], z_mag[finite]), np.interp(tf, t[finite], z_g[finite])


def guideway_blueprint(root: str = "") -> rrb.Blueprint:
    """Time series on the left; the 3D view, notes and parameters on the right.

    ``root`` is the entity path prefix the writer logged under (``""``: the recording's root).
    """
    r = root_path(root)
    left = rrb.Vertical(
        rrb.TimeSeriesView(origin=f"{r}/series/gap", name="air gap z [m]"),
        rrb.TimeSeriesView(origin=f"{r}/series/displacement", name="magnet z_e and beam z_g [m]"),
        rrb.TimeSeriesView(origin=f"{r}/series/current", name="coil current i [A]"),
        rrb.TimeSeriesView(origin=f"{r}/series/force", name="magnet force F_e [N]"),
    )
    right = rrb.Vertical(
        rrb.Spatial3DView(origin=f"{r}/world", name="3D (exaggerated)"),
        rrb.Tabs(
            rrb.TextDocumentView(origin=f"{r}/info/notes", name="notes"),
            rrb.TextDocumentView(origin=f"{r}/info/parameters", name="parameters"),
        ),
        row_shares=[3, 2],
    )
    return rrb.Blueprint(rrb.Horizontal(left, right), rrb.TimePanel(timeline="t"), collapse_panels=False)


def _or_na(v: float | None) -> str:
    return "n/a" if v is None else fmt(v)


def guideway_notes(sim: GuidewaySim, ex: float) -> str:
    """The Markdown notes: the run's settings, indices, ripple, settling and events."""
    t = np.asarray(sim.t, dtype=float)
    ind, rip = sim.indices, sim.ripple
    lines = [
        "# Study B: closed-loop simulation", "",
        f"- {t.size} samples over {t[0]:.6g}..{t[-1]:.6g} s, success: {sim.success}, stable: {sim.stable}",
        f"- scenario: {sim.scenario}",
        f"- current_source: {sim.current_source}",
        f"- coil_model: {sim.coil_model}",
        f"- K: {fmt(sim.K)}",
        f"- g0: {fmt(sim.g0)}",
        f"- reference: {fmt(sim.reference)}",
    ]
    if sim.message:
        lines.append(f"- {sim.message}")
    lines.append(f"- indices: α = {fmt(ind['alpha'])} m·s (gap), β = {fmt(ind['beta'])} m·s (magnet), "
                 f"γ = {fmt(ind['gamma'])} m·s (beam)")
    lines.append(f"- ripple: magnet {_or_na(rip['magnet'])} m, gap {_or_na(rip['gap'])} m, "
                 f"beam {_or_na(rip['beam'])} m")
    lines.append(f"- settling time: {_or_na(sim.settling_time)} s")
    lines += [f"- event `{ev['kind']}` at t = {fmt(ev['t'])} s: {ev['message']}" for ev in sim.events]
    lines.append(f"- 3D displacements exaggerated {ex:.4g}x; the vehicle section rides rigidly on the magnet")
    if not all(np.all(np.isfinite(np.asarray(getattr(sim, k), dtype=float))) for k in ("gap", "z_e", "z_g")):
        lines.append("- **warning:** the simulation holds non-finite values (it diverged)")
    return "\n".join(lines) + "\n"
