"""The parameter machinery: provenance metadata, overrides, validation, files."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

from maglev.errors import ParameterError
from maglev.parameters import ParameterSet, load_parameter_file, param, parse_assignments, with_overrides


@dataclass(frozen=True)
class Toy(ParameterSet):
    m: float = param(2.0, "kg", "paper", "Table 1", minimum=0.0, exclusive_minimum=True)
    gap: float = param(0.01, "m", "assumed", "usual EMS gap", minimum=0.0, exclusive_minimum=True)
    sign: str = param("physical", "-", "convention", "lift sign", choices=("physical", "paper"))


def test_info_carries_unit_and_origin():
    info = Toy.info()
    assert info["m"].unit == "kg" and info["m"].origin == "paper"
    assert info["gap"].origin == "assumed"
    assert "| `m` | 2 | kg | paper |" in Toy.table_markdown()


def test_overrides_coerce_strings_and_validate():
    t = with_overrides(Toy(), {"m": "3.5", "sign": "paper"})
    assert t.m == 3.5 and t.sign == "paper"
    with pytest.raises(ParameterError, match="unknown parameter 'mass'"):
        with_overrides(Toy(), {"mass": 1})
    with pytest.raises(ParameterError, match="m must be a number"):
        with_overrides(Toy(), {"m": "heavy"})
    with pytest.raises(ParameterError, match="non-physical"):
        with_overrides(Toy(), {"m": -1})
    with pytest.raises(ParameterError, match="non-physical"):
        with_overrides(Toy(), {"gap": 0})
    with pytest.raises(ParameterError, match="must be one of"):
        with_overrides(Toy(), {"sign": "up"})
    with pytest.raises(ParameterError, match="finite"):
        with_overrides(Toy(), {"m": "nan"})


def test_parse_assignments():
    assert parse_assignments(["kp=1000", " kd = 40"]) == {"kp": "1000", "kd": "40"}
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        parse_assignments(["kp"])


def test_parameter_files(tmp_path):
    (tmp_path / "p.toml").write_text("m = 4.0\n[ignored]\n")
    with pytest.raises(ParameterError):
        # two tables at top level: 'ignored' is not a parameter
        with_overrides(Toy(), load_parameter_file(tmp_path / "p.toml"))
    (tmp_path / "q.toml").write_text("m = 4.0\ngap = 0.012\n")
    assert with_overrides(Toy(), load_parameter_file(tmp_path / "q.toml")).gap == 0.012
    (tmp_path / "r.json").write_text(json.dumps({"params": {"m": 5}}))
    assert with_overrides(Toy(), load_parameter_file(tmp_path / "r.json")).m == 5.0
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ParameterError, match="cannot read"):
        load_parameter_file(tmp_path / "bad.json")
    with pytest.raises(ParameterError, match="does not exist"):
        load_parameter_file(tmp_path / "missing.toml")
