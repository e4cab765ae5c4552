"""``maglev coupled ...``: JSON fields and status codes, CSV, exit codes, one-line errors for bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev.cli import main
from maglev.models.coupled import CoupledParams
from maglev.studies.coupled import periodic_solution


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_modes_json(capsys):
    code, out, err = run(capsys, "coupled", "modes", "--json", "-")
    assert code == 0, err
    d = json.loads(out)
    assert d["status"] == "complete" and d["success"] is True and d["stable"] is True
    assert len(d["frequencies_hz"]) == len(d["damping_ratios"]) == len(d["labels"])
    assert d["parameters"]["guideway"] == "flexible" and "static_sag" in d["beam"]


def test_periodic_json_matches_the_library(capsys, tmp_path):
    csv = tmp_path / "p.csv"
    code, out, err = run(capsys, "coupled", "periodic", "--f", "1.35", "--set", "A0=5000",
                         "--gain", "3000,60,-3000,-60", "--harmonics", "3", "--json", "-", "--csv", str(csv))
    assert code == 0, err
    d = json.loads(out)
    for key in ("f", "harmonics", "force", "dofs", "a0", "cos", "sin", "amplitude", "stable", "multipliers",
                "validity", "residual", "converged", "h_change", "status", "success", "message"):
        assert key in d
    assert d["dofs"] == ["z_c", "z_f", "z_e", "z_g"] and np.shape(d["cos"]) == (4, 3)
    assert d["parameters"]["controller"] == "state_feedback" and d["parameters"]["f3"] == -3000.0
    ref = periodic_solution(CoupledParams(A0=5000.0).with_gains([3000, 60, -3000, -60]), 1.35, harmonics=3)
    assert np.allclose(d["amplitude"], ref.amplitude, rtol=1e-10)
    assert csv.read_text().splitlines()[0].startswith("harmonic,z_c cos [m]")


def test_travel_and_rigid_errors(capsys):
    code, out, err = run(capsys, "coupled", "travel", "--v", "200", "--set", "n_spans=2", "--json", "-")
    d = json.loads(out)
    assert d["status"] in ("complete", "invalid") and code == (0 if d["status"] == "complete" else 1)
    assert d["max_midspan"] > 0 and d["v_kmh"] == pytest.approx(200.0)
    code, out, err = run(capsys, "coupled", "travel", "--v", "200", "--set", "guideway=rigid")
    assert code == 2 and err.count("\n") == 1 and "flexible" in err


def test_timesim_from_hb_validates_the_orbit(capsys):
    code, out, err = run(capsys, "coupled", "timesim", "--f", "1.35", "--set", "A0=5000", "--periods", "10",
                         "--from-hb", "--json", "-")
    assert code == 0, err
    d = json.loads(out)
    assert d["status"] == "complete" and np.shape(d["steady"]["amplitude"]) == (4, 5)


def test_speeds_json_and_csv(capsys, tmp_path):
    csv = tmp_path / "s.csv"
    code, out, err = run(capsys, "coupled", "speeds", "--from", "100", "--to", "300", "--n", "3",
                         "--set", "n_spans=2", "--json", "-", "--csv", str(csv))
    d = json.loads(out)
    assert code == (0 if d["status"] == "complete" else 1), err
    assert d["v_kmh"] == [100.0, 200.0, 300.0] and len(d["max_gap"]) == 3 and "z_g" in d["resonance_kmh"]
    assert csv.read_text().splitlines()[0] == "v [km/h],max |s| [m],max |w| under vehicle [m],max midspan [m]"


@pytest.mark.parametrize("argv", [
    ("coupled", "periodic", "--f", "-1"),
    ("coupled", "modes", "--set", "n_modes=1.5"),
    ("coupled", "modes", "--gain", "1,2,3"),
    ("coupled", "sweep", "--param", "m_c", "--from", "1", "--to", "2"),
    ("coupled", "frc", "--set", "kp=100"),
    ("coupled", "speeds", "--n", "0"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2 and err.startswith("maglev: error:") and err.count("\n") == 1
