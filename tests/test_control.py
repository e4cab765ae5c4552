"""maglev.control against independent references (scipy Riccati, closed forms)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from maglev import control as ctl
from maglev.errors import DesignError

# a double integrator with a lightly damped mode: controllable, unstable-free test plant
A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [2.0, -1.0, 0.5]])
B = np.array([[0.0], [0.0], [1.0]])
C = np.array([[1.0, 0.0, 0.0]])


def test_lqr_matches_scipy_riccati():
    Q = np.diag([10.0, 1.0, 0.1])
    R = 0.5
    K, E = ctl.lqr_gain(A, B, Q, R)
    P = sla.solve_continuous_are(A, B, Q, np.array([[R]]))
    K_ref = (B.T @ P) / R
    np.testing.assert_allclose(K, K_ref, rtol=1e-8)
    # the closed loop is stable and E are its eigenvalues
    np.testing.assert_allclose(np.sort_complex(E), np.sort_complex(np.linalg.eigvals(A - B @ K)), rtol=1e-8)
    assert np.all(E.real < 0)


def test_lqr_accepts_diagonal_and_full_weights():
    K1, _ = ctl.lqr_gain(A, B, [10.0, 1.0, 0.1], 0.5)
    K2, _ = ctl.lqr_gain(A, B, np.diag([10.0, 1.0, 0.1]), [[0.5]])
    np.testing.assert_allclose(K1, K2, rtol=1e-12)


@pytest.mark.parametrize(
    "Q, R, text",
    [
        (np.diag([1.0, 1.0, 1.0]), 0.0, "singular"),
        (np.diag([1.0, 1.0, 1.0]), -1.0, "indefinite"),
        (np.diag([-1.0, 1.0, 1.0]), 1.0, "positive semidefinite"),
        (np.array([[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), 1.0, "symmetric"),
        (np.eye(2), 1.0, "3x3"),
        ([1.0, 2.0], 1.0, "3 entries"),
        (np.full((3, 3), np.nan), 1.0, "finite"),
    ],
)
def test_lqr_bad_weights_raise_design_error(Q, R, text):
    with pytest.raises(DesignError, match=text):
        ctl.lqr_gain(A, B, Q, R)


def test_lqr_uncontrollable_unstable_mode_is_a_design_error():
    Au = np.diag([1.0, -1.0])  # the unstable mode is not reached by B
    Bu = np.array([[0.0], [1.0]])
    with pytest.raises(DesignError):
        ctl.lqr_gain(Au, Bu, np.eye(2), 1.0)


def test_place_gives_requested_poles():
    target = np.array([-2.0, -1.0 + 3.0j, -1.0 - 3.0j])
    K = ctl.place_gain(A, B, target)
    got = np.linalg.eigvals(A - B @ K)
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(target), rtol=1e-9)


@pytest.mark.parametrize(
    "poles, text",
    [([-1.0, -2.0], "need 3 poles"), ([-1.0, -1.0 + 1j, -2.0], "conjugate"), ([-1.0, -1.0, -2.0], "repeated")],
)
def test_place_bad_poles(poles, text):
    with pytest.raises(DesignError, match=text):
        ctl.place_gain(A, B, poles)


def test_precompensation_zero_steady_state_error():
    K = ctl.place_gain(A, B, [-2.0, -3.0, -4.0])
    N, M = ctl.precompensation(A, B, C)
    r = 0.7
    pre = (M + K @ N).item()
    sol = solve_ivp(lambda t, x: (A - B @ K) @ x + B[:, 0] * pre * r, (0, 20), np.zeros(3),
                    rtol=1e-10, atol=1e-12)
    assert (C @ sol.y[:, -1]).item() == pytest.approx(r, rel=1e-7)
    # closed form: the steady state x = N r solves A x + B u = 0 with C x = r
    np.testing.assert_allclose(A @ N + B @ M, 0.0, atol=1e-12)
    assert (C @ N).item() == pytest.approx(1.0)


def test_precompensation_zero_at_origin_is_an_error():
    Az = np.array([[0.0, 1.0], [0.0, -1.0]])
    Bz = np.array([[0.0], [1.0]])
    Cz = np.array([[0.0, 1.0]])  # output = velocity: zero at s = 0
    with pytest.raises(DesignError, match="zero at s = 0"):
        ctl.precompensation(Az, Bz, Cz)


def test_ranks_and_zeros_closed_forms():
    # (s + 2) / ((s + 1)(s + 3)) in controllable canonical form
    Af = np.array([[0.0, 1.0], [-3.0, -4.0]])
    Bf = np.array([[0.0], [1.0]])
    Cf = np.array([[2.0, 1.0]])
    assert ctl.ranks(Af, Bf, Cf) == (2, 2)
    np.testing.assert_allclose(ctl.zeros(ctl.state_space(Af, Bf, Cf)), [-2.0], atol=1e-10)
    # an unobservable mode lowers the observability rank
    Au = np.diag([-1.0, -2.0])
    assert ctl.ranks(Au, np.array([[1.0], [1.0]]), np.array([[1.0, 0.0]])) == (2, 1)


def test_closed_loop_poles_batch_matches_loop():
    Ks = np.array([[10.0, 5.0, 3.0], [20.0, 9.0, 4.0], [1.0, 1.0, 1.0]])
    batch = ctl.closed_loop_poles_batch(A, B, Ks)
    for k, e in zip(Ks, batch, strict=True):
        np.testing.assert_allclose(np.sort_complex(e), np.sort_complex(ctl.closed_loop_poles(A, B, k)),
                                   rtol=1e-10)
    assert ctl.stability_margin([-1.0 + 2j, -0.5]) == pytest.approx(0.5)


def test_step_states_match_the_closed_form():
    a, b, u, x0 = -2.0, 3.0, 0.5, 1.0
    t = np.linspace(0.0, 3.0, 61)
    x = ctl.step_states([[a]], [[b]], t, u, [x0])
    np.testing.assert_allclose(x[0], (x0 + b * u / a) * np.exp(a * t) - b * u / a, rtol=1e-6, atol=1e-9)
