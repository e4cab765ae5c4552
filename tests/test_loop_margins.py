"""maglev.loop's margins against an independent computation of the same loop.

The reference is a dense sweep of K (jwI - A)^-1 B by the loop's modal expansion (eigenvectors of A, a
different algorithm from the library's batched solve), read by linear interpolation without refinement; each
gain margin is confirmed by the closed loop's eigenvalues at k K just inside and just outside, the delay
margin by a Pade approximation of the delay in the closed loop.
"""

from __future__ import annotations

import numpy as np
import pytest

from maglev import loop as la
from maglev.models.coupled import CoupledParams
from maglev.models.guideway import PRESETS, GuidewayParams
from maglev.models.lift import LiftParams
from maglev.studies import guideway
from maglev.studies.coupled import loop as coupled_loop
from maglev.studies.guideway import loop as guideway_loop
from maglev.studies.lift import loop as lift_loop

LOOPS = {
    **{f"B-{k}-ideal": (lambda k=k: guideway_loop.loop_of(GuidewayParams(), k)) for k in PRESETS},
    "B-K-coil": lambda: guideway_loop.loop_of(GuidewayParams(), "K", "coil"),
    "B-K3-coil": lambda: guideway_loop.loop_of(GuidewayParams(), "K3", "coil"),
    "A-default": lambda: lift_loop.loop_of(LiftParams()),
    "A-kd10": lambda: lift_loop.loop_of(LiftParams(kd=10.0)),
    "A-kp700": lambda: lift_loop.loop_of(LiftParams(kp=700.0, kd=70.0)),
    "C-pd": lambda: coupled_loop.loop_of(CoupledParams()),
    "C-state-feedback": lambda: coupled_loop.loop_of(CoupledParams().with_gains([1500.0, 30.0, -2500.0, -45.0])),
}


def modal_sweep(loop: la.Loop, points: int = 400_000) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = loop.frequency_range()
    w = np.logspace(np.log10(lo), np.log10(hi), points)
    lam, V = np.linalg.eig(loop.A)
    c = loop.K @ V
    b = np.linalg.solve(V, loop.B[:, 0])
    L = np.zeros(w.size, dtype=complex)
    for i in range(lam.size):
        L += c[i] * b[i] / (1j * w - lam[i])
    return w, L


def crossings(x: np.ndarray, f: np.ndarray) -> list[int]:
    return list(np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0))


def interp(w, f, i):
    """The zero of ``f`` between grid points i and i+1 (linear in log w)."""
    t = f[i] / (f[i] - f[i + 1])
    return np.exp(np.log(w[i]) + t * (np.log(w[i + 1]) - np.log(w[i]))), t


@pytest.fixture(scope="module", params=sorted(LOOPS))
def case(request):
    loop = LOOPS[request.param]()
    return loop, la.analyse(loop), modal_sweep(loop)


def test_peaks_and_disk_margin_match_the_dense_sweep(case):
    loop, a, (w, L) = case
    S = 1.0 / (1.0 + L)
    assert a.stable
    assert a.sensitivity_peak == pytest.approx(np.abs(S).max(), rel=1e-3)
    assert a.complementary_peak == pytest.approx(np.abs(1.0 - S).max(), rel=1e-3)
    assert a.disk_margin == pytest.approx(1.0 / np.abs(S - 0.5).max(), rel=1e-3)


def test_phase_margin_and_crossover_match_the_dense_sweep(case):
    loop, a, (w, L) = case
    mag = np.log(np.abs(L))
    idx = crossings(w, mag)
    assert len(idx) == len(a.crossovers_hz)
    ref = []
    for i in idx:
        wc, t = interp(w, mag, i)
        phase = np.angle(L[i] + t * (L[i + 1] - L[i]))
        ref.append((wc, ((180.0 + np.degrees(phase) + 180.0) % 360.0) - 180.0))
    j = int(np.argmin([abs(p) for _, p in ref]))
    assert a.crossover_hz == pytest.approx(ref[j][0] / (2 * np.pi), rel=1e-3)
    assert a.phase_margin_deg == pytest.approx(ref[j][1], rel=1e-3, abs=1e-3)
    taus = [np.radians(p % 360.0) / wc for wc, p in ref]
    assert a.delay_margin_s == pytest.approx(min(taus), rel=1e-3)


def test_gain_margins_match_the_sweep_and_the_closed_loop_eigenvalues(case):
    loop, a, (w, L) = case
    ks = []
    for i in crossings(w, L.imag):
        _, t = interp(w, L.imag, i)
        re = (L[i] + t * (L[i + 1] - L[i])).real
        if re < 0:
            ks.append(-1.0 / re)
    L0 = loop.K @ np.linalg.solve(-loop.A, loop.B[:, 0])
    if L0 < 0:
        ks.append(-1.0 / L0)
    for key in ("upper", "lower"):
        k = a.gain_margin[key]
        if k is None:
            # unbounded upward / down to zero: stable far out along that direction
            assert loop.stable(1e3 if key == "upper" else 1e-3) == (key == "upper" or a.unstable_open_loop_poles == 0)
            continue
        assert min(abs(k - r) / k for r in ks) < 1e-3, (key, k, ks)
        inside, outside = (1 - 1e-3, 1 + 1e-3) if key == "upper" else (1 + 1e-3, 1 - 1e-3)
        assert loop.stable(k * inside) and not loop.stable(k * outside)


def test_delay_margin_against_a_pade_delay_in_the_closed_loop(case):
    import control

    loop, a, _ = case
    tau = a.delay_margin_s
    for factor, stable in ((0.98, True), (1.02, False)):
        num, den = control.pade(tau * factor, 9)
        delay = control.ss(control.tf(num, den))
        plant = control.ss(loop.A, loop.B, loop.K[None, :], [[0.0]])
        ol = plant * delay  # u -> delay -> plant -> K x
        cl = control.feedback(ol, 1)
        assert (np.max(np.real(cl.poles())) < 0) == stable


def test_disk_margin_matches_python_control():
    import control

    loop = guideway_loop.loop_of(GuidewayParams(), "K2")
    a = la.analyse(loop)
    w = np.logspace(-2, 4, 20000)
    dm, _, _ = control.disk_margins(control.ss(loop.A, loop.B, loop.K[None, :], 0), w)
    assert a.disk_margin == pytest.approx(float(dm), rel=1e-3)
    lo, hi = a.disk_gain_range
    assert lo == pytest.approx((2 - a.disk_margin) / (2 + a.disk_margin)) and hi == pytest.approx(1 / lo)


def test_pd_lower_gain_margin_is_the_closed_form():
    """Study A: the magnet's stiffness k1 (k kp - I0/delta0) is positive only for k > (I0/delta0) / kp."""
    for kp in (700.0, 2000.0, 7000.0):
        p = LiftParams(kp=kp, kd=40.0)
        a = lift_loop.margins(p)
        assert a.gain_margin["lower"] == pytest.approx(p.derived().kp_min / kp, rel=1e-9)
        assert a.gain_margin["upper"] is None


@pytest.mark.parametrize("Q, R", [
    *guideway.PAPER_LQR_WEIGHTS.values(),
    ((1.0, 1.0, 1e5, 1.0), 1e-2), ((1e3, 10.0, 1e7, 1e2), 10.0), ((0.0, 0.0, 1e4, 0.0), 1e-3)])
def test_lqr_guarantee_at_the_plant_input(Q, R):
    """Every LQR design keeps PM >= 60 deg, a downward gain margin to 1/2 or below, the upward one unbounded."""
    p = GuidewayParams()
    d = guideway.lqr_design(p, Q, R)
    a = guideway_loop.margins(p, d.K)
    assert a.phase_margin_deg >= 60.0 - 1e-6
    assert a.gain_margin["lower"] is None or a.gain_margin["lower"] <= 0.5 + 1e-9
    assert a.gain_margin["upper"] is None
    assert a.sensitivity_peak <= 1.0 + 1e-9  # Kalman's |1 + L| >= 1, where the guarantee comes from


def test_pole_placement_can_lose_the_lqr_guarantee():
    p = GuidewayParams()
    d = guideway.place_design(p, [-20.0, -30.0, -0.17 + 8.35j, -0.17 - 8.35j])
    a = guideway_loop.margins(p, d.K)
    assert a.phase_margin_deg < 60.0 and a.gain_margin["lower"] > 0.5


def test_unstable_loop_has_no_margins():
    a = guideway_loop.margins(GuidewayParams(), [1000.0, 0.0, 1000.0, 0.0])
    assert not a.stable and a.status.value == "unstable"
    assert a.gain_margin == {"upper": None, "lower": None} and a.phase_margin_deg is None


def test_json_keys():
    d = guideway_loop.margins(GuidewayParams(), "K1").to_dict()
    for key in ("gain_margin", "phase_margin_deg", "crossover_hz", "delay_margin_s", "disk_margin",
                "sensitivity_peak", "complementary_peak", "status"):
        assert key in d
    assert set(d["gain_margin"]) == {"upper", "lower"}
