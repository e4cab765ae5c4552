"""The ride view without a browser: set handle values from Python, wait for the workers, check the plots, the
statuses, the 3D track, the lesson and the exports against the library called directly."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from app.panels import ride_view as view
from app.panels.lessons import LESSONS, LessonsPanel
from app.panels.ride import LIVE_SPEEDS, RidePanel
from maglev.models.coupled import CoupledParams
from maglev.models.irregularity import irregularity
from maglev.recording import read_recording
from maglev.status import Status
from maglev.studies import ride as study


class Log:
    enabled = True

    def __init__(self):
        self.runs = []

    def log(self, kind, *payload):
        self.runs.append((kind, payload))


@pytest.fixture
def panel(server):
    downloads, tracks = [], []
    p = RidePanel(server.gui, server.gui.add_folder("plots ride"), send_file=lambda n, d: downloads.append((n, d)),
                  on_track=tracks.append)
    p.downloads, p.tracks = downloads, tracks
    p.session_log = Log()
    p.ensure_live()
    assert p.live_worker.wait_idle(60)
    yield p
    p.close()
    p.folder.remove()


def test_the_live_view_is_the_spectral_method(panel):
    res = panel.live_result
    rigid = CoupledParams(guideway="rigid")
    ref = study.spectral_ride(rigid, irregularity("german-low"), 300.0)
    assert res.point.indices.acc_wk_rms == ref.indices.acc_wk_rms and res.point.status == Status.COMPLETE
    assert "maglev-ok" in panel.status.content and f"{ref.indices.acc_wk_rms:.3g}" in panel.indices.content
    # the speed chart: the live curve over the whole range, the comfort bands, this speed marked
    curve = study.speed_curve(rigid, irregularity("german-low"), *LIVE_SPEEDS, method="spectral")
    labels = [s.get("label", "") for s in panel.curve_plot.last.series]
    assert any("not uncomfortable" in x or "a little uncomfortable" in x for x in labels)
    assert any(x == "this speed" for x in labels)
    data = np.concatenate([np.asarray(d, dtype=float) for d in panel.curve_plot.last.data[1:]])
    assert np.nanmax(data) >= curve.values("acc_wk_rms").max() - 1e-12
    assert panel.psd_plot.version >= 1 and panel.sample_plot.version >= 1 and panel.acc_plot.version >= 1
    assert panel.session_log.runs and panel.session_log.runs[-1][0] == "ride-run"


def test_a_slider_reruns_and_the_3d_follows_the_rough_rail(panel):
    panel.speed.value = 450.0
    assert panel.live_worker.wait_idle(60)
    assert panel.live_result.request.v_kmh == 450.0
    tr = panel.tracks[-1]
    s = panel.live_result.series
    # the vehicle travels along the rail at 450 km/h; the rail under the magnet is the sample's profile
    assert np.allclose(np.diff(tr.x) / np.diff(tr.t), 450.0 / 3.6)
    assert np.allclose(tr.z_g, np.interp(tr.x, s.x - s.x[0], s.rail))
    assert tr.gap0 == CoupledParams().delta0
    # a travelling track (the guideway moves under the vehicle) whose rails carry the whole rough profile
    assert tr.spans is not None and tr.spans.shape[0] * 25.0 > tr.x[-1] and not np.any(tr.spans)
    assert np.array_equal(tr.rail[1], s.rail) and np.allclose(tr.rail[0], s.x - s.x[0])


def test_a_doubtful_result_is_not_green(panel):
    panel.set_values(spectrum="german-high", speed=500.0)
    assert panel.live_worker.wait_idle(60)
    assert panel.live_result.point.status == Status.INVALID
    assert "maglev-warn" in panel.status.content and "maglev-ok" not in panel.status.content


def test_monte_carlo_run_logs_draws_and_exports(panel):
    panel.guideway.value = "rigid"
    panel.seeds.value = 2
    panel.length.value = 300.0
    panel.request_run()
    assert panel.run_worker.wait_idle(120)
    r = panel.run_result
    assert r.method == "montecarlo" and r.samples == 2 and r.guideway == "rigid"
    assert "Monte Carlo" in panel.run_info.content and panel.session_log.runs[-1][1][1] is r
    name, data = panel.export_as("Result JSON")
    assert name == "ride.json" and json.loads(data)["method"] == "montecarlo"
    name, data = panel.export_as("Recording (.rrd)")
    assert "/series/acceleration/car" in read_recording(data)
    name, data = panel.export_as("Curve CSV")
    assert data.decode().splitlines()[0].startswith("v [km/h]")


def test_an_uploaded_table_and_a_bad_one(panel, tmp_path):
    panel.use_table("bad.csv", b"wavelength [m],S\n10,1e-6\n5,-1e-7\n")
    assert "Cannot use bad.csv" in panel.status.content
    g = irregularity("german-high")
    lam = np.geomspace(0.8, 120.0, 60)
    text = "wavelength [m],S\n" + "\n".join(f"{x:.8g},{s:.8g}" for x, s in zip(lam, g.spectrum.psd(2 * np.pi / lam),
                                                                             strict=True))
    panel.use_table("mine.csv", text.encode())
    assert panel.live_worker.wait_idle(60)
    assert panel.live_result.point.spectrum == "mine.csv"
    assert panel.live_result.point.irregularity_rms == pytest.approx(g.rms(), rel=0.01)


def test_the_lesson_opens_the_ride_view_with_its_values(panel, server):
    opened = []
    lessons = LessonsPanel(server.gui, lift=None, guideway=None, duffing=None, ride=panel, open_study=opened.append)
    lesson = next(x for x in LESSONS if x.study == "ride")
    lessons.open(lesson)
    assert panel.live_worker.wait_idle(60)
    assert opened == ["ride"] and panel.live_result.request.spectrum == "german-high"
    pt = panel.live_result.point
    # what the caption claims: about 0.31 m/s^2 at 500 km/h, invalid (the current) from about 345 km/h on
    assert pt.indices.acc_wk_rms == pytest.approx(0.31, abs=0.01) and pt.status == Status.INVALID
    first_bad = next(p for p in panel.live_result.curve.points if p.status != Status.COMPLETE)
    assert 340.0 <= first_bad.v_kmh <= 360.0 and "current" in first_bad.message  # what the speed chart shows
    rigid = CoupledParams(guideway="rigid")
    assert study.spectral_ride(rigid, irregularity("german-high"), 335.0).status == Status.COMPLETE
    low = irregularity("german-low")
    assert study.spectral_ride(rigid, low, 600.0).indices.acc_wk_rms < 0.315  # comfort beyond 600 km/h
    assert study.spectral_ride(rigid, low, 490.0).status == Status.COMPLETE
    assert study.spectral_ride(rigid, low, 515.0).status == Status.INVALID


def test_plot_helpers_are_pure():
    curve = study.speed_curve(CoupledParams(guideway="rigid"), irregularity("german-high"), 200, 600, 9)
    layers = view.speed_layers(curve, 400.0)
    assert any(layer.markers and layer.color == view.plots.RED for layer in layers)  # the invalid speeds
    bands = view.band_layers((20.0, 600.0), 0.9)
    assert [b.y[0] for b in bands] == [0.315, 0.5, 0.8]
    time.sleep(0)


def test_the_two_methods_are_named_and_compared_like_with_like(panel):
    """At 200 km/h the spectral method (rigid, linearised) and Monte Carlo on the flexible guideway differ
    (0.115 against about 0.186 m/s^2 Wk-weighted): the view names each and says why; Monte Carlo on the rigid
    guideway, the spectral method's model, holds the spectral value in its 95 % interval (and the flexible
    one does not: it is another model)."""
    panel.set_values(speed=200.0)
    assert panel.live_worker.wait_idle(60)
    spectral = study.spectral_ride(CoupledParams(guideway="rigid"), irregularity("german-low"), 200.0)
    assert panel.live_result.point.indices.acc_wk_rms == spectral.indices.acc_wk_rms
    panel.seeds.value, panel.length.value = 4, 1000.0
    panel.guideway.value = "flexible"
    panel.request_run()
    assert panel.run_worker.wait_idle(120)
    flex = panel.run_result
    lo, hi = flex.interval["acc_wk_rms"]
    assert flex.guideway == "flexible" and not lo <= spectral.indices.acc_wk_rms <= hi  # another model
    text, agree = view.comparison(panel.live_result.point, flex)
    assert agree is None and "Not the same model" in text and "rigid guideway" in text
    info = panel.run_info.content
    assert "spectral method (rigid guideway, linearised magnet)" in info
    assert "Monte Carlo (flexible guideway, taylor3 magnet, 4 samples)" in info and "Not the same model" in info
    # like with like: the same rail's samples on the rigid guideway
    panel.compare_like_with_like()
    assert panel.run_worker.wait_idle(120)
    rigid = panel.run_result
    assert rigid.guideway == "rigid" and panel.guideway.value == "rigid"
    lo, hi = rigid.interval["acc_wk_rms"]
    assert lo <= spectral.indices.acc_wk_rms <= hi and hi - lo < 0.25 * rigid.indices.acc_wk_rms
    direct = study.montecarlo_ride(CoupledParams(guideway="rigid"), irregularity("german-low"), 200.0, seeds=4,
                                   length=1000.0, force="taylor3")
    assert rigid.indices.acc_wk_rms == pytest.approx(direct.indices.acc_wk_rms, rel=1e-9)
    text, agree = view.comparison(panel.live_result.point, rigid)
    assert agree is True and "agree on the same model" in panel.run_info.content
    # a new speed: the comparison says the run is at another speed instead of comparing
    panel.set_values(speed=250.0)
    assert panel.live_worker.wait_idle(60)
    assert "run Monte Carlo again at this speed" in panel.run_info.content
