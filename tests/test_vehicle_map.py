"""The ``vehicle`` design-map study: a cell is the car's modes and its spectral ride, the same numbers as the
study's own functions."""

from __future__ import annotations

import pytest

from maglev.maps import STUDIES
from maglev.maps.spec import compute_cell
from maglev.models.irregularity import irregularity
from maglev.models.vehicle import VehicleParams
from maglev.studies.vehicle import linear_modes, spectral_ride


def test_a_vehicle_cell_is_the_studys_modes_and_ride():
    study = STUDIES["vehicle"]
    assert {"module_spacing", "modules", "v_kmh"} <= set(study.axis_names())
    settings = study.check_settings(dict(study.settings))
    row, status = compute_cell(study, VehicleParams(), {"module_spacing": 5.0, "v_kmh": 250.0}, settings,
                               study.metric_names)
    values = dict(zip(study.metric_names, row, strict=True))
    p = VehicleParams(module_spacing=5.0)
    m = linear_modes(p)
    r = spectral_ride(p.replace(guideway="rigid"), irregularity("german-low"), 250.0)
    assert status.value == "complete"
    assert values["f_pitch"] == pytest.approx(m.of_kind("pitch")[0].f_hz, rel=1e-12)
    assert values["acc_wk_rms_rear"] == pytest.approx(r.positions["rear"].acc_wk_rms, rel=1e-12)
    assert values["max_gap_rms"] == pytest.approx(max(x.gap_rms for x in r.margins), rel=1e-12)
