"""``maglev lift|coupled|duffing boundary``: the JSON schema of a boundary, bad input as one line and exit 2."""

from __future__ import annotations

import json

import pytest

from maglev.cli import main


def run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_duffing_fold_boundary_json(tmp_path, capsys):
    path = tmp_path / "b.json"
    code, out, _ = run(["duffing", "boundary", "--vary", "F", "--vmin", "0.005", "--vmax", "0.3", "--json",
                        str(path), "--csv", str(tmp_path / "b.csv")], capsys)
    assert code == 0 and "cusp" in out
    d = json.loads(path.read_text())
    assert d["status"] == "complete" and d["message"] and d["param"] == "omega" and d["vary"] == "F"
    (curve,) = d["curves"]
    assert curve["kind"] == "fold" and curve["status"] == "complete"
    p = curve["points"][0]
    assert {"omega", "F", "amplitude1"} <= set(p)
    (cusp,) = [q for q in d["codim2"] if q["kind"] == "cusp"]
    assert {"omega", "F"} <= set(cusp)
    assert (tmp_path / "b.csv").read_text().startswith("curve")


def test_lift_equilibrium_boundary_json(capsys):
    code, out, _ = run(["lift", "boundary", "--kind", "equilibrium", "--param", "kp", "--vary", "kd", "--vmin", "5",
                        "--vmax", "120", "--json", "-"], capsys)
    assert code == 0
    d = json.loads(out)
    (curve,) = d["curves"]
    assert curve["kind"] == "equilibrium"
    for p in curve["points"]:
        assert {"kp", "kd", "crossing", "omega"} <= set(p) and p["crossing"] == "real" and p["omega"] == 0.0


@pytest.mark.parametrize("argv, words", [
    (["lift", "boundary", "--vary", "f", "--vmin", "1", "--vmax", "2"], "two different parameters"),
    (["lift", "boundary", "--vary", "A0", "--vmin", "2", "--vmax", "1"], "--vmin must be below --vmax"),
    (["lift", "boundary", "--vary", "A0", "--vmin", "1", "--vmax", "1"], "--vmin must be below --vmax"),
    (["lift", "boundary", "--vary", "mass", "--vmin", "1", "--vmax", "2"], "not a parameter"),
    (["lift", "boundary", "--kind", "hopf", "--vary", "A0", "--vmin", "1", "--vmax", "2"], "unknown kind"),
    (["duffing", "boundary", "--kind", "ns", "--vary", "F", "--vmin", "0.01", "--vmax", "1"], "no Neimark-Sacker"),
    (["duffing", "boundary", "--kind", "equilibrium", "--vary", "F", "--vmin", "0.01", "--vmax", "1"],
     "no equilibrium"),
    (["coupled", "boundary", "--kind", "equilibrium", "--param", "kp", "--vary", "A0", "--vmin", "1", "--vmax", "2"],
     "not a parameter of the equilibrium"),
    (["lift", "boundary", "--kind", "pd", "--vary", "A0", "--vmin", "1", "--vmax", "2", "--method", "shooting"],
     "shooting traces fold curves only"),
    (["lift", "boundary", "--vary", "A0", "--vmin", "1", "--vmax", "2", "--method", "magic"], "--method 'magic'"),
])
def test_bad_input_is_one_line_and_exit_2(argv, words, capsys):
    code, out, err = run(argv, capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("maglev: error: ") and words in err


def test_a_range_without_a_bifurcation_is_an_answer(capsys):
    code, out, _ = run(["lift", "boundary", "--vary", "A0", "--vmin", "1000", "--vmax", "3000", "--fmin", "0.5",
                        "--fmax", "2", "--seeds", "2", "--json", "-"], capsys)
    d = json.loads(out)
    assert code == 0 and d["status"] == "complete" and d["curves"] == [] and d["message"].startswith("no fold")


@pytest.mark.slow
def test_lift_period_doubling_brings_its_period2_orbit(tmp_path, capsys):
    """Study A at kp 5000, kd 40, A0 24-25 kN: the period-doubling curve and the period-2 orbit switched onto at
    its seed, in the JSON (kind ``period2``, amplitude at f/2, stability) and as the figure's second chart."""
    from maglev.figures.boundary import boundary_figure  # noqa: F401  (the figure the --plot option draws)

    path, png = tmp_path / "b.json", tmp_path / "b.png"
    code, out, _ = run(["lift", "boundary", "--kind", "pd", "--set", "kp=5000", "--set", "kd=40", "--vary", "A0",
                        "--vmin", "24000", "--vmax", "25000", "--fmin", "0.5", "--fmax", "2", "--seeds", "2",
                        "--json", str(path), "--plot", str(png)], capsys)
    d = json.loads(path.read_text())
    assert out.startswith("[complete] ") and not out.startswith("[complete] [")
    pd, p2 = ([c for c in d["curves"] if c["kind"] == k] for k in ("pd", "period2"))
    assert pd and p2 and p2[0]["status"] == "complete"
    pts = p2[0]["points"]
    assert {"f", "A0", "amplitude_half", "amplitude1", "stable", "multiplier_max"} <= set(pts[0])
    assert len({p["A0"] for p in pts}) == 1 and p2[0]["seed"] in (24000.0, 25000.0)
    # it starts at the period doubling of its A0 (to the subharmonic balance's own accuracy, 1e-3)
    at = [p for p in pd[0]["points"] if p["A0"] == pts[0]["A0"]]
    assert at and min(abs(p["f"] - at[0]["f"]) for p in pts) < 1e-3 * at[0]["f"]
    assert png.stat().st_size > 1000
