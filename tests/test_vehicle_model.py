"""The whole car against independent truth: Study C and Study A as its one-magnet case, the closed form of a
rigid beam on springs, statics, and the modal filtering of the rail by two modules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.errors import ParameterError
from maglev.models import coupled, lift
from maglev.models.irregularity import irregularity
from maglev.models.vehicle import VehicleParams, linear_matrices, magnet_forces, state_matrix, static_loads
from maglev.studies.ride import RideModel, spectral_ride
from maglev.studies.vehicle import VehicleLinear, linear_modes
from maglev.studies.vehicle import spectral_ride as vehicle_spectral_ride

ONE = {"modules": 1, "magnets_per_module": 1}


@pytest.mark.parametrize("guideway", ["rigid", "flexible"])
@pytest.mark.parametrize("controller", ["pd", "state_feedback"])
def test_one_module_with_one_magnet_is_study_c(guideway, controller):
    extra = {"f1": 1500.0, "f2": 30.0, "f3": -2500.0, "f4": -45.0} if controller == "state_feedback" else {}
    car = VehicleParams(**ONE, guideway=guideway, controller=controller, **extra)
    c = coupled.CoupledParams(guideway=guideway, controller=controller, **extra)
    for a, b in zip(linear_matrices(car), coupled.linear_matrices(c), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=0)
    ev_car = np.sort_complex(np.linalg.eigvals(state_matrix(car)))
    ev_c = np.sort_complex(coupled.equilibrium_eigenvalues(c))
    np.testing.assert_allclose(ev_car, ev_c, rtol=1e-12)


def test_one_module_with_one_magnet_on_a_rigid_guideway_is_study_a():
    car = VehicleParams(**ONE, guideway="rigid")
    for a, b in zip(linear_matrices(car), lift.linear_matrices(lift.LiftParams()), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=0)
    assert static_loads(car)[0] == pytest.approx(lift.LiftParams().derived().F0, rel=1e-14)


def test_one_magnet_ride_is_study_c_ride_point_for_point():
    irr = irregularity("german-low")
    car = vehicle_spectral_ride(VehicleParams(**ONE, guideway="rigid"), irr, 300.0)
    ref = spectral_ride(coupled.CoupledParams(guideway="rigid"), irr, 300.0)
    np.testing.assert_allclose(car.f, ref.f, rtol=1e-14)
    np.testing.assert_allclose(car.acc_psd["centre"], ref.acc_psd, rtol=1e-10)
    for name in ("acc_rms", "acc_wk_rms", "sperling_wz", "gap_rms", "current_rms", "skid_per_km"):
        assert getattr(car.positions["centre"], name) == pytest.approx(getattr(ref.indices, name), rel=1e-10)
        assert getattr(car.margins[0], name) == pytest.approx(getattr(ref.indices, name), rel=1e-10)


def test_one_magnet_lift_response_is_study_c():
    p = VehicleParams(**ONE, guideway="rigid")
    w = 2 * math.pi * np.array([0.5, 1.0, 7.0])
    car = VehicleLinear(p).lift_response(w)
    ref = RideModel(coupled.CoupledParams(guideway="rigid"))
    for j, wj in enumerate(w):
        H = ref.lift_response(float(wj))
        assert car["acc"]["centre"][j] == pytest.approx(H["acc"], rel=1e-10)
        assert car["gap"][j, 0] == pytest.approx(H["gap"], rel=1e-10)
        assert car["current"][j, 0] == pytest.approx(H["current"], rel=1e-10)


def _closed_form(p: VehicleParams) -> tuple[float, float]:
    """A rigid beam (mass m, inertia J) on N equal springs at x_i: sqrt(N k / m) and sqrt(k sum x_i^2 / J), the
    spring being a module's secondary in series with its magnets' primaries and magnet stiffnesses mu1."""
    mu1 = magnet_forces(p, "linear")[0].mu[0]
    M = p.n_per_module
    k_low = M * p.k_f * mu1 / (p.k_f + mu1)
    k = 1.0 / (1.0 / (M * p.k_s) + 1.0 / k_low)
    x = p.layout.x_modules
    return (math.sqrt(p.n_modules * k / p.body_mass) / (2 * math.pi),
            math.sqrt(k * float(x @ x) / p.body_inertia) / (2 * math.pi))


@pytest.mark.parametrize("layout", [{}, {"modules": 2, "module_spacing": 14.0, "magnets_per_module": 4},
                                    {"modules": 3, "module_spacing": 8.0, "body_gyration": 6.0}])
def test_bounce_and_pitch_equal_a_rigid_beam_on_springs(layout):
    p = VehicleParams(guideway="rigid", c_s=0.0, **layout)
    m = linear_modes(p)
    fb, fp = _closed_form(p)
    # the frames' and magnets' own inertia (modes at ~37 Hz and above) shifts the body modes by (1/37)^2 at most
    assert m.of_kind("bounce")[0].f_hz == pytest.approx(fb, rel=3e-4)
    assert m.of_kind("pitch")[0].f_hz == pytest.approx(fp, rel=3e-4)
    # with the secondary damping the body modes' damping ratio is c / (2 sqrt(k m)) of the beam on springs
    q = p.replace(c_s=1.0e4)
    zb = q.n_modules * q.n_per_module * q.c_s / (2 * math.sqrt(q.n_modules * q.n_per_module * q.k_s * q.body_mass))
    assert linear_modes(q).of_kind("bounce")[0].damping == pytest.approx(zb, rel=0.03)


def test_default_car_modes_are_named_and_stable():
    m = linear_modes(VehicleParams())
    kinds = {x.kind for x in m.modes}
    assert {"bounce", "pitch", "module"} <= kinds and m.stable
    assert len(m.of_kind("bounce")) == 1 and len(m.of_kind("pitch")) == 1
    assert 2 * len(m.modes) + len(m.overdamped) == 2 * len(m.dofs)


def test_static_loads_balance_weight_lift_and_its_moment():
    p = VehicleParams(C_L=0.8, lift_front=0.8, guideway="rigid")
    F = static_loads(p)
    d = p.derived()
    nm = p.layout.n_magnets
    weight = nm * (p.m_c + p.m_f + p.m_e) * p.g
    lift_total = nm * d.F_L0
    assert F.sum() == pytest.approx(weight - lift_total, rel=1e-12)
    # moments about the centre: the weights are symmetric, the lift's halves act at +-L/4
    moment = lift_total * (p.lift_front - (1 - p.lift_front)) * p.body_length / 4
    assert float(F @ p.layout.x_magnets.ravel()) == pytest.approx(-moment, rel=1e-10)
    assert F[0] < F[-1]  # the front carries less when the front lifts more


def test_two_modules_filter_the_rail_bounce_and_pitch_zeros():
    L, v = 10.0, 100.0
    p = VehicleParams(modules=2, magnets_per_module=1, module_spacing=L, guideway="rigid", v=v)
    lin = VehicleLinear(p)
    f_b = np.array([(2 * k + 1) * v / (2 * L) for k in range(3)])  # 5, 15, 25 Hz
    f_p = np.array([k * v / L for k in range(1, 3)])  # 10, 20 Hz
    f_all = np.linspace(0.5, 30.0, 300)
    th = lin.dofs.theta
    ref = lin.rail_response(2 * math.pi * f_all)["q"]
    scale_b, scale_p = np.max(np.abs(ref[:, 0])), np.max(np.abs(ref[:, th]))
    at_b = lin.rail_response(2 * math.pi * f_b)["q"]
    at_p = lin.rail_response(2 * math.pi * f_p)["q"]
    assert np.all(np.abs(at_b[:, 0]) < 1e-9 * scale_b)
    assert np.all(np.abs(at_p[:, th]) < 1e-9 * scale_p)
    # and each input is alive where the other vanishes
    assert np.all(np.abs(at_b[:, th]) > 1e-3 * scale_p)
    assert np.all(np.abs(at_p[:, 0]) > 1e-3 * scale_b)


@pytest.mark.parametrize("change, words", [
    ({"modules": 0}, "at least one levitation module"),
    ({"module_spacing": 8.0}, "outside the car body"),
    ({"magnet_spacing": 1.0}, "magnets overlap"),
    ({"body_gyration": 13.0}, "pitch inertia"),
    ({"body_gyration": 0.0}, "body_gyration"),
    ({"modules": 2.5}, "whole number"),
])
def test_bad_layouts_raise_one_clear_error(change, words):
    with pytest.raises(ParameterError, match=words):
        VehicleParams(**change)
