"""Study B: an unstable gain run on request until the gap closes (library side of "instability is shown")."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.errors import UnstableEquilibriumError
from maglev.status import Status
from maglev.studies import guideway as g


@pytest.fixture(scope="module")
def unstable_k():
    """K1 with a tenth of its magnet-position gain: one real closed-loop pole in the right half plane."""
    K = np.array(g.PRESETS["K1"], dtype=float)
    K[2] *= 0.1
    return K


def _unstable_pole(params, K) -> complex:
    poles = g.closed_loop(params, K).poles
    return poles[np.argmax(poles.real)]


def test_an_unstable_gain_is_refused_unless_asked_for(unstable_k):
    p = g.GuidewayParams()
    with pytest.raises(UnstableEquilibriumError):
        g.simulate(p, unstable_k)
    run = g.analyse_and_simulate(p, unstable_k, scenario="step")
    assert run.status == Status.UNSTABLE and run.sim is None and not run.success


def test_run_on_request_closes_the_gap_at_the_rate_of_the_unstable_pole(unstable_k):
    p = g.GuidewayParams()
    lam = _unstable_pole(p, unstable_k)
    assert lam.real > 0 and abs(lam.imag) < 1e-9
    # a tiny reference step from the loaded equilibrium: the deviation grows like exp(lambda t)
    sim = g.simulate(p, unstable_k, scenario="step", reference_step=1e-6, t_end=3.0, dt_out=1e-4, allow_unstable=True)
    assert sim.status == Status.GAP_CLOSED and not sim.success and not sim.stable
    assert sim.events[0]["kind"] == "gap_closed" and sim.t[-1] < 3.0
    assert sim.gap[-1] == pytest.approx(1e-3, abs=1e-6)  # ended where the magnet meets the (gap_min) rail
    assert np.all(np.isfinite(sim.gap))
    dev = np.abs(sim.gap - p.z0)
    linear = (dev > 2e-5) & (dev < 2e-4)  # still small: the linearisation holds
    rate = np.polyfit(sim.t[linear], np.log(dev[linear]), 1)[0]
    assert rate == pytest.approx(lam.real, rel=0.05)


def test_the_magnet_falling_away_is_divergence_and_the_run_reports_it(unstable_k):
    p = g.GuidewayParams()
    sim = g.simulate(p, unstable_k, scenario="step", reference_step=-1e-6, t_end=3.0, allow_unstable=True)
    assert sim.status == Status.DIVERGED and not sim.success
    assert sim.gap[-1] == pytest.approx(5 * p.z0, rel=1e-3)  # the levitation-lost bound
    run = g.analyse_and_simulate(p, unstable_k, scenario="step", allow_unstable=True)
    assert run.status == Status.GAP_CLOSED and not run.success and run.sim is not None
    assert run.to_dict()["status"] == "gap_closed"


def test_a_stable_gain_is_unchanged_by_allow_unstable():
    p = g.GuidewayParams()
    a = g.simulate(p, g.PRESETS["K1"], t_end=0.5)
    b = g.simulate(p, g.PRESETS["K1"], t_end=0.5, allow_unstable=True)
    assert a.status == b.status == Status.COMPLETE and b.success
    np.testing.assert_array_equal(a.gap, b.gap)
