"""Keep bench/bench_lift.py from rotting: run it in its tiny mode (no timing assertions)."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "bench" / "bench_lift.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_lift", BENCH)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_lift"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_turning_points_finds_the_two_folds_of_an_s_curve(bench):
    # x(s) = s^3 - 1.2 s reverses direction where dx/ds = 0, at s = -sqrt(0.4) and +sqrt(0.4)
    s = np.linspace(-1.5, 1.5, 301)
    idx = bench.turning_points(s**3 - 1.2 * s)
    assert len(idx) == 2
    assert s[idx[0]] == pytest.approx(-math.sqrt(0.4), abs=0.011)
    assert s[idx[1]] == pytest.approx(math.sqrt(0.4), abs=0.011)
    assert bench.turning_points(np.linspace(0, 1, 10)) == []


def test_quick_run_produces_consistent_rows_and_checks(bench, capsys):
    report = bench.run(quick=True, repeats=1, no_pyharm=True)
    cases = [r.case for r in report.rows]
    assert any(c.startswith("maglev HB lift curve") for c in cases)
    assert any(c.startswith("brute force") for c in cases)
    assert any(c.startswith("maglev Duffing") for c in cases)
    for r in report.rows:
        assert r.points > 0 and math.isfinite(r.total_s) and r.total_s > 0
        assert r.per_point_s == pytest.approx(r.total_s / r.points, rel=1e-12)
    # every consistency check (HB vs time integration, Duffing vs the backbone) must hold
    failed = [(w, d) for w, ok, d in report.checks if not ok]
    assert not failed, failed
    assert any("brute force agrees with HB" in w for w, _, _ in report.checks)
    bench.print_report(report)
    out = capsys.readouterr().out
    assert "nproc=" in out and "per point" in out and "skipped" in out


def test_pyharm_input_describes_the_same_duffing(bench):
    case = bench.DuffingCase.from_defaults(harmonics=5)
    inp = bench.pyharm_input(case, nti=21, ds0=0.01, ds_max=0.05)
    sub = inp["substructures"]["mass"]["matrix"]
    assert (sub["M"][0, 0], sub["C"][0, 0], sub["K"][0, 0]) == (case.m, case.c, case.k)
    assert inp["connectors"]["cubic"]["k"] == case.k3
    assert inp["connectors"]["force"]["amp"] == case.F
    assert inp["system"]["nh"] == 5
    assert (inp["analysis"]["frf"]["puls_inf"], inp["analysis"]["frf"]["puls_sup"]) == (case.wmin, case.wmax)
