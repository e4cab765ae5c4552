"""What the command line writes: H harmonics of a shooting orbit, one status-line format for every study, and
figures that mark what the result says (the points shooting made, the speeds that are not complete, a caption
that fits, the ride study's own figures)."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from maglev import figures
from maglev.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------- harmonics of a shooting orbit


@pytest.mark.parametrize("H", [3, 8])
def test_a_shooting_orbit_writes_the_requested_harmonics(capsys, tmp_path, H):
    csv = tmp_path / "p.csv"
    code, out, err = run(capsys, "lift", "periodic", "--f", "2", "--method", "shooting", "--harmonics", str(H),
                         "--json", "-", "--csv", str(csv))
    assert code == 0, err
    d = json.loads(out)
    assert d["method"] == "shooting" and d["harmonics"] == H
    assert np.shape(d["cos"]) == np.shape(d["sin"]) == np.shape(d["amplitude"]) == (3, H)
    assert len(out) < 20_000  # was 276 KB: 1023 harmonics per body
    assert len(csv.read_text().splitlines()) == H + 2  # the header, the offset, H harmonics
    # the written harmonics are the orbit's: harmonic balance at the same smooth point agrees (a second method)
    code, out, err = run(capsys, "lift", "periodic", "--f", "2", "--method", "hb", "--harmonics", str(H),
                         "--json", "-")
    hb = json.loads(out)
    np.testing.assert_allclose(np.array(d["amplitude"])[:, 0], np.array(hb["amplitude"])[:, 0], rtol=1e-3)


def test_a_curve_writes_at_most_its_harmonics_per_point(capsys):
    from maglev.models.lift import LiftParams
    from maglev.studies import lift

    curve = lift.frequency_response(LiftParams().replace(A0=25000.0), 0.95, 1.05, force="bounded", harmonics=4,
                                    method="auto", h_check=False, stability=False)
    points = curve.to_dict()["points"]
    assert {p["method"] for p in points} >= {"shooting"}
    assert all(np.shape(p["amplitude"]) == (3, 4) for p in points)
    # the drawn orbit keeps its whole series: the shooting points' own series is far longer than what is written
    shot = [p for p in curve.points if p.method == "shooting"]
    assert shot and all(p.harmonics > 4 and p.reported == 4 for p in shot)


# --------------------------------------------------------------------------- one status line format


@pytest.mark.parametrize("argv", [
    ["lift", "modes"],
    ["lift", "periodic", "--f", "2"],
    ["lift", "frc", "--fmin", "2", "--fmax", "5", "--no-stability"],
    ["coupled", "modes"],
    ["coupled", "periodic", "--f", "2", "--no-stability"],
    ["duffing", "frc"],
    ["guideway", "sim", "--t-end", "0.5"],
    ["ride", "psd"],
    ["ride", "run", "--set", "guideway=rigid"],
])
def test_every_study_leads_its_summary_with_the_status_once(capsys, tmp_path, argv):
    path = tmp_path / "r.json"
    code, out, err = run(capsys, *argv, "--json", str(path))
    status = json.loads(path.read_text())["status"]
    first = out.splitlines()[0]
    assert first.startswith(f"[{status}] "), first
    assert first.count(status) == 1 and f"({status})" not in out, first  # never "complete (complete)"


# --------------------------------------------------------------------------- figures


def _markers(chart, word: str):
    return [ln for ln in chart.lines if ln.markers and word in ln.label]


@pytest.mark.slow
def test_the_curve_figure_marks_the_points_shooting_made():
    from maglev.models.lift import LiftParams
    from maglev.studies import lift

    curve = lift.frequency_response(LiftParams().replace(A0=25000.0), 0.85, 1.0, force="bounded", method="auto",
                                    h_check=False, stability=False)
    methods = np.array([p.method for p in curve.points])
    assert (methods == "shooting").any() and (methods == "hb").any()
    amp, off = figures.figure_of(curve).charts
    for chart, value in ((amp, lambda p: p.amplitude[2, 0]), (off, lambda p: p.a0[2])):
        (ring,) = _markers(chart, "shooting")
        shot = [p for p in curve.points if p.method == "shooting"]  # read from the orbits themselves
        np.testing.assert_allclose(ring.x, [p.f for p in shot])
        np.testing.assert_allclose(ring.y, [value(p) * 1e3 for p in shot])
    assert "solved by shooting" in figures.render(amp, "svg").decode()  # in the legend


def test_a_curve_by_one_method_has_no_rings(capsys):
    from maglev.models.lift import LiftParams
    from maglev.studies import lift

    curve = lift.frequency_response(LiftParams(), 2.0, 5.0, harmonics=3, h_check=False, stability=False)
    assert all(p.method == "hb" for p in curve.points)
    assert not any(_markers(c, "shooting") for c in figures.figure_of(curve).charts)


@pytest.fixture(scope="module")
def sweep_with_invalid_speeds():
    from maglev.models.coupled import CoupledParams
    from maglev.studies.coupled import speed_sweep

    # a doubled kd closes the gap at the first pier from 380 km/h (tests/test_ride_cli.py); at the default kd
    # the current reverses only for an instant at each pier, which leaves every run complete
    sw = speed_sweep(CoupledParams(n_spans=3.0, kd=80.0), 300.0, 420.0, 3)
    assert {s.value for s in sw.statuses} == {"complete", "gap_closed"}
    # a run whose gap closed is reported up to its last open-gap step: no maximum carries the closing's overflow
    for y in (sw.max_gap, sw.max_deflection, sw.max_midspan):
        assert np.all(np.isfinite(y)) and np.all(np.abs(y) < CoupledParams().delta0 * 2)
    return sw


def test_the_speed_figure_rings_every_speed_that_is_not_complete(sweep_with_invalid_speeds):
    sw = sweep_with_invalid_speeds
    (chart,) = figures.figure_of(sw).charts
    bad = np.array([s.value != "complete" for s in sw.statuses])
    rings = _markers(chart, "gap_closed")
    assert len(rings) == 3  # on each of the three curves
    for ring, y in zip(rings, (sw.max_gap, sw.max_deflection, sw.max_midspan), strict=True):
        np.testing.assert_allclose(ring.x, np.asarray(sw.v_kmh)[bad])
        np.testing.assert_allclose(ring.y, np.asarray(y)[bad] * 1e3)


def _ink_at_the_right_edge(png: bytes, columns: int = 4) -> int:
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    return int((img[:, -columns:] < 200).sum())


def test_a_long_caption_is_wrapped_inside_the_picture(sweep_with_invalid_speeds):
    fig = figures.figure_of(sweep_with_invalid_speeds)
    fig.charts[0].note = "[invalid] " + "a long reason why the runs are not complete, " * 6
    assert _ink_at_the_right_edge(figures.render(fig, "png")) == 0
    two = figures.Figure([fig.charts[0], fig.charts[0]], columns=2)  # the same in a narrower column
    assert _ink_at_the_right_edge(figures.render(two, "png")) == 0


def test_a_log_axis_over_many_decades_keeps_labelled_ticks():  # 12 decades: a spectrum to 100 Hz
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MplFigure

    from maglev.figures.chart import _draw

    f = np.geomspace(0.1, 100.0, 200)
    chart = figures.Chart("PSD", "f [Hz]", "PSD", [figures.Line(f, 1e-1 * (f / 0.1) ** -4.0)], log_x=True,
                          log_y=True)
    mpl = MplFigure(figsize=(6.4, 3.6), dpi=150, layout="constrained")
    FigureCanvasAgg(mpl)
    ax = mpl.add_subplot()
    _draw(ax, chart, 10.0)
    mpl.canvas.draw()
    lo, hi = ax.get_ylim()
    shown = [t.get_text() for t, v in zip(ax.get_yticklabels(), ax.get_yticks(), strict=True)
             if lo <= v <= hi and t.get_text()]
    assert len(shown) >= 3, shown


# --------------------------------------------------------------------------- the ride study's figures


def test_ride_run_and_speeds_draw_their_figure(capsys, tmp_path):
    run_png, speeds_svg = tmp_path / "run.png", tmp_path / "speeds.svg"
    code, out, err = run(capsys, "ride", "run", "--set", "guideway=rigid", "--plot", str(run_png))
    assert code == 0 and run_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", err
    code, out, err = run(capsys, "ride", "speeds", "--set", "guideway=rigid", "--from", "100", "--to", "600",
                         "--n", "6", "--plot", str(speeds_svg), "--json", str(tmp_path / "s.json"))
    assert "figure written" in err and "Wk-weighted RMS acceleration against speed" in speeds_svg.read_text()


def test_the_ride_speed_figure_draws_the_curve_the_bands_and_the_speeds_not_complete():
    from maglev.models.coupled import CoupledParams
    from maglev.models.irregularity import irregularity
    from maglev.studies.ride import NOT_UNCOMFORTABLE, spectral_ride, speed_curve

    params = CoupledParams(guideway="rigid")
    c = speed_curve(params, irregularity("german-low"), 100.0, 600.0, 6)
    acc, gap = figures.figure_of(c).charts
    curve = acc.lines[0]
    # each drawn value is the spectral method's at that speed, run again on its own
    for v, a in zip(curve.x[[0, -1]], curve.y[[0, -1]], strict=True):
        assert a == pytest.approx(spectral_ride(params, irregularity("german-low"), v).indices.acc_wk_rms)
    band = [ln for ln in acc.lines if "not" not in ln.label and ln.dash]
    assert band and band[0].y.tolist() == [NOT_UNCOMFORTABLE] * 2
    bad = np.array([not p.success for p in c.points])
    rings = [ln for ln in acc.lines if ln.markers]
    if bad.any():
        assert np.concatenate([r.x for r in rings]).tolist() == np.asarray(c.v_kmh)[bad].tolist()
    else:
        assert rings == []


def test_the_ride_run_figure_draws_the_spectrum_in_its_band():
    from maglev.figures.ride import PSD_BAND
    from maglev.models.coupled import CoupledParams
    from maglev.models.irregularity import irregularity
    from maglev.studies.ride import spectral_ride, wk

    r = spectral_ride(CoupledParams(guideway="rigid"), irregularity("german-low"), 300.0)
    (chart,) = figures.figure_of(r).charts
    psd, weighted = chart.lines
    assert chart.log_x and chart.log_y and PSD_BAND[0] <= psd.x.min() and psd.x.max() <= PSD_BAND[1]
    np.testing.assert_allclose(psd.y, np.interp(psd.x, r.f, r.acc_psd), rtol=1e-12)
    np.testing.assert_allclose(weighted.y, psd.y * wk(psd.x) ** 2, rtol=1e-12)
