"""docs/ride.md: its parameter tables are the code's, and the numbers of its worked answer are what the
library computes (the rigid-guideway ones here; the flexible ones, Monte Carlo, in a slow test)."""

from __future__ import annotations

from pathlib import Path

import pytest

from maglev.errors import ParameterError
from maglev.models.coupled import CoupledParams
from maglev.models.irregularity import GermanConstants, IrregularityParams, irregularity
from maglev.status import Status
from maglev.studies.ride import comfort_limit, ride, spectral_ride

DOC = (Path(__file__).resolve().parents[1] / "docs" / "ride.md").read_text(encoding="utf-8")
RIGID = CoupledParams(guideway="rigid")


def test_the_parameter_tables_are_generated_from_the_code():
    assert GermanConstants.table_markdown() in DOC
    assert IrregularityParams.table_markdown() in DOC
    assert "2.34 mm RMS (`german-low`) and 3.83 mm RMS (`german-high`)" in DOC
    assert f"{irregularity('german-low').rms() * 1e3:.3g}" == "2.34"
    assert f"{irregularity('german-high').rms() * 1e3:.3g}" == "3.83"


def first_invalid(spectrum: str) -> float:
    lo, hi = 200.0, 700.0
    while hi - lo > 0.5:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if spectral_ride(RIGID, irregularity(spectrum), mid).status == Status.INVALID else (mid, hi)
    return hi


def test_the_rigid_guideway_numbers_of_the_worked_answer():
    low, high = irregularity("german-low"), irregularity("german-high")
    assert comfort_limit(RIGID, low, v_to=1000.0) is None  # "never leaves the band" below 1000 km/h
    with pytest.raises(ParameterError, match="at most 1000 km/h"):  # beyond it the lift model does not hold
        comfort_limit(RIGID, low, v_to=1200.0)
    assert comfort_limit(RIGID, high, v_to=600.0) == pytest.approx(503.0, abs=1.0)
    assert first_invalid("german-low") == pytest.approx(503.0, abs=1.5)
    assert first_invalid("german-high") == pytest.approx(344.0, abs=1.5)
    assert spectral_ride(RIGID, low, 100.0).indices.acc_wk_rms == pytest.approx(0.07, abs=0.005)
    assert spectral_ride(RIGID, low, 600.0).indices.acc_wk_rms == pytest.approx(0.22, abs=0.005)
    for change, v in (({"kp": 1000.0}, 529.0), ({"kp": 4000.0}, 476.0), ({"kd": 20.0}, 492.0),
                      ({"kd": 80.0}, 484.0)):
        assert comfort_limit(RIGID.replace(**change), high, v_to=600.0) == pytest.approx(v, abs=1.0), change


@pytest.mark.slow
def test_the_flexible_guideway_leaves_the_band_at_the_span_passing_resonance():
    low = irregularity("german-low")
    at = {v: ride(CoupledParams(), low, v, seeds=4, length=1000.0) for v in (80.0, 100.0, 140.0)}
    assert at[100.0].indices.acc_wk_rms > 0.315 > at[80.0].indices.acc_wk_rms
    assert at[140.0].indices.acc_wk_rms < 0.315 and all(r.status == Status.COMPLETE for r in at.values())
    assert at[100.0].indices.acc_wk_rms == pytest.approx(0.333, abs=0.005)
