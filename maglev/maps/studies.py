"""What a map can compute: the definition of each study (the registry :data:`~maglev.maps.registry.STUDIES` names them).

A :class:`MapStudy` names its parameter set (any numeric field can be a grid
axis), extra axes that are run arguments rather than parameters (the gain
entries ``f1..f4`` of Study B), its default run settings with a checker, the
scalar metrics it keeps per cell (name, unit, meaning) and the function that
computes one cell from the public study API.

Each study has ONE small function turning its result into a cell status
(:func:`lift_status`, :func:`guideway_status`; Study C's travel runs keep theirs); failures raised as typed
errors become a status too (:func:`status_of_error`), so a failed cell is a
visible, explained hole in the map, never a silent NaN.

Adding a study is a few lines: its metrics, a settings checker, a cell
function and one :class:`MapStudy` row in :data:`maglev.maps.registry.STUDIES`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import MaglevError, NotConvergedError, ParameterError, UnstableEquilibriumError
from ..models.guideway import GuidewayParams
from ..models.lift import DOFS, LiftParams
from ..parameters import ParameterSet, positive_number, speed_kmh
from ..status import Status


@dataclass(frozen=True)
class Metric:
    """One scalar kept per cell."""

    name: str
    unit: str
    long_name: str


@dataclass(frozen=True)
class MapStudy:
    """A study as the map engine sees it."""

    name: str
    title: str
    params: type[ParameterSet]
    metrics: tuple[Metric, ...]
    settings: dict[str, Any]  # defaults of the run settings
    check_settings: Callable[[dict], dict]
    # cell(params, extra axis values, settings, kept metric names) -> (metric values, status)
    cell: Callable[[ParameterSet, dict, dict, tuple], tuple[dict[str, float], Status]]
    extra_axes: dict[str, tuple[str, str]] = field(default_factory=dict)  # name -> (unit, meaning)
    settings_help: dict[str, str] = field(default_factory=dict)  # name -> meaning (CLI help)
    axis_checks: dict[str, Callable[[Any], Any]] = field(default_factory=dict)  # extra axis -> value check

    @property
    def metric_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.metrics)

    def axis_names(self) -> list[str]:
        info = self.params.info()
        return [n for n, i in info.items() if i.choices is None] + list(self.extra_axes)

    def axis_attrs(self, name: str) -> dict[str, str]:
        """Unit and provenance of an axis (its parameter's, or the run argument's)."""
        if name in self.extra_axes:
            unit, meaning = self.extra_axes[name]
            return {"units": unit, "origin": "run argument", "long_name": meaning}
        inf = self.params.info()[name]
        return {"units": inf.unit, "origin": inf.origin, "long_name": inf.source}


def status_of_error(exc: MaglevError) -> Status:
    """The cell status for a typed error raised while computing it."""
    if isinstance(exc, UnstableEquilibriumError):
        return Status.UNSTABLE
    if isinstance(exc, NotConvergedError):
        return Status.NOT_CONVERGED
    return Status.FAILED


def _check_choice(value: Any, name: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ParameterError(f"{name} must be one of {', '.join(choices)}, not {value!r}")
    return str(value)


# --------------------------------------------------------------------------- Studies A and C: curves

_DOF_NAMES = {"z_c": "car body (z_c)", "z_f": "magnet frame (z_f)", "s": "magnet (s)", "z_e": "magnet (z_e)",
              "z_g": "beam at the levitation point (z_g)"}


def _curve_metrics(dofs: tuple[str, ...], extra: tuple[Metric, ...] = ()) -> tuple[Metric, ...]:
    """The scalars a cell keeps of one curve of periodic orbits (Study A's and Study C's alike)."""
    return (
        *(Metric(f"amp1_{d}", "m", f"peak first-harmonic amplitude of the {_DOF_NAMES[d]} over the curve")
          for d in dofs),
        *(Metric(f"f_peak_{d}", "Hz", f"lift frequency of the peak first-harmonic amplitude of the {_DOF_NAMES[d]}")
          for d in dofs),
        *(Metric(f"offset_{d}", "m", f"offset a0 of the {_DOF_NAMES[d]} of largest magnitude over the curve "
                 "(signed)") for d in dofs),
        *extra,
        Metric("folds", "-", "number of folds (turning points) on the curve"),
        Metric("valid_fraction", "-", "fraction of the curve's points inside the model's range of validity"),
        Metric("unstable_fraction", "-",
               "fraction of the curve's points with a Floquet multiplier outside the unit circle"),
        Metric("h_check", "-", "largest relative change of the gap's amplitude or offset with two more harmonics "
               "at the curve's harmonic-balance peak and folds (NaN: no such point)"),
        Metric("method_agreement", "-", "largest relative difference between harmonic balance and shooting where "
               "both apply (NaN: nowhere)"),
        Metric("shooting_fraction", "-", "fraction of the curve's points computed by shooting"),
        Metric("points", "-", "number of points on the curve"),
    )


LIFT_METRICS = _curve_metrics(DOFS)
COUPLED_METRICS = _curve_metrics(("z_c", "z_f", "z_e", "z_g"), (
    Metric("amp1_gap", "m", "peak first-harmonic amplitude of the air gap s = z_e - z_g over the curve"),
    Metric("beam_max", "m", "largest |z_g| bound |a0| + sum of harmonic amplitudes of the beam over the curve "
           "(NaN on a rigid guideway)"),
))


def check_lift_settings(s: dict) -> dict:
    from ..models.magnet_force import FORCE_MODELS
    from ..periodic import METHOD_NAMES

    out = dict(s)
    out["fmin"] = positive_number(s["fmin"], "fmin", "Hz")
    out["fmax"] = positive_number(s["fmax"], "fmax", "Hz")
    if out["fmax"] <= out["fmin"]:
        raise ParameterError(f"fmax ({out['fmax']:g} Hz) must be larger than fmin ({out['fmin']:g} Hz)")
    H = positive_number(s["harmonics"], "harmonics")
    if H != int(H) or H > 50:
        raise ParameterError(f"harmonics must be an integer from 1 to 50, not {s['harmonics']!r}")
    out["harmonics"] = int(H)
    out["force"] = _check_choice(s["force"], "force", FORCE_MODELS)
    out["method"] = _check_choice(s.get("method", "auto"), "method", METHOD_NAMES)
    return out


def lift_status(curve) -> Status:
    """Cell status of a lift (or coupled) curve: its own ``status`` (a complete curve with a point outside the
    model's validity is already ``invalid``; its metrics are kept and ``valid_fraction`` says how much)."""
    own = Status(curve.status)
    if own is Status.COMPLETE and not all(p.validity.ok for p in curve.points):
        return Status.INVALID
    return own


def _curve_cell(frequency_response, params, s: dict, metrics: tuple[str, ...]):
    """One frequency-response curve ``fmin..fmax`` and its scalars (either study's ``frequency_response``).

    Floquet stability is computed only when ``unstable_fraction`` is kept, the check with two more harmonics
    only when ``h_check`` is kept, the methods' agreement only when ``method_agreement`` is kept. Returns the
    scalars, the cell's status and the curve.
    """
    stability = "unstable_fraction" in metrics
    curve = frequency_response(params, s["fmin"], s["fmax"], force=s["force"], harmonics=s["harmonics"],
                               stability=stability, h_check="h_check" in metrics,
                               agreement="method_agreement" in metrics, method=s.get("method", "auto"))
    status = lift_status(curve)
    out: dict[str, float] = {"points": float(len(curve.points)), "folds": float(len(curve.folds))}
    if not curve.points:
        return out, status, curve
    amp, f, a0 = curve.amplitude1, curve.values, curve.a0
    for j, d in enumerate(curve.dofs):
        k = int(np.argmax(amp[:, j]))
        out[f"amp1_{d}"] = float(amp[k, j])
        out[f"f_peak_{d}"] = float(f[k])
        out[f"offset_{d}"] = float(a0[int(np.argmax(np.abs(a0[:, j]))), j])
    out["valid_fraction"] = float(np.mean([p.validity.ok for p in curve.points]))
    out["shooting_fraction"] = float(np.mean(curve.methods == "shooting"))
    if stability:
        out["unstable_fraction"] = float(np.mean([p.stable is False for p in curve.points]))
    if curve.h_convergence is not None:
        out["h_check"] = float(curve.h_convergence.max_difference)
    ma = curve.method_agreement
    if ma is not None and any(r["applies"] for r in ma.points):
        out["method_agreement"] = float(ma.max_difference)
    return out, status, curve


def lift_cell(params: LiftParams, extra: dict, s: dict,
              metrics: tuple[str, ...]) -> tuple[dict[str, float], Status]:
    """One Study A frequency-response curve and its scalars."""
    from ..studies.lift import frequency_response

    out, status, _ = _curve_cell(frequency_response, params, s, metrics)
    return out, status


def coupled_cell(params, extra: dict, s: dict, metrics: tuple[str, ...]) -> tuple[dict[str, float], Status]:
    """One Study C frequency-response curve: Study A's scalars plus the gap's and the beam's maxima."""
    from ..studies.coupled import frequency_response

    out, status, curve = _curve_cell(frequency_response, params, s, metrics)
    if curve.points:
        out["amp1_gap"] = float(np.max(curve.gap_amplitude1))
        if "z_g" in curve.dofs:
            j = curve.dofs.index("z_g")
            out["beam_max"] = float(max(abs(p.a0[j]) + float(np.sum(p.amplitude[j])) for p in curve.points))
    return out, status


# --------------------------------------------------------------------------- Study B

GAIN_AXES = {f"f{k}": ("-", f"entry f{k} of the gain vector K (u' = -K x), replacing the --gain value")
             for k in range(1, 5)}

GUIDEWAY_METRICS = (
    Metric("alpha", "m s", "gap index: integral of |z - z_ref| (paper eq. 34)"),
    Metric("beta", "m s", "magnet index: integral of |z_e - z_e_ref| (paper eq. 35)"),
    Metric("gamma", "m s", "beam index: integral of |z_g - g0| (paper eq. 36)"),
    Metric("ripple_magnet", "m", "largest magnet deviation after ripple_start"),
    Metric("ripple_gap", "m", "largest gap deviation after ripple_start"),
    Metric("ripple_beam", "m", "largest beam deviation after ripple_start"),
    Metric("settling_time", "s", "last exit of the gap from the settle band (inf: not settled by t_end)"),
    Metric("stability_margin", "1/s", "-max Re of the closed-loop poles (negative: unstable)"),
)


def check_guideway_settings(s: dict) -> dict:
    from ..studies.guideway import CURRENT_SOURCES, SCENARIOS, resolve_gain

    out = dict(s)
    out["gain"] = [float(v) for v in resolve_gain(s["gain"])]
    out["scenario"] = _check_choice(s["scenario"], "scenario", SCENARIOS)
    out["current"] = _check_choice(s["current"], "current", CURRENT_SOURCES)
    out["t_end"] = positive_number(s["t_end"], "t_end", "s")
    return out


def guideway_status(sim) -> Status:
    """Cell status of a guideway run: its own ``status``."""
    return Status(sim.status)


def guideway_cell(params: GuidewayParams, extra: dict, s: dict,
                  metrics: tuple[str, ...]) -> tuple[dict[str, float], Status]:
    """One nonlinear closed-loop run; the stability margin is kept even when the loop is unstable."""
    from ..studies.guideway import closed_loop, simulate

    K = np.array(s["gain"], dtype=float)
    for k in range(4):
        K[k] = extra.get(f"f{k + 1}", K[k])
    cl = closed_loop(params, K, current=s["current"], zeros=False)
    out = {"stability_margin": float(cl.stability_margin)}
    if not cl.stable:
        return out, Status.UNSTABLE
    sim = simulate(params, K, scenario=s["scenario"], t_end=s["t_end"], current=s["current"])
    out.update({k: float(v) for k, v in sim.indices.items()})
    for k in ("magnet", "gap", "beam"):
        if sim.ripple[k] is not None:
            out[f"ripple_{k}"] = float(sim.ripple[k])
    if sim.success:
        out["settling_time"] = math.inf if sim.settling_time is None else float(sim.settling_time)
    return out, guideway_status(sim)


SPEED_AXIS = {"v_kmh": ("km/h", "vehicle speed of the travel run (replaces the parameter v)")}
SPEED_CHECK = {"v_kmh": speed_kmh}  # positive and within the models' speed range

TRAVEL_METRICS = (
    Metric("max_gap", "m", "largest air-gap deviation |s| during the passage"),
    Metric("max_deflection", "m", "largest beam deflection |w| under the vehicle"),
    Metric("max_midspan", "m", "largest midspan deflection over every span, loaded or vibrating freely"),
    Metric("static_sag", "m", "midspan sag of one span under F0 at rest (the reference for the deflection)"),
)


def check_travel_settings(s: dict) -> dict:
    from ..models.magnet_force import FORCE_MODELS

    out = dict(s)
    out["force"] = _check_choice(s["force"], "force", FORCE_MODELS)
    out["dt"] = positive_number(s["dt"], "dt", "s")
    return out


def travel_cell(params, extra: dict, s: dict, metrics: tuple[str, ...]) -> tuple[dict[str, float], Status]:
    """One passage of the vehicle over the multi-span guideway (speed: axis ``v_kmh``, else the parameter ``v``)."""
    from ..studies.coupled import travel

    v_kmh = float(extra.get("v_kmh", params.v * 3.6))
    run = travel(params, v_kmh, force=s["force"], dt=s["dt"])
    out = {"max_gap": run.max_gap, "max_deflection": run.max_deflection, "max_midspan": run.max_midspan,
           "static_sag": run.static_sag}
    return {k: float(v) for k, v in out.items()}, Status(run.status)


# --------------------------------------------------------------------------- ride quality

RIDE_METRICS = (
    Metric("acc_rms", "m/s^2", "car-body vertical acceleration RMS"),
    Metric("acc_wk_rms", "m/s^2", "ISO 2631-1 Wk-weighted car-body acceleration RMS"),
    Metric("sperling_wz", "-", "Sperling's ride index Wz (B-weighted RMS over 0.5..30 Hz)"),
    Metric("gap_rms", "m", "RMS of the gap change s"),
    Metric("skid_per_km", "1/km", "closures of the gap to the skid clearance per km"),
    Metric("current_rms", "A", "RMS of the coil current deviation"),
    Metric("current_zero_share", "-", "share of time with the coil current at or below zero"),
    Metric("irregularity_rms", "m", "RMS of the rail profile in the band"),
)


def check_ride_settings(s: dict) -> dict:
    from ..models.irregularity import irregularity
    from ..models.magnet_force import FORCE_MODELS
    from ..parameters import number

    out = dict(s)
    out["method"] = _check_choice(s["method"], "method", ("auto", "spectral", "montecarlo"))
    out["force"] = _check_choice(s["force"], "force", FORCE_MODELS)
    out["seeds"] = int(number(s["seeds"], "seeds", positive=True, integer=True, maximum=1000))
    out["length"] = positive_number(s["length"], "length", "m")
    for name in ("level", "lambda_min", "lambda_max"):
        out[name] = number(s[name], name)
    out["spectrum"] = str(s["spectrum"])
    irregularity(out["spectrum"], level=out["level"], lambda_min=out["lambda_min"], lambda_max=out["lambda_max"])
    return out


def ride_cell(params, extra: dict, s: dict, metrics: tuple[str, ...]) -> tuple[dict[str, float], Status]:
    """The ride indices at one speed (axis ``v_kmh``, else the parameter ``v``), by the run's method."""
    from ..models.irregularity import irregularity
    from ..studies.ride import ride

    irr = irregularity(s["spectrum"], level=s["level"], lambda_min=s["lambda_min"], lambda_max=s["lambda_max"])
    v_kmh = float(extra.get("v_kmh", params.v * 3.6))
    r = ride(params, irr, v_kmh, method=s["method"], seeds=s["seeds"], length=s["length"], force=s["force"],
             keep_series=False)
    values = {**r.indices.to_dict(), "irregularity_rms": r.irregularity_rms}
    return {m.name: float(values[m.name]) for m in RIDE_METRICS}, Status(r.status)
