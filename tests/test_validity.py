"""One set of validity limits (:mod:`maglev.validity`): the ride's sample verdict and the spectral rule turn
invalid exactly where the shared limits say, and the periodic layer's indicators use the same small-gap limit.
"""

from __future__ import annotations

import numpy as np
import pytest

from maglev import validity
from maglev.comfort.indices import Indices
from maglev.comfort.verdict import verdict
from maglev.models.coupled import CoupledParams
from maglev.status import Status
from maglev.studies.ride.verdict import overall, sample_verdict

P = CoupledParams(guideway="rigid")


def _record(peak_gap: float, n: int = 1000) -> np.ndarray:
    rec = np.zeros((n, 3))
    rec[:, 1] = peak_gap * np.sin(np.linspace(0.0, 2 * np.pi, n))
    return rec


@pytest.mark.parametrize("factor,expected", [(0.99, Status.COMPLETE), (1.01, Status.INVALID)])
def test_a_sample_is_invalid_just_beyond_the_shared_small_gap_limit(factor, expected):
    peak = factor * validity.SMALL_GAP * P.delta0
    status, words = sample_verdict(P, "taylor3", Status.COMPLETE, 999, 999, _record(peak), 1e-3, 0.0)
    assert status is expected, words


def _indices(gap_rms: float, current_rms: float) -> Indices:
    names = Indices.names()
    values = dict.fromkeys(names, 0.0)
    values.update(gap_rms=gap_rms, current_rms=current_rms)
    return Indices(**values)


@pytest.mark.parametrize("factor,expected", [(0.99, Status.COMPLETE), (1.01, Status.INVALID)])
def test_the_spectral_rule_turns_at_the_same_limits(factor, expected):
    gap = factor * validity.SMALL_GAP * P.delta0 / validity.SIGMAS
    assert verdict(_indices(gap, 0.0), P, "x")[0] is expected
    I0 = P.derived().I0
    cur = factor * I0 / validity.SIGMAS
    assert verdict(_indices(0.0, cur), P, "x")[0] is (Status.INVALID if factor >= 1 else Status.COMPLETE)


def test_a_current_reversal_counts_by_its_share_of_the_run():
    t = np.linspace(0.0, 1.0, 10_001)
    short = validity.reversal(1.0 - 2.0 * (np.abs(t - 0.5) < 0.5 * 0.5 * validity.REVERSAL_SHARE))
    long = validity.reversal(1.0 - 2.0 * (np.abs(t - 0.5) < 0.5 * 2.0 * validity.REVERSAL_SHARE))
    assert 0 < short.share < validity.REVERSAL_SHARE and not short.outside and short.minimum == -1.0
    assert long.share > validity.REVERSAL_SHARE and long.outside and abs(t[long.index] - 0.5) < 0.02


def test_the_periodic_layer_reads_the_same_limits():
    from maglev.periodic import validity as pv

    assert pv.REVERSAL_SHARE is validity.REVERSAL_SHARE and pv.reversal is validity.reversal
    assert validity.beyond_small_gap(0.51) and not validity.beyond_small_gap(0.5)


def test_a_group_is_invalid_only_when_every_bad_member_is_only_invalid():
    assert overall([]) is Status.COMPLETE
    assert overall([Status.INVALID, Status.INVALID]) is Status.INVALID
    assert overall([Status.INVALID, Status.GAP_CLOSED]) is Status.GAP_CLOSED
    assert overall([Status.DIVERGED, Status.GAP_CLOSED]) is Status.FAILED
