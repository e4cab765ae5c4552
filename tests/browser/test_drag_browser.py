"""A slider dragged with the mouse (down, several moves, up): the chart follows while it moves and ends on
the final value with its checks."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.studies import lift as study
from tests.support import browser as B

pytestmark = pytest.mark.browser

AMP = "First-harmonic amplitude"

def _session(dashboard, before: set):
    assert B.wait_until(lambda: set(dashboard.sessions) - before, 30)
    return dashboard.sessions[max(set(dashboard.sessions) - before)]


def test_a_dragged_slider_is_followed_and_ends_drawn_and_checked(chromium, dashboard, url):
    known = set(dashboard.sessions)
    page = B.open_dashboard(chromium, url)
    try:
        session = _session(dashboard, known)
        curve = session.lift.curve
        assert curve.worker.wait_idle(60)
        drawn = []  # kp of every curve the panel drew (drafts before their checks, then checked), in order
        checked = []  # kp of every curve drawn with its checks (the listeners hear only these)
        partial = curve.worker._on_partial
        curve.worker._on_partial = lambda result: (partial(result), drawn.append(result.request.params.kp))
        curve.on_curve(lambda result: (drawn.append(result.request.params.kp), checked.append(result)))
        page.evaluate(B.WATCH_DATA_JS, AMP)
        thumb = B.slider(page, "kp [A/m]")
        box = thumb.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        for k in range(1, 9):  # about 1.6 s of dragging to the right, a move every 0.2 s
            page.mouse.move(x + 6 * k, y, steps=2)
            page.wait_for_timeout(200)
        page.mouse.up()
        final = float(thumb.get_attribute("aria-valuenow"))
        assert curve.worker.wait_idle(60)
        # the last slider message may reach the server after the worker went idle: wait for its checked curve
        assert B.wait_until(lambda: checked and checked[-1].request.params.kp == final, 30), (drawn, final)
        assert curve.worker.wait_idle(60)
        assert drawn[-1] == final, (drawn, final)
        assert len(set(drawn)) >= 2, f"only the final value was drawn: {drawn}"  # followed, not starved
        result = curve.result
        assert result.request.params.kp == final and not result.draft and checked[-1] is result
        c = result.curve
        assert c.status.value == "complete" and c.h_convergence is not None and c.method_agreement is not None
        # the final picture is the full computation's: one call at the final value, with its checks
        full = study.frequency_response(result.request.params, 0.2, 30.0, force="taylor3", harmonics=5)
        np.testing.assert_array_equal(c.amplitude1, full.amplitude1)
        assert list(c.stable) == list(full.stable) and c.message == full.message
        assert "Complete" in curve.status.content
        page.wait_for_timeout(500)
        n_pixels = page.evaluate("window.__maglevDraws.length")
        assert n_pixels >= 3  # the opening curve, at least one intermediate and the final one reached the chart
    finally:
        page.evaluate("window.__maglevDraws = null")
        page.close()
