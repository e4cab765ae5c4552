"""Progressive answers: a curve is drawn before its checks, and the picture a slider ends on is the full
computation's.

The library hands a draft (the traced points with their Floquet stability, not yet judged) to ``draft``
before the H check and the method agreement run; the curve it returns is the same as without the hook. The
Study A panel draws each draft at once, skips the checks of a value the slider has left, and ends on the
value it rests on with exactly what a single full computation at that value gives: the same points,
stability, status and checks, and the same chart data.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest

from app.jobs import SUPERSEDED, LatestWorker
from app.panels.lift import LiftPanel
from app.panels.lift.curve import LiftResult
from maglev.models.lift import LiftParams
from maglev.periodic.curves import DRAFT_NOTE
from maglev.status import Status
from maglev.studies import lift as lstudy

OPEN = LiftParams()


def _same_curve(a, b) -> None:
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.amplitude1, b.amplitude1)
    np.testing.assert_array_equal(a.a0, b.a0)
    assert list(a.stable) == list(b.stable)
    assert a.status is b.status and a.message == b.message and a.success == b.success
    assert len(a.folds) == len(b.folds)
    for name in ("h_convergence", "method_agreement"):
        ca, cb = getattr(a, name), getattr(b, name)
        assert (ca is None) == (cb is None)
        if ca is not None:
            assert ca.to_dict() == cb.to_dict()


def test_the_draft_is_the_traced_curve_and_the_result_is_unchanged_by_the_hook():
    drafts = []
    with_hook = lstudy.frequency_response(OPEN, 0.2, 30.0, draft=drafts.append)
    plain = lstudy.frequency_response(OPEN, 0.2, 30.0)
    _same_curve(with_hook, plain)  # the hook changes nothing in what is returned
    assert plain.h_convergence is not None and plain.method_agreement is not None
    (d,) = drafts
    assert d.points is with_hook.points and list(d.stable) == list(plain.stable)  # the same orbits, stability
    assert all(s is not None for s in d.stable)  # the colours are in the draft
    assert d.success is False and d.message.endswith(DRAFT_NOTE)  # never shown as a success
    assert d.h_convergence is None and d.method_agreement is None  # the checks had not run


def test_a_draft_declined_skips_the_checks_and_says_cancelled():
    c = lstudy.frequency_response(OPEN, 0.2, 30.0, draft=lambda _d: False)
    assert c.status is Status.CANCELLED and not c.success
    assert c.h_convergence is None and c.method_agreement is None


def test_a_partial_answer_is_delivered_and_a_superseded_job_delivers_nothing_more():
    got = []
    w = LatestWorker("t", lambda r, _s: got.append(("final", r)), lambda m: got.append(("error", m)),
                     follow=5.0, on_partial=lambda r: got.append(("draft", r)))
    gate = threading.Event()

    def first(ticket):
        ticket.partial(1)
        gate.wait(10)
        return SUPERSEDED if ticket.superseded else 1

    try:
        w.submit(first)
        assert ticket_wait(got, 1)
        w.submit(lambda t: (t.partial(2), 2)[1])
        gate.set()
        assert w.wait_idle(30)
    finally:
        w.close()
    assert got == [("draft", 1), ("draft", 2), ("final", 2)]


def ticket_wait(got, n, timeout=10.0) -> bool:
    import time

    t0 = time.monotonic()
    while len(got) < n and time.monotonic() - t0 < timeout:
        time.sleep(0.005)
    return len(got) >= n


@pytest.fixture
def lift(server):
    panel = LiftPanel(server.gui, server.gui.add_folder("plots A"))
    panel.request_curve()
    assert panel.curve.worker.wait_idle(60)
    yield panel
    panel.close()
    panel.folder.remove()


def test_a_dragged_slider_ends_on_the_full_computation_drawn(lift):
    curve = lift.curve
    drafts, finals, texts = [], [], []
    draft, done = curve._draft, curve._done

    def spy_draft(result):
        draft(result)
        drafts.append(result)
        texts.append(curve.status.content)

    curve._draft = spy_draft  # the worker calls these through the panel (bound at construction)
    curve.worker._on_partial = spy_draft
    curve.worker._on_result = lambda r, s: (done(r, s), finals.append(r))
    kp0 = OPEN.kp
    for k in range(1, 7):  # a drag: requests faster than a curve with its checks
        lift.controls.kp.value = kp0 + 150.0 * k
    assert curve.worker.wait_idle(60)
    final_kp = kp0 + 900.0
    assert drafts and all(d.draft and not d.curve.success for d in drafts)
    assert all("Complete" not in t for t in texts)  # a draft is never called complete
    assert finals and finals[-1].request.params.kp == final_kp
    assert [f.request.params.kp for f in finals] == [final_kp]  # the values left behind got no checks
    res = curve.result
    assert res is finals[-1] and not res.draft
    full = lstudy.frequency_response(OPEN.replace(kp=final_kp), 0.2, 30.0, force="taylor3", harmonics=5)
    _same_curve(res.curve, full)
    assert res.curve.status is Status.COMPLETE and "Complete" in curve.status.content
    # the picture: what is on the chart now equals the chart of the single full computation
    shown = [curve.amp_plot.last, curve.offset_plot.last]
    with curve._lock:
        curve.state.result = LiftResult(res.request, full, res.linear)
    curve.redraw()
    for before, widget in zip(shown, (curve.amp_plot, curve.offset_plot), strict=True):
        after = widget.last
        assert before.series == after.series
        for a, b in zip(before.data, after.data, strict=True):
            np.testing.assert_array_equal(a, b)


def test_study_c_ends_on_the_full_computation_drawn(server):
    from app.panels.coupled import CoupledPanel, CurveResult
    from maglev.models.coupled import CoupledParams
    from maglev.studies import coupled as cstudy

    frange = (0.5, 20.0)
    p = CoupledPanel(server.gui, server.gui.add_folder("plots C"))
    try:
        p.set_values(f_range=frange, A0=5000.0)
        assert p.curve_worker.wait_idle(120)
        seen = []
        done = p._curve_done
        p.curve_worker._on_result = lambda r, s: (done(r, s), seen.append(("final", r)))
        p.curve_worker._on_partial = lambda r: (done(r, 0.0), seen.append(("draft", r, p.status.content)))
        kp0 = CoupledParams().kp
        for k in range(1, 5):  # a drag
            p.kp.value = kp0 + 100.0 * k
        assert p.curve_worker.wait_idle(120)
        finals = [s[1] for s in seen if s[0] == "final"]
        drafts = [s for s in seen if s[0] == "draft"]
        assert drafts and all("Curve:" not in text for _, _, text in drafts)  # no status claimed for a draft
        assert [r.request.params.kp for r in finals] == [kp0 + 400.0]
        full = cstudy.frequency_response(CoupledParams(A0=5000.0, kp=kp0 + 400.0), *frange, harmonics=5)
        res = p.result
        assert res is finals[-1] and not res.draft
        _same_curve(res.curve, full)
        shown = [w.last for w in p.curve_plots]
        p._draw_curves(CurveResult(res.request, res.modes, full))
        for before, w in zip(shown, p.curve_plots, strict=True):
            assert before.series == w.last.series
            for a, b in zip(before.data, w.last.data, strict=True):
                np.testing.assert_array_equal(a, b)
    finally:
        p.close()
        p.folder.remove()


def test_rest_waits_for_the_slider_and_gives_way_to_a_newer_request():
    outcomes = []
    w = LatestWorker("t", lambda r, _s: outcomes.append(r), lambda m: outcomes.append(("error", m)))
    try:
        w.submit(lambda t: ("rested", t.rest(0.05)))
        assert w.wait_idle(10)
        started = threading.Event()

        def first(t):
            started.set()
            return ("first", t.rest(5.0))

        w.submit(first)
        assert started.wait(10)
        w.submit(lambda t: "newer")  # comes while the first one rests: it gives way at once
        assert w.wait_idle(10)
    finally:
        w.close()
    assert outcomes == [("rested", True), "newer"]
