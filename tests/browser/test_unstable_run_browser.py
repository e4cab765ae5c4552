"""End-to-end: an unstable Study B gain is run on request from the browser, and seen to close the gap."""

from __future__ import annotations

import numpy as np
import pytest

from maglev.models.guideway import PRESETS
from maglev.status import Status
from tests.support import browser as B

pytestmark = pytest.mark.browser


def test_run_anyway_closes_the_gap_on_the_plots_and_in_the_scene(page, dashboard):
    assert B.wait_until(lambda: len(dashboard.sessions) >= 1)
    s = list(dashboard.sessions.values())[-1]
    page.get_by_role("button", name="B - Guideway").click()
    assert B.wait_until(lambda: s.guideway.result is not None, 60)
    K = np.round(PRESETS["K"], 1)
    K[3] = 5.0  # positive velocity feedback: unstable (outside the slider's range: it widens)
    s.guideway.set_gains(K, source="test")
    button = page.get_by_role("button", name="Run anyway (unstable)")
    button.wait_for(timeout=60000)
    page.get_by_text("Unstable gain vector").first.wait_for(timeout=20000)
    button.click()
    assert B.wait_until(lambda: s.guideway.shown is not None and s.guideway.shown.status is Status.GAP_CLOSED, 60)
    page.get_by_text("Unstable gain run anyway").first.wait_for(timeout=20000)
    tr = s.animator.track("guideway")
    assert tr is not None and tr.gap(tr.duration) == pytest.approx(0.0, abs=1e-9)
    assert "maglev-ok" not in s.guideway.status.content
