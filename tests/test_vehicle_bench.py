"""Keep bench/bench_vehicle.py from rotting: its tiny mode runs every case (no timing assertions)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "bench" / "bench_vehicle.py"


def test_bench_vehicle_quick_runs_every_case(tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("bench_vehicle", BENCH)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_vehicle"] = mod
    spec.loader.exec_module(mod)
    assert mod.main(["--quick", "--json", str(tmp_path / "out.json")]) == 0
    rows = mod.json.loads((tmp_path / "out.json").read_text())
    assert [r["ratio"] for r in rows][0::2] == [1.0] * 4  # every case beside its baseline
    assert all(r["seconds"] > 0 for r in rows) and sum("target" in r for r in rows) == 2
    assert "whole car travel" in capsys.readouterr().out
