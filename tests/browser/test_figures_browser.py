"""End-to-end: charts for slides in a real Chromium — PNG and SVG downloads, presentation mode's chart text,
a real logarithmic amplitude axis."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from tests.support import browser as B

pytestmark = pytest.mark.browser

_AXES_JS = """
(title) => {
  const reg = (window.__viserTestpoints || {}).uplots || {};
  for (const tp of Object.values(reg)) {
    const u = tp.chart;
    const t = u.root.querySelector('.u-title');
    if (t && t.textContent.startsWith(title) && u.root.offsetParent !== null) {
      const splits = u.axes[1]._splits || [];
      return {font: u.axes[1].font[0], values: (u.axes[1]._values || []).map(String), label: u.axes[1].label,
              px: splits.map(v => u.valToPos(v, 'y')), title: getComputedStyle(t).fontSize};
    }
  }
  return null;
}
"""


def _session(dashboard):
    return dashboard.sessions[max(dashboard.sessions)]


def _figure_buttons(page, fmt: str):
    return page.get_by_role("button", name=fmt, exact=True).filter(visible=True)


def test_png_and_svg_of_a_chart_download_a_non_empty_image(page):
    from PIL import Image

    with page.expect_download(timeout=60_000) as d:
        _figure_buttons(page, "PNG").first.click()
    png = open(d.value.path(), "rb").read()
    assert d.value.suggested_filename == "first_harmonic_amplitude.png"
    img = Image.open(io.BytesIO(png))
    assert png[:4] == b"\x89PNG" and img.size[0] >= 900 and B.screenshot_not_blank(png) > 0.05
    with page.expect_download(timeout=60_000) as d:
        _figure_buttons(page, "SVG").first.click()
    svg = open(d.value.path(), "rb").read()
    root = ET.fromstring(svg)
    assert root.tag.endswith("svg") and b"First-harmonic amplitude" in svg and len(svg) > 10_000


def test_presentation_mode_enlarges_the_chart_text_and_log_axes_have_decades_in_mm(page, dashboard):
    session = _session(dashboard)
    before = page.evaluate(_AXES_JS, "First-harmonic amplitude")
    assert before["font"].startswith("12px")
    page.get_by_text("View and state").click()
    page.get_by_label("presentation mode", exact=True).check()
    assert B.wait_until(lambda: page.evaluate(_AXES_JS, "First-harmonic amplitude")["font"].startswith("17px"))
    after = page.evaluate(_AXES_JS, "First-harmonic amplitude")
    assert float(after["title"].rstrip("px")) > float(before["title"].rstrip("px"))
    page.get_by_label("presentation mode", exact=True).uncheck()
    # the chart back at its own text size before the next change, so the two updates cannot cross
    assert B.wait_until(lambda: page.evaluate(_AXES_JS, "First-harmonic amplitude")["font"].startswith("12px"))
    # the log amplitude axis: decades equally spaced, ticks in mm (0.01, 0.1, 1), the label unchanged
    session.lift.controls.log_amp.value = True
    # "0.1" alone is also a linear tick (0, 0.1, ... 0.5): wait for the decade below it
    assert B.wait_until(lambda: {"0.01", "0.1"} <= set((page.evaluate(_AXES_JS, "First-harmonic amplitude")
                                                       or {}).get("values", [])))
    axis = page.evaluate(_AXES_JS, "First-harmonic amplitude")
    assert axis["label"] == "amplitude [mm]"
    shown = [v for v in axis["values"] if v not in ("", "null")]
    assert {"0.01", "0.1"} <= set(shown), shown
    assert not any("e" in v.lower() for v in shown), shown
    decade_px = [p for p, v in zip(axis["px"], axis["values"], strict=True) if v in ("0.001", "0.01", "0.1", "1")]
    steps = np.diff(decade_px)
    assert len(steps) >= 2 and np.allclose(steps, steps[0], rtol=0.02), decade_px  # decades equally spaced
