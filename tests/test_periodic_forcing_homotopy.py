"""The periodic-orbit layer's homotopy in the forcing for a model without a magnet and without an ``A0``: the
Duffing oscillator at a large force, where Newton from the linear guess fails and the homotopy from zero
forcing brings the orbit up (it used to stop at the model's missing ``A0`` and magnet)."""

from __future__ import annotations

import math

import numpy as np

from maglev.models.duffing import DuffingParams, single_harmonic_amplitudes
from maglev.periodic import periodic_solution
from maglev.studies.duffing import DuffingModel


def test_duffing_orbit_by_the_forcing_homotopy_is_the_closed_form():
    p = DuffingParams(F=8.0)
    sol = periodic_solution(DuffingModel(p), 1.0 / (2 * math.pi), method="hb", harmonics=1)
    assert sol.converged and "homotopy" in sol.message
    want = single_harmonic_amplitudes(p, 1.0)  # the H = 1 balance's closed form at omega = 1 rad/s
    assert float(np.min(np.abs(want - sol.amplitude[0, 0]))) < 1e-9 * float(want.max())
