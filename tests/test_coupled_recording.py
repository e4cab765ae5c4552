"""Study C recordings: written from real runs, read back with rerun's reader, compared with the results."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev import geometry
from maglev.cli import main
from maglev.errors import ParameterError
from maglev.models.coupled import CoupledParams
from maglev.recording import coupled_recording, read_recording
from maglev.recording.coupled import MAX_FRAMES, span_line
from maglev.studies.coupled import time_simulation, travel

P = CoupledParams(n_spans=3.0)


@pytest.fixture(scope="module")
def run():
    return travel(P, 250.0)


def test_travel_series_are_the_results(run):
    ents = read_recording(coupled_recording(P, travel=run, exaggeration=20.0))
    for entity, ref in (("z_c", run.q[0]), ("z_e", run.q[2]), ("z_g", run.deflection)):
        e = ents[f"/series/displacement/{entity}"]
        assert np.allclose(e.times["t"], run.t, atol=1e-9) and np.allclose(e.scalars(), ref, rtol=1e-12, atol=0)
    assert np.allclose(ents["/series/gap/s"].scalars(), run.gap)
    assert np.allclose(ents["/series/position/x"].scalars(), run.x)
    for k in range(3):
        assert np.allclose(ents[f"/series/midspan/span_{k + 1}"].scalars(), run.midspan[k])


def test_travel_3d_moves_the_vehicle_along_and_bends_each_span(run):
    ex = 20.0
    ents = read_recording(coupled_recording(P, travel=run, exaggeration=ex))
    car = ents["/world/vehicle/car"]
    tf = car.times["t"]
    assert 2 <= tf.size <= MAX_FRAMES
    tr = np.asarray(car.components["Transform3D:translation"], dtype=float).reshape(-1, 3)
    # the car travels with x = v t and moves up by its exaggerated displacement
    assert np.allclose(tr[:, 0], run.v * tf, atol=1e-9)
    assert np.allclose(tr[:, 2], -ex * np.interp(tf, run.t, run.q[0]), atol=1e-9)
    assert tr[-1, 0] == pytest.approx(3 * P.span, rel=1e-6)
    for k in range(3):
        span = ents[f"/world/guideway/span_{k + 1}"]
        strips = span.components["LineStrips3D:strips"]
        j = len(strips) // 2
        pts = np.asarray(strips[j][0] if np.ndim(strips[j][0]) == 2 else strips[j], dtype=float).reshape(-1, 3)
        w_mid = np.interp(span.times["t"][j], run.t, run.midspan[k])
        assert np.allclose(pts, span_line(k, w_mid, P.span, ex), atol=1e-6)
        assert pts[0, 0] == pytest.approx(k * P.span) and pts[-1, 0] == pytest.approx((k + 1) * P.span)
    assert {f"/world/guideway/pier_{k}" for k in range(4)} <= set(ents)
    notes = ents["/info/notes"].static["TextDocument:text"]
    assert run.status.value in str(notes)


def test_c1_time_integration_recording():
    sim = time_simulation(CoupledParams(A0=5000.0), 3.0, periods=5)
    ents = read_recording(coupled_recording(CoupledParams(A0=5000.0), sim=sim))
    assert np.allclose(ents["/series/displacement/z_g"].scalars(), sim.q[3])
    assert np.allclose(ents["/series/gap/s"].scalars(), sim.gap)
    assert "/world/guideway/span_1" in ents and "/series/midspan/span_1" not in ents
    ex = geometry.auto_exaggeration([sim.q[0], sim.q[1], sim.q[2], sim.q[3]])
    tr = np.asarray(ents["/world/vehicle/magnet_left"].components["Transform3D:translation"]).reshape(-1, 3)
    assert np.allclose(tr[:, 0], P.span / 2)  # the unit stays at mid-span
    assert np.max(np.abs(tr[:, 2])) == pytest.approx(ex * np.max(np.abs(sim.q[2])), rel=0.05)


def test_bad_input():
    with pytest.raises(ParameterError):
        coupled_recording(P)
    with pytest.raises(ParameterError):
        coupled_recording(P, travel=travel(P.replace(n_spans=1.0), 300.0), exaggeration=-1.0)


def test_cli_record(capsys, tmp_path):
    out = tmp_path / "c.rrd"
    code = main(["coupled", "record", "--v", "300", "--set", "n_spans=2", "--out", str(out), "--json", "-"])
    stdout, err = capsys.readouterr()
    d = json.loads(stdout)
    assert code == (0 if d["status"] == "complete" else 1) and out.exists()
    ents = read_recording(out)
    assert np.max(ents["/series/position/x"].scalars()) == pytest.approx(2 * P.span, rel=1e-6)
    assert code == 0 or d["status"] == "invalid"
    code = main(["coupled", "record", "--out", str(tmp_path / "x.rrd")])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1
    code = main(["coupled", "record", "--v", "300", "--out", str(tmp_path / "x.txt")])
    _, err = capsys.readouterr()
    assert code == 2 and ".rrd" in err
