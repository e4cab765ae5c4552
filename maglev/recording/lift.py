"""The Study A writer: a periodic solution, its curve and a time integration.

:func:`write_lift` logs below any :class:`~maglev.recording.stream.Stream`
(the root of a file, or one run of a live session); :func:`lift_recording`
is the one-result file: the writer, the recording's name and its layout.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .. import geometry
from ..errors import ParameterError
from ..parameters import positive_number
from .curve2d import log_curve_2d
from .params import fmt, log_parameters
from .scene3d import log_scene
from .stream import MemoryRecording, Stream, root_path

if TYPE_CHECKING:
    from ..models.lift import LiftParams
    from ..studies.lift import Curve, LiftSimResult, PeriodicSolution

LIFT_APP_ID = "maglev-lift"
#: samples per period of the periodic solution (time series and 3D frames)
SAMPLES_PER_PERIOD = 100
MAX_PERIODS = 50

DOF_COLORS = {"z_c": (235, 160, 40), "z_f": (70, 110, 190), "s": (200, 60, 50)}
SIM_COLOR = (90, 90, 90)


def lift_recording(solution: PeriodicSolution, params: LiftParams, *, curve: Curve | None = None,
                   sim: LiftSimResult | None = None, periods: int = 3, exaggeration: float | None = None) -> bytes:
    """The ``.rrd`` bytes of a Study A result (one recording, with its name and layout).

    ``solution`` is sampled over ``periods`` periods (:data:`SAMPLES_PER_PERIOD`
    per period) for every DOF, the coil current and the magnet force, and the
    3D bodies replay it. ``curve`` adds the amplitude-frequency (or
    parameter-sweep) curve; ``sim`` adds the time integration on the same
    time line: the periodic solution is then placed on the last ``periods``
    whole forcing periods of the simulation, where the two should overlap.
    ``exaggeration`` multiplies the drawn displacements (``None``:
    :func:`maglev.geometry.auto_exaggeration`).
    """
    out = MemoryRecording(LIFT_APP_ID, lift_title(solution, params))
    out.blueprint(lift_blueprint(curve_timeline(curve.parameter) if curve is not None else None))
    write_lift(out.stream, solution, params, curve=curve, sim=sim, periods=periods, exaggeration=exaggeration)
    return out.bytes()


def lift_title(solution: PeriodicSolution, params: LiftParams) -> str:
    """The recording's name: the study and its main settings."""
    return f"Study A: f = {solution.f:g} Hz, kp = {fmt(params.kp)}, kd = {fmt(params.kd)}, C_L = {fmt(params.C_L)}"


def write_lift(out: Stream, solution: PeriodicSolution, params: LiftParams, *, curve: Curve | None = None,
               sim: LiftSimResult | None = None, periods: int = 3, exaggeration: float | None = None) -> float:
    """Log a Study A result below ``out`` (entities of ``docs/recordings.md``); returns the exaggeration used."""
    periods = check_periods(periods)
    f = positive_number(solution.f, "solution.f", "Hz")
    t_start = _start_time(sim, 1.0 / f, periods) if sim is not None else 0.0
    n = periods * SAMPLES_PER_PERIOD + 1
    t = t_start + np.linspace(0.0, periods / f, n)
    q = np.asarray(solution.displacement(t), dtype=float)
    if q.shape != (3, n):
        raise ParameterError(f"solution.displacement(t) must return shape (3, {n}), got {q.shape}")
    dofs = tuple(solution.dofs)
    sq = _sim_displacement(sim) if sim is not None else None
    ex = (positive_number(exaggeration, "exaggeration") if exaggeration is not None
          else geometry.auto_exaggeration([q] + ([sq] if sq is not None else [])))

    for k, name in enumerate(dofs):
        out.series(f"series/displacement/periodic/{name}", t, q[k], f"{name} periodic [m]", DOF_COLORS[name])
    out.series("series/current/periodic", t, np.asarray(solution.current(t), dtype=float).reshape(n),
               "I0 + i periodic [A]", (200, 60, 50))
    out.series("series/force/periodic", t, np.asarray(solution.magnet_force(t), dtype=float).reshape(n),
               "F periodic [N]", (70, 110, 190))
    if sim is not None:
        for k, name in enumerate(dofs):
            out.series(f"series/displacement/simulation/{name}", sim.t, sq[k], f"{name} simulation [m]", SIM_COLOR)
        out.series("series/current/simulation", sim.t, sim.current, "I0 + i simulation [A]", SIM_COLOR)
        out.series("series/force/simulation", sim.t, sim.force, "F simulation [N]", SIM_COLOR)

    # 3D: rigid guideway, the three bodies follow (z_c, z_f, s)
    log_scene(out, t, z_c=q[0], z_f=q[1], z_e=q[2], z_g=None, a=geometry.SPAN / 2, exaggeration=ex)
    if curve is not None:
        log_curve(out, curve, dofs)
        log_curve_2d(out, curve)
    log_parameters(out, params)
    out.text("info/notes", lift_notes(solution, curve, sim, ex, periods, t_start))
    return ex


def check_periods(periods: int) -> int:
    """``periods`` as an int in 1..:data:`MAX_PERIODS`, else :class:`ParameterError`."""
    if isinstance(periods, float) and periods.is_integer():
        periods = int(periods)
    if isinstance(periods, bool) or not isinstance(periods, (int, np.integer)):
        raise ParameterError(f"periods must be a whole number, not {periods!r}")
    if not 1 <= periods <= MAX_PERIODS:
        raise ParameterError(f"periods = {periods} is out of range: it must be 1..{MAX_PERIODS}")
    return int(periods)


def _start_time(sim: LiftSimResult, period: float, periods: int) -> float:
    """The start of the simulation's last ``periods`` whole forcing periods (0 if it is shorter)."""
    t = np.asarray(sim.t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ParameterError("sim.t must hold at least two time samples")
    whole = math.floor(t[-1] / period + 1e-9)
    return max(0.0, (whole - periods) * period)


def _sim_displacement(sim: LiftSimResult) -> np.ndarray:
    sq = np.asarray(sim.q, dtype=float)
    if sq.shape != (3, np.size(sim.t)):
        raise ParameterError(f"sim.q must have shape (3, {np.size(sim.t)}), got {sq.shape}")
    return sq


def curve_timeline(parameter: str) -> str:
    """The integer timeline of a curve's parameter: ``f_mHz`` or ``{parameter}_x1000``."""
    return "f_mHz" if parameter == "f" else f"{parameter}_x1000"


def log_curve(out: Stream, curve: Curve, dofs: tuple[str, ...]) -> None:
    """The curve over the continuation index ``point`` and over the parameter (x1000, integer)."""
    values = np.asarray(curve.values, dtype=float).reshape(-1)
    n = values.size
    if n == 0:
        return
    amp = np.asarray(curve.amplitude1, dtype=float).reshape(n, -1)
    a0 = np.asarray(curve.a0, dtype=float).reshape(n, -1)
    scaled = np.round(values * 1000.0)
    scaled = np.where(np.isfinite(scaled), scaled, 0).astype(np.int64)
    idx = [rr.TimeColumn("point", sequence=np.arange(n, dtype=np.int64)),
           rr.TimeColumn(curve_timeline(curve.parameter), sequence=scaled)]
    for k, name in enumerate(dofs):
        for group, arr, label in (("amplitude1", amp, "first-harmonic amplitude"), ("offset", a0, "offset a0")):
            path = f"curve/{group}/{name}"
            out.columns(path, idx, rr.Scalars.columns(scalars=arr[:, k]))
            style = rr.SeriesPoints(names=f"{name} {label} [m]", colors=[DOF_COLORS[name]], marker_sizes=[2.0])
            out.static(path, style)
    out.columns("curve/parameter", idx, rr.Scalars.columns(scalars=values))
    out.static("curve/parameter", rr.SeriesLines(names=f"{curve.parameter} [{curve.unit}]"))
    st = np.array([np.nan if v is None else float(bool(v)) for v in np.asarray(curve.stable, dtype=object).reshape(-1)])
    if st.size == n and np.isfinite(st).any():
        out.columns("curve/stable", idx, rr.Scalars.columns(scalars=st))
        out.static("curve/stable", rr.SeriesPoints(names="stable (1) / unstable (0)", marker_sizes=[2.0]))


def curve_view_name(timeline: str) -> str:
    """The 2D curve view's title: what is drawn against what."""
    x = "log10 f" if timeline == "f_mHz" else timeline.removesuffix("_x1000")
    return f"amplitude of z_f and s [mm] against {x} (pale: unstable)"


def lift_blueprint(timeline: str | None, root: str = "") -> rrb.Blueprint:
    """Time series on the left; the 3D view, the curve (if any), notes and parameters on the right.

    ``root`` is the entity path prefix the writer logged under (``""``: the recording's root).
    """
    r = root_path(root)
    runs = ("periodic", "simulation")
    left = rrb.Vertical(
        rrb.TimeSeriesView(origin=f"{r}/series/displacement", name="car body z_c [m]",
                           contents=[f"+ {r}/series/displacement/{k}/z_c" for k in runs]),
        rrb.TimeSeriesView(origin=f"{r}/series/displacement", name="magnet frame z_f and magnet s (gap change) [m]",
                           contents=[f"+ {r}/series/displacement/{k}/{d}" for k in runs for d in ("z_f", "s")]),
        rrb.TimeSeriesView(origin=f"{r}/series/current", name="coil current I0 + i [A]"),
        rrb.TimeSeriesView(origin=f"{r}/series/force", name="magnet force F [N]"),
    )
    tabs = [
        rrb.TextDocumentView(origin=f"{r}/info/notes", name="notes"),
        rrb.TextDocumentView(origin=f"{r}/info/parameters", name="parameters"),
    ]
    if timeline is not None:
        tabs[:0] = [
            rrb.Spatial2DView(origin=f"{r}/curve2d", name=curve_view_name(timeline)),
            rrb.TimeSeriesView(
                origin=f"{r}/curve/amplitude1", contents=[f"+ {r}/curve/amplitude1/s", f"+ {r}/curve/amplitude1/z_f"],
                name=f"curve numbers [m] (select the timeline {timeline})"),
        ]
    right = rrb.Vertical(rrb.Spatial3DView(origin=f"{r}/world", name="3D (exaggerated)"), rrb.Tabs(*tabs),
                         row_shares=[3, 2])
    return rrb.Blueprint(rrb.Horizontal(left, right), rrb.TimePanel(timeline="t"), collapse_panels=False)


def lift_notes(solution: PeriodicSolution, curve: Curve | None, sim: LiftSimResult | None,
               ex: float, periods: int, t_start: float) -> str:
    """The Markdown notes: the solution, its validity, the curve and the simulation."""
    stable = "not computed" if solution.stable is None else solution.stable
    lines = [
        "# Study A: periodic solution", "",
        f"- f = {fmt(solution.f)} Hz, force model `{solution.force}`, {solution.harmonics} harmonics, "
        f"converged: {solution.converged}, stable: {stable}",
    ]
    if solution.message:
        lines.append(f"- solver: {solution.message}")
    if not solution.converged:
        lines.append("- **warning:** the harmonic balance did not converge: the orbit shown is not a solution")
    lines.append(f"- shown over {periods} periods from t = {t_start:.6g} s, {SAMPLES_PER_PERIOD} samples per period")
    lines.append(f"- 3D displacements exaggerated {ex:.4g}x")
    lines += _validity_notes(solution)
    if curve is not None:
        lines += _curve_notes(curve)
    if sim is not None:
        lines += _sim_notes(sim, solution)
    return "\n".join(lines) + "\n"


def _validity_notes(solution: PeriodicSolution) -> list[str]:
    val = solution.validity
    lines = ["", "## Validity", ""]
    for label, v in (
        ("peak |s|/δ0", val.peak_gap_ratio),
        ("peak |i|/I0", val.peak_current_ratio),
        ("current I0 + i < 0 somewhere", val.current_reverses),
        ("max relative error of the truncated force vs exact", "n/a" if val.taylor_error is None else val.taylor_error),
        ("within the model's validity", val.ok),
    ):
        lines.append(f"- {label}: {fmt(v)}")
    lines += [f"- **warning:** {w}" for w in val.warnings]
    return lines


def _curve_notes(curve: Curve) -> list[str]:
    lines = ["", "## Curve", "",
             f"- {len(np.asarray(curve.values).reshape(-1))} points over `{curve.parameter}` [{curve.unit}], "
             f"complete: {curve.complete}, success: {curve.success}"]
    if curve.message:
        lines.append(f"- {curve.message}")
    lines += [f"- fold ({fd.kind}, {fd.direction}) at point {fd.index}, value {fmt(fd.value)}" for fd in curve.folds]
    return lines


def _sim_notes(sim: LiftSimResult, solution: PeriodicSolution) -> list[str]:
    t = np.asarray(sim.t, dtype=float)
    lines = ["", "## Time simulation", "",
             f"- {t.size} samples over {t[0]:.6g}..{t[-1]:.6g} s, success: {sim.success}, gap closed: {sim.gap_closed}"]
    if sim.message:
        lines.append(f"- {sim.message}")
    if abs(sim.f - float(solution.f)) > 1e-9 * float(solution.f):
        lines.append(f"- **warning:** the simulation ran at f = {sim.f:g} Hz, the periodic solution is at "
                     f"{fmt(solution.f)} Hz: the two do not overlap")
    if not np.all(np.isfinite(np.asarray(sim.q, dtype=float))):
        lines.append("- **warning:** the simulation holds non-finite values (it diverged)")
    return lines
