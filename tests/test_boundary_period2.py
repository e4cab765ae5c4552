"""Branch switching at a period doubling (maglev.boundaries.period2) against independent truth: long time
integration of the period-2 orbit, and the period doubling located on the period-1 frequency curve.

The case: the symmetric Duffing oscillator cannot period-double from its symmetric orbit (its monodromy is
the square of a half-period map, so -1 would need a pair at +-i), and Study A's period doublings lie on
orbits that are invalid and strongly unstable (their period-2 orbits escape under integration). The quadratic
oscillator ``x'' + c x' + x + x^2 - x^3 / 75 = F cos(w t)`` (the compiled third-order magnet law with no
current, at a gap scale of 100 m, so the cubic term is small) has the textbook subharmonic resonance near
``w = 2``: a period doubling at ``w = 2.171`` from which a stable period-2 orbit grows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.boundaries import stability_boundary
from maglev.boundaries.orbits import OrbitRequest, make_system, seed_curve, starts
from maglev.boundaries.period2 import Period2Problem, period2_branch
from maglev.boundaries.systems import TwoParameters
from maglev.kernels.magnet import KIND_TAYLOR3, parameter_vector
from maglev.models.duffing import DuffingParams
from maglev.models.system import ForcedSystem, GapLaw
from maglev.studies.duffing import DuffingModel
from maglev.timeint import simulate, steady_state_coefficients

TWO_PI = 2 * math.pi
D = 100.0  # the law's gap scale: g = (G I0^2 / D^4) (3 x^2 - 4 x^3 / D) = x^2 - x^3 / 75
RANGE = (1.5 / TWO_PI, 2.6 / TWO_PI)  # [Hz]


class Quadratic(DuffingModel):
    """The Duffing study's parameters (m, c, k, F) with the quadratic law in place of the cubic spring."""

    def build(self):
        p = self.params
        law = GapLaw(KIND_TAYLOR3, parameter_vector(G=D**4 / 3.0, I0=1.0, delta0=D), np.ones(1), np.zeros(1),
                     np.zeros(1))
        return ForcedSystem(M=np.array([[p.m]]), C=np.array([[p.c]]), K=np.array([[p.k]]), f_cos=np.array([p.F]),
                            f_sin=np.zeros(1), nl_dof=0, dof_names=("x",), law=law), None


@pytest.fixture(scope="module")
def branch():
    model = Quadratic(DuffingParams(c=0.05, F=0.9))
    tp = TwoParameters(model, "f", "F", 5)
    req = OrbitRequest(model, "pd", "f", RANGE, "F", (0.5, 1.0), harmonics=5)
    curve, _ = seed_curve(req, 0.9)  # the period-1 frequency curve with its Floquet multipliers
    (y,) = starts(req, tp, make_system(tp, "pd"), curve, 0.9)  # where its multiplier crosses -1
    c = period2_branch(tp, y[:-1], float(y[-1]), tp.lam2(0.9), RANGE)
    return tp, y, c


@pytest.mark.slow
def test_period2_branch_is_born_where_the_multiplier_crosses_minus_one(branch):
    tp, y, c = branch
    assert c is not None and c.kind == "period2" and c.status.value == "complete"
    f_pd = tp.value1(float(y[-1]))
    assert 2.16 < f_pd * TWO_PI < 2.18
    assert "rejoined the period-1 orbit" in c.message
    end = int(np.argmax(c.p1))  # the branch's end next to the period doubling
    assert abs(c.p1[end] - f_pd) < 1e-3 * f_pd  # (the subharmonic balance's own pitchfork, at the same H)
    half = np.array(c.extra["amplitude_half"])[:, 0]
    assert half[end] < 0.05 and half.max() > 0.3  # it grows from nothing at the period doubling
    near = (c.p1 > 2.0 / TWO_PI) & (c.p1 < f_pd)
    assert near.any() and all(c.extra["stable"][i] for i in np.flatnonzero(near))  # born stable (supercritical)


@pytest.mark.slow
def test_period2_orbit_equals_long_time_integration(branch):
    """From 2 % off the period-2 orbit at w ~ 2.05, 150 periods of 2T (DOP853, rtol 1e-10) converge onto it:
    the content at w/2 and the mean agree with the subharmonic balance to 1e-7."""
    tp, _, c = branch
    i = int(np.argmin(np.abs(c.p1 * TWO_PI - 2.05)))
    w = float(c.p1[i]) * TWO_PI
    m = Period2Problem(tp, tp.lam2(0.9)).method(0.0)
    a = c.orbits[i]  # the subharmonic coefficients [x: a0, cos 1..10, sin 1..10 of w t / 2]
    T2 = 2 * TWO_PI / w
    sim = simulate(m.model.system, w, 150 * T2, m.state(a, w / 2, 0.0) * 1.02, rtol=1e-10, method="DOP853",
                   dense_output=True)
    a0, cos, sin = steady_state_coefficients(sim.sol, 150 * T2, w / 2, 10, 1, samples=512)
    assert float(np.hypot(cos[0, 0], sin[0, 0])) == pytest.approx(c.extra["amplitude_half"][i][0], rel=1e-7)
    assert float(a0[0]) == pytest.approx(float(a[0]), rel=1e-7)


def test_pd_request_returns_the_period2_curve_in_its_json():
    b = stability_boundary(Quadratic(DuffingParams(c=0.05, F=0.9)), "pd", "F", 0.85, 0.95, range1=RANGE,
                           harmonics=5, seeds=2, study="duffing", key1="omega", scale1=TWO_PI)
    d = b.to_dict()
    kinds = [c["kind"] for c in d["curves"]]
    assert "pd" in kinds and "period2" in kinds
    p2 = d["curves"][kinds.index("period2")]
    assert {"omega", "F", "amplitude_half", "stable", "multiplier_max"} <= set(p2["points"][0])
    assert "period-2" in d["message"]
