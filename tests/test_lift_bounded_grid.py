"""The bounded magnet on the paper's grid at A0 = 25 kN: every 0.2-30 Hz curve is complete (the orbits that
clip the current or strike the rail by shooting, across the corners where a contact grazes in). Five curves
are the ones this version must get complete; every curve takes longer than a quick test may, so all are
marked slow (the README's test command runs them all)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from maglev.models.lift import LiftParams
from maglev.status import Status
from maglev.studies.lift import frequency_response

GRID = list(itertools.product((700.0, 1000.0, 2000.0, 5000.0, 7000.0), (10.0, 40.0, 70.0), (-1.6, 0.0, 1.6)))
FAST = [(700.0, 70.0, 1.6), (1000.0, 40.0, 1.6), (2000.0, 10.0, 0.0), (5000.0, 70.0, -1.6), (7000.0, 10.0, 1.6)]
# a status that says why a curve is not complete (a gap needs its interval; spurious its turns)
EXPLAINED = {Status.GAP, Status.LEFT_GAP, Status.SPURIOUS, Status.POINT_LIMIT}


def _check(kp, kd, C_L):
    p = LiftParams(kp=kp, kd=kd, C_L=C_L, A0=25000.0)
    c = frequency_response(p, 0.2, 30.0, force="bounded", harmonics=5, stability=False, h_check=False)
    v = c.values
    assert v.min() >= 0.2 * (1 - 1e-9) and v.max() <= 30.0 * (1 + 1e-9)
    if c.status is Status.COMPLETE:
        assert c.complete and c.gap is None
        assert v.min() == pytest.approx(0.2) and v.max() == pytest.approx(30.0)
    else:
        assert c.status in EXPLAINED, (kp, kd, C_L, c.status, c.message)
        assert c.gap is not None or c.status is not Status.GAP
    # a physical orbit everywhere: the gap never closes (contact) nor grows past the set-down
    s_min = min(float(np.min(q.displacement(np.linspace(0, q.period, 64))[2])) for q in c.points)
    assert p.delta0 + s_min > 0.0
    return c


@pytest.mark.slow  # measured: 98 s for the five (63 s for 7000-10-1.6), each over the 5 s of a quick test
@pytest.mark.parametrize("kp,kd,C_L", FAST)
def test_bounded_grid_curve(kp, kd, C_L):
    c = _check(kp, kd, C_L)
    assert c.status is Status.COMPLETE  # what this version achieves on these five


@pytest.mark.slow
@pytest.mark.parametrize("kp,kd,C_L", [g for g in GRID if g not in FAST])
def test_bounded_grid_curve_all(kp, kd, C_L):
    c = _check(kp, kd, C_L)
    assert c.status is Status.COMPLETE, (kp, kd, C_L, c.message)  # the whole grid, contact orbits by shooting
