"""The charts as the browser draws them, at device-pixel ratios 1 and 2 and at 1024x768 and 1920x1080.

Every view and every lesson is opened in one page per configuration and every visible chart is read back
from its canvas (:mod:`tests.support.charts`): each series must show its colour along the polyline its data
describe, and each axis must have at least three labelled ticks, no "-0", tick labels that fit the axis and
a title that fits the chart. Presentation mode must make the charts at least 1.5 times larger without the
panels overlapping.
"""

from __future__ import annotations

import pytest

from tests.support import browser as B
from tests.support import charts as C

pytestmark = [pytest.mark.browser, pytest.mark.slow]

VIEWS = ("A - Lift", "B - Guideway", "C - Coupled", "Ride quality", "Duffing")
CONFIGS = [((1024, 768), 1), ((1024, 768), 2), ((1920, 1080), 1), ((1920, 1080), 2)]


def _open(chromium, url, dashboard, size, dpr):
    """A page at this size and pixel ratio, and its dashboard session."""
    before = set(dashboard.sessions)
    ctx = chromium.new_context(viewport={"width": size[0], "height": size[1]}, device_scale_factor=dpr)
    page = ctx.new_page()
    page.set_default_timeout(60_000)
    page.goto(url)
    page.get_by_role("button", name="A - Lift").wait_for()
    page.evaluate("1")
    B.wait_for_plot(page, "First-harmonic amplitude", min_points=3, timeout=200)
    assert B.wait_until(lambda: set(dashboard.sessions) - before)
    session = dashboard.sessions[next(iter(set(dashboard.sessions) - before))]
    return ctx, page, session


def _open_lesson(session, lesson):
    session.lessons.menu.value = lesson.title
    session.lessons.open(lesson)


@pytest.mark.parametrize(("size", "dpr"), CONFIGS, ids=[f"{w}x{h}-dpr{d}" for (w, h), d in CONFIGS])
def test_every_view_and_lesson_draws_every_series_whole_on_readable_axes(chromium, url, dashboard, size, dpr):
    from app.panels.lessons import LESSONS

    ctx, page, session = _open(chromium, url, dashboard, size, dpr)
    found = []
    try:
        for view in VIEWS:
            session.open(view)
            C.settle(page, session)
            found += C.settled_defects(page, f"view {view}")
        for lesson in LESSONS:
            _open_lesson(session, lesson)
            C.settle(page, session)
            found += C.settled_defects(page, f"lesson {lesson.title!r}")
    finally:
        ctx.close()
    assert not found, f"{len(found)} defects at {size[0]}x{size[1]}, ratio {dpr}:\n" + "\n".join(found)


AREAS_JS = """() => Object.fromEntries([...document.querySelectorAll('.uplot')].filter(e => e.offsetParent)
  .map(e => [e.querySelector('.u-title').textContent, e.getBoundingClientRect().width
             * e.getBoundingClientRect().height]))"""
#: the docked panels' boxes (the plot panel on the left, the controls on the right)
PANELS_JS = """() => [...document.querySelectorAll('[data-dock-column]')].map(e => {
  const r = e.getBoundingClientRect(); return [r.left, r.right]; })"""
#: slider end labels that overlap each other (the min and max marks of one slider)
MARKS_JS = """() => [...document.querySelectorAll('.mantine-Slider-root')].filter(s => s.offsetParent).flatMap(s => {
  const m = [...s.querySelectorAll('.mantine-Slider-markLabel')].map(e => e.getBoundingClientRect());
  const out = [];
  for (let i = 1; i < m.length; i++) if (m[i].left < m[i - 1].right + 2) out.push(s.textContent);
  return out; })"""


@pytest.mark.parametrize("size", [(1024, 768), (1920, 1080)], ids=["1024x768", "1920x1080"])
def test_presentation_mode_grows_the_charts_and_nothing_overlaps(chromium, url, dashboard, size):
    ctx, page, session = _open(chromium, url, dashboard, size, 1)
    try:
        session.lift.curve.worker.wait_idle(120)
        C.settle(page, session)
        normal = page.evaluate(AREAS_JS)
        session.presentation.value = True
        assert B.wait_until(lambda: min(page.evaluate(AREAS_JS).values()) > 1.2 * min(normal.values()), 30)
        page.wait_for_timeout(1500)  # the charts' resize settles
        big = page.evaluate(AREAS_JS)
        small = {t: big[t] / a for t, a in normal.items() if t in big and big[t] < 1.5 * a}
        assert not small, f"charts not 1.5 times larger in presentation mode: {small}"
        panels = sorted(page.evaluate(PANELS_JS))
        assert len(panels) >= 2 and all(a[1] <= b[0] + 1 for a, b in zip(panels, panels[1:], strict=False)), panels
        assert panels[0][1] - panels[0][0] >= 0.5 * size[0], "the plot panel does not take most of the width"
        assert not page.evaluate(MARKS_JS), "slider end labels run together"
        assert not C.settled_defects(page, "presentation mode")
    finally:
        ctx.close()


MAP_JS = """() => {
  const svg = document.querySelector('svg.maglev-heatmap');
  if (!svg) return null;
  let panel = svg, e = svg;  // the docked panel around the heatmap
  while (e && e.getBoundingClientRect().width < window.innerWidth - 1) { panel = e; e = e.parentElement; }
  return {svg: svg.getBoundingClientRect().height, panel: panel.getBoundingClientRect().height,
          ticks: [...svg.querySelectorAll('text:not(.label)')].map(t => t.textContent)};
}"""


def _round(text: str) -> bool:
    """A tick label of at most two significant digits (2000, 0.5, 1.5, 30 k), not 1845 or 0.0999."""
    digits = text.replace(" k", "").replace(" M", "").replace("-", "").replace(".", "").strip("0")
    return len(digits) <= 2


def test_the_design_map_says_it_computes_fills_its_panel_and_rounds_its_ticks(chromium, url, dashboard):
    ctx, page, session = _open(chromium, url, dashboard, (1024, 768), 1)
    try:
        session.open("Design map")
        view = session.panels["Design map"]
        job = view.request()
        assert job is not None
        page.get_by_text("Computing the map", exact=False).first.wait_for(timeout=10_000)
        assert page.get_by_text("Choose two axes").count() == 0
        job.wait(300)
        page.get_by_text("finished:").first.wait_for(timeout=60_000)
        page.wait_for_timeout(1000)
        geo = page.evaluate(MAP_JS)
        assert geo is not None and geo["svg"] >= 0.55 * geo["panel"], geo  # no empty lower half
        numeric = [t for t in geo["ticks"] if t and t[0] in "-0123456789"]
        assert len(numeric) >= 9, geo["ticks"]  # both axes and the colour bar
        assert all(_round(t) for t in numeric), numeric
    finally:
        ctx.close()


def test_a_chart_cleared_and_drawn_again_with_its_old_series_is_drawn(chromium, url, dashboard):
    """A cleared chart that gets its earlier series back is drawn: the clear once sent fewer data arrays
    than the chart's series, which left uPlot unable to commit ever again (a blank chart, no ticks)."""
    ctx, page, session = _open(chromium, url, dashboard, (1024, 768), 1)
    try:
        session.open("B - Guideway")
        C.settle(page, session)
        gap = session.guideway.gap_plot
        pd = gap.last
        assert pd is not None and len(pd.series) >= 3  # at least two curves: more than an empty chart's one
        gap.clear()
        page.wait_for_timeout(1500)  # the browser draws the empty chart on its own
        gap.show(pd)  # the same series as before the clear: only the data go out
        C.settle(page, session)
        found = [d for d in C.defects(page, "after a clear") if gap.title in d]
        assert not found, found
    finally:
        ctx.close()
