"""End to end: the Design map view computes a map and the browser renders its heatmap and colour bar."""

from __future__ import annotations

from tests.support import browser as B


def test_the_design_map_view_renders_a_heatmap(page, dashboard):
    page.get_by_role("button", name="Design map").click()
    page.get_by_role("button", name="Compute map").click()
    cells = page.locator("svg rect[fill^='#']")  # coloured cells and the colour bar's 20 steps
    assert B.wait_until(lambda: cells.count() > 20 + 4, timeout=180)
    assert page.locator("svg text", has_text="amp1_s [m]").count() == 1
    assert page.locator("svg rect title").count() >= 12 * 8  # one hover text per cell
