"""Lift continuation: every gain combination of the paper finishes or stops with a reason; folds; sweeps; cancel."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.errors import ParameterError, UnstableEquilibriumError
from maglev.models.lift import LiftParams
from maglev.status import Status
from maglev.studies.lift import frequency_response, parameter_sweep, periodic_solution

# how a run of the paper's combinations may end: it reaches fmax, or it stops for a physical reason
# (leaves the gap, turns back onto current-reversing orbits) or at a limit of the continuation
# (or winds through folds on invalid orbits: spurious)
RUN_ENDS = {Status.COMPLETE, Status.STOPPED, Status.TURNED_BACK, Status.STEP_COLLAPSE, Status.POINT_LIMIT,
            Status.SPURIOUS}


@pytest.mark.parametrize("kp", [700, 1000, 2000, 5000, 7000])
def test_every_paper_combination_finishes_or_stops_with_a_reason(kp):
    for kd in (10, 40, 70):
        for C_L in (-1.6, 0.0, 1.6):
            p = LiftParams(kp=kp, kd=kd, C_L=C_L, A0=25000.0)
            c = frequency_response(p, 0.2, 30.0, force="taylor3", harmonics=5, stability=False, h_check=False,
                                   agreement=False)  # about how a run ends, not about its checks
            assert c.message and len(c.points) < 600
            assert c.branch_status and set(c.branch_status) <= RUN_ENDS, (c.branch_status, c.message)
            if c.status is Status.SPURIOUS:
                assert not c.success and Status.SPURIOUS in c.branch_status
            elif c.complete:  # a complete curve may still fail its check in H, or hold orbits outside validity
                assert c.status in (Status.COMPLETE, Status.H_NOT_CONVERGED, Status.INVALID)
                assert c.values[-1] == pytest.approx(30.0)
                if c.status is Status.INVALID:
                    assert any(not q.validity.ok for q in c.points)
                assert c.success == (c.status is Status.COMPLETE)
            else:
                assert not c.success and c.status in (Status.GAP, Status.LEFT_GAP) and c.gap is not None
            for q in c.points:  # every point is a converged solution
                assert q.converged and q.residual < 1e-3
                assert np.max(np.abs(q.displacement(np.linspace(0, q.period, 64))[2])) < p.delta0


@pytest.mark.parametrize("kp", [5000, 7000])
def test_softening_fold_near_1hz_is_traversed_not_trapped(kp):
    c = frequency_response(LiftParams(kp=kp, kd=40, A0=25000.0), force="taylor3", stability=True, h_check=False,
                           agreement=False)
    assert c.folds, c.message
    fold = c.folds[0]
    assert 0.8 < fold.value < 1.05 and fold.direction == "max"
    # the continuation went on past the fold: frequency decreasing on the other (unstable) side
    after = c.points[fold.index:]
    assert len(after) > 5 and after[5].f < fold.value
    assert all(q.stable is False for q in after[1:5])
    assert c.points[fold.index - 3].stable is True


def test_linear_curve_complete_and_resonance_at_first_mode():
    c = frequency_response(LiftParams(), force="linear", stability=True, h_check=False, agreement=False)
    assert c.complete and not c.folds
    i = int(np.argmax(c.amplitude1[:, 2]))
    assert 0.95 < c.values[i] < 1.06  # paper claim 2: largest magnet amplitude near the first mode (1.03 Hz)
    assert np.all(c.a0 == 0) and all(c.stable)


def test_callback_reports_progress_and_cancels():
    seen = []

    def cb(point, progress):
        seen.append((point.f, progress))
        return False if len(seen) == 4 else None

    c = frequency_response(LiftParams(), callback=cb)
    assert not c.complete and c.status is Status.CANCELLED and len(c.points) == 4
    assert [s[0] for s in seen] == [q.f for q in c.points]
    assert all(0 <= s[1] <= 1 for s in seen) and seen[0][1] == 0.0


def test_parameter_sweep_points_match_direct_solutions():
    c = parameter_sweep(LiftParams(kd=40), "kp", 2000, 7000, f=2.0, force="exact", h_check=False, agreement=False)
    assert c.status is Status.COMPLETE and c.branch_status == (Status.COMPLETE,)
    assert c.complete and c.parameter == "kp" and c.unit == "A/m"
    assert c.values[0] == 2000 and c.values[-1] == pytest.approx(7000)
    # claim 4 at this frequency: larger kp, smaller first-harmonic amplitude and smaller |offset| of the magnet
    assert np.all(np.diff(c.amplitude1[:, 2]) < 0)
    assert abs(c.a0[-1, 2]) < abs(c.a0[0, 2])
    mid = c.points[len(c.points) // 2]
    direct = periodic_solution(mid.params, 2.0, force="exact")
    np.testing.assert_allclose(mid.amplitude, direct.amplitude, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(mid.a0, direct.a0, rtol=1e-6, atol=1e-12)


def test_amplitude_sweep_is_linear_for_small_a0():
    c = parameter_sweep(LiftParams(), "A0", 1000, 25000, f=2.0, stability=False, h_check=False, agreement=False)
    assert c.complete
    a1 = c.amplitude1[:, 2]
    A0 = c.values
    # first harmonic nearly proportional to A0; offset grows like A0^2 (quadratic nonlinearity)
    assert a1[0] / A0[0] == pytest.approx(a1[-1] / A0[-1], rel=0.05)
    assert c.a0[-1, 2] / c.a0[0, 2] == pytest.approx((A0[-1] / A0[0]) ** 2, rel=0.1)


def test_sweep_that_folds_back_stops_with_reason():
    c = parameter_sweep(LiftParams(kp=5000, kd=10, A0=25000.0), "C_L", -1.6, 1.6, f=1.0, stability=False,
                        h_check=False, agreement=False)
    assert not c.complete and c.status in (Status.GAP, Status.LEFT_GAP) and c.message
    assert c.branch_status[0] in (Status.TURNED_BACK, Status.STEP_COLLAPSE), c.branch_status


def test_bad_requests_are_refused():
    with pytest.raises(ParameterError, match="cannot sweep"):
        parameter_sweep(LiftParams(), "m_c", 1, 2, f=1.0)
    with pytest.raises(ParameterError, match="fmax"):
        frequency_response(LiftParams(), 5.0, 1.0)
    with pytest.raises(UnstableEquilibriumError):
        frequency_response(LiftParams(kp=300))
    with pytest.raises(UnstableEquilibriumError):
        parameter_sweep(LiftParams(), "kp", 300, 2000, f=1.0)
    with pytest.raises(ParameterError, match="harmonics"):
        periodic_solution(LiftParams(), 1.0, harmonics=0)
    with pytest.raises(ValueError, match="force model"):
        periodic_solution(LiftParams(), 1.0, force="cubic")
