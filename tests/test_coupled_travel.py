"""Study C2: the vehicle travelling over a multi-span guideway, against static and moving-load closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.errors import ParameterError
from maglev.models.coupled import CoupledParams
from maglev.status import Status
from maglev.studies.coupled import moving_force_response, speed_sweep, travel


def _static_sag_under(p: CoupledParams, x: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Quasi-static deflection under a force at x on a simply supported span (the modes' static sum)."""
    k = np.arange(1, int(p.n_modes) + 1)[:, None]
    m = p.beam().mass_per_length * p.span / 2
    phi = np.sin(k * np.pi * (x % p.span)[None, :] / p.span)
    return np.sum(phi**2 / (m * (k**2 * p.omega1) ** 2), axis=0) * force


@pytest.mark.parametrize("controller", ["pd", "state_feedback"])
def test_walking_speed_deflection_is_the_static_sag(controller):
    p = CoupledParams(n_spans=1, controller=controller, f1=3000.0, f2=60.0, f3=-3000.0, f4=-60.0)
    r = travel(p, 5.0, dt=4e-3)  # quasi-static: a coarse step resolves it
    assert r.status == Status.COMPLETE and r.success
    F0 = p.replace(v=5.0 / 3.6).derived().F0
    static = _static_sag_under(p, r.x, F0)
    # along the whole span, within 2 % of the midspan sag (a small entry transient of the beam mode rings
    # down), and within 2 % of the static value at midspan itself
    assert np.max(np.abs(r.deflection - static)) < 0.02 * r.static_sag
    mid = np.argmin(np.abs(r.x - p.span / 2))
    assert r.deflection[mid] == pytest.approx(r.static_sag, rel=0.02)
    assert r.max_gap < 0.01 * r.static_sag  # the gap controller follows the slowly sagging rail


def test_constant_moving_force_against_the_closed_form():
    p = CoupledParams(n_spans=1, n_modes=1, eta=0.0)
    for v in (100.0, 300.0):
        r = travel(p, v, load="constant")
        F0 = p.replace(v=v / 3.6).derived().F0
        ref = moving_force_response(p, v, F0, r.t)
        assert np.max(np.abs(r.midspan[0] - ref)) < 1e-3 * np.max(np.abs(ref))


def test_free_vibration_after_the_vehicle_left():
    """A span the vehicle has left rings down at its first frequency from its state at the exit."""
    p = CoupledParams(n_spans=3, n_modes=1, eta=0.0)
    r = travel(p, 300.0, load="constant")
    T = p.span / (300.0 / 3.6)
    late = r.t > T
    q0 = r.midspan[0][np.argmin(np.abs(r.t - T))]
    amp = np.max(np.abs(r.midspan[0][late]))
    assert amp >= abs(q0) * 0.999  # undamped: the free vibration never decays below its start
    assert np.all(r.midspan[2][r.t < 2 * T - 1e-9] == 0)  # at rest until the vehicle arrives


def test_travel_status_and_step_convergence():
    p = CoupledParams(n_spans=3)
    fine = travel(p, 300.0, dt=2.5e-4)
    coarse = travel(p, 300.0)
    assert coarse.status == Status.COMPLETE
    assert coarse.max_gap == pytest.approx(fine.max_gap, rel=0.05)
    assert coarse.max_midspan == pytest.approx(fine.max_midspan, rel=1e-3)
    t = coarse.table()
    assert "midspan 3 [m]" in t.header and len(t.column("s")) == coarse.t.size


def test_speed_sweep_shape_and_bad_input():
    sw = speed_sweep(CoupledParams(n_spans=2), 100.0, 400.0, 3)
    assert sw.v_kmh.tolist() == [100.0, 250.0, 400.0]
    assert np.all(sw.max_midspan > 0) and len(sw.statuses) == 3
    assert set(sw.resonance_kmh) == {"z_c", "z_g"}
    assert 80 < sw.resonance_kmh["z_c"] < 100 and 110 < sw.resonance_kmh["z_g"] < 130
    with pytest.raises(ParameterError):
        travel(CoupledParams(), -5.0)
    with pytest.raises(ParameterError):
        travel(CoupledParams(guideway="rigid"), 100.0)
    with pytest.raises(ParameterError):
        travel(CoupledParams(), 100.0, load="train")
    with pytest.raises(ParameterError):
        speed_sweep(CoupledParams(), 50.0, 600.0, 0)


def test_stepping_is_second_order():
    """The trapezoidal rule's error against the closed form falls by 4x per halved step."""
    p = CoupledParams(n_spans=1, n_modes=1, eta=0.0)
    errs = []
    for dt in (8e-3, 4e-3, 2e-3):
        r = travel(p, 150.0, dt=dt, load="constant")
        ref = moving_force_response(p, 150.0, p.replace(v=150 / 3.6).derived().F0, r.t)
        errs.append(np.max(np.abs(r.midspan[0] - ref)))
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(order - 2.0) < 0.2), order
