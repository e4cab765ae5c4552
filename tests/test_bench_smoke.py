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


@pytest.mark.slow
def test_pyharm_and_maglev_agree_on_the_duffing_curve(bench):
    """An external harmonic-balance code (pyHarm, bench extra) gives the same curve as maglev."""
    pytest.importorskip("numba")
    if bench.pyharm_available() is not None:
        pytest.skip("pyHarm is a benchmark-only dependency: pip install pyharm-os")
    import logging
    import warnings

    case = bench.DuffingCase.from_defaults(harmonics=5)
    mg = bench.run_maglev_duffing(case, stability=False)
    logging.disable(logging.CRITICAL)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ph = bench.run_pyharm(case, nti=4 * case.harmonics + 1, ds0=0.01, ds_max=0.05)
    finally:
        logging.disable(logging.NOTSET)
    a_mg, w_mg = mg.peak
    a_ph, w_ph = ph.peak
    assert a_ph == pytest.approx(a_mg, rel=2e-3)
    assert w_ph == pytest.approx(w_mg, rel=2e-3)
    assert len(ph.folds) == len(mg.folds) == 2
    for a, b in zip(sorted(ph.folds), sorted(mg.folds), strict=True):
        assert a == pytest.approx(b, rel=2e-3)
    # away from the folds, the two curves agree point for point (interpolated in omega on the
    # lower branch below the first fold, where the curve is single-valued)
    lo = min(mg.folds)
    sel_mg = mg.omega < 0.95 * lo
    sel_ph = ph.omega < 0.95 * lo
    from scipy.interpolate import CubicSpline

    i_mg = np.argsort(mg.omega[sel_mg])
    spline = CubicSpline(mg.omega[sel_mg][i_mg], mg.amp1[sel_mg][i_mg])
    inside = ph.omega[sel_ph] >= mg.omega[sel_mg].min()
    interp = spline(ph.omega[sel_ph][inside])
    sel_ph[np.flatnonzero(sel_ph)[~inside]] = False
    assert np.max(np.abs(interp - ph.amp1[sel_ph]) / ph.amp1[sel_ph]) < 2e-3
