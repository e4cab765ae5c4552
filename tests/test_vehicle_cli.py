"""``maglev vehicle ...``: the JSON keys the issue names, bad layouts as one line and exit code 2."""

from __future__ import annotations

import json

import pytest

from maglev.cli import main


def _json(capsys, argv) -> tuple[int, dict]:
    code = main(argv + ["--json", "-"])
    return code, json.loads(capsys.readouterr().out)


def test_modes_lists_kind_frequency_and_damping(capsys):
    code, d = _json(capsys, ["vehicle", "modes", "--set", "guideway=rigid"])
    assert code == 0 and d["status"] == "complete"
    kinds = [m["kind"] for m in d["modes"]]
    assert kinds.count("bounce") == 1 and kinds.count("pitch") == 1 and "module" in kinds
    for m in d["modes"]:
        assert m["f_hz"] > 0 and 0 < m["damping"] <= 1


def test_layout_is_set_like_any_parameter(capsys):
    code, d = _json(capsys, ["vehicle", "modes", "--set", "modules=2", "--set", "magnets_per_module=3",
                             "--set", "module_spacing=12"])
    assert code == 0
    assert sum(name.startswith("z_e") for name in d["dofs"]) == 6 and "z_g" in d["dofs"]


def test_ride_gives_three_positions_with_the_ride_run_keys_and_every_magnet(capsys):
    code, d = _json(capsys, ["vehicle", "ride", "--v", "300"])
    assert code == 0
    code2, single = _json(capsys, ["ride", "run", "--v", "300", "--set", "guideway=rigid"])
    assert set(d["positions"]) == {"front", "centre", "rear"}
    keys = {"acc_rms", "acc_wk_rms", "sperling_wz", "gap_rms", "current_rms", "skid_per_km"}
    assert keys <= set(d["positions"]["front"]) and keys <= set(single)
    assert len(d["magnets"]) == 8 and {"gap_rms", "current_rms", "min_current"} <= set(d["magnets"][0])


def test_travel_and_periodic_run(capsys):
    code, d = _json(capsys, ["vehicle", "travel", "--v", "150", "--set", "n_spans=2"])
    assert code == 0 and d["max_gap"] > 0 and len(d["max_gap_per_magnet"]) == 8
    code, d = _json(capsys, ["vehicle", "periodic", "--f", "1", "--set", "lift_front=0.7"])
    assert code == 0 and d["body"]["front"][0] > d["body"]["rear"][0]


def test_a_linearised_run_whose_current_reverses_is_invalid(capsys):
    """The linearised magnets obey the same rule as the nonlinear ones: a coil current below zero for more
    than 1 % of the run is outside every force model without clipping (a real magnet cannot push)."""
    code, d = _json(capsys, ["vehicle", "travel", "--v", "500", "--set", "n_spans=3"])
    assert d["status"] == "invalid" and code != 0 and "coil current becomes negative" in d["message"]


@pytest.mark.parametrize("setting, words", [
    ("module_spacing=9", "outside the car body"),
    ("magnet_spacing=1", "magnets overlap"),
    ("modules=0", "at least one levitation module"),
    ("body_gyration=20", "pitch inertia"),
])
def test_bad_layout_is_one_line_and_exit_2(capsys, setting, words):
    assert main(["vehicle", "modes", "--set", setting]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("maglev: error: ") and words in err[0]


def test_modes_csv_has_the_energy_shares(tmp_path, capsys):
    path = tmp_path / "modes.csv"
    assert main(["vehicle", "modes", "--set", "guideway=rigid", "--csv", str(path)]) == 0
    head, first = path.read_text().splitlines()[:2]
    assert head.startswith("f [Hz],damping ratio,number,bounce share,pitch share")
    row = [float(x) for x in first.split(",")]
    assert abs(sum(row[3:]) - 1.0) < 1e-9 and max(row[3:5]) > 0.5  # the first mode is the body's


def test_periodic_solves_the_nonlinear_car_and_lists_every_magnets_margins(capsys):
    code, d = _json(capsys, ["vehicle", "periodic", "--f", "1", "--set", "guideway=rigid", "--set", "A0=16000",
                             "--set", "lift_front=0.7", "--force", "bounded", "--method", "shooting"])
    assert code == 0 and d["method"] == "shooting" and d["force"] == "bounded" and d["success"]
    assert len(d["magnets"]) == 8 and {"gap_margin", "current_min", "rail_contact"} <= set(d["magnets"][0])
    assert any(m["current_zero"] > 0 for m in d["magnets"])  # a front magnet's current clips
    assert d["body"]["front"][0] > d["body"]["rear"][0] and d["reported_magnet"] == "1.1"
    code, lin = _json(capsys, ["vehicle", "periodic", "--f", "1", "--set", "guideway=rigid", "--method", "linear"])
    assert code == 0 and lin["method"] == "linear"


def test_travel_takes_every_magnets_force_model(capsys):
    code, d = _json(capsys, ["vehicle", "travel", "--v", "100", "--set", "n_spans=1", "--force", "exact"])
    assert code == 0 and "every magnet's exact force" in d["message"]
