"""Curves traced from both ends: a run from fmin that folds back is completed by a run from fmax."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app import plots
from maglev.models.lift import LiftParams
from maglev.periodic import HarmonicBalance
from maglev.status import Status
from maglev.studies.lift import Curve, LiftModel, frequency_response, parameter_sweep, time_simulation


@pytest.fixture(scope="module")
def two_sided():
    # kp = 2500 used to stop at the softening fold near 0.94 Hz ("turned back below fmin/2")
    p = LiftParams(kp=2500.0, A0=25000.0)
    return p, frequency_response(p, 0.2, 30.0, force="taylor3", harmonics=5, stability=True)


def test_curve_that_used_to_stop_covers_both_ends_in_two_branches(two_sided):
    p, c = two_sided
    seg = c.segments()
    assert len(seg) == 2 and set(np.unique(c.branch)) == {0, 1}
    v = c.values
    first, second = v[seg[0]], v[seg[1]]
    assert first[0] == pytest.approx(0.2) and second[0] == pytest.approx(30.0)
    # each segment in continuation order: upward from fmin, downward from fmax
    assert first[1] > first[0] and second[1] < second[0]
    assert np.all(c.branch[seg[0]] == 0) and np.all(c.branch[seg[1]] == 1)
    assert np.concatenate(seg).tolist() == list(range(len(c.points)))
    # the gap is around the resonance and the message says where and why
    assert not c.complete and c.gap is not None
    lo, hi = c.gap
    assert 0.85 < lo < hi < 1.5
    assert lo == pytest.approx(np.max(first)) and hi == pytest.approx(np.min(second))
    assert c.status is Status.GAP and not c.success
    # both runs turned back at a fold (the one from fmin below fmin/2 on the unstable side)
    assert c.branch_status == (Status.TURNED_BACK, Status.TURNED_BACK)
    # and the message says where the gap is, in the curve's unit
    assert f"{lo:.4g} Hz" in c.message and f"{hi:.4g} Hz" in c.message
    # the orbits at the gap's edges are not physical: the coil current reverses there
    assert any(q.validity.current_reverses for q in (c.points[i] for i in seg[0][-5:]))
    # the second run stops at its own fold (the low branch's jump point), it does not wander
    assert len(seg[1]) < 150
    assert any(fd.index in set(seg[1].tolist()) for fd in c.folds)
    fold1 = [fd for fd in c.folds if fd.index >= seg[1][0]][0]
    assert fold1.direction == "min" and fold1.value == pytest.approx(hi, rel=0.02)


def test_every_point_of_both_branches_is_a_harmonic_balance_solution(two_sided):
    p, c = two_sided
    hb = HarmonicBalance(LiftModel(p, "taylor3"), 5)
    for q in c.points:
        a = hb.res.pack(q.a0, q.cos, q.sin)
        R = hb.res.evaluate(a, q.omega, jacobian=False)
        assert np.max(np.abs(R)) < 1e-5 * p.A0, q.f  # force residual, independent of the continuation
        assert q.stable is not None


def test_stable_point_on_the_second_branch_agrees_with_time_integration(two_sided):
    p, c = two_sided
    seg = c.segments()[1]
    cand = [i for i in seg if 1.5 < c.values[i] < 3.0 and c.points[i].stable]
    assert cand
    sol = c.points[cand[len(cand) // 2]]
    sim = time_simulation(p, sol.f, periods=60, initial=sol, harmonics=5)
    assert sim.success and sim.steady is not None
    amp = np.asarray(sim.steady["amplitude"])
    np.testing.assert_allclose(amp[:, 0], sol.amplitude[:, 0], rtol=5e-3)
    np.testing.assert_allclose(np.asarray(sim.steady["a0"])[2], sol.a0[2], rtol=0.02, atol=1e-6)


def test_json_points_carry_their_branch(two_sided):
    _, c = two_sided
    d = json.loads(json.dumps(c.to_dict(), default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))
    assert [pt["branch"] for pt in d["points"]] == c.branch.tolist()
    assert d["gap"] == [pytest.approx(c.gap[0]), pytest.approx(c.gap[1])]


def test_plot_layers_do_not_draw_across_the_gap(two_sided):
    _, c = two_sided
    lo, hi = c.gap
    layers = plots.curve_layers(c, "amplitude1", 2, color=plots.BLUE, label="s")
    for lay in layers:
        x = lay.x
        assert not (np.min(x) < lo + 1e-9 and np.max(x) > hi - 1e-9), "a line spans the gap"
    pd = plots.compose(layers, x_label="f")
    assert pd.n_points >= len(c.points)
    from app.panels.lift import two_branches

    assert two_branches(c) and not two_branches(frequency_response(LiftParams(), 0.5, 3.0, stability=False))


def test_complete_curve_has_one_branch(default_lift_curve):
    c = default_lift_curve
    assert c.complete and c.gap is None
    assert len(c.segments()) == 1 and np.all(c.branch == 0)
    empty = Curve("f", "Hz", [], [], False, False, "x", 0.0)
    assert empty.segments() == [] and empty.branch.size == 0


@pytest.mark.parametrize("f", [1.0, 2.0])
def test_lift_coefficient_sweep_stays_short(f):
    # at 1 Hz the run used to wind back and forth through ~20 folds on orbits whose current
    # reverses and hit the 3000-point limit; it must finish or stop early with a reason
    c = parameter_sweep(LiftParams(A0=25000.0), "C_L", -1.6, 1.6, f=f, stability=False)
    assert len(c.points) < 100, (len(c.points), c.message)
    assert c.message
    if f == 2.0:
        assert c.complete and c.values[-1] == pytest.approx(1.6)
    else:
        assert not c.complete and c.gap is not None and c.status is Status.LEFT_GAP
        # the run from the start turned back onto current-reversing orbits; none starts at C_L = 1.6
        assert c.branch_status == (Status.TURNED_BACK, Status.START_FAILED)


def test_amplitude_sweep_near_resonance_takes_reasonable_steps():
    # unknowns scaled by the response size: the A0 sweep at 1 Hz used ~1000 points
    c = parameter_sweep(LiftParams(), "A0", 1000, 25000, f=1.0, stability=False)
    assert c.complete and len(c.points) < 100
    paper = LiftParams(A0=25000.0)
    direct = frequency_response(paper, 0.9, 1.1, stability=False)
    # the sweep's last point (A0 = 25 kN, f = 1 Hz) lies on the frequency curve at 25 kN
    i = int(np.argmin(np.abs(direct.values - 1.0)))
    assert abs(direct.values[i] - 1.0) < 0.05
    from maglev.studies.lift import periodic_solution

    ref = periodic_solution(paper, 1.0, initial=direct.points[i])
    np.testing.assert_allclose(c.points[-1].amplitude[:, 0], ref.amplitude[:, 0], rtol=1e-6)


def test_run_stopped_by_the_point_limit_is_completed_from_the_other_end(default_lift_curve):
    # the first run stops after 40 points; the run from fmax meets it, so the union covers the range
    c = frequency_response(LiftParams(), 0.2, 30.0, stability=False, max_points=40, h_check=False)
    seg = c.segments()
    assert len(seg) == 2 and len(seg[0]) == 40
    assert c.complete and c.success and c.gap is None and c.status is Status.COMPLETE
    assert c.branch_status[0] is Status.POINT_LIMIT
    # with too few points for both runs, the message says the middle is not covered (not "no solution")
    short = frequency_response(LiftParams(), 0.2, 30.0, stability=False, max_points=10)
    assert not short.complete and short.gap is not None and short.status is Status.GAP
    assert short.branch_status == (Status.POINT_LIMIT, Status.POINT_LIMIT)
    reach = np.max(c.values[seg[0]])
    assert np.min(c.values[seg[1]]) <= reach * 1.5 and c.values[seg[1]][0] == pytest.approx(30.0)
    # the two runs agree where they meet (same branch of the default, single-valued curve)
    full = default_lift_curve  # frequency_response(LiftParams(), 0.2, 30.0, stability=False)
    j = seg[1][-1]
    ref = full.points[int(np.argmin(np.abs(full.values - c.values[j])))]
    assert abs(ref.f - c.values[j]) < 0.05 * c.values[j]


def test_sweep_stopped_by_the_point_limit_is_completed_from_stop():
    c = parameter_sweep(LiftParams(), "A0", 1000, 25000, f=2.0, stability=False, max_points=14)
    seg = c.segments()
    assert len(seg) == 2 and c.complete and c.gap is None
    assert c.values[seg[1]][0] == pytest.approx(25000.0) and np.all(np.diff(c.values[seg[1]]) < 0)
    # each point is the periodic solution at its own A0 (checked by a direct solve)
    from maglev.studies.lift import periodic_solution

    q = c.points[seg[1][-1]]
    direct = periodic_solution(q.params, 2.0)
    np.testing.assert_allclose(q.amplitude[:, 0], direct.amplitude[:, 0], rtol=1e-7)


def test_the_two_sided_driver_is_generic():
    """A toy problem (points are plain floats): the driver joins the runs and names the gap, nothing of maglev."""
    from maglev.periodic.two_sided import Run, two_sided

    def trace(reach_of_run0, end_of_run1):
        def trace_branch(branch, v_from, v_to, reach):
            if branch == 0:
                return Run(list(np.linspace(v_from, reach_of_run0, 5)), [], Status.STOPPED, "stopped")
            assert reach == pytest.approx(reach_of_run0)
            return Run(list(np.linspace(v_from, end_of_run1, 4)), [], Status.TURNED_BACK, "turned back",
                       overlap=end_of_run1 <= reach)
        return trace_branch

    r = two_sided(trace(4.0, 6.0), float, 0.0, 10.0, lambda v: f"{v:g}")
    assert r.status is Status.GAP and not r.complete and r.gap == (4.0, 6.0)
    assert r.branch.tolist() == [0] * 5 + [1] * 4
    assert [x.status for x in r.runs] == [Status.STOPPED, Status.TURNED_BACK]
    assert "between 4 and 6" in r.message
    r = two_sided(trace(4.0, 3.0), float, 0.0, 10.0, lambda v: f"{v:g}")
    assert r.status is Status.COMPLETE and r.complete and r.gap is None
