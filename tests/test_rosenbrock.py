"""The batched ROS2 integrator against closed forms: order 2, L-stability, running integrals, frozen members."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.errors import ParameterError
from maglev.rosenbrock import ros2
from maglev.status import Status

LAM = np.array([-1.0, -10.0, -0.3])


def _linear(lam):
    def f_jac(Y, want_jac):
        J = np.zeros((Y.shape[1], 2, 2))
        J[:, 0, 0] = lam
        J[:, 1, 1] = -1.0
        return np.vstack([lam * Y[0], -Y[1]]), (J if want_jac else None)
    return f_jac


def test_order_two_on_linear_decay():
    y0 = np.ones((2, LAM.size))
    errs = []
    for dt in (0.02, 0.01, 0.005):
        run = ros2(_linear(LAM), y0, 1.0, dt)
        errs.append(np.max(np.abs(run.y[0] - np.exp(LAM))))
        assert run.status == Status.COMPLETE and run.success and run.ok.all()
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(order > 1.8) and np.all(order < 2.3), order


def test_l_stable_on_a_very_stiff_member():
    lam = np.array([-1e7])
    run = ros2(_linear(lam), np.ones((2, 1)), 1.0, 0.01)
    assert abs(run.y[0, 0]) < 1e-6  # R(-inf) = 0: no oscillating, undamped remainder


def test_running_integrals_match_the_closed_form():
    exact = (np.exp(2.0 * LAM) - 1.0) / LAM  # int_0^2 exp(lam t) dt
    errs = []
    for dt in (2e-3, 1e-3):
        run = ros2(_linear(LAM), np.ones((2, LAM.size)), 2.0, dt, integrand=lambda Y: Y[:1])
        np.testing.assert_allclose(run.integrals[0], exact, rtol=1e-3)
        errs.append(np.abs(run.integrals[0] - exact))
    # states and trapezoidal rule are both second order: halving the step quarters the error
    np.testing.assert_allclose(errs[0] / errs[1], 4.0, rtol=0.1)


def test_members_leaving_the_admissible_set_are_frozen_and_marked():
    run = ros2(_linear(LAM), np.ones((2, LAM.size)), 1.0, 1e-3, admissible=lambda Y: Y[0] > 0.5, record=True)
    # exp(lam) > 0.5 only for lam = -0.3
    np.testing.assert_array_equal(run.ok, [False, False, True])
    assert run.status == Status.STOPPED and not run.success
    assert np.all(run.y[0, :2] > 0.5)  # frozen at the last admissible state
    assert run.states.shape == (run.steps + 1, 2, LAM.size) and run.t[-1] == pytest.approx(1.0)


@pytest.mark.parametrize("dt, t_end", [(0.0, 1.0), (2.0, 1.0), (float("nan"), 1.0), (0.1, -1.0)])
def test_bad_steps_are_refused(dt, t_end):
    with pytest.raises(ParameterError):
        ros2(_linear(LAM), np.ones((2, LAM.size)), t_end, dt)
