"""The design-map benchmark keeps working: its quick mode runs and every map equals its serial cells."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bench_maps_quick_runs_and_maps_equal_serial_cells():
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_maps.py"), "--quick"], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = [ln for ln in proc.stdout.splitlines() if "cells  serial" in ln]
    assert len(lines) >= 2 and all("same cells" in ln for ln in lines)
    assert "overhead:" in proc.stdout
