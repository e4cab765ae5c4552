"""``maglev guideway ...``: JSON fields, CSV, one-line errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from maglev.cli import main
from maglev.models.guideway import PRESETS, GuidewayParams
from maglev.studies import guideway as gw


def run(capsys, *argv):
    code = main(["guideway", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_poles_json(capsys):
    code, out, err = run(capsys, "poles", "--gain", "K1", "--json", "-")
    assert code == 0 and not err
    d = json.loads(out)
    for key in ("open_loop_poles", "zeros", "controllability_rank", "observability_rank", "closed_loop_poles"):
        assert key in d
    assert d["controllability_rank"] == 5 and d["observability_rank"] == 5
    poles = np.array([complex(*p) for p in d["open_loop_poles"]])
    ref = gw.open_loop(GuidewayParams()).poles
    np.testing.assert_allclose(poles, ref, rtol=1e-12)
    assert all(len(z) == 2 for z in d["zeros"])  # complex as [re, im]
    cl = np.array([complex(*p) for p in d["closed_loop_poles"]])
    assert np.all(cl.real < 0)


def test_poles_summary_shows_the_papers_numbers(capsys):
    code, out, _ = run(capsys, "poles")
    assert code == 0
    assert "-11.3708" in out and "rank 5" in out and "8.349" in out


def test_numeric_gain_equals_preset(capsys):
    K = ",".join(f"{k:g}" for k in PRESETS["K2"])
    _, a, _ = run(capsys, "poles", "--gain", K, "--json", "-")
    _, b, _ = run(capsys, "poles", "--gain", "K2", "--json", "-")
    np.testing.assert_allclose(json.loads(a)["closed_loop_poles"], json.loads(b)["closed_loop_poles"], rtol=1e-12)


def test_sim_json_and_csv(capsys, tmp_path):
    path = tmp_path / "sim.csv"
    code, out, err = run(capsys, "sim", "--gain", "K3", "--t-end", "1.0", "--json", "-", "--csv", str(path))
    assert code == 0 and not err
    d = json.loads(out)
    for key in ("t", "gap", "z_e", "z_g", "current", "indices", "ripple", "stable", "events", "message"):
        assert key in d
    assert set(d["indices"]) >= {"alpha", "beta", "gamma"} and set(d["ripple"]) >= {"magnet", "gap"}
    assert d["stable"] is True and d["events"] == [] and d["status"] == "complete"
    ref = gw.simulate(GuidewayParams(), "K3", t_end=1.0)
    assert d["indices"]["alpha"] == pytest.approx(ref.indices["alpha"], rel=1e-12)
    rows = list(csv.reader(path.open()))
    assert rows[0] == ref.table().header == ["t [s]", "gap [m]", "z_e [m]", "z_g [m]", "current [A]", "force [N]"]
    assert len(rows) == 1 + len(d["t"])
    assert path.read_text() == ref.table().csv()  # byte for byte the result's one table


def test_sim_options(capsys):
    code, out, _ = run(capsys, "sim", "--gain", "K", "--current", "coil", "--initial-gap", "0.014",
                       "--t-end", "0.5", "--set", "omega_c=400", "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["current_source"] == "coil" and d["gap"][0] == pytest.approx(0.014)
    code, out, _ = run(capsys, "sim", "--scenario", "step", "--step", "0.002", "--t-end", "0.5")
    assert code == 0 and "step" in out


def test_sim_event_gives_nonzero_exit_and_json(capsys):
    code, out, err = run(capsys, "sim", "--scenario", "disturbance", "--disturbance", "-20000", "--json", "-")
    d = json.loads(out)
    assert code == 3 and d["stable"] is False and d["events"][0]["kind"] == "gap_closed"
    assert d["status"] == "gap_closed" and d["success"] is False


def test_lqr_place_cancel(capsys):
    code, out, _ = run(capsys, "lqr", "--Q", "1e6,1,1e6,1", "--R", "1e-3", "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["stable"] and len(d["K"]) == 4 and d["status"] == "complete"
    ref = gw.lqr_design(GuidewayParams(), [1e6, 1, 1e6, 1], 1e-3)
    np.testing.assert_allclose(d["K"], ref.K, rtol=1e-10)
    code, out, _ = run(capsys, "place", "--poles=-60,-70,-0.3+8j,-0.3-8j", "--json", "-")
    d = json.loads(out)
    got = sorted(complex(*p).real for p in d["closed_loop_poles"])
    assert code == 0 and got == pytest.approx([-70, -60, -0.3, -0.3])
    code, out, _ = run(capsys, "place", "--cancel-zeros", "--gain", "K", "--json", "-")
    assert code == 0 and json.loads(out)["method"] == "cancel_zeros"


def test_sweep_csv_and_json(capsys, tmp_path):
    path = tmp_path / "sweep.csv"
    code, out, _ = run(capsys, "sweep", "--index", "3", "--from", "-9000", "--to", "900", "--n", "20",
                       "--t-end", "0.5", "--csv", str(path), "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["index"] == 3 and d["name"] == "f3" and len(d["values"]) == 20
    assert any(a is None for a in d["alpha"]) and any(a is not None for a in d["alpha"])
    rows = list(csv.reader(path.open()))
    assert rows[0][0] == "f3 [A/m]" and len(rows) == 21
    assert rows[0] == gw.gain_sweep(GuidewayParams(), "K", 2, -9000, 900, 2, t_end=0.1).table().header
    assert d["status"] == "complete"


def test_params_listing(capsys):
    code, out, _ = run(capsys, "params", "--json", "-")
    d = json.loads(out)
    names = [r["name"] for r in d["parameters"]]
    assert code == 0 and "phi_a" in names and "static_deflection" in d["derived"]
    assert d["status"] == "complete"


def test_unstable_gain_in_poles_json_carries_the_status(capsys):
    code, out, _ = run(capsys, "poles", "--gain", "1,1,1,1", "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["status"] == "unstable" and d["stable"] is False


def test_public_helpers_for_other_commands():
    """guideway_params / add_sim_options / simulate_kwargs: one place for the simulate options."""
    import argparse

    from maglev.cli import guideway as cli
    from maglev.cli.common import add_parameter_options

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="study")
    gsub = cli.register(sub)
    assert isinstance(gsub, argparse._SubParsersAction) and "sim" in gsub.choices and "record" not in gsub.choices
    p = argparse.ArgumentParser()
    cli.add_sim_options(p)
    add_parameter_options(p)
    args = p.parse_args(["--scenario", "step", "--step", "0.002", "--t-end", "0.4", "--gain", "K1",
                         "--set", "z0=0.011"])
    kw = cli.simulate_kwargs(args)
    assert kw["scenario"] == "step" and kw["reference_step"] == 0.002 and kw["t_end"] == 0.4
    params = cli.guideway_params(args)
    assert params.z0 == 0.011
    s = gw.simulate(params, args.gain, **kw)
    assert s.reference == pytest.approx(0.013) and s.t[-1] == pytest.approx(0.4)


@pytest.mark.parametrize(
    "argv, text",
    [
        (["sim", "--gain", "1,1,1,1"], "does not stabilise"),
        (["sim", "--gain", "K7"], "preset"),
        (["sim", "--initial-gap", "0"], "initial_gap"),
        (["sim", "--set", "z0=-0.01"], "z0"),
        (["sim", "--set", "bogus=1"], "unknown parameter"),
        (["poles", "--set", "Kz=1e6"], "inconsistent"),
        (["lqr", "--Q", "1,1,1,1", "--R", "0"], "singular"),
        (["lqr", "--Q=-1,1,1,1", "--R", "1"], "semidefinite"),
        (["lqr", "--Q", "1,2,3", "--R", "1"], "4 diagonal"),
        (["lqr", "--Q", "1,1,1,1", "--R", "x"], "numbers"),
        (["place", "--poles", "1,2"], "need 4 poles"),
        (["sweep", "--index", "7", "--from", "0", "--to", "1"], "--index"),
        (["sweep", "--index", "1", "--from", "0", "--to", "1", "--n", "0"], "positive integer"),
        (["sim", "--params", "/nonexistent.toml"], "does not exist"),
    ],
)
def test_bad_input_is_one_line(capsys, argv, text):
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("maglev: error:") and text in lines[0]
    assert "Traceback" not in err
