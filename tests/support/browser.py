"""Drive the dashboard in a real headless Chromium (tests, benchmark, screenshot script; not shipped).

Uses Debian's ``/usr/bin/chromium`` through the ``playwright`` Python
package (a test dependency, imported lazily; no browser download). Selectors
follow viser 1.1: a GUI label is ``<label for=ID>`` and its control has that
id; uPlot charts register themselves in ``window.__viserTestpoints.uplots``.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1500, "height": 940}


def chromium_path() -> str:
    if os.path.exists(CHROMIUM):
        return CHROMIUM
    found = shutil.which("chromium")
    if not found:
        raise RuntimeError("chromium not found: apt-get install chromium (the .ci/run script does)")
    return found


def launch(playwright) -> Any:
    return playwright.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS)


@contextmanager
def running_dashboard(host: str = "127.0.0.1", *, autoplay: bool = False) -> Iterator[Any]:
    """A :class:`app.dashboard.Dashboard` on a free port, stopped afterwards (animation paused by default)."""
    from app.dashboard import Dashboard

    dash = Dashboard(host=host, port=0, autoplay=autoplay)
    try:
        yield dash
    finally:
        dash.stop()


#: how long a new page may take to show the dashboard's controls (s): the page load and the first scene render are
#: the machine's, not the dashboard's to answer for (bench/bench_dashboard.py measures those); on the shared
#: 2-core machine, with a second test process beside it, 30 s was not always enough
PAGE_LOAD_TIMEOUT = 90.0


def open_dashboard(browser, url: str, *, timeout: float = 30.0):
    """A new page with the dashboard loaded and its first 3D render done (``timeout``: every later wait)."""
    page = browser.new_page(viewport=VIEWPORT)
    page.set_default_timeout(timeout * 1000)
    load_ms = max(timeout, PAGE_LOAD_TIMEOUT) * 1000
    page.goto(url, timeout=load_ms)
    page.get_by_role("button", name="A - Lift").wait_for(timeout=load_ms)
    page.evaluate("1")  # waits out the main thread's freeze on the first scene render
    wait_for_plot(page, "First-harmonic amplitude", min_points=3, timeout=timeout)
    return page


def control_id(page, label: str) -> str:
    lab = page.locator("label", has_text=label).filter(has_text=label)
    for i in range(lab.count()):
        el = lab.nth(i)
        if el.inner_text().strip() == label:
            return el.get_attribute("for")
    raise LookupError(f"no GUI label {label!r} on the page")


def slider(page, label: str):
    return page.locator(f'[id="{control_id(page, label)}"] [role=slider]').first


def press_slider(page, label: str, key: str = "ArrowRight", times: int = 1) -> float:
    """Focus a slider and press a key ``times`` times; returns the new ``aria-valuenow``."""
    s = slider(page, label)
    s.focus()
    for _ in range(times):
        page.keyboard.press(key)  # no actionability wait: the slider has focus
    return float(s.get_attribute("aria-valuenow"))


PLOTS_JS = """
() => {
  const reg = (window.__viserTestpoints || {}).uplots || {};
  return Object.values(reg).map(tp => {
    const u = tp.chart;
    const t = u.root.querySelector('.u-title');
    const vis = u.root.offsetParent !== null;
    let sum = 0, n = 0;
    for (let s = 1; s < u.data.length; s++) {
      for (const v of u.data[s]) { if (v !== null && isFinite(v)) { sum += v * (s + 1); n += 1; } }
    }
    return {title: t ? t.textContent : '', visible: vis, points: n, checksum: sum, series: u.data.length - 1};
  });
}
"""


#: records in ``window.__maglevDraws`` the time of every new data set of the visible chart titled ``title``
#: (checked once per animation frame) until ``window.__maglevDraws`` is set to null
WATCH_DATA_JS = """
(title) => {
  window.__maglevDraws = [];
  const find = () => Object.values((window.__viserTestpoints || {}).uplots || {}).map(tp => tp.chart)
      .find(c => c.root.offsetParent !== null
                 && (c.root.querySelector('.u-title') || {}).textContent?.startsWith(title));
  let last = null;
  const tick = () => {
    const u = find();
    if (u && u.data !== last) { last = u.data; if (window.__maglevDraws) window.__maglevDraws.push(performance.now()); }
    if (window.__maglevDraws) requestAnimationFrame(tick);
  };
  tick();
}
"""


def plots(page) -> list[dict]:
    """Title, visibility, finite point count and a checksum of every uPlot chart."""
    return page.evaluate(PLOTS_JS)


def plot(page, title_prefix: str) -> dict | None:
    for p in plots(page):
        if p["title"].startswith(title_prefix) and p["visible"]:
            return p
    for p in plots(page):
        if p["title"].startswith(title_prefix):
            return p
    return None


def wait_for_plot(
    page, title_prefix: str, *, min_points: int = 1, differs_from: float | None = None, timeout: float = 30.0
) -> dict:
    """Poll until the chart exists with data (and, if given, a checksum different from ``differs_from``)."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        last = plot(page, title_prefix)
        if last and last["points"] >= min_points and (differs_from is None or last["checksum"] != differs_from):
            return last
        page.wait_for_timeout(15)
    raise TimeoutError(f"plot {title_prefix!r} did not update within {timeout:g} s (last: {last})")


def screenshot_not_blank(png: bytes) -> float:
    """Fraction of pixels that differ from the most common colour (0 = blank).

    Pillow comes with rerun-sdk, a dependency of the package.
    """
    import io

    import numpy as np
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    flat = img.reshape(-1, 3).astype(np.int64)
    packed = (flat[:, 0] << 16) | (flat[:, 1] << 8) | flat[:, 2]
    _, counts = np.unique(packed, return_counts=True)
    return 1.0 - counts.max() / packed.size


def wait_until(predicate, timeout: float = 20.0, interval: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())


__all__ = [
    "CHROMIUM_ARGS",
    "PLOTS_JS",
    "launch",
    "running_dashboard",
    "open_dashboard",
    "slider",
    "press_slider",
    "plots",
    "plot",
    "wait_for_plot",
    "screenshot_not_blank",
    "wait_until",
]
