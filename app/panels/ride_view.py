"""What the ride view draws: plot data of the ride results (pure functions, tested without a GUI), the
indices table and the 3D track (the rough rail drawn in the rails)."""

from __future__ import annotations

import numpy as np

from maglev import geometry as geo
from maglev.comfort.weighting import sperling_meaning
from maglev.figures.layers import BAND_COLORS, comfort_band_lines, ride_speed_lines  # one drawing: figure and view
from maglev.studies.ride import COMFORT_BANDS, RideCurve, RideResult, RideSeries, wk

from .. import plots
from ..animation import Track
from .common import esc, fmt, table_html

SAMPLE_VIEW = 300.0  # [m] of the rail profile drawn
TIME_VIEW = 20.0  # [s] of the car-body acceleration drawn
TRACK_LENGTH = 600.0  # [m] of a run handed to the 3D scene
TRACK_FRAMES = 3000
#: comfort band lower bounds drawn on the speed chart (ISO 2631-1 Annex C), with their colours
BAND_LINES = tuple((lo, name) for lo, _, name in COMFORT_BANDS if lo > 0)
PSD_POINTS = 300  # points of each drawn PSD (a smooth curve on a log axis)
SERIES_POINTS = 800  # points of each drawn time series (min-max decimated: peaks kept)


def _window(x: np.ndarray, *ys: np.ndarray, upto: float) -> tuple[np.ndarray, ...]:
    keep = x <= x[0] + upto
    return (x[keep], *(np.asarray(y)[keep] for y in ys))


def sample_layers(series: RideSeries) -> list[plots.Layer]:
    """The rail profile under the magnet over the first :data:`SAMPLE_VIEW` metres [mm]."""
    x, z = _window(np.asarray(series.x, dtype=float), series.rail, upto=SAMPLE_VIEW)
    xx, zz = plots.decimate(x, z * plots.MM, SERIES_POINTS)
    return [plots.Layer(xx, zz, color=plots.GREY, width=1.5, label="rail z_r")]


def acceleration_layers(series: RideSeries, label: str) -> list[plots.Layer]:
    """The car-body acceleration over the first :data:`TIME_VIEW` seconds [m/s^2]."""
    t, a = _window(np.asarray(series.t, dtype=float), series.acc, upto=TIME_VIEW)
    tt, aa = plots.decimate(t, a, SERIES_POINTS)
    return [plots.Layer(tt, aa, color=plots.BLUE, width=1.5, label=label)]


def psd_layers(result: RideResult, *, spectral: RideResult | None = None,
               f_range: tuple[float, float] | None = None) -> list[plots.Layer]:
    """``log10`` of the car-body acceleration PSD, its Wk-weighted PSD and the shape of ``|Wk|^2`` (scaled to
    the PSD's peak) over the frequency (within ``f_range`` [Hz]); a spectral reference drawn dashed under a
    Monte Carlo estimate."""
    out = []
    if spectral is not None and spectral is not result:
        out += _log_layer(spectral.f, spectral.acc_psd, plots.GREY, "spectral (linear, rigid)", dash=(5.0, 4.0))
    f, P = np.asarray(result.f, dtype=float), np.asarray(result.acc_psd, dtype=float)
    if f_range is not None:
        keep = (f >= f_range[0]) & (f <= f_range[1])
        f, P = f[keep], P[keep]
    out += _log_layer(f, P, plots.BLUE, "acceleration PSD")
    out += _log_layer(f, P * wk(f) ** 2, plots.PURPLE, "Wk-weighted PSD")
    ok = (f > 0) & np.isfinite(P)
    if ok.any() and np.nanmax(P[ok]) > 0:
        out += _log_layer(f[ok], wk(f[ok]) ** 2 * float(np.nanmax(P[ok])), plots.ORANGE, "Wk^2 (shape, scaled)",
                          dash=(2.0, 3.0))
    return out


def _log_layer(f, P, color: str, label: str, dash=None) -> list[plots.Layer]:
    f, P = np.asarray(f, dtype=float), np.asarray(P, dtype=float)
    ok = np.flatnonzero((f > 0) & (P > 0) & np.isfinite(P))
    if ok.size < 2:
        return []
    ok = ok[np.unique(np.linspace(0, ok.size - 1, min(ok.size, PSD_POINTS)).round().astype(int))]
    return [plots.Layer(f[ok], np.log10(P[ok]), color=color, label=label, dash=dash, width=1.8)]


def speed_layers(curve: RideCurve, v_now: float | None, *, color: str = plots.BLUE, label: str = "") -> list:
    """The Wk-weighted RMS acceleration against speed as the figure draws it (drawn where complete, every
    other speed ringed by its status: :func:`maglev.figures.layers.ride_speed_lines`), and this speed."""
    out = ride_speed_lines(curve, color=color, label=label)
    v, a = np.asarray(curve.v_kmh, dtype=float), np.asarray(curve.values("acc_wk_rms"), dtype=float)
    if v_now is not None and v.size and v[0] <= v_now <= v[-1]:
        out.append(plots.Layer([v_now], [float(np.interp(v_now, v, a))], color=plots.DARK, markers=True,
                               marker_size=9.0, hollow=True, label="this speed"))
    return out


def band_layers(v_range: tuple[float, float], top: float) -> list[plots.Layer]:
    """The ISO 2631-1 comfort bands' lower bounds below ``top`` as dashed horizontal lines (the figure's)."""
    return comfort_band_lines(v_range, top)


def band_legend(top: float, *, monte_carlo: bool = False) -> list[tuple[str, str, bool]]:
    """The speed chart's legend: the curves, the markers and the comfort bands below ``top``."""
    items = [(plots.BLUE, "spectral, rigid guideway", False), (plots.RED, "&#9679; not complete (see status)", False)]
    if monte_carlo:
        items.append((plots.GREEN, "Monte Carlo", False))
    return items + [(c, f"{name} &ge; {lo:g} m/s&sup2;", True)
                    for (lo, name), c in zip(BAND_LINES, BAND_COLORS, strict=True) if lo <= top]


def share(x: float) -> str:
    """A share of time: below one in a million (a Gaussian tail) says so instead of printing 1e-183."""
    if not np.isfinite(x):
        return "-"
    return "< 1e-6" if 0 < x < 1e-6 else fmt(x, 2)


def indices_html(r: RideResult) -> str:
    """The indices of one result as a table (with the Monte Carlo interval where there is one)."""
    i = r.indices

    def ci(name: str, scale: float = 1.0, digits: int = 3) -> str:
        lo, hi = r.interval.get(name, (np.nan, np.nan)) if r.interval else (np.nan, np.nan)
        return f" ({fmt(scale * lo, digits)}..{fmt(scale * hi, digits)})" if np.isfinite(lo) else ""

    rows = [("car-body acceleration RMS", fmt(i.acc_rms, 3, "m/s²") + ci("acc_rms")),
            ("Wk-weighted (ISO 2631-1)", fmt(i.acc_wk_rms, 3, "m/s²") + ci("acc_wk_rms")),
            ("comfort (ISO 2631-1 Annex C)", esc(r.comfort)),
            ("Sperling Wz", fmt(i.sperling_wz, 3) + ci("sperling_wz") + f", {esc(sperling_meaning(i.sperling_wz))}"),
            ("gap change RMS", fmt(1e3 * i.gap_rms, 3, "mm") + ci("gap_rms", 1e3)),
            ("closures to the skid clearance", fmt(i.skid_per_km, 3, "per km")),
            ("coil current RMS", fmt(i.current_rms, 3, "A") + ci("current_rms")),
            ("current at zero / saturated", f"{share(i.current_zero_share)} / {share(i.current_saturated_share)}"
                                            " of the time"),
            ("rail roughness in the band", fmt(1e3 * r.irregularity_rms, 3, "mm RMS"))]
    return table_html(rows)


def ride_track(series: RideSeries, title: str, gap0: float, span: float = geo.SPAN) -> Track:
    """A run's first :data:`TRACK_LENGTH` metres for the 3D scene, as a travelling track: the vehicle stands
    mid-span and the guideway moves under it (its spans straight; the beam's deflection under the magnet
    bends the span the vehicle is on), with the rail's roughness drawn in the rails. ``z_g`` is the rail
    under the magnet (``z_r`` plus the beam's deflection), so the magnet hangs the drawn gap under it."""
    x = np.asarray(series.x, dtype=float)
    keep = np.flatnonzero(x <= x[0] + TRACK_LENGTH)
    idx = keep[np.unique(np.linspace(0, keep.size - 1, min(keep.size, TRACK_FRAMES)).round().astype(int))]
    rough = np.asarray(series.rail, dtype=float)
    under = rough + np.asarray(series.beam, dtype=float)
    t, xs = np.asarray(series.t, dtype=float), x - x[0]
    n_spans = int(np.ceil(xs[idx[-1]] / span + 1e-9)) + 1
    return Track(t=t[idx] - t[idx[0]], z_c=series.z_c[idx], z_f=series.z_f[idx], z_e=series.z_e[idx],
                 z_g=under[idx], periodic=False, title=title, gap0=gap0, x=xs[idx],
                 spans=np.zeros((n_spans, idx.size)), rail=(xs, rough))


def method_words(r: RideResult) -> str:
    """What a result is, in words: its method, guideway, force model and samples."""
    if r.method == "spectral":
        return "spectral method (rigid guideway, linearised magnet)"
    return f"Monte Carlo ({r.guideway} guideway, {r.force} magnet, {r.samples} samples)"


def comparison(spectral: RideResult, run: RideResult, span: float = geo.SPAN) -> tuple[str, bool | None]:
    """What the two methods' Wk-weighted accelerations say side by side: a sentence, and whether the spectral
    value lies in the Monte Carlo interval (``None`` when the two are not the same model at the same speed).
    ``span`` [m]: the flexible guideway's span (the once-per-span excitation)."""
    a_sp, a_mc = spectral.indices.acc_wk_rms, run.indices.acc_wk_rms
    lo, hi = run.interval.get("acc_wk_rms", (np.nan, np.nan)) if run.interval else (np.nan, np.nan)
    if not np.isclose(spectral.v, run.v):
        return (f"The Monte Carlo run is at {run.v_kmh:.0f} km/h, the spectral result at {spectral.v_kmh:.0f} km/h: "
                "run Monte Carlo again at this speed to compare them."), None
    if run.guideway != "rigid":
        return (f"Not the same model: the spectral method takes a rigid guideway, the rail's roughness alone "
                f"({fmt(a_sp, 3, 'm/s²')}); on the flexible guideway each span bends under the passing vehicle "
                f"and drives the car body once per span, {run.v / span:.2g} Hz at this speed, on top of "
                f"the roughness ({fmt(a_mc, 3, 'm/s²')}). To compare like with like, run Monte Carlo on the "
                "rigid guideway."), None
    if not np.isfinite(lo):
        return "One sample has no interval: run two or more samples to compare the methods.", None
    inside = bool(lo <= a_sp <= hi)
    verdict = ("within it: the two methods agree on the same model" if inside else
               "outside it: on this rail the nonlinear magnet (or too few samples) makes a difference")
    return (f"The same model (rigid guideway): spectral {fmt(a_sp, 3, 'm/s²')}, Monte Carlo {fmt(a_mc, 3, 'm/s²')} "
            f"with 95 % interval {fmt(lo, 3)}..{fmt(hi, 3)}: the spectral value is {verdict}."), inside


def comparison_html(spectral: RideResult | None, run: RideResult, span: float = geo.SPAN) -> str:
    """The two methods side by side, each named, with :func:`comparison`'s sentence."""
    if spectral is None:
        return ""
    text, _ = comparison(spectral, run, span)
    rows = [(esc(method_words(spectral)), fmt(spectral.indices.acc_wk_rms, 3, "m/s²")),
            (esc(method_words(run)), fmt(run.indices.acc_wk_rms, 3, "m/s²"))]
    return ("<b>Wk-weighted acceleration, the two methods</b>" + table_html(rows)
            + f'<div style="font-size: 0.875em">{esc(text)}</div>')
