"""Generic pseudo-arclength continuation on curves with known turning points."""

from __future__ import annotations

import math

import numpy as np

from maglev.continuation import Settings, continue_curve
from maglev.status import Status


def s_curve(y, lam):
    """y^3 - y - lam = 0: folds at lam = +-2/(3 sqrt 3)."""
    return np.array([y[0] ** 3 - y[0] - lam]), np.array([[3 * y[0] ** 2 - 1]]), np.array([-1.0])


def test_s_curve_two_folds_located_and_points_on_the_curve():
    r = continue_curve(s_curve, np.array([-1.3]), -1.0, 1.0)
    assert r.complete and r.success and r.status is Status.COMPLETE
    lam_fold = 2 / (3 * math.sqrt(3))
    assert [f.direction for f in r.folds] == ["max", "min"]
    assert abs(r.folds[0].value - lam_fold) < 1e-8
    assert abs(r.folds[1].value + lam_fold) < 1e-8
    for p in r.points:
        assert abs(p.y[0] ** 3 - p.y[0] - p.lam) < 1e-8
    assert r.points[-1].lam == 1.0
    assert abs(r.points[-1].y[0] - 1.324717957244746) < 1e-9  # real root of y^3 - y - 1


def test_circle_runs_until_max_points_with_folds_each_turn():
    def circle(y, lam):
        return np.array([y[0] ** 2 + lam**2 - 1]), np.array([[2 * y[0]]]), np.array([2 * lam])

    r = continue_curve(circle, np.array([1.0]), 0.0, 2.0, settings=Settings(max_points=200))
    assert not r.complete and r.status is Status.POINT_LIMIT and "maximum" in r.message
    assert len(r.points) == 200
    vals = sorted({round(abs(f.value), 3) for f in r.folds})
    assert vals == [1.0] and len(r.folds) >= 4


def test_callback_cancels_and_check_stops_with_reason():
    seen = []

    def cb(p, progress):
        seen.append(progress)
        return len(seen) < 5

    r = continue_curve(s_curve, np.array([-1.3]), -1.0, 1.0, on_point=cb)
    assert r.status is Status.CANCELLED and not r.complete and len(r.points) == 5
    assert all(0 <= s <= 1 for s in seen) and seen == sorted(seen)

    r = continue_curve(s_curve, np.array([-1.3]), -1.0, 1.0,
                       check=lambda y, lam: "left the region y < 0" if y[0] > 0 else None)
    assert r.status is Status.STOPPED and r.message == "left the region y < 0"
    assert all(p.y[0] <= 0 for p in r.points)
    # a check may name its own code
    r = continue_curve(s_curve, np.array([-1.3]), -1.0, 1.0,
                       check=lambda y, lam: (Status.TURNED_BACK, "left") if y[0] > 0 else None)
    assert r.status is Status.TURNED_BACK and not r.complete and all(p.y[0] <= 0 for p in r.points)


def test_step_collapse_and_start_failure_are_reported():
    def broken(y, lam):
        if lam > 0.3:
            return np.array([np.nan]), np.array([[np.nan]]), np.array([np.nan])
        return np.array([y[0] - lam]), np.array([[1.0]]), np.array([-1.0])

    r = continue_curve(broken, np.array([0.0]), 0.0, 1.0)
    assert r.status is Status.STEP_COLLAPSE and "collapsed" in r.message
    assert 0.25 < r.points[-1].lam <= 0.3

    def no_root(y, lam):
        return np.array([y[0] ** 2 + 1]), np.array([[2 * y[0]]]), np.array([0.0])

    r = continue_curve(no_root, np.array([0.5]), 0.0, 1.0)
    assert r.status is Status.START_FAILED and not r.points


def test_stop_on_turn_ends_the_run_at_the_first_fold():
    import math as _m

    import numpy as _np

    from maglev.continuation import continue_curve as _cc

    def circle(y, lam):  # y^2 + lam^2 = 1: lam has a maximum (fold) at lam = 1
        return _np.array([y[0] ** 2 + lam**2 - 1.0]), _np.array([[2.0 * y[0]]]), _np.array([2.0 * lam])

    y0 = _np.array([-_m.sqrt(0.75)])
    free = _cc(circle, y0, -0.5, 2.0)
    assert not free.complete and free.folds  # goes round the circle (and on) without the option
    stop = _cc(circle, y0, -0.5, 2.0, stop_on_turn=True)
    assert stop.status is Status.TURNED_BACK and not stop.complete and len(stop.folds) == 1
    assert abs(stop.folds[0].value - 1.0) < 1e-6 and stop.folds[0].direction == "max"
    assert stop.points[-1].lam < 1.0 and stop.points[-1].y[0] > 0  # the point just past the fold
    assert len(stop.points) < len(free.points)
