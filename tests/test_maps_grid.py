"""Design maps: grid specs, the study registry and every check made before any work."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.errors import ParameterError
from maglev.maps import STUDIES, make_spec, parse_axis, parse_grid
from maglev.maps.grid import block_shape, blocks
from maglev.models.lift import LiftParams


def test_linear_log_list_and_single_axes():
    a = parse_axis("kp=700:7000:10")
    assert a.name == "kp" and a.size == 10
    assert a.values[0] == 700.0 and a.values[-1] == 7000.0
    assert np.allclose(np.diff(a.values), 700.0)
    b = parse_axis("A0=1e3:3e4:8:log")
    assert b.size == 8 and np.allclose(np.diff(np.log(b.values)), np.log(30.0) / 7)
    assert parse_axis("kd=10,40,70").values == (10.0, 40.0, 70.0)
    assert parse_axis("kd = 70,10").values == (70.0, 10.0)  # the order given is kept
    assert parse_axis("C_L=0").values == (0.0,)


@pytest.mark.parametrize("text", [
    "kp", "=1:2:3", "kp=", "kp=a,b", "kp=1,,2", "kp=1:2", "kp=1:2:0", "kp=1:2:2.5", "kp=1:2:3:cubic",
    "A0=0:10:3:log", "kp=1:1:4", "kp=1,1", "kp=nan", "kp=1:2:1e9",
])
def test_bad_axis_specs_are_one_line_errors(text):
    with pytest.raises(ParameterError) as e:
        parse_axis(text)
    assert "\n" not in str(e.value)


def test_grid_size_limit_needs_confirmation():
    with pytest.raises(ParameterError):
        parse_grid(["kp=1:2:200", "kd=1:2:100"])
    assert parse_grid(["kp=1:2:200", "kd=1:2:100"], confirm=True).shape == (200, 100)
    with pytest.raises(ParameterError):
        parse_grid([])
    with pytest.raises(ParameterError):
        parse_grid(["kp=1,2", "kp=3"])


def test_blocks_tile_the_grid_exactly_once():
    for shape, cells in [((10, 7), 8), ((10, 3), 8), ((5,), 16), ((4, 3, 5), 16), ((2, 2), 1)]:
        b = block_shape(shape, cells)
        count = np.zeros(shape, int)
        for region in blocks(shape, b):
            count[region] += 1
        assert (count == 1).all()
        assert int(np.prod(b)) <= max(cells, shape[-1])


def test_spec_checks_names_values_settings_and_metrics_first():
    spec = make_spec("lift", ["kp=1000,2000", "kd=10,70"], params={"A0": 5000}, settings={"harmonics": 3},
                     metrics=["amp1_s", "folds"])
    assert spec.grid.shape == (2, 2) and spec.params.A0 == 5000.0
    assert spec.settings["harmonics"] == 3 and spec.metrics == ("amp1_s", "folds")
    bad = [
        dict(study="lifty", grid=["kp=1,2"]),
        dict(study="lift", grid=["kq=1,2"]),
        dict(study="lift", grid=["kp=-1,2"]),  # non-physical value, checked per axis value
        dict(study="lift", grid=["lift_convention=1,2"]),  # not a numeric parameter
        dict(study="lift", grid=["kp=1,2"], params={"nope": 1}),
        dict(study="lift", grid=["kp=1,2"], settings={"nope": 1}),
        dict(study="lift", grid=["kp=1,2"], settings={"fmin": 5, "fmax": 1}),
        dict(study="lift", grid=["kp=1,2"], settings={"force": "cubic"}),
        dict(study="lift", grid=["kp=1,2"], metrics=["amp1_x"]),
        dict(study="lift", grid=["kp=1,2"], metrics=[""]),
        dict(study="guideway", grid=["f1=1,2"], settings={"gain": "K9"}),
        dict(study="guideway", grid=["f5=1,2"]),
        dict(study="guideway", grid=["f1=1,2"], settings={"t_end": -1}),
    ]
    for kw in bad:
        with pytest.raises(ParameterError) as e:
            make_spec(kw.pop("study"), kw.pop("grid"), **kw)
        assert "\n" not in str(e.value)


def test_registry_axes_are_numeric_parameters_and_run_arguments():
    lift = STUDIES["lift"]
    assert "kp" in lift.axis_names() and "lift_convention" not in lift.axis_names()
    assert lift.axis_attrs("kp")["units"] == LiftParams.info()["kp"].unit
    gw = STUDIES["guideway"]
    assert {"f1", "f2", "f3", "f4", "z0"} <= set(gw.axis_names())
    assert gw.axis_attrs("f1")["origin"] == "run argument"
    for study in STUDIES.values():
        assert len(set(study.metric_names)) == len(study.metrics)
        assert all(m.unit for m in study.metrics)


def test_docs_list_every_metric_and_setting():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "maps.md").read_text(encoding="utf-8")
    for study in STUDIES.values():
        assert f"`{study.name}`" in text
        for m in study.metric_names:
            assert f"`{m}`" in text, m
        for name in study.settings:
            assert f"--{name.replace('_', '-')}" in text, name
