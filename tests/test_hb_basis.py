"""Harmonic basis and AFT: exactness for polynomials (against an analytic Galerkin product), FFT helpers."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.hb.basis import HarmonicBasis, alias_free_samples, evaluate_series, fourier_coefficients


def _complex(c, H):
    """Real coefficients [a0, a1..aH, b1..bH] -> complex coefficients X_k, k = -H..H (x = sum X_k e^{ik tau})."""
    a0, a, b = c[0], c[1 : H + 1], c[H + 1 :]
    X = np.zeros(2 * H + 1, complex)
    X[H] = a0
    X[H + 1 :] = 0.5 * (a - 1j * b)
    X[:H] = (0.5 * (a + 1j * b))[::-1]
    return X


def _real(X, H):
    """Complex coefficients (k = -K..K, centred) -> real [a0, a1..aH, b1..bH] truncated to H."""
    K = (len(X) - 1) // 2
    a0 = X[K].real
    a = 2 * X[K + 1 : K + 1 + H].real
    b = -2 * X[K + 1 : K + 1 + H].imag
    return np.r_[a0, a, b]


def _derivative(c, H):
    k = np.arange(1, H + 1)
    return np.r_[0.0, k * c[H + 1 :], -k * c[1 : H + 1]]


def galerkin_cubic(cs, cv, mu, H):
    """Galerkin projection of mu3 s^2 + mu4 s v + mu5 v^2 + mu6 s^3 + mu7 s^2 v + mu8 v^2 s by exact convolution."""
    S, V = _complex(cs, H), _complex(cv, H)
    conv = np.convolve
    terms = [
        (mu[0], conv(S, S)), (mu[1], conv(S, V)), (mu[2], conv(V, V)),
        (mu[3], conv(conv(S, S), S)), (mu[4], conv(conv(S, S), V)), (mu[5], conv(conv(V, V), S)),
    ]
    K = 3 * H
    total = np.zeros(2 * K + 1, complex)
    for m, X in terms:
        pad = (2 * K + 1 - len(X)) // 2
        total += m * np.pad(X, pad)
    return _real(total, H)


@pytest.mark.parametrize("H", [1, 3, 5, 8])
def test_aft_equals_analytic_galerkin_for_the_cubic_force(H):
    rng = np.random.default_rng(H)
    cs = rng.normal(size=2 * H + 1) * 1e-3
    cv = _derivative(cs, H) * 7.0  # v = omega * s_tau with omega = 7
    mu = rng.normal(size=6) * np.array([1e8, 1e7, 1e6, 1e10, 1e9, 1e8])
    ref = galerkin_cubic(cs, cv, mu, H)
    N = alias_free_samples(H, 3)
    assert N == 4 * H + 1
    b = HarmonicBasis(H, N)
    s, v = b.E @ cs, b.E @ cv
    g = mu[0] * s * s + mu[1] * s * v + mu[2] * v * v + mu[3] * s**3 + mu[4] * s * s * v + mu[5] * v * v * s
    aft = b.P @ g
    assert np.max(np.abs(aft - ref)) <= 1e-12 * np.max(np.abs(ref))
    # one sample fewer aliases harmonic 3H onto harmonic H: the bound is tight
    b2 = HarmonicBasis(H, N - 1)
    s2, v2 = b2.E @ cs, b2.E @ cv
    g2 = (
        mu[0] * s2 * s2 + mu[1] * s2 * v2 + mu[2] * v2 * v2
        + mu[3] * s2**3 + mu[4] * s2 * s2 * v2 + mu[5] * v2 * v2 * s2
    )
    assert np.max(np.abs(b2.P @ g2 - ref)) > 1e-6 * np.max(np.abs(ref))


def test_derivative_matrix_matches_analytic_derivative():
    H = 4
    b = HarmonicBasis(H, 64)
    rng = np.random.default_rng(0)
    c = rng.normal(size=2 * H + 1)
    np.testing.assert_allclose(b.ED @ c, b.E @ _derivative(c, H), atol=1e-12)
    # d/dtau cos(2 tau) = -2 sin(2 tau)
    c = np.zeros(2 * H + 1)
    c[2] = 1.0
    np.testing.assert_allclose(b.ED @ c, -2 * np.sin(2 * b.tau), atol=1e-12)


def test_projection_inverts_sampling_and_fft_helper():
    H = 5
    b = HarmonicBasis(H, 32)
    rng = np.random.default_rng(1)
    c = rng.normal(size=2 * H + 1)
    np.testing.assert_allclose(b.P @ (b.E @ c), c, atol=1e-13)
    a0, cos, sin = fourier_coefficients(b.E @ c, H)
    np.testing.assert_allclose(np.r_[a0, cos, sin], c, atol=1e-13)
    x = evaluate_series(np.array([c[0]]), c[None, 1 : H + 1], c[None, H + 1 :], 2.0, b.tau / 2.0)[0]
    np.testing.assert_allclose(x, b.E @ c, atol=1e-12)


def test_bad_sizes_are_refused():
    with pytest.raises(ValueError):
        HarmonicBasis(5, 10)
    with pytest.raises(ValueError):
        alias_free_samples(-1, 3)
