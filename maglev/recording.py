"""Rerun recordings (``.rrd``) of study results.

:func:`lift_recording` turns a Study A periodic solution (optionally with its
amplitude-frequency curve and a time simulation) into the bytes of a rerun
recording; :func:`guideway_recording` does the same for a Study B simulation.
:func:`save_recording` writes those bytes to a file and :func:`read_recording`
reads any ``.rrd`` back into numpy arrays with rerun's own reader.

Every call builds its own private :class:`rerun.RecordingStream` (never the
global one) and logs with explicit time columns (``send_columns``), so it is
safe to call from several threads at once. The entity layout is documented in
``docs/recordings.md``; the 3D picture comes from :mod:`maglev.geometry`, the
same one the dashboard draws.

Units are SI throughout (m, s, A, N, Hz); displacements are positive
**downward**, as in the papers. The 3D world is z-up and its displacements are
multiplied by ``exaggeration``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tempfile
import uuid
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from . import geometry
from .errors import ParameterError
from .parameters import positive_number

LIFT_APP_ID = "maglev-lift"
GUIDEWAY_APP_ID = "maglev-guideway"

#: samples per period of the periodic solution (time series and 3D frames)
SAMPLES_PER_PERIOD = 100
#: frame rate of the Study B 3D animation (frames per simulated second)
GUIDEWAY_FPS = 100.0
#: most 3D frames a recording holds (the series keep their full resolution)
MAX_FRAMES = 2000
#: an automatic exaggeration draws the largest displacement this large (m)
AUTO_DRAWN_DISPLACEMENT = 0.25
MAX_PERIODS = 50

DOF_COLORS = {
    "z_c": (235, 160, 40),
    "z_f": (70, 110, 190),
    "s": (200, 60, 50),
    "z_e": (200, 60, 50),
    "z_g": (120, 120, 120),
}

# units of the derived values of both studies (LiftDerived, GuidewayDerived)
DERIVED_UNITS = {
    "weight": "N",
    "G": "N·m²/A²",
    "I0": "A",
    "F_L0": "N",
    "F0": "N",
    "k1": "N/A",
    "k2": "N/A²",
    "k3": "N/(A²·m)",
    "kp_min": "A/m",
    "i0": "A",
    "Kz": "N/m",
    "Ki": "N/A",
    "L0": "H",
    "static_deflection": "m",
    "m_g": "kg",
}
MU_UNITS = ("N/m", "N·s/m", "N/m²", "N·s/m²", "N·s²/m²", "N/m³", "N·s/m³", "N·s²/m³")


# --------------------------------------------------------------------------- public API


def lift_recording(
    solution: Any,
    params: Any,
    *,
    curve: Any = None,
    sim: Any = None,
    periods: int = 3,
    exaggeration: float | None = None,
) -> bytes:
    """The ``.rrd`` bytes of a Study A result.

    ``solution`` is a :class:`~maglev.studies.lift.PeriodicSolution`; it is
    sampled over ``periods`` periods (:data:`SAMPLES_PER_PERIOD` per period)
    for every DOF, the coil current and the magnet force, and the 3D bodies
    replay it. ``curve`` (a :class:`~maglev.studies.lift.Curve`) adds the
    amplitude-frequency (or parameter-sweep) curve; ``sim`` (a
    :class:`~maglev.studies.lift.LiftSimResult`) adds the time integration,
    on the same time line: the periodic solution is then placed on the last
    ``periods`` whole forcing periods of the simulation, where the two should
    overlap. ``exaggeration`` multiplies the drawn displacements (``None``:
    chosen so that the largest one is drawn about 0.25 m).
    """
    _require(solution, ("f", "displacement", "current", "magnet_force"), "solution", "PeriodicSolution")
    _require(params, ("info",), "params", "LiftParams")
    if sim is not None:
        _require(sim, ("t", "q", "current", "force"), "sim", "LiftSimResult")
    if curve is not None:
        _require(curve, ("values", "amplitude1"), "curve", "Curve")
    periods = _check_periods(periods)
    f = positive_number(getattr(solution, "f"), "solution.f", "Hz")
    period = 1.0 / f

    t_start = 0.0
    sim_t = None
    if sim is not None:
        sim_t = np.asarray(sim.t, dtype=float)
        if sim_t.ndim != 1 or sim_t.size < 2:
            raise ParameterError("sim.t must hold at least two time samples")
        whole = math.floor(sim_t[-1] / period + 1e-9)
        t_start = max(0.0, (whole - periods) * period)
    n = periods * SAMPLES_PER_PERIOD + 1
    t = t_start + np.linspace(0.0, periods * period, n)
    q = np.asarray(solution.displacement(t), dtype=float)
    if q.shape != (3, n):
        raise ParameterError(f"solution.displacement(t) must return shape (3, {n}), got {q.shape}")
    current = np.asarray(solution.current(t), dtype=float).reshape(n)
    force = np.asarray(solution.magnet_force(t), dtype=float).reshape(n)
    dofs = tuple(getattr(solution, "dofs", ("z_c", "z_f", "s")))

    ex = _exaggeration(exaggeration, [q] + ([np.asarray(sim.q, dtype=float)] if sim is not None else []))

    import rerun as rr

    rec, stream = _new_stream(LIFT_APP_ID)
    rec.send_recording_name(f"Study A: f = {f:g} Hz{_gains(params, ('kp', 'kd', 'C_L'))}")
    curve_timeline = _curve_timeline(str(getattr(curve, "parameter", "f"))) if curve is not None else None
    rec.send_blueprint(_lift_blueprint(curve_timeline), make_active=True, make_default=True)

    # time series of the periodic solution
    for k, name in enumerate(dofs):
        _series(rec, f"series/displacement/periodic/{name}", t, q[k], f"{name} periodic [m]", DOF_COLORS.get(name))
    _series(rec, "series/current/periodic", t, current, "I0 + i periodic [A]", (200, 60, 50))
    _series(rec, "series/force/periodic", t, force, "F periodic [N]", (70, 110, 190))

    # the time simulation on the same time line
    if sim is not None:
        sq = np.asarray(sim.q, dtype=float)
        if sq.shape != (3, sim_t.size):
            raise ParameterError(f"sim.q must have shape (3, {sim_t.size}), got {sq.shape}")
        for k, name in enumerate(dofs):
            _series(rec, f"series/displacement/simulation/{name}", sim_t, sq[k], f"{name} simulation [m]", (90, 90, 90))
        _series(rec, "series/current/simulation", sim_t, np.asarray(sim.current, dtype=float), "I0 + i simulation [A]", (90, 90, 90))
        _series(rec, "series/force/simulation", sim_t, np.asarray(sim.force, dtype=float), "F simulation [N]", (90, 90, 90))

    # 3D: rigid guideway, the three bodies follow (z_c, z_f, s)
    a = geometry.SPAN / 2
    rest = geometry.bodies(a=a, exaggeration=ex)
    frames = [geometry.bodies(z_c=q[0, j], z_f=q[1, j], z_e=q[2, j], z_g=0.0, a=a, exaggeration=ex) for j in range(n)]
    _log_world_static(rec, rest)
    _log_beam(rec, np.zeros(1), a, ex, times=None)
    _log_bodies(rec, t, rest, frames)

    if curve is not None:
        _log_curve(rec, curve, dofs)

    info = _params_markdown(params)
    rec.log("info/parameters", rr.TextDocument(info, media_type=rr.MediaType.MARKDOWN), static=True)
    rec.log("info/parameters_json", rr.TextDocument(_params_json(params), media_type=rr.MediaType.TEXT), static=True)
    notes = _lift_notes(solution, curve, sim, ex, periods, t_start)
    rec.log("info/notes", rr.TextDocument(notes, media_type=rr.MediaType.MARKDOWN), static=True)
    return _finish(rec, stream)


def guideway_recording(sim: Any, params: Any, *, exaggeration: float | None = None) -> bytes:
    """The ``.rrd`` bytes of a Study B simulation (:class:`~maglev.studies.guideway.GuidewaySim`).

    Time series of the air gap (with its reference ``z0``), the magnet and
    beam displacements, the coil current and the magnet force at full
    resolution; the 3D bodies and the deflected beam (first bending mode)
    replay the run at :data:`GUIDEWAY_FPS` frames per simulated second. The
    vehicle section rides rigidly on the magnet (Study B has one mass).
    ``exaggeration`` multiplies the drawn displacements (``None``: chosen so
    that the largest one is drawn about 0.25 m).
    """
    _require(sim, ("t", "gap", "z_e", "z_g", "current", "force"), "sim", "GuidewaySim")
    _require(params, ("info",), "params", "GuidewayParams")
    t = np.asarray(sim.t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ParameterError("sim.t must hold at least two time samples")
    cols = {}
    for name in ("gap", "z_e", "z_g", "current", "force"):
        v = np.asarray(getattr(sim, name), dtype=float)
        if v.shape != t.shape:
            raise ParameterError(f"sim.{name} must have the shape of sim.t {t.shape}, got {v.shape}")
        cols[name] = v
    z0 = float(getattr(params, "z0", geometry.NOMINAL_GAP))
    a = float(getattr(params, "a", geometry.SPAN / 2))
    span = float(getattr(params, "span", geometry.SPAN))
    a = min(max(a, 0.0), span)
    # magnet displacement about its nominal place z0 below the unloaded beam
    z_mag = cols["z_e"] - z0
    ex = _exaggeration(exaggeration, [cols["z_g"], z_mag])

    import rerun as rr

    rec, stream = _new_stream(GUIDEWAY_APP_ID)
    K = _get(sim, "K")
    gains = "" if K is None else ", K = " + _fmt(K)
    rec.send_recording_name(f"Study B: {_get(sim, 'scenario', 'simulation')}{gains}")
    rec.send_blueprint(_guideway_blueprint(), make_active=True, make_default=True)

    _series(rec, "series/gap/gap", t, cols["gap"], "gap z = z_e − z_g [m]", (200, 60, 50))
    reference = _positive_or(_get(sim, "reference"), z0)
    _series(rec, "series/gap/reference", t, np.full(t.size, reference), "gap reference [m]", (120, 120, 120))
    _series(rec, "series/displacement/z_e", t, cols["z_e"], "z_e magnet [m]", DOF_COLORS["z_e"])
    _series(rec, "series/displacement/z_g", t, cols["z_g"], "z_g beam at a [m]", DOF_COLORS["z_g"])
    z_e_ref = _positive_or(_get(sim, "z_e_ref"), None)
    if z_e_ref is not None:
        _series(rec, "series/displacement/z_e_ref", t, np.full(t.size, z_e_ref), "z_e reference [m]", (230, 150, 140))
    _series(rec, "series/current/i", t, cols["current"], "i coil current [A]", (200, 60, 50))
    _series(rec, "series/force/F_e", t, cols["force"], "F_e magnet force [N]", (70, 110, 190))
    voltage = _get(sim, "voltage")
    if voltage is not None and np.shape(voltage) == t.shape:
        _series(rec, "series/voltage/u", t, np.asarray(voltage, dtype=float), "u coil voltage [V]", (120, 60, 160))

    # 3D frames on a uniform grid
    finite = np.isfinite(z_mag) & np.isfinite(cols["z_g"])
    tf = _frame_times(t[finite] if finite.any() else t)
    zm = np.interp(tf, t[finite], z_mag[finite]) if finite.any() else np.zeros_like(tf)
    zg = np.interp(tf, t[finite], cols["z_g"][finite]) if finite.any() else np.zeros_like(tf)
    rest = geometry.bodies(a=a, exaggeration=ex)
    frames = [geometry.bodies(z_c=zm[j], z_f=zm[j], z_e=zm[j], z_g=zg[j], a=a, exaggeration=ex) for j in range(tf.size)]
    _log_world_static(rec, rest, span=span)
    _log_beam(rec, zg, a, ex, times=tf, span=span)
    _log_bodies(rec, tf, rest, frames)

    rec.log("info/parameters", rr.TextDocument(_params_markdown(params), media_type=rr.MediaType.MARKDOWN), static=True)
    rec.log("info/parameters_json", rr.TextDocument(_params_json(params), media_type=rr.MediaType.TEXT), static=True)
    rec.log("info/notes", rr.TextDocument(_guideway_notes(sim, ex), media_type=rr.MediaType.MARKDOWN), static=True)
    return _finish(rec, stream)


def save_recording(data: bytes, path: str | Path) -> Path:
    """Write ``.rrd`` bytes to ``path`` (parent folders must exist); returns the path."""
    if not isinstance(data, (bytes, bytearray)) or not bytes(data[:4]) == b"RRF2":
        raise ParameterError("save_recording expects the bytes of a rerun recording (starting with RRF2)")
    p = Path(path)
    if p.is_dir():
        raise ParameterError(f"{str(p)!r} is a folder, not a file name")
    if not p.parent.exists():
        raise ParameterError(f"folder {str(p.parent)!r} does not exist")
    p.write_bytes(bytes(data))
    return p


@dataclasses.dataclass
class EntityData:
    """What one entity holds in a recording, read back as numpy arrays.

    ``times`` maps each timeline name to its values (seconds for duration
    timelines, integers for sequences); ``components`` maps a component
    column name such as ``"Scalars:scalars"`` to one entry per row (a float
    array of shape (rows,) for single scalars, else a list of per-row arrays).
    ``static`` holds the static components the same way, with their last value.
    """

    path: str
    times: dict[str, np.ndarray]
    components: dict[str, Any]
    static: dict[str, Any]

    @property
    def rows(self) -> int:
        return max((len(v) for v in self.components.values()), default=0)

    def scalars(self) -> np.ndarray:
        """The logged scalar values (``Scalars:scalars``) as a float array."""
        return np.asarray(self.components["Scalars:scalars"], dtype=float)


def read_recording(source: str | Path | bytes) -> dict[str, EntityData]:
    """Read a recording (a path or ``.rrd`` bytes) back with :class:`rerun.chunk.RrdReader`.

    Returns one :class:`EntityData` per entity path (``"/series/gap/gap"``,
    ...), rows sorted by the timeline ``t`` (or ``point``, else the first by
    name). Only the recording store is read (the blueprint is a separate store
    in the same file).
    """
    from rerun.chunk import RrdReader

    tmp = None
    if isinstance(source, (bytes, bytearray)):
        fd, tmp = tempfile.mkstemp(suffix=".rrd")
        with os.fdopen(fd, "wb") as fh:
            fh.write(bytes(source))
        path = tmp
    else:
        path = str(source)
        if not Path(path).is_file():
            raise ParameterError(f"recording {path!r} does not exist")
    try:
        try:
            chunks = list(RrdReader(path).stream().to_chunks())
        except Exception as exc:  # rerun raises its own error types
            raise ParameterError(f"cannot read recording {str(source)[:80]!r}: {exc}") from None
    finally:
        if tmp is not None:
            os.unlink(tmp)
    temporal: dict[str, list] = {}
    static: dict[str, dict[str, Any]] = {}
    for ch in chunks:
        rb = ch.to_record_batch()
        names = [n for n in rb.schema.names if n != "rerun.controls.RowId"]
        timelines = [n for n in names if ":" not in n]
        comps = [n for n in names if ":" in n]
        ent = str(ch.entity_path)
        if not timelines:
            st = static.setdefault(ent, {})
            for c in comps:
                st[c] = _arrow_rows(rb.column(c))[-1]
            continue
        temporal.setdefault(ent, []).append(
            ({tl: _arrow_times(rb.column(tl)) for tl in timelines}, {c: _arrow_rows(rb.column(c)) for c in comps})
        )
    out: dict[str, EntityData] = {}
    for ent in sorted(set(temporal) | set(static)):
        times: dict[str, list] = {}
        comps: dict[str, list] = {}
        for tl_map, comp_map in temporal.get(ent, []):
            for k, v in tl_map.items():
                times.setdefault(k, []).append(v)
            for k, v in comp_map.items():
                comps.setdefault(k, []).append(v)
        tarr = {k: np.concatenate(v) for k, v in times.items()}
        carr: dict[str, Any] = {k: [x for part in v for x in part] for k, v in comps.items()}
        if tarr:
            first = next((k for k in ("t", "point") if k in tarr), sorted(tarr)[0])
            order = np.argsort(tarr[first], kind="stable")
            tarr = {k: v[order] for k, v in tarr.items()}
            carr = {k: [v[i] for i in order] if len(v) == len(order) else v for k, v in carr.items()}
        for k, v in list(carr.items()):
            if v and all(isinstance(x, np.ndarray) and x.shape == (1,) for x in v):
                carr[k] = np.array([x[0] for x in v])
        out[ent] = EntityData(ent, tarr, carr, static.get(ent, {}))
    return out


# --------------------------------------------------------------------------- helpers


def _require(obj: Any, attrs: Iterable[str], what: str, kind: str) -> None:
    missing = [a for a in attrs if not hasattr(obj, a)]
    if obj is None or missing:
        raise ParameterError(f"{what} must be a {kind} (missing {', '.join(missing) or 'value'})")


def _check_periods(periods: Any) -> int:
    if isinstance(periods, bool) or not isinstance(periods, (int, np.integer)):
        if isinstance(periods, float) and periods.is_integer():
            periods = int(periods)
        else:
            raise ParameterError(f"periods must be a whole number, not {periods!r}")
    if not 1 <= periods <= MAX_PERIODS:
        raise ParameterError(f"periods = {periods} is out of range: it must be 1..{MAX_PERIODS}")
    return int(periods)


def _gains(params: Any, names: tuple[str, ...]) -> str:
    parts = [f"{n} = {_fmt(getattr(params, n))}" for n in names if hasattr(params, n)]
    return (", " + ", ".join(parts)) if parts else ""


def _positive_or(v: Any, default: Any) -> Any:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return default
    return x if math.isfinite(x) and x > 0 else default


def _exaggeration(exaggeration: float | None, arrays: list[np.ndarray]) -> float:
    if exaggeration is not None:
        return positive_number(exaggeration, "exaggeration")
    peak = 0.0
    for arr in arrays:
        a = np.asarray(arr, dtype=float)
        a = a[np.isfinite(a)]
        if a.size:
            peak = max(peak, float(np.max(np.abs(a))))
    if peak <= 0:
        return 1.0
    return float(np.clip(AUTO_DRAWN_DISPLACEMENT / peak, 1.0, 1000.0))


def _new_stream(app_id: str):
    import rerun as rr

    rec = rr.RecordingStream(app_id, recording_id=uuid.uuid4(), send_properties=False)
    return rec, rec.binary_stream()


def _finish(rec, stream) -> bytes:
    data = stream.read(flush=True)
    if data is None:  # pragma: no cover - rerun returns bytes after a flush
        data = b""
    return bytes(data)


def _tcol(name: str, t: np.ndarray):
    import rerun as rr

    return rr.TimeColumn(name, duration=np.asarray(t, dtype=float))


def _series(rec, path: str, t: np.ndarray, y: np.ndarray, label: str, color) -> None:
    import rerun as rr

    y = np.asarray(y, dtype=float)
    if y.shape != np.shape(t):
        raise ParameterError(f"{path}: {y.size} values for {np.size(t)} time samples")
    rec.send_columns(path, indexes=[_tcol("t", t)], columns=rr.Scalars.columns(scalars=y))
    style = rr.SeriesLines(names=label, colors=[color]) if color else rr.SeriesLines(names=label)
    rec.log(path, style, static=True)


def _frame_times(t: np.ndarray) -> np.ndarray:
    t0, t1 = float(t[0]), float(t[-1])
    n = int(round((t1 - t0) * GUIDEWAY_FPS)) + 1
    n = max(2, min(n, MAX_FRAMES))
    return np.linspace(t0, t1, n)


def _log_world_static(rec, rest: Mapping[str, geometry.Box], span: float = geometry.SPAN) -> None:
    import rerun as rr

    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for p in geometry.piers(span):
        rec.log(
            f"world/guideway/{p.name}",
            rr.Boxes3D(half_sizes=[p.half_size], centers=[p.center], colors=[p.color], fill_mode="solid"),
            static=True,
        )
    for name, box in rest.items():
        # boxes sit at their rest place; the animated Transform3D carries the displacement
        rec.log(
            f"world/vehicle/{name}",
            rr.Boxes3D(half_sizes=[box.half_size], centers=[box.center], colors=[box.color], fill_mode="solid"),
            static=True,
        )


BEAM_SEGMENTS = 25  # boxes along the span per layer (deck and web)
DECK_DEPTH = geometry.BEAM_DEPTH * 0.35  # the deck reaches down to the magnets' reaction rail
WEB_HALF_WIDTH = 0.65  # m, assumed (as app/scene.py): the web is narrower so magnets and frames fit under the deck
BEAM_COLOR = (176, 182, 190)


def _beam_boxes(z_g: float, a: float, ex: float, span: float) -> np.ndarray:
    """Centres (2 * BEAM_SEGMENTS, 3) of the deck and web boxes of the beam bent in its first mode."""
    x = (np.arange(BEAM_SEGMENTS) + 0.5) * span / BEAM_SEGMENTS
    top = geometry.BEAM_TOP - ex * geometry.beam_deflection(x, z_g, a, span)
    deck = np.column_stack([x, np.zeros_like(x), top - DECK_DEPTH / 2])
    web_h = geometry.BEAM_DEPTH - DECK_DEPTH
    web = np.column_stack([x, np.zeros_like(x), top - DECK_DEPTH - web_h / 2])
    return np.vstack([deck, web])


def _beam_half_sizes(span: float) -> np.ndarray:
    hx = span / BEAM_SEGMENTS / 2
    deck = np.tile([hx, geometry.BEAM_WIDTH / 2, DECK_DEPTH / 2], (BEAM_SEGMENTS, 1))
    web = np.tile([hx, WEB_HALF_WIDTH, (geometry.BEAM_DEPTH - DECK_DEPTH) / 2], (BEAM_SEGMENTS, 1))
    return np.vstack([deck, web])


def _log_beam(rec, z_g: np.ndarray, a: float, ex: float, *, times: np.ndarray | None, span: float = geometry.SPAN) -> None:
    """The beam: solid deck and web boxes (``world/guideway/beam``) and its top centre line (``beam_line``)."""
    import rerun as rr

    halves = _beam_half_sizes(span)
    style = dict(half_sizes=halves, colors=[BEAM_COLOR], fill_mode="solid")
    if times is None:
        rec.log("world/guideway/beam", rr.Boxes3D(centers=_beam_boxes(0.0, a, ex, span), **style), static=True)
        rec.log("world/guideway/beam_line", rr.LineStrips3D([geometry.beam_centerline(0.0, a, ex, span=span)],
                                                            colors=[(90, 90, 100)]), static=True)
        return
    idx = [_tcol("t", times)]
    centers = np.vstack([_beam_boxes(float(zg), a, ex, span) for zg in z_g])
    cols = rr.Boxes3D.columns(centers=centers).partition([2 * BEAM_SEGMENTS] * len(times))
    rec.send_columns("world/guideway/beam", indexes=idx, columns=cols)
    rec.log("world/guideway/beam", rr.Boxes3D.from_fields(**style), static=True)
    lines = [geometry.beam_centerline(float(zg), a, ex, span=span) for zg in z_g]
    rec.send_columns("world/guideway/beam_line", indexes=idx, columns=rr.LineStrips3D.columns(strips=lines))
    rec.log("world/guideway/beam_line", rr.LineStrips3D.from_fields(colors=[(90, 90, 100)]), static=True)


def _log_bodies(rec, times: np.ndarray, rest: Mapping[str, geometry.Box], frames: list[Mapping[str, geometry.Box]]) -> None:
    import rerun as rr

    idx = [_tcol("t", times)]
    for name, box in rest.items():
        c0 = np.asarray(box.center)
        offs = np.array([np.asarray(fr[name].center) - c0 for fr in frames])
        rec.send_columns(f"world/vehicle/{name}", indexes=idx, columns=rr.Transform3D.columns(translation=offs))
    strips = _spring_frames(rest, frames)
    per_frame = strips.shape[1]
    strips = strips.reshape(-1, strips.shape[2], 3)
    cols = rr.LineStrips3D.columns(strips=strips).partition([per_frame] * len(frames))
    rec.send_columns("world/vehicle/springs", indexes=idx, columns=cols)
    rec.log("world/vehicle/springs", rr.LineStrips3D.from_fields(colors=[(60, 60, 60)], radii=[0.02]), static=True)


def _spring_frames(rest: Mapping[str, geometry.Box], frames: list[Mapping[str, geometry.Box]]) -> np.ndarray:
    """The springs of :func:`geometry.suspension_lines` for every frame, shape (frames, springs, points, 3).

    The spring polylines are affine in the bodies' vertical positions (a
    zig-zag between two faces), so they are the rest springs plus each body's
    vertical offset times the springs' derivative with respect to it, computed
    once from the geometry itself by moving that body by 1 m.
    """
    def lines(boxes):
        return np.array([pts for _, pts in geometry.suspension_lines(boxes)], dtype=float)

    base = lines(rest)
    out = np.broadcast_to(base, (len(frames),) + base.shape).copy()
    for name, box in rest.items():
        moved = dict(rest)
        moved[name] = dataclasses.replace(box, center=(box.center[0], box.center[1], box.center[2] + 1.0))
        d = lines(moved) - base
        if not np.any(d):
            continue
        off = np.array([fr[name].center[2] - box.center[2] for fr in frames])
        out += off[:, None, None, None] * d[None]
    return out


def _curve_timeline(parameter: str) -> str:
    return "f_mHz" if parameter == "f" else f"{parameter}_x1000"


def _log_curve(rec, curve: Any, dofs: tuple[str, ...]) -> None:
    """The curve over the continuation index ``point`` and over the parameter (x1000, integer)."""
    import rerun as rr

    values = np.asarray(curve.values, dtype=float).reshape(-1)
    n = values.size
    if n == 0:
        return
    amp = np.asarray(curve.amplitude1, dtype=float).reshape(n, -1)
    a0 = np.asarray(getattr(curve, "a0", np.full((n, len(dofs)), np.nan)), dtype=float).reshape(n, -1)
    parameter = str(getattr(curve, "parameter", "f"))
    unit = str(getattr(curve, "unit", "Hz" if parameter == "f" else ""))
    seq = np.arange(n, dtype=np.int64)
    scaled = np.round(values * 1000.0)
    scaled = np.where(np.isfinite(scaled), scaled, 0).astype(np.int64)
    idx = [rr.TimeColumn("point", sequence=seq), rr.TimeColumn(_curve_timeline(parameter), sequence=scaled)]
    for k, name in enumerate(dofs):
        for group, arr, label in (("amplitude1", amp, "first-harmonic amplitude"), ("offset", a0, "offset a0")):
            path = f"curve/{group}/{name}"
            rec.send_columns(path, indexes=idx, columns=rr.Scalars.columns(scalars=arr[:, k]))
            rec.log(path, rr.SeriesPoints(names=f"{name} {label} [m]", colors=[DOF_COLORS.get(name, (0, 0, 0))], marker_sizes=[2.0]), static=True)
    rec.send_columns("curve/parameter", indexes=idx, columns=rr.Scalars.columns(scalars=values))
    rec.log("curve/parameter", rr.SeriesLines(names=f"{parameter} [{unit}]"), static=True)
    stable = getattr(curve, "stable", None)
    if stable is not None:
        st = np.array([np.nan if v is None else float(bool(v)) for v in np.asarray(stable, dtype=object).reshape(-1)])
        if st.size == n and np.isfinite(st).any():
            rec.send_columns("curve/stable", indexes=idx, columns=rr.Scalars.columns(scalars=st))
            rec.log("curve/stable", rr.SeriesPoints(names="stable (1) / unstable (0)", marker_sizes=[2.0]), static=True)


def _lift_blueprint(curve_timeline: str | None):
    import rerun.blueprint as rrb

    left = rrb.Vertical(
        rrb.TimeSeriesView(origin="/series/displacement", name="car body z_c [m]",
                           contents=[f"+ /series/displacement/{k}/z_c" for k in ("periodic", "simulation")]),
        rrb.TimeSeriesView(origin="/series/displacement", name="magnet frame z_f and magnet s (gap change) [m]",
                           contents=[f"+ /series/displacement/{k}/{d}" for k in ("periodic", "simulation")
                                     for d in ("z_f", "s")]),
        rrb.TimeSeriesView(origin="/series/current", name="coil current I0 + i [A]"),
        rrb.TimeSeriesView(origin="/series/force", name="magnet force F [N]"),
    )
    tabs = [
        rrb.TextDocumentView(origin="/info/notes", name="notes"),
        rrb.TextDocumentView(origin="/info/parameters", name="parameters"),
    ]
    if curve_timeline is not None:
        tabs.insert(0, rrb.TimeSeriesView(
            origin="/curve/amplitude1", contents=["+ /curve/amplitude1/s", "+ /curve/amplitude1/z_f"],
            name=f"first-harmonic amplitude of s and z_f [m] (select the timeline {curve_timeline})"))
    right = rrb.Vertical(rrb.Spatial3DView(origin="/world", name="3D (exaggerated)"), rrb.Tabs(*tabs), row_shares=[3, 2])
    return rrb.Blueprint(rrb.Horizontal(left, right), rrb.TimePanel(timeline="t"), collapse_panels=False)


def _guideway_blueprint():
    import rerun.blueprint as rrb

    left = rrb.Vertical(
        rrb.TimeSeriesView(origin="/series/gap", name="air gap z [m]"),
        rrb.TimeSeriesView(origin="/series/displacement", name="magnet z_e and beam z_g [m]"),
        rrb.TimeSeriesView(origin="/series/current", name="coil current i [A]"),
        rrb.TimeSeriesView(origin="/series/force", name="magnet force F_e [N]"),
    )
    right = rrb.Vertical(
        rrb.Spatial3DView(origin="/world", name="3D (exaggerated)"),
        rrb.Tabs(
            rrb.TextDocumentView(origin="/info/notes", name="notes"),
            rrb.TextDocumentView(origin="/info/parameters", name="parameters"),
        ),
        row_shares=[3, 2],
    )
    return rrb.Blueprint(rrb.Horizontal(left, right), rrb.TimePanel(timeline="t"), collapse_panels=False)


def _fmt(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    if isinstance(v, (np.ndarray, list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in np.asarray(v).reshape(-1)) + "]"
    return str(v)


def _params_markdown(params: Any) -> str:
    rows = ["# Parameters", "", "| name | value | unit | origin | source / reason |", "|---|---|---|---|---|"]
    for name, inf in params.info().items():
        src = str(inf.source).replace("|", "/")
        rows.append(f"| `{name}` | {_fmt(getattr(params, name))} | {inf.unit} | {inf.origin} | {src} |")
    derived = _derived_dict(params)
    if derived:
        rows += ["", "## Derived values", "", "| name | value | unit |", "|---|---|---|"]
        for name, v in derived.items():
            if name == "mu":
                for k, x in enumerate(np.asarray(v).reshape(-1)):
                    unit = MU_UNITS[k] if k < len(MU_UNITS) else ""
                    rows.append(f"| `mu{k + 1}` | {_fmt(x)} | {unit} |")
            else:
                rows.append(f"| `{name}` | {_fmt(v)} | {DERIVED_UNITS.get(name, '')} |")
    return "\n".join(rows) + "\n"


def _derived_dict(params: Any) -> dict[str, Any]:
    fn = getattr(params, "derived", None)
    if not callable(fn):
        return {}
    try:
        d = fn()
    except Exception:  # a derived value that cannot be computed is left out of the table
        return {}
    if dataclasses.is_dataclass(d):
        return {f.name: getattr(d, f.name) for f in dataclasses.fields(d)}
    if isinstance(d, Mapping):
        return dict(d)
    return {}


def _params_json(params: Any) -> str:
    from .results import to_jsonable

    info = params.info()
    out = {
        "parameters": {
            n: {"value": getattr(params, n), "unit": i.unit, "origin": i.origin, "source": i.source} for n, i in info.items()
        },
        "derived": _derived_dict(params),
    }
    return json.dumps(to_jsonable(out), indent=2, allow_nan=False)


def _get(obj: Any, name: str, default: Any = None) -> Any:
    if obj is None:
        return default
    if isinstance(obj, Mapping):
        return obj.get(name, default)
    return getattr(obj, name, default)


def _lift_notes(solution, curve, sim, ex, periods, t_start) -> str:
    lines = ["# Study A: periodic solution", ""]
    lines.append(
        f"- f = {_fmt(solution.f)} Hz, force model `{_get(solution, 'force', '?')}`, "
        f"{_get(solution, 'harmonics', '?')} harmonics, converged: {_get(solution, 'converged', '?')}, "
        f"stable: {_get(solution, 'stable', 'not computed')}"
    )
    msg = _get(solution, "message")
    if msg:
        lines.append(f"- solver: {msg}")
    if _get(solution, "converged", True) is False:
        lines.append("- **warning:** the harmonic balance did not converge: the orbit shown is not a solution")
    lines.append(f"- shown over {periods} periods from t = {t_start:.6g} s, {SAMPLES_PER_PERIOD} samples per period")
    lines.append(f"- 3D displacements exaggerated {ex:.4g}x")
    val = _get(solution, "validity")
    if val is not None:
        lines += ["", "## Validity", ""]
        for key, label in (
            ("peak_gap_ratio", "peak |s|/δ0"),
            ("peak_current_ratio", "peak |i|/I0"),
            ("current_reverses", "current I0 + i < 0 somewhere"),
            ("taylor_error", "max relative error of the truncated force vs exact"),
            ("ok", "within the model's validity"),
        ):
            lines.append(f"- {label}: {_fmt(_get(val, key, 'n/a'))}")
        for w in _get(val, "warnings", []) or []:
            lines.append(f"- **warning:** {w}")
    if curve is not None:
        lines += ["", "## Curve", ""]
        lines.append(
            f"- {len(np.asarray(curve.values).reshape(-1))} points over `{_get(curve, 'parameter', 'f')}` "
            f"[{_get(curve, 'unit', '')}], complete: {_get(curve, 'complete', '?')}, success: {_get(curve, 'success', '?')}"
        )
        if _get(curve, "message"):
            lines.append(f"- {_get(curve, 'message')}")
        for fold in _get(curve, "folds", []) or []:
            lines.append(f"- fold ({_get(fold, 'kind', '?')}) at point {_get(fold, 'index', '?')}, value {_fmt(_get(fold, 'value', '?'))}")
    if sim is not None:
        lines += ["", "## Time simulation", ""]
        t = np.asarray(sim.t, dtype=float)
        lines.append(
            f"- {t.size} samples over {t[0]:.6g}..{t[-1]:.6g} s, success: {_get(sim, 'success', '?')}, "
            f"gap closed: {_get(sim, 'gap_closed', '?')}"
        )
        if _get(sim, "message"):
            lines.append(f"- {_get(sim, 'message')}")
        f_sim = _positive_or(_get(sim, "f"), None)
        if f_sim is not None and abs(f_sim - float(solution.f)) > 1e-9 * float(solution.f):
            lines.append(f"- **warning:** the simulation ran at f = {f_sim:g} Hz, the periodic solution is at "
                         f"{_fmt(solution.f)} Hz: the two do not overlap")
        if not np.all(np.isfinite(np.asarray(sim.q, dtype=float))):
            lines.append("- **warning:** the simulation holds non-finite values (it diverged)")
    return "\n".join(lines) + "\n"


def _guideway_notes(sim, ex) -> str:
    t = np.asarray(sim.t, dtype=float)
    lines = ["# Study B: closed-loop simulation", ""]
    lines.append(f"- {t.size} samples over {t[0]:.6g}..{t[-1]:.6g} s, success: {_get(sim, 'success', '?')}, stable: {_get(sim, 'stable', '?')}")
    for key in ("scenario", "current_source", "coil_model", "K", "g0", "reference"):
        if _get(sim, key) is not None:
            lines.append(f"- {key}: {_fmt(_get(sim, key))}")
    if _get(sim, "message"):
        lines.append(f"- {_get(sim, 'message')}")
    ind = _get(sim, "indices")
    if ind is not None:
        lines.append(
            f"- indices: α = {_fmt(_get(ind, 'alpha'))} m·s (gap), β = {_fmt(_get(ind, 'beta'))} m·s (magnet), "
            f"γ = {_fmt(_get(ind, 'gamma'))} m·s (beam)"
        )
    rip = _get(sim, "ripple")
    if rip is not None:
        lines.append(f"- ripple: magnet {_fmt(_get(rip, 'magnet'))} m, gap {_fmt(_get(rip, 'gap'))} m")
    if _get(sim, "settling_time") is not None:
        lines.append(f"- settling time: {_fmt(_get(sim, 'settling_time'))} s")
    for ev in _get(sim, "events", []) or []:
        if isinstance(ev, Mapping):
            lines.append(f"- event `{ev.get('kind', '?')}` at t = {_fmt(ev.get('t', '?'))} s: {ev.get('message', '')}")
        else:
            lines.append(f"- event: {ev}")
    lines.append(f"- 3D displacements exaggerated {ex:.4g}x; the vehicle section rides rigidly on the magnet")
    if not all(np.all(np.isfinite(np.asarray(getattr(sim, k), dtype=float))) for k in ("gap", "z_e", "z_g")):
        lines.append("- **warning:** the simulation holds non-finite values (it diverged)")
    return "\n".join(lines) + "\n"


def _arrow_times(col) -> np.ndarray:
    import pyarrow as pa

    if pa.types.is_duration(col.type) or pa.types.is_timestamp(col.type):
        unit = col.type.unit
        scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[unit]
        return col.cast(pa.int64()).to_numpy(zero_copy_only=False).astype(float) * scale
    return col.to_numpy(zero_copy_only=False)


def _arrow_rows(col) -> list:
    rows = []
    for v in col.to_pylist():
        if v is None:
            rows.append(None)
            continue
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            arr = np.asarray(v, dtype=object)
        rows.append(arr)
    return rows
