"""The robustness Monte Carlo on a local Dask cluster gives the serial run's numbers."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.maps.samples import dask_runner
from maglev.models.guideway import GuidewayParams
from maglev.studies.guideway import loop as guideway_loop


@pytest.mark.slow
def test_dask_robustness_equals_serial():
    box = {"m_e": (540.0, 660.0), "omega1": (7.0, 9.5), "eta": (0.01, 0.04)}
    p = GuidewayParams()
    serial = guideway_loop.robustness(p, "K2", box, samples=60, seed=3)
    dask = guideway_loop.robustness(p, "K2", box, samples=60, seed=3, runner=dask_runner(workers=2))
    np.testing.assert_array_equal(serial.samples, dask.samples)
    np.testing.assert_allclose(np.nan_to_num(dask.sample_records), np.nan_to_num(serial.sample_records), rtol=1e-12)
    assert dask.worst == serial.worst and dask.status == serial.status
