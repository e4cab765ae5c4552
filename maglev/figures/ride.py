"""Figures of the ride study: one run (the car-body acceleration spectrum and, for Monte Carlo, the first
sample's acceleration against time) and the indices against speed with ISO 2631-1's comfort bands.

The ride study is imported inside the builders: it loads the compiled kernels, which drawing a lift curve
(or ``maglev --help``) does not need.
"""

from __future__ import annotations

import numpy as np

from .chart import Chart, Figure, Line
from .style import BLUE, DARK, GREEN, MM, PURPLE
from .style import status_line as _status
from .units import number

TIME_VIEW = 10.0  # [s] of a sample's acceleration drawn (the first seconds: the shape, not the whole run)
PSD_BAND = (0.1, 100.0)  # [Hz] of the spectra drawn: ISO 2631-1's Wk weighting is defined over 0.4..100 Hz
PSD_POINTS = 400  # log-spaced points of each drawn spectrum (a Welch estimate holds thousands)
BAND_COLORS = ("#e0b000", "#e08a1e", "#d1352b", "#a3241c", "#6e1410")


def _spectrum(f, P) -> tuple[np.ndarray, np.ndarray]:
    """The points of a spectrum a log-log chart draws: positive, finite, within :data:`PSD_BAND`, at most
    :data:`PSD_POINTS` of them spread evenly in log f."""
    f, P = np.asarray(f, dtype=float), np.asarray(P, dtype=float)
    ok = np.flatnonzero((f >= PSD_BAND[0]) & (f <= PSD_BAND[1]) & (P > 0) & np.isfinite(P))
    if ok.size > PSD_POINTS:
        at = np.searchsorted(f[ok], np.geomspace(f[ok][0], f[ok][-1], PSD_POINTS))
        ok = ok[np.unique(np.clip(at, 0, ok.size - 1))]
    return f[ok], P[ok]


def ride_run_figure(r, *, title: str = "") -> Figure:
    """One ride run: the car-body acceleration PSD and its Wk-weighted PSD against frequency (log-log), and a
    Monte Carlo run's first sample over its first :data:`TIME_VIEW` seconds."""
    from ..comfort.weighting import wk

    f, P = _spectrum(r.f, r.acc_psd)
    psd = [Line(f, P, color=BLUE, label="acceleration PSD"),
           Line(f, P * wk(f) ** 2, color=PURPLE, label="Wk-weighted PSD (ISO 2631-1)")]
    name = f"Car-body acceleration at {number(r.v_kmh)} km/h ({r.method}, {r.guideway} guideway)"
    charts = [Chart(name, "f [Hz]", "PSD [(m/s^2)^2/Hz]", psd, log_x=True, log_y=True)]
    if r.series is not None:
        t, a = np.asarray(r.series.t, dtype=float), np.asarray(r.series.acc, dtype=float)
        keep = t <= t[0] + TIME_VIEW
        charts.append(Chart(f"First sample (seed {r.series.seed}): the first {number(TIME_VIEW)} s", "t [s]",
                            "acceleration [m/s^2]", [Line(t[keep], a[keep], color=BLUE, width=1.2,
                                                          label="car body")]))
    charts[-1].note = _status(r)
    return Figure(charts, title=title, columns=2)


def _band_lines(v: np.ndarray, top: float) -> list[Line]:
    """The lower bounds of ISO 2631-1's comfort bands below ``top`` [m/s^2] (at least the end of "not
    uncomfortable", the margin a reader looks for), dashed across the speeds."""
    from ..comfort.weighting import COMFORT_BANDS, NOT_UNCOMFORTABLE

    bands = [(lo, name) for lo, _, name in COMFORT_BANDS if 0 < lo <= max(top, NOT_UNCOMFORTABLE)]
    return [Line([v.min(), v.max()], [lo, lo], color=color, width=1.2, dash=(6.0, 4.0), label=f"{name} from {lo:g}")
            for (lo, name), color in zip(bands, BAND_COLORS, strict=False)]


def _not_complete(v: np.ndarray, y: np.ndarray, statuses) -> list[Line]:
    status = np.array([getattr(s, "value", s) for s in statuses])
    return [Line(v[status == st], y[status == st], color=DARK, markers=True, hollow=True, marker_size=6.0,
                 label=f"{st} (see the note)") for st in sorted(set(status) - {"complete"})]


def ride_speed_figure(c, *, title: str = "") -> Figure:
    """Ride indices against speed: the Wk-weighted RMS acceleration with the comfort bands it reaches, and the
    gap change's RMS [mm]; every speed that is not complete ringed, by its status."""
    v = np.asarray(c.v_kmh, dtype=float)
    a = np.asarray(c.values("acc_wk_rms"), dtype=float)
    gap = np.asarray(c.values("gap_rms"), dtype=float) * MM
    top = float(np.nanmax(a)) * 1.25 if np.isfinite(a).any() else 0.0
    acc = ([Line(v, a, color=BLUE, label=f"a_w ({c.method}, {c.guideway})")] + _band_lines(v, top)
           + _not_complete(v, a, c.statuses))
    gaps = [Line(v, gap, color=GREEN, label="gap change s, RMS")] + _not_complete(v, gap, c.statuses)
    charts = [Chart("Wk-weighted RMS acceleration against speed", "v [km/h]", "a_w [m/s^2]", acc),
              Chart("Gap change against speed", "v [km/h]", "s RMS [mm]", gaps, note=_status(c))]
    return Figure(charts, title=title, columns=2)

