"""End-to-end teaching checks in a real headless Chromium.

Opening view, lessons, designed gains, the LQR designer, state files and the layout at projector sizes.
"""

from __future__ import annotations

import numpy as np
import pytest

from maglev.models.guideway import PRESETS, GuidewayParams
from maglev.studies import guideway as gstudy
from tests.support import browser as B

pytestmark = pytest.mark.browser

AMP = "First-harmonic amplitude"
#: width [px] of the 3D canvas actually visible at height y (not covered by the panels or a chart)
VISIBLE_CANVAS_JS = """(y) => { let n = 0; for (let x = 0; x < window.innerWidth; x += 2) {
  const e = document.elementFromPoint(x, y);
  if (e && e.tagName === 'CANVAS' && !e.closest('.uplot')) n += 2; } return n; }"""


def _session(dashboard):
    assert B.wait_until(lambda: len(dashboard.sessions) >= 1)
    return list(dashboard.sessions.values())[-1]


def _label_for(page, text: str):
    return page.locator(f'[id="{B.control_id(page, text)}"]')


def test_opening_view_is_green_and_shows_no_validity_warning(page, dashboard):
    s = _session(dashboard)
    assert s.lift.selection.pick_worker.wait_idle(30)
    frac = B.screenshot_not_blank(page.screenshot(clip={"x": 360, "y": 250, "width": 450, "height": 450}))
    assert frac > 0.05, f"3D view looks blank ({frac:.3f})"
    page.get_by_text("Complete.").first.wait_for()
    assert (
        page.get_by_text("Outside the model's range").count() == 0
        or not page.get_by_text("Outside the model's range").first.is_visible()
    )
    assert "maglev-ok" in s.lift.curve.status.content
    assert "solved exactly" in s.lift.selection.pick_info.content


def test_a_lesson_sets_its_sliders_and_pins_labelled_curves(page, dashboard):
    s = _session(dashboard)
    page.get_by_role("button", name="Open lesson").click()  # the first lesson: the kp family at 5 kN
    assert B.wait_until(lambda: len(s.lift.curve.state.pins) == 4, 120)
    legend = page.locator(".maglev-legend", has_text="kp = 7000").first  # the amplitude chart's legend
    legend.wait_for(timeout=20000)
    for label in ("kp = 700", "kp = 2000", "kp = 4000", "kp = 7000"):  # one entry per pin
        assert legend.get_by_text(label, exact=True).count() == 1
    assert float(B.slider(page, "A0 [N]").get_attribute("aria-valuenow")) == 5000.0
    assert float(B.slider(page, "kd [A·s/m]").get_attribute("aria-valuenow")) == 40.0
    assert [p.label for p in s.lift.curve.state.pins] == ["kp = 700", "kp = 2000", "kp = 4000", "kp = 7000"]


def test_pole_zero_cancel_after_K3_runs_the_designed_f1(page, dashboard):
    s = _session(dashboard)
    page.get_by_role("button", name="B - Guideway").click()
    page.get_by_role("button", name="K3", exact=True).click()
    assert B.wait_until(lambda: s.guideway.K[0] == pytest.approx(round(PRESETS["K3"][0], 1)))
    page.get_by_role("button", name="Pole-zero cancel").click()
    want = gstudy.cancel_zeros(GuidewayParams(), PRESETS["K3"]).K
    assert B.wait_until(
        lambda: float(B.slider(page, "f1 [A/m]").get_attribute("aria-valuenow")) == pytest.approx(round(want[0], 1)), 20
    )
    assert round(want[0], 1) == pytest.approx(12753.3)
    assert B.wait_until(
        lambda: s.guideway.result is not None and s.guideway.result.request.K[0] == pytest.approx(12753.3), 30
    )
    np.testing.assert_allclose(s.guideway.result.request.K, np.round(want, 1))


def test_lqr_with_R_minus_one_gives_an_error_not_a_design(page, dashboard):
    s = _session(dashboard)
    page.get_by_role("button", name="B - Guideway").click()
    page.get_by_text("LQR designer").click()
    box = _label_for(page, "R")
    box.fill("-1")
    box.press("Enter")
    assert B.wait_until(lambda: s.guideway.r.value == -1.0)
    before = s.guideway.K.copy()
    page.get_by_role("button", name="Design LQR and set the gains").click()
    page.get_by_text("LQR design refused").wait_for()
    np.testing.assert_array_equal(s.guideway.K, before)


def test_an_exported_state_file_reimported_gives_the_same_curve(page, dashboard, tmp_path):
    s = _session(dashboard)
    B.press_slider(page, "kp [A/m]", "ArrowRight", 6)
    assert B.wait_until(lambda: s.lift.curve.result.request.params.kp == 2300.0, 30)
    assert s.lift.curve.worker.wait_idle(30)
    first = s.lift.curve.result.curve.amplitude1.copy()
    page.get_by_text("View and state").click()
    with page.expect_download() as dl:
        page.get_by_role("button", name="Export state (TOML)").click()
    path = tmp_path / "state.toml"
    dl.value.save_as(path)
    assert "kp = 2300.0" in path.read_text()
    B.press_slider(page, "kp [A/m]", "ArrowLeft", 10)
    assert B.wait_until(lambda: s.lift.curve.result.request.params.kp == 1800.0, 30)
    page.locator('input[type="file"]').set_input_files(str(path))
    assert B.wait_until(lambda: s.lift.curve.result.request.params.kp == 2300.0, 30)
    assert s.lift.curve.worker.wait_idle(30)
    np.testing.assert_allclose(s.lift.curve.result.curve.amplitude1, first, rtol=1e-12)
    assert float(B.slider(page, "kp [A/m]").get_attribute("aria-valuenow")) == 2300.0


@pytest.mark.parametrize("size", [(1024, 768), (1280, 720)])
def test_projector_sizes_keep_the_3d_view_wide(page, size):
    page.set_viewport_size({"width": size[0], "height": size[1]})
    page.wait_for_timeout(500)
    widths = [page.evaluate(VISIBLE_CANVAS_JS, y) for y in (size[1] // 2, size[1] - 150)]
    assert min(widths) >= 300 and min(widths) >= size[0] / 3 - 10, widths


def test_a_dashboard_started_with_a_state_file_opens_on_it(chromium):
    from app.dashboard import Dashboard
    from app.panels.state import parse

    state = parse('kp = 3000.0\nkd = 60.0\nA0 = 4000.0\n\n[dashboard]\nstudy = "A"\nharmonics = 3\n')
    dash = Dashboard(host="127.0.0.1", port=0, autoplay=False, state=state)
    try:
        page = B.open_dashboard(chromium, f"http://127.0.0.1:{dash.port}")
        s = _session(dash)
        assert s.lift.curve.worker.wait_idle(30)
        req = s.lift.curve.result.request
        assert (req.params.kp, req.params.kd, req.params.A0, req.harmonics) == (3000.0, 60.0, 4000.0, 3)
        assert float(B.slider(page, "kp [A/m]").get_attribute("aria-valuenow")) == 3000.0
        page.close()
    finally:
        dash.stop()


def test_full_screen_3d_and_presentation_mode(page, dashboard):
    s = _session(dashboard)
    page.set_viewport_size({"width": 1024, "height": 768})
    s.full_3d.value = True
    assert B.wait_until(lambda: page.evaluate(VISIBLE_CANVAS_JS, 400) >= 0.6 * 1024, 30)
    s.full_3d.value = False
    assert B.wait_until(lambda: page.evaluate(VISIBLE_CANVAS_JS, 400) < 0.6 * 1024, 30)
    # presentation mode: the charts grow (their text with them), the 3D view yields
    area = """() => Math.max(...[...document.querySelectorAll('.uplot')].filter(e => e.offsetParent)
                .map(e => e.getBoundingClientRect().width * e.getBoundingClientRect().height))"""
    page.wait_for_timeout(1000)  # the plot panel is back: its charts at their size
    before = page.evaluate(area)
    s.presentation.value = True
    assert B.wait_until(lambda: page.evaluate(area) >= 1.5 * before, 30)
    s.presentation.value = False
    assert B.wait_until(lambda: page.evaluate(area) < 1.1 * before, 30), (page.evaluate(area), before)
