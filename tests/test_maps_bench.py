"""The design-map benchmark keeps working: its quick mode runs and every map equals its serial cells."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bench_maps_quick_runs_and_maps_equal_serial_cells(tmp_path):
    out = tmp_path / "bench.json"
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_maps.py"), "--quick", "--json", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    result = json.loads(out.read_text())
    assert {c["case"] for c in result["cases"]} >= {"A taylor3", "B lift-off"}
    assert all(c["same"] and c["cells"] > 0 and c["speedup"] > 0 for c in result["cases"])
    assert result["overhead"]["cell_compute_us"] > 0
