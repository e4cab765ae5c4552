"""The whole car's travel run: one magnet is Study C2's travel run step for step, and at a crawl the spans bend
under the car's magnet forces as an Euler-Bernoulli beam does under point loads."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.errors import ParameterError
from maglev.models.coupled import CoupledParams
from maglev.models.vehicle import VehicleParams, magnet_forces
from maglev.studies.coupled.multispan import travel as study_c_travel
from maglev.studies.vehicle.travel import travel


def test_one_magnet_travel_is_study_c_step_for_step():
    car = travel(VehicleParams(modules=1, magnets_per_module=1, n_spans=3), 300.0)
    ref = study_c_travel(CoupledParams(n_spans=3), 300.0, force="linear")
    assert car.t.size == ref.t.size and car.success and ref.success
    np.testing.assert_allclose(car.t, ref.t, rtol=1e-14)
    np.testing.assert_allclose(car.gap[0], ref.gap, rtol=0, atol=1e-12 * np.abs(ref.gap).max())
    np.testing.assert_allclose(car.deflection[0], ref.deflection, rtol=0, atol=1e-12 * np.abs(ref.deflection).max())
    np.testing.assert_allclose(car.acc["centre"], ref.acc, rtol=0, atol=1e-12 * np.abs(ref.acc).max())
    # the spans left behind: Study C's closed-form free vibration against the trapezoidal rule here
    np.testing.assert_allclose(car.midspan, ref.midspan, rtol=0, atol=1e-3 * np.abs(ref.midspan).max())
    # the current away from the piers (at a pier the two record the gap rate's one-sided limits)
    I0 = CoupledParams(v=300.0 / 3.6).derived().I0
    sps = (car.t.size - 1) // 3
    away = np.arange(car.t.size) % sps != 0
    np.testing.assert_allclose(car.current[0, away], ref.current[away] - I0, rtol=0, atol=1e-9)


def test_at_a_crawl_the_span_bends_as_a_beam_under_the_magnet_forces():
    p = VehicleParams(n_spans=1.0)
    v_kmh = 5.0
    r = travel(p, v_kmh, dt=2e-2)
    L = p.span
    k = int(np.argmin(np.abs(r.x - L / 2)))  # the car's centre at midspan
    mfs = magnet_forces(p.replace(v=v_kmh / 3.6), "linear")
    F = np.array([m.G * m.I0**2 / m.delta0**2 + m.mu[0] * r.gap[j, k] for j, m in enumerate(mfs)])
    # (the gap rate's share of the force is nil at a crawl; the car's weight is carried whole)
    weight = p.layout.n_magnets * (p.m_c + p.m_f + p.m_e) * p.g
    assert F.sum() == pytest.approx(weight, rel=2e-3)
    a = r.x[k] + p.layout.x_magnets.ravel()
    EI = p.beam().mass_per_length * p.omega1**2 * (L / math.pi) ** 4  # from omega1 = (pi/L)^2 sqrt(EI / m')
    b = L - a
    x = L / 2
    w = np.where(x <= a, F * b * x * (L**2 - b**2 - x**2), F * a * (L - x) * (L**2 - a**2 - (L - x) ** 2))
    w_beam = float(np.sum(w)) / (6 * L * EI)
    assert r.midspan[0, k] == pytest.approx(w_beam, rel=5e-3)  # three modes of the span, a crawl: 0.5 %
    assert r.success


def test_travel_needs_the_flexible_guideway():
    with pytest.raises(ParameterError, match="flexible"):
        travel(VehicleParams(guideway="rigid"), 300.0)


@pytest.mark.parametrize("force", ["taylor3", "exact", "bounded"])
def test_one_magnet_nonlinear_travel_is_study_c2s_nonlinear_run(force):
    """Each magnet's own law in the time domain: with one magnet, Study C2's travel run with the same force
    model (its own scheme: the remainder by predictor-corrector), to the two schemes' step error."""
    car = travel(VehicleParams(modules=1, magnets_per_module=1, n_spans=3), 300.0, force=force)
    ref = study_c_travel(CoupledParams(n_spans=3), 300.0, force=force)
    lin = travel(VehicleParams(modules=1, magnets_per_module=1, n_spans=3), 300.0)
    assert car.success and ref.success and car.t.size == ref.t.size
    peak = np.abs(ref.gap).max()
    assert np.abs(car.gap[0] - ref.gap).max() <= 1e-3 * peak
    assert np.abs(car.acc["centre"] - ref.acc).max() <= 1e-3 * np.abs(ref.acc).max()
    assert np.abs(car.gap[0] - lin.gap[0]).max() > 0.05 * peak  # and the nonlinearity is there (the current
    # swings by a quarter of I0 at the piers)


@pytest.mark.slow
def test_nonlinear_travel_approaches_the_linearised_run_at_small_amplitude():
    """The laws' remainder is of second order in the gap and current changes: at a crawl (small changes) the
    nonlinear car and the linearised car agree closely, and faster (larger changes) they part."""
    p = VehicleParams(n_spans=2)
    diffs = []
    for v in (10.0, 40.0):
        lin, nl = travel(p, v, dt=4e-3), travel(p, v, dt=4e-3, force="exact")
        assert lin.success and nl.success
        ratio = float(np.max(np.abs(nl.current)) / min(m.I0 for m in magnet_forces(p, "exact")))
        diffs.append((np.abs(nl.gap - lin.gap).max() / np.abs(lin.gap).max(), ratio))
    (d_slow, r_slow), (d_fast, r_fast) = diffs
    assert r_slow < r_fast < 0.5  # the current's change grows with speed, staying well inside I0
    assert d_slow < 2 * r_slow and d_fast < 2 * r_fast  # the relative difference is of the current's change
    assert d_fast > d_slow


def test_a_nonlinear_run_whose_current_reverses_says_so():
    r = travel(VehicleParams(n_spans=3), 300.0, force="exact")
    assert not r.success and r.status.value in ("invalid", "not_converged")
    assert "coil current becomes negative" in r.message and "magnet" in r.message
