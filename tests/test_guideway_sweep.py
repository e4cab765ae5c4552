"""The batched Rosenbrock integrator and the gain sweeps (paper Figs. 13-16)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev.errors import ParameterError
from maglev.models.guideway import PRESETS, GuidewayParams
from maglev.results import dumps
from maglev.status import Status
from maglev.studies import guideway as gw

P = GuidewayParams()
# presets plus a stiff gain (f4 = -10000: a pole near -1.1e4 1/s) and a large f1
GAINS = np.array([PRESETS[k] for k in ("K", "K1", "K2", "K3")]
                 + [[4981.0, 92.3, -5101.7, -10000.0], [10000.0, 92.3, -5101.7, -95.1]])
Y0 = np.array([0.0, 0.0, gw.DEFAULT_INITIAL_GAP, 0.0])


@pytest.fixture(scope="module")
def reference():
    """Tight LSODA runs of the same lift-off (solve_ivp), one per gain."""
    out = []
    for k in GAINS:
        s = gw.simulate(P, k, rtol=1e-10, atol=1e-13, dt_out=2.5e-4, method="LSODA")
        out.append(s.indices)
    return out


def test_batched_integrator_matches_solve_ivp(reference):
    out = gw.integrate_batch(P, GAINS, Y0, 3.0, 2e-3)
    assert out.ok.all()
    for j, ref in enumerate(reference):
        for name in ("alpha", "beta", "gamma"):
            assert getattr(out, name)[j] == pytest.approx(ref[name], rel=1e-2), (j, name)


def test_batched_integrator_is_second_order(reference):
    errs = []
    for dt in (4e-3, 2e-3, 1e-3):
        out = gw.integrate_batch(P, GAINS[:4], Y0, 3.0, dt)
        errs.append(max(abs(out.alpha[j] / reference[j]["alpha"] - 1) for j in range(4)))
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(order > 1.5), order


def test_batched_trajectory_matches_solve_ivp():
    out = gw.integrate_batch(P, GAINS[2:3], Y0, 1.0, 1e-3, record=True)
    s = gw.simulate(P, GAINS[2], t_end=1.0, rtol=1e-10, atol=1e-13, method="LSODA")
    gap = out.states[:, 2, 0] - out.states[:, 0, 0]
    assert out.t.shape == s.t.shape
    assert np.max(np.abs(gap - s.gap)) < 1.5e-5  # 0.25 % of the 6 mm transient (order 2, h = 1 ms)


@pytest.mark.parametrize("index", [0, 1, 2, 3])
def test_paper_sweeps_mark_unstable_gains(index):
    start, stop = gw.SWEEP_RANGES[index]
    sw = gw.gain_sweep(P, "K", index, start, stop, 40, t_end=1.0)
    assert sw.values.shape == (40,) and sw.values[0] == start and sw.values[-1] == stop
    for j, v in enumerate(sw.values):
        K = PRESETS["K"].copy()
        K[index] = v
        assert sw.stable[j] == gw.closed_loop(P, K).stable
    for a in (sw.alpha, sw.beta, sw.gamma):
        assert isinstance(a, np.ma.MaskedArray)
        assert not np.isnan(a.data).any()
        np.testing.assert_array_equal(a.mask, ~sw.valid)
        assert np.all(a.compressed() > 0)
    d = json.loads(dumps(sw))
    assert all((x is None) == (not ok) for x, ok in zip(d["alpha"], sw.valid, strict=True))


def test_f3_sweep_has_an_unstable_band():
    sw = gw.gain_sweep(P, "K", "f3", -9000.0, 900.0, 100, t_end=0.5)
    assert sw.stable.any() and (~sw.stable).any()
    assert sw.status == Status.COMPLETE and sw.success


def test_sweep_entry_equals_a_single_simulation():
    sw = gw.gain_sweep(P, "K", 0, 4981.0, 4981.0, 1)
    s = gw.simulate(P, "K")
    for name in ("alpha", "beta", "gamma"):
        assert float(getattr(sw, name)[0]) == pytest.approx(s.indices[name], rel=1e-2)


def test_sweep_marks_lost_levitation():
    # with the current limited below the lift-off current every run loses levitation
    i_lift = gw.DEFAULT_INITIAL_GAP * np.sqrt(P.derived().F0 / P.C)
    sw = gw.gain_sweep(P, "K", 0, 4000.0, 6000.0, 5, t_end=0.5, i_max=0.9 * i_lift)
    assert sw.stable.all() and not sw.levitated.any() and sw.alpha.mask.all()
    assert not sw.success


@pytest.mark.parametrize(
    "kwargs, text",
    [
        (dict(index=4), "gain index"),
        (dict(index="f9"), "gain index"),
        (dict(n=0), "positive integer"),
        (dict(start=float("nan")), "finite"),
        (dict(dt=0.0), "dt"),
        (dict(scenario="disturbance"), "scenario"),
        (dict(initial_gap=0.0), "initial_gap"),
    ],
)
def test_bad_sweep_input(kwargs, text):
    args = dict(index=0, start=0.0, stop=1.0, n=3)
    args.update(kwargs)
    with pytest.raises(ParameterError, match=text):
        gw.gain_sweep(P, "K", args.pop("index"), args.pop("start"), args.pop("stop"), args.pop("n"), **args)


def test_sweep_status_codes():
    allbad = gw.gain_sweep(P, "K", "f3", 500.0, 900.0, 3, t_end=0.2)
    assert not allbad.stable.any()
    assert allbad.status == Status.UNSTABLE and not allbad.success
    i_lift = gw.DEFAULT_INITIAL_GAP * np.sqrt(P.derived().F0 / P.C)
    lost = gw.gain_sweep(P, "K", 0, 4000.0, 6000.0, 3, t_end=0.5, i_max=0.9 * i_lift)
    assert lost.status == Status.STOPPED
    assert json.loads(dumps(lost))["status"] == "stopped"


def test_sweep_table():
    sw = gw.gain_sweep(P, "K", "f3", -9000.0, 900.0, 12, t_end=0.3)
    tab = sw.table()
    assert tab.header == ["f3 [A/m]", "alpha [m*s]", "beta [m*s]", "gamma [m*s]", "stable", "levitated",
                          "stability_margin [1/s]"]
    alpha = tab.column("alpha")
    assert np.all(np.isnan(alpha[~sw.valid])) and np.all(alpha[sw.valid] == sw.alpha.compressed())
    np.testing.assert_array_equal(tab.column("stable") == 1.0, sw.stable)


def test_batch_result_is_typed():
    out = gw.integrate_batch(P, GAINS[:2], Y0, 0.2, 2e-3)
    assert isinstance(out, gw.BatchIndices)
    assert out.status == Status.COMPLETE and out.success
    low = gw.integrate_batch(P, GAINS[:2], Y0, 0.5, 2e-3, i_max=10.0)  # too little current: the magnet drops
    assert not low.ok.any() and low.status == Status.STOPPED and not low.success
