"""The whole car's ride: the spectral method against Monte Carlo, and the delayed rail against the explicit
cross-spectral matrix of the magnets' inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.errors import ParameterError
from maglev.models.irregularity import irregularity
from maglev.models.vehicle import VehicleParams
from maglev.studies.vehicle import POSITIONS, VehicleLinear, montecarlo_ride, spectral_ride


def test_output_psd_equals_the_cross_spectral_quadratic_form():
    """Each magnet's own transfer function H_k (the rail under that magnet alone), and the inputs' cross-spectral
    matrix S e^(j w (x_k - x_l) / v): sum_kl H_k S_kl conj(H_l) is the PSD the one-solve path gives."""
    p = VehicleParams(guideway="rigid", v=120.0)
    lin = VehicleLinear(p)
    w = 2 * math.pi * np.geomspace(0.3, 40.0, 60)
    M, C, K = lin.matrices
    F = lin.magnet_inputs(w)  # (w, n, k): the generalised force of each magnet's rail alone
    Z = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * C[None]
    Hk = np.linalg.solve(Z, F)  # (w, n, k)
    row = lin.dofs.body_row(lin.position("front"), p.layout)
    h = -(w[:, None] ** 2) * np.einsum("n,wnk->wk", row, Hk)
    x = lin.x_magnets
    S = np.exp(1j * w[:, None, None] * (x[None, :, None] - x[None, None, :]) / p.v)
    quad = np.einsum("wk,wkl,wl->w", h, S, np.conj(h)).real
    one = np.abs(lin.rail_response(w)["acc"]["front"]) ** 2
    np.testing.assert_allclose(quad, one, rtol=1e-9)


def test_front_and_rear_feel_more_than_the_centre():
    r = spectral_ride(VehicleParams(guideway="rigid"), irregularity("german-low"), 300.0)
    pos = r.positions
    assert pos["front"].acc_wk_rms > pos["centre"].acc_wk_rms < pos["rear"].acc_wk_rms
    assert len(r.margins) == 8 and r.success


@pytest.mark.slow
def test_spectral_ride_equals_monte_carlo_within_its_interval():
    p = VehicleParams(guideway="rigid")
    irr = irregularity("german-low")
    spec = spectral_ride(p, irr, 400.0)
    mc = montecarlo_ride(p, irr, 400.0, seeds=8, length=1500.0)
    for k in POSITIONS:
        for name in ("acc_rms", "acc_wk_rms", "gap_rms", "current_rms"):
            lo, hi = mc.interval[k][name]
            assert lo <= getattr(spec.positions[k], name) <= hi, (k, name, lo, hi)
            assert hi - lo < 0.25 * getattr(mc.positions[k], name)  # a real interval, not an empty statement
    for a, b in zip(spec.margins, mc.margins, strict=True):
        assert b.gap_rms == pytest.approx(a.gap_rms, rel=0.05)


def test_flexible_guideway_ride_is_refused():
    with pytest.raises(ParameterError, match="guideway=rigid"):
        spectral_ride(VehicleParams(), irregularity("german-low"), 300.0)


@pytest.mark.slow
def test_nonlinear_monte_carlo_ride_holds_the_spectral_ride_within_its_interval():
    """Every magnet's own (exact) law in the Monte Carlo samples: at 100 km/h on the low-excitation rail the
    gaps change by a fraction of a millimetre, so the nonlinear samples equal the linearised ones closely and
    the spectral ride lies inside their 95 % interval."""
    p = VehicleParams(guideway="rigid")
    irr = irregularity("german-low")
    kw = {"seeds": 4, "length": 200.0}
    nl = montecarlo_ride(p, irr, 100.0, force="exact", **kw)
    lin = montecarlo_ride(p, irr, 100.0, **kw)
    sp = spectral_ride(p, irr, 100.0)
    assert nl.success and "exact force" in nl.message
    for k in ("front", "centre", "rear"):
        lo, hi = nl.interval[k]["acc_wk_rms"]
        assert lo <= sp.positions[k].acc_wk_rms <= hi, k
        assert nl.positions[k].acc_wk_rms == pytest.approx(lin.positions[k].acc_wk_rms, rel=0.01)
