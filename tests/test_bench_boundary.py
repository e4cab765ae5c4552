"""Keep bench/bench_boundary.py from rotting: its quick run and what it reports."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "bench" / "bench_boundary.py"


@pytest.mark.slow
def test_quick_run_reports_the_ratios(tmp_path, capsys):
    sys.path.insert(0, str(BENCH.parent))
    spec = importlib.util.spec_from_file_location("bench_boundary", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "b.json"
    assert mod.main(["--quick", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert 20e3 < d["junction_A0"] < 22e3 and d["points"] >= 20
    assert d["boundary_s"] > 0 and d["frc_hb_s"] > 0 and d["map_s"] > 0 and d["map_cells"] >= 2
    assert "target" in capsys.readouterr().out
