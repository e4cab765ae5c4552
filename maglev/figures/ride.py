"""Figures of the ride study: one run (the car-body acceleration spectrum and, for Monte Carlo, the first
sample's acceleration against time) and the indices against speed with ISO 2631-1's comfort bands.

The ride study is imported inside the builders: it loads the compiled kernels, which drawing a lift curve
(or ``maglev --help``) does not need.
"""

from __future__ import annotations

import numpy as np

from .chart import Chart, Figure, Line
from .layers import band_top, comfort_band_lines, not_complete_lines, ride_speed_lines
from .style import BLUE, GREEN, MM, PURPLE
from .style import status_line as _status
from .units import number

TIME_VIEW = 10.0  # [s] of a sample's acceleration drawn (the first seconds: the shape, not the whole run)
PSD_BAND = (0.1, 100.0)  # [Hz] of the spectra drawn: ISO 2631-1's Wk weighting is defined over 0.4..100 Hz
PSD_POINTS = 400  # log-spaced points of each drawn spectrum (a Welch estimate holds thousands)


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


def ride_speed_figure(c, *, title: str = "") -> Figure:
    """Ride indices against speed: the Wk-weighted RMS acceleration with the comfort bands it reaches, and the
    gap change's RMS [mm]; every speed that is not complete marked, by its status (the lines of
    :func:`maglev.figures.layers.ride_speed_lines`, as the dashboard's speed chart)."""
    v = np.asarray(c.v_kmh, dtype=float)
    a = np.asarray(c.values("acc_wk_rms"), dtype=float)
    gap = np.asarray(c.values("gap_rms"), dtype=float) * MM
    top = band_top(float(np.nanmax(a)) if np.isfinite(a).any() else 0.0)
    acc = ride_speed_lines(c) + comfort_band_lines((v.min(), v.max()), top)
    gaps = [Line(v, gap, color=GREEN, label="gap change s, RMS")] + not_complete_lines(v, gap, c.statuses)
    charts = [Chart("Wk-weighted RMS acceleration against speed", "v [km/h]", "a_w [m/s^2]", acc),
              Chart("Gap change against speed", "v [km/h]", "s RMS [mm]", gaps, note=_status(c))]
    return Figure(charts, title=title, columns=2)

