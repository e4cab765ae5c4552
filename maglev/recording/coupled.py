"""The Study C writer: the whole vehicle on the elastic guideway.

:func:`write_coupled` logs below any :class:`~maglev.recording.stream.Stream`
either a C1 time integration (one levitation unit at mid-span of one span,
the beam in its first mode) or a C2 travel run (the vehicle moving along
``n_spans`` spans, each drawn through its own midspan deflection);
:func:`coupled_recording` is the one-result file with its name and layout.

Entities (below the writer's prefix): ``series/displacement/{z_c,z_f,z_e,z_g}``
(``z_g``: the beam under the vehicle), ``series/gap/s``, ``series/current/i``,
``series/force/F``, for a travel run also ``series/position/x`` and
``series/midspan/span_{k}``; ``world/guideway/pier_{k}``,
``world/guideway/span_{k}`` (deck line strip, animated),
``world/vehicle/{car,frame_*,magnet_*}`` (boxes moved by ``Transform3D``),
``world/vehicle/springs``; ``info/notes`` and ``info/parameters``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .. import geometry
from ..errors import ParameterError
from ..parameters import positive_number
from .params import fmt, log_parameters
from .scene3d import SPRING_COLOR
from .stream import MemoryRecording, Stream, root_path, time_column

if TYPE_CHECKING:
    from ..models.coupled import CoupledParams
    from ..studies.coupled import CoupledSimResult, TravelResult

COUPLED_APP_ID = "maglev-coupled"
#: most 3D frames a recording holds (the series keep their full resolution)
MAX_FRAMES = 600
#: points of each span's drawn deck line
SPAN_POINTS = 21
BODY_COLORS = {"z_c": (90, 90, 100), "z_f": (70, 110, 190), "z_e": (200, 60, 50), "z_g": (120, 120, 120)}


def coupled_recording(params: CoupledParams, *, travel: TravelResult | None = None,
                      sim: CoupledSimResult | None = None, exaggeration: float | None = None) -> bytes:
    """The ``.rrd`` bytes of one Study C run: a ``travel`` run (C2) or a time integration ``sim`` (C1)."""
    what = f"travel at {travel.v * 3.6:.4g} km/h" if travel is not None else "time integration"
    out = MemoryRecording(COUPLED_APP_ID, f"Study C: {what}")
    out.blueprint(coupled_blueprint())
    write_coupled(out.stream, params, travel=travel, sim=sim, exaggeration=exaggeration)
    return out.bytes()


def _histories(params: CoupledParams, travel, sim) -> dict[str, np.ndarray]:
    """``t, x, z_c, z_f, z_e, z_g, s, i, F`` and ``midspan`` (spans, nt) of the run, SI, downward positive."""
    if (travel is None) == (sim is None):
        raise ParameterError("record either a travel run or a time integration (exactly one)")
    if travel is not None:
        t = np.asarray(travel.t, dtype=float)
        h = {"t": t, "x": np.asarray(travel.x, dtype=float), "z_c": travel.q[0], "z_f": travel.q[1],
             "z_e": travel.q[2], "z_g": travel.deflection, "midspan": np.atleast_2d(travel.midspan)}
        h.update(s=travel.gap, i=travel.current, F=travel.force)
    else:
        t = np.asarray(sim.t, dtype=float)
        q = {d: sim.q[j] for j, d in enumerate(sim.dofs)}
        zg = q.get("z_g", np.zeros(t.size))
        # the levitation point is at mid-span, where the first mode's deflection is z_g itself
        h = {"t": t, "x": np.full(t.size, params.span / 2), "z_c": q["z_c"], "z_f": q["z_f"], "z_e": q["z_e"],
             "z_g": zg, "midspan": zg[None, :], "s": sim.gap, "i": sim.current, "F": sim.force}
    if t.ndim != 1 or t.size < 2:
        raise ParameterError("the run must hold at least two time samples")
    return {k: np.asarray(v, dtype=float) for k, v in h.items()}


def write_coupled(out: Stream, params: CoupledParams, *, travel: TravelResult | None = None,
                  sim: CoupledSimResult | None = None, exaggeration: float | None = None) -> float:
    """Log a Study C run below ``out`` (entities in the module doc); returns the exaggeration used."""
    h = _histories(params, travel, sim)
    t = h["t"]
    ex = (positive_number(exaggeration, "exaggeration") if exaggeration is not None
          else geometry.auto_exaggeration([h["z_c"], h["z_f"], h["z_e"], h["z_g"]]))
    for d in ("z_c", "z_f", "z_e", "z_g"):
        label = "z_g beam under the vehicle [m]" if d == "z_g" else f"{d} [m]"
        out.series(f"series/displacement/{d}", t, h[d], label, BODY_COLORS[d])
    out.series("series/gap/s", t, h["s"], "gap change s = z_e − z_g [m]", (200, 60, 50))
    out.series("series/current/i", t, h["i"], "coil current I0 + i [A]", (200, 60, 50))
    out.series("series/force/F", t, h["F"], "magnet force F0 + dF [N]", (70, 110, 190))
    if travel is not None:
        out.series("series/position/x", t, h["x"], "vehicle position x [m]", (90, 90, 100))
        for k, w in enumerate(h["midspan"]):
            out.series(f"series/midspan/span_{k + 1}", t, w, f"midspan deflection, span {k + 1} [m]")
    n_spans = h["midspan"].shape[0]
    idx = np.unique(np.linspace(0, t.size - 1, min(t.size, MAX_FRAMES)).round().astype(int))
    _log_guideway(out, t[idx], h["midspan"][:, idx], params.span, ex)
    _log_vehicle(out, {k: v[idx] for k, v in h.items() if k != "midspan"}, ex)
    log_parameters(out, params)
    out.text("info/notes", coupled_notes(travel if travel is not None else sim, n_spans, ex, travel is not None))
    return ex


def span_line(k: int, w_mid: float, span: float, ex: float) -> np.ndarray:
    """Points (SPAN_POINTS, 3) of span ``k``'s deck line bent in ``sin(pi x / L)`` through its midspan ``w_mid``."""
    xi = np.linspace(0.0, 1.0, SPAN_POINTS)
    z = geometry.BEAM_TOP - ex * w_mid * np.sin(np.pi * xi)
    return np.column_stack([(k + xi) * span, np.zeros(SPAN_POINTS), z])


def _log_guideway(out: Stream, tf: np.ndarray, midspan: np.ndarray, span: float, ex: float) -> None:
    idx = [time_column(tf)]
    p = geometry.piers(span)[0]
    for k in range(midspan.shape[0] + 1):
        center = (k * span, p.center[1], p.center[2])
        out.static(f"world/guideway/pier_{k}", rr.Boxes3D(half_sizes=[p.half_size], centers=[center],
                                                          colors=[p.color], fill_mode="solid"))
    out.static("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP)
    for k, w in enumerate(midspan):
        strips = [span_line(k, float(wj), span, ex) for wj in w]
        out.columns(f"world/guideway/span_{k + 1}", idx, rr.LineStrips3D.columns(strips=strips))
        out.static(f"world/guideway/span_{k + 1}",
                   rr.LineStrips3D.from_fields(colors=[geometry.BEAM_COLOR], radii=[0.25]))


def _log_vehicle(out: Stream, h: dict[str, np.ndarray], ex: float) -> None:
    """The bodies at rest at ``x = 0``, moved along the guideway and up/down by animated translations."""
    idx = [time_column(h["t"])]
    rest = geometry.bodies(a=0.0, exaggeration=ex)
    frames = [geometry.bodies(z_c=h["z_c"][j], z_f=h["z_f"][j], z_e=h["z_e"][j], z_g=h["z_g"][j],
                              a=float(h["x"][j]), exaggeration=ex) for j in range(h["t"].size)]
    for name, box in rest.items():
        out.static(f"world/vehicle/{name}", rr.Boxes3D(half_sizes=[box.half_size], centers=[box.center],
                                                       colors=[box.color], fill_mode="solid"))
        c0 = np.asarray(box.center)
        offs = np.array([np.asarray(fr[name].center) - c0 for fr in frames])
        out.columns(f"world/vehicle/{name}", idx, rr.Transform3D.columns(translation=offs))
    lines = [[pts for _, pts in geometry.suspension_lines(fr)] for fr in frames]
    per_frame = len(lines[0])
    strips = [s for fr in lines for s in fr]
    cols = rr.LineStrips3D.columns(strips=strips).partition([per_frame] * len(frames))
    out.columns("world/vehicle/springs", idx, cols)
    out.static("world/vehicle/springs", rr.LineStrips3D.from_fields(colors=[SPRING_COLOR], radii=[0.02]))


def coupled_blueprint(root: str = "") -> rrb.Blueprint:
    """Time series on the left; the 3D view, notes and parameters on the right (``root``: the writer's prefix)."""
    r = root_path(root)
    left = rrb.Vertical(
        rrb.TimeSeriesView(origin=f"{r}/series/displacement", name="bodies and beam under the vehicle [m]"),
        rrb.TimeSeriesView(origin=f"{r}/series/gap", name="gap change s [m]"),
        rrb.TimeSeriesView(origin=f"{r}/series/midspan", name="midspan deflections [m]"),
        rrb.TimeSeriesView(origin=f"{r}/series/current", name="coil current [A]"),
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


def coupled_notes(result, n_spans: int, ex: float, is_travel: bool) -> str:
    """The Markdown notes: what was run, its status and how the picture is drawn."""
    t = np.asarray(result.t, dtype=float)
    lines = ["# Study C: " + ("travel over the multi-span guideway" if is_travel else "time integration (C1)"), "",
             f"- status: `{result.status.value}` ({result.message})",
             f"- {t.size} samples over {t[0]:.6g}..{t[-1]:.6g} s"]
    if is_travel:
        lines += [f"- speed: {result.v * 3.6:.4g} km/h over {n_spans} spans",
                  f"- largest gap change {fmt(result.max_gap)} m, beam under the vehicle {fmt(result.max_deflection)}"
                  f" m, midspan {fmt(result.max_midspan)} m (static sag {fmt(result.static_sag)} m)"]
    else:
        lines.append(f"- lift frequency: {result.f:.4g} Hz; the unit sits at mid-span of one span")
    lines.append(f"- 3D displacements exaggerated {ex:.4g}x; each span is drawn in the shape sin(pi x / L) "
                 "through its computed midspan deflection (the higher modes are in the series, not the picture)")
    return "\n".join(lines) + "\n"
