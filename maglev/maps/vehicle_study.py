"""The whole car in the design maps: its bounce and pitch, and its ride at the front, centre and rear.

Every numeric field of :class:`~maglev.models.vehicle.VehicleParams` can be an axis (module spacing,
modules, body length, ...), and the speed ``v_kmh`` as a run argument: for example module spacing x speed,
where the rail's modal filtering by the spacing shows. The modes are those of the guideway set; the ride is
the spectral method's, on the rigid guideway (the flexible one makes the loop time-varying).
"""

from __future__ import annotations

from ..models.vehicle import VehicleParams
from ..status import Status
from .studies import SPEED_AXIS, MapStudy, Metric, check_ride_settings

POSITIONS = ("front", "centre", "rear")
VEHICLE_METRICS = (
    Metric("f_bounce", "Hz", "natural frequency of the car body's bounce mode"),
    Metric("f_pitch", "Hz", "natural frequency of the car body's pitch mode"),
    Metric("damping_bounce", "-", "damping ratio of the bounce mode"),
    Metric("damping_pitch", "-", "damping ratio of the pitch mode"),
    *(Metric(f"acc_wk_rms_{k}", "m/s^2", f"ISO 2631-1 Wk-weighted acceleration RMS at the body's {k} (rigid "
             "guideway, spectral)") for k in POSITIONS),
    *(Metric(f"sperling_wz_{k}", "-", f"Sperling's ride index Wz at the body's {k}") for k in POSITIONS),
    Metric("max_gap_rms", "m", "largest RMS gap change over the magnets"),
    Metric("min_current", "A", "smallest coil current I0 - 4 sigma over the magnets"),
)


def vehicle_cell(params: VehicleParams, extra: dict, s: dict, metrics: tuple[str, ...]):
    """The modes and the spectral ride of the car at one speed (axis ``v_kmh``, else the parameter ``v``)."""
    from ..models.irregularity import irregularity
    from ..studies.vehicle import linear_modes, spectral_ride

    m = linear_modes(params)
    out: dict[str, float] = {}
    for kind in ("bounce", "pitch"):
        found = m.of_kind(kind)
        out[f"f_{kind}"] = found[0].f_hz if found else float("nan")
        out[f"damping_{kind}"] = found[0].damping if found else float("nan")
    status = m.status
    if any(name.startswith(("acc_", "sperling_", "max_gap", "min_current")) for name in metrics):
        irr = irregularity(s["spectrum"], level=s["level"], lambda_min=s["lambda_min"], lambda_max=s["lambda_max"])
        r = spectral_ride(params.replace(guideway="rigid"), irr, float(extra.get("v_kmh", params.v * 3.6)))
        for k in POSITIONS:
            out[f"acc_wk_rms_{k}"] = r.positions[k].acc_wk_rms
            out[f"sperling_wz_{k}"] = r.positions[k].sperling_wz
        out["max_gap_rms"] = max(x.gap_rms for x in r.margins)
        out["min_current"] = min(x.min_current for x in r.margins)
        status = r.status if status == Status.COMPLETE else status
    return {name: float(out.get(name, float("nan"))) for name in metrics}, Status(status)


def _settings(s: dict) -> dict:
    return check_ride_settings({"method": "spectral", "force": "linear", "seeds": 1, "length": 1.0, **s})


def vehicle_study() -> MapStudy:
    return MapStudy(
        name="vehicle", title="The whole car: bounce, pitch and the ride at its front, centre and rear per cell",
        params=VehicleParams, metrics=VEHICLE_METRICS, check_settings=_settings, cell=vehicle_cell,
        extra_axes=SPEED_AXIS,
        settings={"spectrum": "german-low", "level": 1.0, "lambda_min": 1.0, "lambda_max": 100.0},
        settings_help={"spectrum": "german-low, german-high or a PSD table's CSV file",
                       "level": "factor on the profile's amplitude", "lambda_min": "shortest wavelength [m]",
                       "lambda_max": "longest wavelength [m]"})


__all__ = ["VEHICLE_METRICS", "vehicle_cell", "vehicle_study"]
