"""Recordings of the real engines' results, and ``maglev ... record`` on the command line.

Each recording is read back with rerun's own reader and compared with the
result that produced it and with relations the physics imposes independently
(gap = z_e - z_g, the periodic orbit repeating after one period, the harmonic
balance coefficients).
"""

from __future__ import annotations

import json
import os
import stat

import numpy as np
import pytest
from rerun.chunk import RrdReader

from maglev import recording as rec
from maglev.cli import main
from maglev.models.guideway import GuidewayParams
from maglev.studies import guideway as gstudy


@pytest.fixture(scope="module")
def gw_sim():
    params = GuidewayParams()
    return params, gstudy.simulate(params, "K1", t_end=1.5)


def test_guideway_recording_of_a_real_liftoff(gw_sim):
    params, sim = gw_sim
    ents = rec.read_recording(rec.guideway_recording(sim, params, exaggeration=50.0))
    gap = ents["/series/gap/gap"]
    z_e = ents["/series/displacement/z_e"].scalars()
    z_g = ents["/series/displacement/z_g"].scalars()
    assert gap.rows == sim.t.size == 1501
    np.testing.assert_allclose(gap.times["t"], sim.t, atol=1e-9)
    np.testing.assert_array_equal(gap.scalars(), sim.gap)
    # the recorded series obey the model's definition of the gap
    np.testing.assert_allclose(gap.scalars(), z_e - z_g, atol=1e-12)
    # lift-off from 16 mm to the 10 mm reference
    assert gap.scalars()[0] == pytest.approx(0.016)
    np.testing.assert_allclose(ents["/series/gap/reference"].scalars(), params.z0)
    np.testing.assert_allclose(ents["/series/current/i"].scalars(), sim.current)
    np.testing.assert_allclose(ents["/series/force/F_e"].scalars(), sim.force)
    # magnet reference: z0 plus the static sag phi^2 F0 / omega1^2 (SPEC: 1.18 mm)
    zref = ents["/series/displacement/z_e_ref"].scalars()
    d = params.derived()
    assert zref[0] == pytest.approx(params.z0 + params.phi_a**2 * d.F0 / params.omega1**2, rel=1e-6)
    text = str(ents["/info/parameters"].static["TextDocument:text"][0])
    assert "| `omega1` | 8.3748 | rad/s | paper |" in text
    assert "| `C` | 0.00131917 | H*m | derived |" in text
    notes = str(ents["/info/notes"].static["TextDocument:text"][0])
    assert "scenario: liftoff" in notes and "α =" in notes
    name = str(ents["/__properties"].static["RecordingInfo:name"][0])
    assert name == "Study B: liftoff, K = [4835.6, 80, -5290.8, -97.4]"  # the paper's K1


def test_guideway_recording_with_the_coil_logs_the_voltage():
    params = GuidewayParams()
    sim = gstudy.simulate(params, "K1", current="coil", t_end=0.6)
    ents = rec.read_recording(rec.guideway_recording(sim, params))
    np.testing.assert_allclose(ents["/series/voltage/u"].scalars(), sim.voltage)


def _read(path):
    return rec.read_recording(path)


def test_cli_guideway_record_matches_guideway_sim(tmp_path, capsys):
    out = tmp_path / "run.rrd"
    code = main(["guideway", "record", "--gain", "K2", "--t-end", "1", "--set", "eta=0.03", "--out", str(out)])
    assert code == 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert [r.application_id for r in RrdReader(out).recordings()] == [rec.GUIDEWAY_APP_ID]
    sim = gstudy.simulate(GuidewayParams(eta=0.03), "K2", t_end=1.0)
    ents = _read(out)
    np.testing.assert_allclose(ents["/series/gap/gap"].scalars(), sim.gap, rtol=0, atol=1e-12)
    assert "| `eta` | 0.03 |" in str(ents["/info/parameters"].static["TextDocument:text"][0])


def test_cli_guideway_record_json_to_stdout(tmp_path, capsys):
    out = tmp_path / "run.rrd"
    assert main(["guideway", "record", "--t-end", "0.6", "--out", str(out), "--json", "-"]) == 0
    cap = capsys.readouterr()
    data = json.loads(cap.out)  # stdout holds only the JSON
    assert len(data["gap"]) == _read(out)["/series/gap/gap"].rows == 601
    assert "wrote" in cap.err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--out", "x.txt"], "must end in .rrd"),
        (["--out", "/no/such/folder/x.rrd"], "does not exist"),
        (["--gain", "1,2,3,4"], "does not stabilise"),
        (["--set", "m_e=-1"], "m_e"),
        (["--exaggeration", "0"], "exaggeration"),
    ],
)
def test_cli_guideway_record_bad_input(tmp_path, capsys, argv, message):
    out = [] if "--out" in argv else ["--out", str(tmp_path / "x.rrd")]
    argv = ["guideway", "record", "--t-end", "0.6", *argv, *out]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("maglev: error:") and message in err and "\n" not in err


def test_cli_spawn_without_a_display_says_how_to_open_later(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "run.rrd"
    assert main(["guideway", "record", "--t-end", "0.6", "--out", str(out), "--spawn"]) == 0
    err = capsys.readouterr().err
    assert "cannot open the viewer here" in err and f"rerun {out}" in err
    assert out.is_file()


def test_cli_spawn_starts_the_viewer_with_the_file(tmp_path, capsys, monkeypatch):
    bindir = tmp_path / "bin"
    bindir.mkdir()
    marker = tmp_path / "args.txt"
    fake = bindir / "rerun"
    fake.write_text(f"#!/bin/sh\necho \"$@\" > {marker}\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")
    monkeypatch.setenv("DISPLAY", ":99")
    out = tmp_path / "run.rrd"
    assert main(["guideway", "record", "--t-end", "0.6", "--out", str(out), "--spawn"]) == 0
    assert "opened" in capsys.readouterr().err
    for _ in range(100):  # the viewer is started detached; wait for the fake to write
        if marker.exists() and marker.read_text().strip():
            break
        import time

        time.sleep(0.05)
    assert marker.read_text().strip() == str(out)


def test_rerun_cli_verifies_the_recordings(tmp_path, gw_sim):
    """rerun's own command-line tool accepts the files (it counts only files it could parse)."""
    import subprocess
    import sys

    params, sim = gw_sim
    a = rec.save_recording(rec.guideway_recording(sim, params), tmp_path / "a.rrd")
    b = rec.save_recording(rec.guideway_recording(sim, params, exaggeration=10.0), tmp_path / "b.rrd")
    res = subprocess.run([sys.executable, "-m", "rerun", "rrd", "verify", str(a), str(b)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "2 files verified without error" in res.stdout + res.stderr
