"""``maglev ride ...``: the JSON keys and statuses of run, speeds and psd, the CSV, exit codes, and one line on
stderr with exit 2 for bad input; ``maglev coupled speeds`` says why each run is not complete."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev.cli import main
from maglev.models.coupled import CoupledParams
from maglev.models.irregularity import irregularity
from maglev.studies.ride import spectral_ride

KEYS = ("acc_rms", "acc_wk_rms", "sperling_wz", "gap_rms", "irregularity_rms", "method", "status", "success",
        "message")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_run_spectral_json_and_csv(capsys, tmp_path):
    csv = tmp_path / "psd.csv"
    code, out, err = run(capsys, "ride", "run", "--v", "250", "--set", "guideway=rigid", "--set", "kd=60",
                         "--json", "-", "--csv", str(csv))
    assert code == 0, err
    d = json.loads(out)
    for k in KEYS:
        assert k in d
    assert d["method"] == "spectral" and d["status"] == "complete" and d["success"] is True
    ref = spectral_ride(CoupledParams(guideway="rigid", kd=60.0), irregularity("german-low"), 250.0)
    assert d["acc_wk_rms"] == pytest.approx(ref.indices.acc_wk_rms, rel=1e-12)
    assert d["irregularity_rms"] == pytest.approx(irregularity("german-low").rms(), rel=1e-12)
    assert d["parameters"]["kd"] == 60.0 and d["comfort"] == "not uncomfortable"
    assert csv.read_text().splitlines()[0] == ("f [Hz],acceleration PSD [(m/s^2)^2/Hz],"
                                               "Wk-weighted acceleration PSD [(m/s^2)^2/Hz],gap PSD [m^2/Hz]")


def test_run_montecarlo_on_both_guideways(capsys, tmp_path):
    series = tmp_path / "series.csv"
    code, out, err = run(capsys, "ride", "run", "--v", "200", "--set", "guideway=rigid", "--method", "montecarlo",
                         "--seeds", "3", "--length", "400", "--force", "exact", "--json", "-", "--series",
                         str(series))
    assert code == 0, err
    d = json.loads(out)
    assert d["method"] == "montecarlo" and d["samples"] == 3 and d["seeds"] == [0, 1, 2]
    lo, hi = d["interval"]["acc_wk_rms"]
    assert lo <= d["acc_wk_rms"] <= hi and d["force"] == "exact"
    assert series.read_text().splitlines()[0].startswith("t [s],x [m],z_r [m]")
    # the default guideway is flexible: auto takes Monte Carlo over the spans
    code, out, err = run(capsys, "ride", "run", "--v", "60", "--seeds", "1", "--length", "100", "--json", "-")
    d = json.loads(out)
    assert code == (0 if d["status"] == "complete" else 1) and d["guideway"] == "flexible"
    assert d["method"] == "montecarlo" and d["gap_rms"] > 0


def test_speeds_and_psd(capsys, tmp_path):
    code, out, err = run(capsys, "ride", "speeds", "--from", "100", "--to", "600", "--n", "6", "--set",
                         "guideway=rigid", "--spectrum", "german-high", "--json", "-")
    d = json.loads(out)
    assert len(d["points"]) == 6 and all(k in d["points"][0] for k in KEYS)
    statuses = [p["status"] for p in d["points"]]
    assert "invalid" in statuses and d["status"] == "invalid" and code == 1  # the current reverses at speed
    assert "current" in d["message"]
    code, out, err = run(capsys, "ride", "psd", "--spectrum", "german-high", "--length", "500", "--json", "-")
    assert code == 0, err
    d = json.loads(out)
    assert d["irregularity_rms"] == pytest.approx(irregularity("german-high").rms())
    assert d["sample"]["rms"] == pytest.approx(d["irregularity_rms"], rel=0.05)
    assert np.all(np.array(d["S"]) > 0) and len(d["Omega"]) == len(d["S"])
    code, out, err = run(capsys, "ride", "limit", "--spectrum", "german-high", "--json", "-")
    d = json.loads(out)
    assert code == 0 and 300 < d["v_kmh"] < 700


@pytest.mark.parametrize("text, argv", [
    ("wavelength [m],S\n10,1e-6\n5,-2e-7\n", ()),  # a PSD file with a negative value
    ("wavelength [m]\n10\n5\n", ()),  # one column
    (None, ("--lambda-min", "50", "--lambda-max", "5")),  # the band upside down
    (None, ("--v", "0")),  # v <= 0
    (None, ("--v=-100",)),
    (None, ("--seeds", "0", "--method", "montecarlo")),  # no samples
    (None, ("--method", "spectral", "--set", "guideway=flexible")),  # the spectral method needs a rigid guideway
    (None, ("--level", "x")),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, text, argv):
    args = ["ride", "run", "--set", "guideway=rigid"]
    if text is not None:
        f = tmp_path / "psd.csv"
        f.write_text(text)
        args += ["--spectrum", str(f)]
    code, out, err = run(capsys, *args, *argv)
    assert code == 2 and err.count("\n") == 1 and err.startswith("maglev: error:"), err


def test_coupled_speeds_say_why_each_run_is_not_complete(capsys):
    # from 350 km/h the current reverses for an instant at each pier: well under the share a run may spend
    # there, so the runs are complete and say so
    code, out, err = run(capsys, "coupled", "speeds", "--from", "300", "--to", "420", "--n", "3", "--set",
                         "n_spans=3", "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["status"] == "complete" and set(d["statuses"]) == {"complete"}
    brief = [m for m in d["messages"] if "negative for only" in m]
    assert len(brief) == 2 and all("a pier" in m for m in brief)
    # a doubled kd closes the gap at the first pier: each run that is not complete says why
    code, out, err = run(capsys, "coupled", "speeds", "--from", "300", "--to", "420", "--n", "3", "--set",
                         "n_spans=3", "--set", "kd=80", "--json", "-")
    d = json.loads(out)
    assert code == 3 and d["status"] == "failed"  # the gap closed: a failure (exit code 3)
    bad = [m for m, s in zip(d["messages"], d["statuses"], strict=True) if s != "complete"]
    assert len(bad) == 2 and all("gap closed" in m for m in bad)
    assert "gap closed" in d["message"] and "km/h" in d["message"]
    code, out, err = run(capsys, "coupled", "speeds", "--from", "300", "--to", "420", "--n", "3", "--set",
                         "n_spans=3", "--set", "kd=80")
    lines = out.splitlines()
    assert any(line.strip().startswith(("380 km/h [gap_closed]", "420 km/h [gap_closed]")) for line in lines[1:])


def test_coupled_travel_has_a_default_speed(capsys):
    code, out, err = run(capsys, "coupled", "travel", "--set", "n_spans=2", "--json", "-")
    d = json.loads(out)
    assert d["v_kmh"] == pytest.approx(300.0) and code in (0, 1)


def test_a_measured_profile_from_the_command_line(capsys, tmp_path):
    src = irregularity("german-low").sample(400.0, seed=9)
    f = tmp_path / "rail.csv"
    f.write_text("x [m],z [m]\n" + "\n".join(f"{a:.5f},{b:.8g}" for a, b in zip(src.x, src.z, strict=True)))
    code, out, err = run(capsys, "ride", "run", "--v", "150", "--set", "guideway=rigid", "--profile", str(f),
                         "--method", "montecarlo", "--length", "1000", "--json", "-")
    d = json.loads(out)
    assert code == 0, err
    assert d["spectrum"] == "rail.csv" and d["samples"] == 1 and d["seeds"] == [None] and "repeats" in d["message"]
    code, out, err = run(capsys, "ride", "run", "--v", "150", "--set", "guideway=rigid", "--profile", str(f),
                         "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["method"] == "spectral" and d["irregularity_rms"] == pytest.approx(src.rms, rel=0.1)
