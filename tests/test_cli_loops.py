"""The loop-analysis commands: JSON keys, CSV and figures, one-line errors with exit code 2."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from maglev.cli import main
from maglev.models.guideway import GuidewayParams
from maglev.models.lift import LiftParams
from maglev.studies.guideway import loop as guideway_loop
from maglev.studies.lift import loop as lift_loop

KEYS = ("gain_margin", "phase_margin_deg", "crossover_hz", "delay_margin_s", "disk_margin", "sensitivity_peak",
        "complementary_peak", "status")


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("argv", [
    ("guideway", "margins", "--gain", "K1"), ("guideway", "margins", "--gain", "K", "--current", "coil"),
    ("guideway", "margins", "--gain=4981,92.3,-5101.7,-95.1"), ("lift", "margins", "--set", "kd=60"),
    ("coupled", "margins"), ("coupled", "margins", "--gain=1500,30,-2500,-45"),
    ("guideway", "lqr", "--Q", "0,0,1e6,1e2", "--R", "1", "--margins")])
def test_margins_json_keys(capsys, argv):
    code, out, err = run(capsys, *argv, "--json", "-")
    assert code == 0 and not err
    d = json.loads(out)
    for key in KEYS:
        assert key in d, key
    assert set(d["gain_margin"]) == {"upper", "lower"} and d["status"] == "complete"


def test_margins_json_equals_the_library(capsys):
    _, out, _ = run(capsys, "guideway", "margins", "--gain", "K2", "--json", "-")
    d = json.loads(out)
    a = guideway_loop.margins(GuidewayParams(), "K2")
    assert d["gain_margin"] == {"upper": None, "lower": pytest.approx(a.gain_margin["lower"], rel=1e-12)}
    assert d["phase_margin_deg"] == pytest.approx(a.phase_margin_deg, rel=1e-12)
    _, out, _ = run(capsys, "lift", "margins", "--set", "kp=3000", "--json", "-")
    assert json.loads(out)["gain_margin"]["lower"] == pytest.approx(LiftParams(kp=3000.0).derived().kp_min / 3000)


def test_margins_csv_is_the_bode_nyquist_data(capsys, tmp_path):
    path = tmp_path / "bode.csv"
    code, _, _ = run(capsys, "guideway", "margins", "--gain", "K3", "--csv", str(path))
    assert code == 0
    rows = list(csv.reader(path.open()))
    assert rows[0][:4] == ["f [Hz]", "omega [rad/s]", "L_mag_db [dB]", "L_phase_deg [deg]"]
    f = np.array([float(r[0]) for r in rows[1:]])
    re = np.array([float(r[4]) for r in rows[1:]])
    loop = guideway_loop.loop_of(GuidewayParams(), "K3")
    np.testing.assert_allclose(re, loop.return_ratio(2 * np.pi * f).real, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("argv", [("guideway", "margins"), ("guideway", "locus", "--over", "rho", "--gain", "K1"),
                                  ("lift", "locus", "--over", "kd", "--points", "50"),
                                  ("guideway", "step-info", "--gain", "K")])
def test_plot_writes_a_figure(capsys, tmp_path, argv):
    path = tmp_path / "fig.png"
    code, _, err = run(capsys, *argv, "--plot", str(path))
    assert code == 0 and path.read_bytes()[:4] == b"\x89PNG" and "figure written" in err


def test_locus_json_and_csv(capsys, tmp_path):
    path = tmp_path / "locus.csv"
    code, out, _ = run(capsys, "guideway", "locus", "--gain", "K2", "--over", "rho", "--points", "50", "--json", "-",
                       "--csv", str(path))
    assert code == 0
    d = json.loads(out)
    assert d["parameter"].startswith("rho") and len(d["values"]) == 50 + 1  # the design value is added
    rows = list(csv.reader(path.open()))
    assert len(rows) == 52 and rows[0][2:4] == ["re_1 [1/s]", "im_1 [1/s]"]


def test_step_info_rows_and_exit_code(capsys):
    code, out, _ = run(capsys, "guideway", "step-info", "--gain", "K", "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["passed"] and len(d["rows"]) == 7
    code, out, _ = run(capsys, "guideway", "step-info", "--gain", "K", "--spec", "reference.rise_time=0.01",
                       "--spec", "disturbance.peak=off")
    assert code == 1 and "FAIL  reference.rise_time" in out and "disturbance.peak" not in out


def test_robust_serial_reports_an_unstable_corner(capsys):
    code, out, _ = run(capsys, "lift", "robust", "--set", "kp=700", "--vary", "m_c=4000:13000", "--samples", "10",
                       "--serial", "--json", "-")
    d = json.loads(out)
    assert code == 3 and d["status"] == "unstable"
    assert d["unstable_corners"] == [{"m_c": 13000.0}]
    ref = lift_loop.robustness(LiftParams(kp=700.0), {"m_c": (4000.0, 13000.0)}, samples=10)
    assert d["share_stable"] == pytest.approx(ref.share_stable)


@pytest.mark.parametrize("argv, text", [
    (("guideway", "margins", "--gain", "1,2,3"), "4 entries"),
    (("guideway", "margins", "--gain", "K9"), "neither a preset"),
    (("guideway", "lqr", "--Q", "1,1,1,1", "--R", "0", "--margins"), "R must be positive definite"),
    (("guideway", "lqr", "--Q=-1,1,1,1", "--R", "1"), "positive semidefinite"),
    (("guideway", "locus", "--gain", "1,2,3,4", "--over", "rho"), "weights"),
    (("guideway", "locus", "--over", "f7"), "runs over"),
    (("guideway", "robust", "--vary", "m_e=700:500", "--serial"), "low 700 > high 500"),
    (("guideway", "robust", "--vary", "m_e=-5:600", "--serial"), "non-physical"),
    (("lift", "robust", "--vary", "m_c=-1:5000"), "non-physical"),
    (("coupled", "robust", "--vary", "kp=1:2"), "unknown uncertain parameter"),
    (("guideway", "robust", "--vary", "m_e"), "NAME=LOW:HIGH"),
    (("guideway", "step-info", *[f"--spec={n}=off" for n in guideway_loop.DEFAULT_SPEC.rows]), "empty"),
    (("guideway", "step-info", "--spec", "reference.speed=1"), "unknown specification row"),
    (("lift", "locus", "--points", "1"), "2..100000 points"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, text):
    code, out, err = run(capsys, *argv)
    assert code == 2, (code, err)
    assert err.startswith("maglev: error: ") and text in err and err.count("\n") == 1
    assert "Traceback" not in err
