"""The time runs' verdict on a reversed coil current weighs how long it lasts: the defaults answer."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev.cli import main
from maglev.models.coupled import CoupledParams
from maglev.periodic.validity import REVERSAL_SHARE, reversal
from maglev.status import Status
from maglev.studies import coupled


@pytest.mark.parametrize("c", [0.0, 0.5, 0.999, 1.0])
def test_the_share_below_zero_of_a_shifted_sine(c):
    theta = np.linspace(0.0, 2 * np.pi, 200_001)[:-1]
    rev = reversal(c + np.sin(theta))
    assert rev.share == pytest.approx(np.arccos(c) / np.pi, abs=1e-4)  # closed form: P(sin < -c)
    assert rev.minimum == pytest.approx(c - 1.0, abs=1e-9) and rev.outside == (rev.share > REVERSAL_SHARE)


def test_the_dashboards_study_c_travel_run_at_its_defaults_is_usable_and_the_physical_magnets():
    p = CoupledParams(n_spans=10.0)
    r = coupled.travel(p, 600.0)
    assert r.status == Status.COMPLETE and "negative for only" in r.message and "a pier" in r.message
    assert 0 < reversal(r.current).share <= REVERSAL_SHARE
    b = coupled.travel(p, 600.0, force="bounded")  # the magnet that clips its current: the same answer
    for name in ("max_gap", "max_deflection", "max_midspan"):
        assert getattr(r, name) == pytest.approx(getattr(b, name), rel=2e-3)


@pytest.mark.slow
def test_maglev_ride_run_at_300_kmh_at_the_defaults_is_complete_and_equals_the_bounded_magnet(capsys):
    def ride(*extra):
        code = main(["ride", "run", "--v", "300", "--json", "-", *extra])
        return code, json.loads(capsys.readouterr().out)

    code, d = ride()
    assert code == 0 and d["status"] == "complete" and "negative for only" in d["message"]
    assert 0 < d["current_zero_share"] <= REVERSAL_SHARE
    code_b, b = ride("--force", "bounded")
    assert code_b == 0 and b["status"] == "complete"
    for key in ("acc_wk_rms", "acc_rms", "sperling_wz", "gap_rms"):
        assert d[key] == pytest.approx(b[key], rel=1e-4)
