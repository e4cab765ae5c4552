"""The time-domain layer: its compiled steppers pinned to scipy's integrators, its one end-code table and its
driver's checks of bad input.

- TR-BDF2 (:mod:`maglev.kernels.trbdf2`, through :func:`maglev.timedomain.integrate`) against scipy's Radau
  at ``rtol = 1e-10`` on the ride's first-order system with the third-order and the exact force over a
  harmonic rail: second order (the error falls by about 4 when the step halves) and within 1e-3 of the
  gap's amplitude at 0.2 ms.
- The trapezoidal travel stepper (:mod:`maglev.kernels.trapezoid`, through
  :func:`maglev.timedomain.travel.run`) against Radau on the same modal system over one span, the mode
  shapes and force rows evaluated at the vehicle's position ``x = v t``: second order as well.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from maglev.errors import ParameterError
from maglev.kernels import codes
from maglev.kernels.gap_force import KINDS, force, force_parameters
from maglev.models.coupled import CoupledParams, passive_matrices
from maglev.models.system import companion_matrix
from maglev.status import Status
from maglev.studies.ride.model import RideModel, speed_params
from maglev.timedomain import FirstOrderSystem, integrate, travel

RIGID = CoupledParams(guideway="rigid")


def _harmonic_rail(model: RideModel, a: float, lam: float):
    k = 2 * math.pi / lam
    return lambda t: model.rail_offsets(a * np.sin(k * model.v * t), a * k * np.cos(k * model.v * t))


def _ride_run(force_kind: str, h: float, method: str, t_end: float = 0.4):
    model = RideModel(speed_params(RIGID, 200.0), force_kind)
    t = h * np.arange(int(round(t_end / h)) + 1)
    return integrate(model.system(), t, np.zeros((1, 6)), magnet=model.magnet, method=method,
                     rail=[_harmonic_rail(model, 2e-3, 5.0)], record=3)


@pytest.mark.parametrize("force_kind", ["taylor3", "exact"])
def test_trbdf2_is_pinned_to_scipy_radau(force_kind):
    ref = _ride_run(force_kind, 2e-4, "Radau")
    coarse, fine = _ride_run(force_kind, 4e-4, "trbdf2"), _ride_run(force_kind, 2e-4, "trbdf2")
    assert ref.ok and coarse.ok and fine.ok and ref.status == [Status.COMPLETE]
    gap_ref = ref.y[0, :, 1]
    scale = float(np.max(np.abs(gap_ref)))
    assert scale > 1e-4  # the rail moves the gap: the comparison is not of zeros
    err_fine = float(np.max(np.abs(fine.y[0, :, 1] - gap_ref)))
    err_coarse = float(np.max(np.abs(coarse.y[0, :, 1] - gap_ref[::2])))
    assert err_fine < 1e-3 * scale, (err_fine, scale)
    assert 3.0 < err_coarse / err_fine < 5.0  # second order
    for col in (0, 2, 3):  # the car body's acceleration, the current and the force change agree as well
        ref_col = ref.y[0, :, col]
        assert float(np.max(np.abs(fine.y[0, :, col] - ref_col))) < 2e-3 * float(np.max(np.abs(ref_col)))


def _travel_reference(g: travel.Guideway, sps: int) -> np.ndarray:
    """The gap change at the steps of one span by Radau on the stepper's own system: ``y' = A y + dF u(x) +
    F0 u_b(x)`` with ``dF`` the full force change at ``s = c_s(x) . y``, ``r = c_r(x) . y``, ``x = v t``."""
    kind, fp, v = KINDS[g.mf.kind], force_parameters(g.models[0]), float(g.v[0])

    def rows(tk):
        phi, dphi = g.shapes(v * tk)
        cs, cr, u, ub = g.rows(phi, dphi)
        return cs, cr[0], u, ub

    def rhs(tk, y):
        cs, cr, u, ub = rows(tk)
        return g.A @ y + force(kind, fp, float(cs @ y), float(cr @ y))[0] * u + g.F0[0] * ub

    t = g.L / v * np.arange(sps + 1) / sps
    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(2 * g.n), method="Radau", t_eval=t, rtol=1e-10, atol=1e-13)
    assert sol.status == 0
    return np.array([rows(tk)[0] @ sol.y[:, j] for j, tk in enumerate(t)])


def test_the_trapezoidal_travel_stepper_is_pinned_to_scipy_radau():
    p = CoupledParams(n_spans=1.0)
    v = np.array([300.0 / 3.6])
    ref = _travel_reference(travel.Guideway(p, "taylor3", "vehicle", v), 900)
    scale = float(np.max(np.abs(ref)))
    assert scale > 1e-4
    errs = []
    for sps in (450, 900):
        run = travel.run(travel.Guideway(p, "taylor3", "vehicle", v), 1, sps)
        assert run.status == [Status.COMPLETE]
        errs.append(float(np.max(np.abs(run.rec[:, 0, 1] - ref[:: 900 // sps]))))
    assert errs[1] < 2e-3 * scale, (errs, scale)
    assert 3.0 < errs[0] / errs[1] < 5.0  # second order


def test_the_travel_state_matrix_is_the_companion_matrix_of_its_blocks():
    g = travel.Guideway(CoupledParams(n_spans=2.0), "linear", "vehicle", np.array([50.0]))
    lam = np.linalg.eigvals(g.A)
    modes = -g.zeta * g.w + 1j * g.w * np.sqrt(1 - g.zeta**2)  # the span's damped modes
    for m in modes:
        assert np.min(np.abs(lam - m)) < 1e-9 * abs(m)


def test_one_end_code_table_for_every_stepper():
    assert codes.status_of(codes.OK) is Status.COMPLETE
    assert codes.status_of(codes.GAP_CLOSED) is Status.GAP_CLOSED
    assert codes.status_of(codes.DIVERGED) is Status.DIVERGED
    assert set(codes.STATUS) == set(codes.MESSAGES)
    assert all(codes.message_of(c) for c in codes.STATUS if c != codes.OK)


def test_a_member_whose_gap_closes_ends_with_a_typed_event():
    model = RideModel(speed_params(RIGID, 200.0), "taylor3")
    t = 1e-4 * np.arange(2001)
    run = integrate(model.system(), t, np.zeros((2, 6)), magnet=model.magnet,
                    rail=[lambda tt: (np.zeros_like(tt), np.zeros_like(tt)), _harmonic_rail(model, 0.05, 5.0)])
    assert run.status[0] is Status.COMPLETE and run.status[1] in (Status.GAP_CLOSED, Status.DIVERGED)
    (ev,) = run.events
    assert ev.member == 1 and ev.status is run.status[1] and 0 < ev.t < t[-1]
    assert np.all(np.isfinite(run.y[1, : run.last[1] + 1, 1])) and np.all(np.isnan(run.y[1, run.last[1] + 1:, 1]))
    assert "member 1" in run.message


def test_bad_input_is_one_clear_error():
    model = RideModel(speed_params(RIGID, 200.0), "linear")
    ts = model.system()
    with pytest.raises(ParameterError, match="uniform"):
        integrate(ts, np.array([0.0, 1e-3, 3e-3]), np.zeros(6), magnet=model.magnet)
    with pytest.raises(ParameterError, match="6 entries"):
        integrate(ts, np.linspace(0, 1e-2, 11), np.zeros(4), magnet=model.magnet)
    with pytest.raises(ParameterError, match="rail samples"):
        integrate(ts, np.linspace(0, 1e-2, 11), np.zeros((2, 6)), magnet=model.magnet, rail=[None])


def test_the_system_is_built_from_the_companion_matrix():
    model = RideModel(speed_params(RIGID, 200.0), "linear")
    ts = model.system()
    M, C, K = passive_matrices(model.params)
    assert np.array_equal(ts.A, companion_matrix(M, C, K))
    assert isinstance(ts, FirstOrderSystem) and ts.u[ts.n + 2] == pytest.approx(-1.0 / model.params.m_e)
