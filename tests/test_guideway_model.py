"""Study B model and linear analysis against the paper's printed numbers (seed 001, eq. 17-20, 26)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.errors import DesignError, ParameterError, UnstableEquilibriumError
from maglev.models.guideway import PRESETS, GuidewayParams, matrices4, matrices5
from maglev.status import Status
from maglev.studies import guideway as gw

P = GuidewayParams()

# The paper prints 4 decimals; its phi(a) = 0.0031 has only 2 significant digits, which moves the
# mechanical poles and zeros by up to 3e-4 (4e-5 relative). Exact 4-decimal agreement needs
# phi(a) ~ 0.003115 (see docs/reproduction-guideway.md); C enters only lambda_5, which is exact.
PRINTED_RTOL = 5e-5


def _by_imag(z):
    z = np.asarray(z, dtype=complex)
    return z[np.lexsort((z.real, z.imag))]


def test_derived_values_from_the_papers_numbers():
    d = P.derived()
    assert d.F0 == pytest.approx(8583.75, rel=1e-12)  # = Kz z0 / 2 with the printed Kz
    assert d.Kz == pytest.approx(1_716_750, rel=1e-9)  # printed
    assert d.Ki == pytest.approx(673.0053, rel=1e-5)  # printed
    assert d.i0 == pytest.approx(25.508, abs=1e-3)  # SPEC: i0 = Kz z0 / Ki
    assert d.i0 == pytest.approx(1_716_750 * 0.01 / 673.0053, rel=1e-5)
    assert P.m_e + P.m_b / 4 == pytest.approx(875.0)
    assert P.C == pytest.approx(1.3192e-3, rel=5e-5)  # SPEC's 5-digit value
    assert d.L0 == pytest.approx(2 * P.C / P.z0)
    # static deflection and modal mass, closed forms
    assert d.static_deflection == pytest.approx(0.0031**2 * 8583.75 / 8.3748**2, rel=1e-12)
    assert d.static_deflection == pytest.approx(1.176e-3, abs=1e-6)
    assert math.sqrt(2 / d.m_g) * math.sin(math.pi * P.a / P.span) == pytest.approx(P.phi_a, rel=1e-12)


def test_open_loop_poles_and_zeros_to_the_printed_digits():
    ol = gw.open_loop(P)
    p = ol.poles
    real = np.sort(p[np.abs(p.imag) < 1e-9].real)
    cplx = p[p.imag > 1e-9]
    assert real.size == 3 and cplx.size == 1
    assert real[-1] == pytest.approx(53.6415, rel=PRINTED_RTOL)
    assert real[0] == pytest.approx(-53.6415, rel=PRINTED_RTOL)
    assert real[1] == pytest.approx(-11.3708, abs=5e-5)  # exact: C comes from this pole
    assert cplx[0].real == pytest.approx(-0.1666, abs=5e-5)
    assert cplx[0].imag == pytest.approx(8.3494, rel=PRINTED_RTOL)
    z = ol.zeros
    assert z.size == 2
    assert z[1].real == pytest.approx(-0.1665, abs=5e-5)
    assert z[1].imag == pytest.approx(8.3489, rel=PRINTED_RTOL)
    assert z[0] == pytest.approx(np.conj(z[1]))


def test_zeros_closed_form():
    # gap = 0 forces z_g'' + (1 - rho)(2 eta w z_g' + w^2 z_g) = 0 with rho = phi^2 m_e / (1 + phi^2 m_e)
    ol = gw.open_loop(P)
    c = 1.0 / (1.0 + P.phi_a**2 * P.m_e)
    ref = np.roots([1.0, c * 2 * P.eta * P.omega1, c * P.omega1**2])
    np.testing.assert_allclose(_by_imag(ol.zeros), _by_imag(ref), rtol=1e-10)
    np.testing.assert_allclose(_by_imag(ol.zeros4), _by_imag(ref), rtol=1e-10)


def test_ranks_are_full():
    ol = gw.open_loop(P)
    assert ol.controllability_rank == 5
    assert ol.observability_rank == 5


def test_matrices_entries():
    A, B, Cm = matrices5(P)
    assert A[4, 4] == pytest.approx(-11.3708, abs=1e-9)  # the sign the paper's print lacks
    assert B[4, 0] == pytest.approx(P.z0 / (2 * P.C))
    A4, B4, H = matrices4(P)
    np.testing.assert_array_equal(A4, A[:4, :4])
    np.testing.assert_allclose(B4[:, 0], A[:4, 4])  # the current enters where i does in A_m
    np.testing.assert_array_equal(H, Cm[:, :4])


def test_ss_objects():
    ol = gw.open_loop(P)
    assert ol.ss5.nstates == 5 and ol.ss4.nstates == 4
    np.testing.assert_allclose(_by_imag(ol.ss5.poles()), _by_imag(ol.poles), rtol=1e-10)


@pytest.mark.parametrize("name", ["K", "K1", "K2", "K3"])
def test_paper_gains_are_stable(name):
    cl = gw.closed_loop(P, name)
    A4, B4, _ = matrices4(P)
    eig = np.linalg.eigvals(A4 - B4 @ PRESETS[name][None, :])
    assert cl.stable and cl.stability_margin > 0
    assert cl.stability_margin == pytest.approx(-eig.real.max(), rel=1e-10)
    # with the coil's current loop the loop stays stable
    assert gw.closed_loop(P, name, current="coil").stable


def test_unstable_gain_reported():
    cl = gw.closed_loop(P, [1.0, 1.0, 1.0, 1.0])
    assert not cl.stable and cl.stability_margin < 0
    assert cl.status == Status.UNSTABLE and not cl.success


def test_precompensation_closed_form():
    N, M = gw.precompensation(P)
    # steady state with a gap offset r: beam unmoved, magnet moves by r, current by (i0/z0) r
    np.testing.assert_allclose(N, [0.0, 0.0, 1.0, 0.0], atol=1e-12)
    assert M == pytest.approx(P.derived().i0 / P.z0, rel=1e-10)


def test_precompensation_zero_steady_state_error_linear():
    t = np.linspace(0.0, 40.0, 4001)
    for name in PRESETS:
        x = gw.linear_response(P, name, t, r=1e-3)
        gap = x[2] - x[0]
        assert gap[-1] == pytest.approx(1e-3, rel=1e-4), name


def test_lqr_design_and_errors():
    d = gw.lqr_design(P, [1e6, 1.0, 1e6, 1.0], 1e-3)
    assert d.stable and d.method == "lqr"
    A4, B4, _ = matrices4(P)
    np.testing.assert_allclose(_by_imag(np.linalg.eigvals(A4 - B4 @ d.K[None, :])),
                               _by_imag(d.poles), rtol=1e-8)
    with pytest.raises(DesignError, match="singular"):
        gw.lqr_design(P, [1, 1, 1, 1], 0.0)
    with pytest.raises(DesignError, match="indefinite"):
        gw.lqr_design(P, [1, 1, 1, 1], -2.0)
    with pytest.raises(DesignError, match="semidefinite"):
        gw.lqr_design(P, [1, -1, 1, 1], 1.0)
    # Q = 0: the minimum-energy stabilising gain mirrors the unstable pole (closed form)
    d0 = gw.lqr_design(P, np.zeros((4, 4)), 1.0)
    ol = np.linalg.eigvals(A4)
    mirrored = np.where(ol.real > 0, -ol.real, ol.real) + 1j * ol.imag
    np.testing.assert_allclose(_by_imag(d0.poles), _by_imag(mirrored), rtol=1e-6)


def test_place_design():
    target = [-60.0, -70.0, -0.5 + 8.0j, -0.5 - 8.0j]
    d = gw.place_design(P, target)
    np.testing.assert_allclose(_by_imag(d.poles), _by_imag(target), rtol=1e-8)
    with pytest.raises(DesignError, match="left half plane"):
        gw.place_design(P, [60.0, -70.0, -1.0, -2.0])


@pytest.mark.parametrize("name", ["K", "K3"])
def test_cancel_zeros_puts_poles_on_the_zeros(name):
    d = gw.cancel_zeros(P, name)
    ol = gw.open_loop(P)
    before = gw.closed_loop(P, name).poles
    for z in ol.zeros:
        assert np.min(np.abs(d.poles - z)) < 1e-7
    # the two other poles are kept
    fast_before = _by_imag(before[np.abs(before) > 20])
    fast_after = _by_imag(d.poles[np.abs(d.poles) > 20])
    np.testing.assert_allclose(fast_after, fast_before, rtol=1e-7)
    with pytest.raises(UnstableEquilibriumError):
        gw.cancel_zeros(P, [1.0, 1.0, 1.0, 1.0])


def test_parameter_errors():
    with pytest.raises(ParameterError, match="z0"):
        GuidewayParams(z0=0.0)
    with pytest.raises(ParameterError, match="m_e"):
        GuidewayParams(m_e=-1.0)
    with pytest.raises(ParameterError, match="inside the span"):
        GuidewayParams(a=30.0)
    with pytest.raises(ParameterError, match="coil_model"):
        GuidewayParams(coil_model="magic")
    with pytest.raises(ParameterError, match="Kz .* inconsistent"):
        GuidewayParams(Kz=2.0e6)
    # the paper's printed Kz, Ki agree with C, i0, z0
    ok = GuidewayParams(Kz=1_716_750, Ki=673.0053)
    assert ok.derived().Kz == pytest.approx(1_716_750)
    with pytest.raises(ParameterError, match="Ki .* inconsistent"):
        P.replace(C=0.0013, Ki=673.0053)  # the rounded C is not consistent with the printed Ki


@pytest.mark.parametrize("bad", ["K9", "1,2,3", [1, 2, np.nan, 4], "a,b,c,d"])
def test_bad_gain(bad):
    with pytest.raises(ParameterError):
        gw.resolve_gain(bad)


def test_table_has_provenance():
    info = GuidewayParams.info()
    for name in ("eta", "omega1", "phi_a", "C", "R", "z0", "m_e", "m_b", "g", "span", "a", "Kz", "Ki"):
        assert name in info and info[name].unit and info[name].source
    assert info["C"].origin == "derived" and info["m_b"].origin == "derived"
    assert info["span"].origin == "assumed"


@pytest.mark.parametrize("name", ["K", "K1", "K2", "K3"])
def test_lqr_reproduces_the_papers_gains(name):
    """The paper does not print Q, R; these diagonal weights give its K, K1, K2, K3 (python-control lqr)."""
    Q, R = gw.PAPER_LQR_WEIGHTS[name]
    d = gw.lqr_design(P, list(Q), R)
    printed = PRESETS[name]
    # printed as 1e3 * [x.xxxx ...]: one unit of the last digit is 0.1 (1 for K3's -12.871)
    unit = np.array([0.1, 0.1, 1.0 if name == "K3" else 0.1, 0.1])
    assert np.all(np.abs(d.K - printed) <= 2.5 * unit), (d.K, printed)


# --------------------------------------------------------------------------- the nonlinear plant (written once)


def _plant_and_gain(name="K2"):
    from maglev.models.guideway import Plant

    pl = Plant.of(P)
    K = PRESETS[name]
    N, M = gw.precompensation(P)
    return pl, K, M + float(K @ N)


def test_equilibrium_current_and_force():
    from maglev.models.guideway import command_current, magnet_force

    pl, K, pre = _plant_and_gain()
    x_eq = (pl.g0, 0.0, pl.z0 + pl.g0, 0.0)
    i = command_current(pl, K, pre, x_eq)
    assert i == pytest.approx(pl.i0, rel=1e-14)
    assert magnet_force(P.C, i, P.z0) == pytest.approx(pl.weight, rel=1e-12)  # F0 = (m_e + m_b/4) g
    # the limits clip (f3 < 0: a small gap asks for less current, a large one for more)
    assert command_current(pl, K, pre, (pl.g0, 0.0, pl.g0 + 1e-3, 0.0)) == 0.0
    assert command_current(pl, K, pre, (pl.g0, 0.0, pl.g0 + 0.02, 0.0), i_max=30.0) == 30.0
    batch = command_current(pl, np.tile(K, (3, 1)).T, np.full(3, pre),
                            np.array([[pl.g0] * 3, [0.0] * 3, [pl.g0 + 1e-3, pl.z0 + pl.g0, pl.g0 + 0.02], [0.0] * 3]),
                            0.0, 30.0)
    np.testing.assert_allclose(batch, [0.0, pl.i0, 30.0], rtol=1e-14)


def test_batched_rhs_equals_the_scalar_rhs_and_its_jacobian_is_exact():
    from maglev.models.guideway import closed_loop_rhs, rhs_batch

    pl, _, _ = _plant_and_gain()
    rng = np.random.default_rng(1)
    Ks = np.array([PRESETS[k] for k in ("K", "K1", "K2", "K3")])
    N, M = gw.precompensation(P)
    pre = M + Ks @ N
    Y = np.array([pl.g0, 0.0, pl.z0 + pl.g0, 0.0])[:, None] + rng.normal(0, [[1e-4], [1e-3], [1e-3], [1e-2]], (4, 4))
    f, J = rhs_batch(pl, Y, Ks.T, pre, r=1e-3, d=50.0)
    for j in range(4):
        scalar = closed_loop_rhs(pl, Ks[j], pre[j], reference=lambda t: 1e-3, disturbance=lambda t: 50.0)
        np.testing.assert_allclose(scalar(0.0, Y[:, j]), f[:, j], rtol=1e-12, atol=1e-12)
        for k in range(4):
            h = 1e-7 * max(1e-3, abs(Y[k, j]))
            Yp, Ym = Y.copy(), Y.copy()
            Yp[k, j] += h
            Ym[k, j] -= h
            fp, fm = rhs_batch(pl, Yp, Ks.T, pre, 1e-3, 50.0)[0], rhs_batch(pl, Ym, Ks.T, pre, 1e-3, 50.0)[0]
            fd = (fp[:, j] - fm[:, j]) / (2 * h)
            np.testing.assert_allclose(J[j, :, k], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(J[j])))
