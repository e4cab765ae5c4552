"""The whole car's nonlinear periodic response to the lift, against independent truth: Study A as its one-magnet
case point for point, shooting and a plain time integration of the same car, and the symmetric car whose
modules all move as Study A's one levitation point."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.models.lift import LiftParams
from maglev.models.system import GapLaws
from maglev.models.vehicle import DofMap, VehicleParams, vehicle_system
from maglev.status import Status
from maglev.studies.lift import periodic as study_a
from maglev.studies.vehicle import lift_response
from maglev.studies.vehicle.periodic import VehicleModel, frequency_response, magnet_margins, periodic_solution
from maglev.timeint import simulate

ONE = {"modules": 1, "magnets_per_module": 1}
STRONG = 16000.0  # N of lift per levitation point: the gaps swing by about a sixth of delta0 at 1 Hz


def _gap_amplitude(sol) -> float:
    _, c, s = sol.gap_coefficients
    return math.hypot(c[0], s[0])


@pytest.mark.parametrize("force", ["linear", "taylor3", "exact", "bounded"])
def test_one_module_with_one_magnet_is_study_a_at_one_frequency(force):
    car = periodic_solution(VehicleParams(**ONE, guideway="rigid", A0=STRONG), 1.3, force=force, h_check=False)
    ref = study_a.periodic_solution(LiftParams(A0=STRONG), 1.3, force=force)
    assert car.status is Status.COMPLETE and ref.status is Status.COMPLETE
    assert car.dofs == ("z_b", "z_f1", "z_e1.1")
    scale = np.abs(ref.cos).max()
    for a, b in ((car.a0, ref.a0), (car.cos, ref.cos), (car.sin, ref.sin)):
        assert np.abs(a - b).max() <= 1e-10 * scale


@pytest.mark.slow
def test_one_module_with_one_magnet_traces_study_a_frc_point_for_point():
    kw = {"force": "taylor3", "method": "hb", "h_check": False, "agreement": False}
    car = frequency_response(VehicleParams(**ONE, guideway="rigid", A0=STRONG), 0.5, 4.0, **kw)
    ref = study_a.frequency_response(LiftParams(A0=STRONG), 0.5, 4.0, **kw)
    assert car.status is Status.COMPLETE and len(car.points) == len(ref.points) > 10
    np.testing.assert_allclose(car.values, ref.values, rtol=1e-9, atol=0)
    np.testing.assert_allclose(car.gap_amplitude1, ref.gap_amplitude1, rtol=1e-8, atol=0)
    assert [p.stable for p in car.points] == [p.stable for p in ref.points]


@pytest.mark.parametrize("force, A0", [("taylor3", 14000.0), ("bounded", 12000.0)])  # at STRONG the current
# reverses (taylor3, exact: INVALID) or clips (bounded: harmonic balance then needs more harmonics, see below)
def test_harmonic_balance_equals_shooting_for_the_whole_car_where_the_nonlinearity_matters(force, A0):
    p = VehicleParams(guideway="rigid", A0=A0, lift_front=0.7)
    hb = periodic_solution(p, 1.0, force=force, method="hb", h_check=True)
    sh = periodic_solution(p, 1.0, force=force, method="shooting", h_check=False)
    assert hb.status is Status.COMPLETE and sh.status is Status.COMPLETE and hb.stable and sh.stable
    lin = float(lift_response(p, 1.0).gap[0, VehicleModel(p, force).reported_magnet])
    A1 = _gap_amplitude(hb)
    assert A1 / lin - 1 > 0.04  # the nonlinear amplitude lies 4 % and more above the linear one
    assert abs(hb.gap_coefficients[0]) > 0.04 * A1  # and the orbit's centre has moved (an offset of 4 %+)
    scale = np.abs(hb.cos[:, 0]).max()
    assert np.abs(hb.a0 - sh.a0).max() <= 1e-6 * scale
    assert np.abs(hb.cos[:, 0] - sh.cos[:, 0]).max() <= 1e-6 * scale
    assert np.abs(hb.sin[:, 0] - sh.sin[:, 0]).max() <= 1e-6 * scale


@pytest.mark.slow
def test_the_harmonic_balance_orbit_of_the_car_is_an_orbit_of_a_plain_time_integration():
    """scipy's Radau on the car's force in Python (no compiled kernel) from the orbit's state comes back to it."""
    p = VehicleParams(guideway="rigid", A0=12000.0, lift_front=0.7)
    sysm, _ = vehicle_system(p, "exact")
    for method, tol in (("shooting", 1e-7), ("hb", 1e-4)):  # harmonic balance: the truncation at H = 5 (2e-5)
        sol = periodic_solution(p, 1.0, force="exact", method=method, h_check=False)
        assert sol.status is Status.COMPLETE
        y0 = np.concatenate([sol.displacement(np.zeros(1))[:, 0], sol.velocity(np.zeros(1))[:, 0]])
        T = 1 / sol.f
        t = np.linspace(T, 2 * T, 41)
        sim = simulate(sysm, sol.omega, 2 * T, y0, t_eval=t, rtol=1e-10, atol=np.full(y0.size, 1e-12))
        assert sim.success
        err = np.abs(sim.q - sol.displacement(t)).max()
        assert err <= tol * np.abs(sol.cos[:, 0]).max(), method


def test_a_symmetric_car_moves_as_study_as_one_levitation_point():
    """Under a lift without pitch moment, every module of 4 x 2 identical modules carries one eighth of the body
    and every magnet swings as Study A's one magnet (the body does not pitch, no frame pitches)."""
    p = VehicleParams(guideway="rigid", A0=STRONG, lift_front=0.5)
    car = periodic_solution(p, 1.0, force="taylor3", h_check=False)
    ref = study_a.periodic_solution(LiftParams(A0=STRONG), 1.0, force="taylor3")
    dm = DofMap(p.layout)
    scale = np.abs(ref.cos).max()
    rows = {"theta": dm.theta, **{f"pitch{i}": dm.frame_pitch(i) for i in range(dm.N)}}
    for name, j in rows.items():
        assert np.abs(car.cos[j]).max() + np.abs(car.sin[j]).max() <= 1e-9 * scale, name
    groups = [(0, 0), *[(dm.frame(i), 1) for i in range(dm.N)], *[(dm.magnet(k), 2) for k in range(8)]]
    for j, k in groups:
        for a, b in ((car.a0, ref.a0), (car.cos, ref.cos), (car.sin, ref.sin)):
            assert np.abs(a[j] - b[k]).max() <= 1e-8 * scale
    assert _gap_amplitude(car) == pytest.approx(_gap_amplitude(ref), rel=1e-8)


def test_the_system_carries_one_law_per_magnet_on_its_own_gap():
    p = VehicleParams(guideway="flexible")
    sysm, mags = vehicle_system(p, "bounded")
    assert isinstance(sysm.laws, GapLaws) and len(sysm.laws) == len(mags) == 8
    assert sysm.law is None and sysm.laws.b.shape == (8, sysm.n)
    assert len({float(m.I0) for m in mags.magnets}) == 1  # a symmetric car: equal loads
    loaded = VehicleParams(guideway="rigid", lift_front=0.9, C_L=0.8)
    I0 = [m.I0 for m in vehicle_system(loaded, "exact")[1].magnets]
    assert I0[0] < I0[-1]  # the front, lifted more, carries less and needs less current


def test_margins_name_the_magnet_that_strikes_the_rail():
    p = VehicleParams(guideway="rigid", A0=30000.0, lift_front=0.9)
    sol = periodic_solution(p, 1.0, force="bounded", method="shooting", h_check=False)
    assert sol.converged
    margins = magnet_margins(sol)
    assert [m["magnet"] for m in margins][:2] == ["1.1", "1.2"] and len(margins) == 8
    worst = max(margins, key=lambda m: m["peak_gap_change"])
    touching = [m for m in margins if m["rail_contact"] > 0 or m["saturated"] > 0 or m["current_zero"] > 0]
    assert touching and sol.validity.switches
    assert worst["gap_margin"] == pytest.approx(1 - worst["peak_gap_change"] / p.delta0)
    assert max(m["rail_contact"] for m in margins) == sol.validity.fractions["rail_contact"]


def test_where_a_magnets_current_clips_auto_hands_the_car_to_shooting():
    p = VehicleParams(guideway="rigid", A0=STRONG, lift_front=0.7)
    sol = periodic_solution(p, 1.0, force="bounded", method="auto", h_check=True)
    assert sol.method == "shooting" and sol.status is Status.COMPLETE and sol.validity.switches
    hb = periodic_solution(p, 1.0, force="bounded", method="hb", h_check=True)
    assert hb.status is Status.H_NOT_CONVERGED  # five harmonics do not hold a clipped current: said, not hidden
    assert abs(_gap_amplitude(hb) / _gap_amplitude(sol) - 1) < 0.05
