"""Probes of the dashboard for ``bench_dashboard.py``: the in-page slider latency (key event to uPlot's draw
hook), the server's stage stamps of one step (:class:`StageClock`), the browser's CPU from ``/proc``, and a
drag of Study A's ``kp`` in the page and on the server alone."""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.support import browser as B  # noqa: E402

_ARM = """
(title) => {
  const find = () => Object.values((window.__viserTestpoints || {}).uplots || {})
      .map(tp => tp.chart)
      .find(u => u.root.offsetParent !== null
                 && (u.root.querySelector('.u-title') || {}).textContent?.startsWith(title));
  if (!window.__maglevKeyHook) {
    document.addEventListener('keydown', () => { window.__maglevKeyT0 = performance.now(); }, true);
    window.__maglevKeyHook = true;
  }
  window.__maglevResult = null;
  window.__maglevKeyT0 = null;
  const u0 = find();
  const d0 = u0 ? u0.data : null;
  const poll = () => {
    const u = find();
    if (u && u.data !== d0 && window.__maglevKeyT0 !== null) {
      requestAnimationFrame(() => {
        window.__maglevResult = performance.now() - window.__maglevKeyT0;
        // new series rebuild the chart: the new instance drew on creation, where no draw hook was set
        if (u !== u0 && window.__maglevDrawT === null) window.__maglevDrawT = performance.now();
      });
    } else {
      setTimeout(poll, 1);
    }
  };
  poll();
}
"""


def measure(page, slider_label: str, plot_title: str, n: int, settle, start: int = 0, *,
            drawn: bool = False) -> list[float]:
    """``n`` one-step slider changes (up and down in turns, from step ``start``); each returns the in-page
    latency in ms: to the first animation frame after the new data, or with ``drawn`` to uPlot's draw
    hook after it."""
    s = visible_slider(page, slider_label)
    out = []
    done = "window.__maglevResult !== null" + (" && window.__maglevDrawT !== null" if drawn else "")
    for i in range(start, start + n):
        settle()
        if drawn:
            page.evaluate(_DRAW_HOOK, plot_title)
            page.evaluate("window.__maglevDrawT = null")
        page.evaluate(_ARM, plot_title)
        s.focus()
        page.keyboard.press("ArrowRight" if i % 2 == 0 else "ArrowLeft")
        page.wait_for_function(done, timeout=60000)
        key = "window.__maglevDrawT - window.__maglevKeyT0" if drawn else "window.__maglevResult"
        out.append(float(page.evaluate(key)))
    return out


def visible_slider(page, label: str):
    """The slider labelled ``label`` in the open study (several studies have a ``kp [A/m]``)."""
    labels = page.locator("label", has_text=label)
    for i in range(labels.count()):
        el = labels.nth(i)
        if el.inner_text().strip() == label and el.is_visible():
            return page.locator(f'[id="{el.get_attribute("for")}"] [role=slider]').first
    raise LookupError(f"no visible slider {label!r}")


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (the Playwright driver and Chromium's processes)."""
    children: dict[int, list[int]] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(d.name))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def browser_cpu_s() -> float:
    """CPU seconds (user + system) used so far by this process' child processes (the browser), from /proc:
    the work done, not the time spent waiting for a core (the idle 3D heartbeat still adds per wall second)."""
    import os

    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in _descendants(os.getpid()):
        try:
            f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(f[11]) + int(f[12])) / tick
        except (OSError, IndexError, ValueError):
            continue
    return total


_DRAW_HOOK = """
(title) => {
  const u = Object.values((window.__viserTestpoints || {}).uplots || {}).map(tp => tp.chart)
      .find(c => c.root.offsetParent !== null
                 && (c.root.querySelector('.u-title') || {}).textContent?.startsWith(title));
  if (u && !u.__maglevHooked) {
    u.hooks.draw = (u.hooks.draw || []).concat([() => { window.__maglevDrawT = performance.now(); }]);
    u.__maglevHooked = true;
  }
  return !!u;
}
"""

STAGES = ("queued (callback -> job start)", "engine (job start -> engine done)",
          "hand-over (engine done -> result delivered)", "chart data built (delivered -> data set)",
          "messages sent (data set -> flushed)", "browser and transport (rest of key -> drawn)")


class StageClock:
    """Time stamps of one slider step on the server, patched onto one panel: callback (the slider's request
    reaches the worker), job start, engine done (the first answer: a draft curve, or the whole result),
    delivered, chart data set, messages flushed (``flush_owner._flush``; without one, data set = sent)."""

    def __init__(self, worker, widget, flush_owner=None) -> None:
        self.rows: list[dict] = []
        self.cur: dict | None = None
        submit, deliver, show = worker.submit, worker._on_result, widget.show
        partial = worker._on_partial

        def timed_submit(fn):
            self.cur = {"callback": time.perf_counter()}
            row = self.cur

            def job(ticket):
                row.setdefault("start", time.perf_counter())
                out = fn(ticket)
                row.setdefault("engine", time.perf_counter())
                return out

            return submit(job)

        def first_delivery(row):
            if row is not None:
                row.setdefault("engine", time.perf_counter())
                row.setdefault("delivered", time.perf_counter())

        def timed_deliver(result, seconds):
            first_delivery(self.cur)
            deliver(result, seconds)
            self._sent_if_no_flush(flush_owner)

        def timed_partial(result):
            first_delivery(self.cur)
            partial(result)
            self._sent_if_no_flush(flush_owner)

        def timed_show(*a, **k):
            show(*a, **k)
            if self.cur is not None and "delivered" in self.cur:
                self.cur.setdefault("data", time.perf_counter())

        worker.submit, worker._on_result, widget.show = timed_submit, timed_deliver, timed_show
        if partial is not None:
            worker._on_partial = timed_partial
        if flush_owner is not None:
            flush = flush_owner._flush

            def timed_flush():
                flush()
                self._sent()

            flush_owner._flush = timed_flush

    def _sent(self) -> None:
        if self.cur is not None and "data" in self.cur and "sent" not in self.cur:
            self.cur["sent"] = time.perf_counter()
            self.rows.append(self.cur)

    def _sent_if_no_flush(self, flush_owner) -> None:
        if flush_owner is None:
            self._sent()

    def shares(self, totals_ms: list[float]) -> dict:
        """Median ms of each stage (the browser's share: the in-page total less the server's part)."""
        keys = ("callback", "start", "engine", "delivered", "data", "sent")
        per = {name: [] for name in STAGES}
        for row, total in zip(self.rows[-len(totals_ms):], totals_ms, strict=False):
            if not all(k in row for k in keys):
                continue
            for name, (a, b) in zip(STAGES, zip(keys[:-1], keys[1:], strict=True), strict=False):
                per[name].append(1e3 * (row[b] - row[a]))
            per[STAGES[-1]].append(total - 1e3 * (row["sent"] - row["callback"]))
        return {name: round(statistics.median(v), 1) for name, v in per.items() if v}


def measure_drag(page, session, seconds: float = 3.0, period_ms: int = 50) -> dict:
    """Drag the ``kp`` slider with the mouse for ``seconds`` (a move every ``period_ms``): the curves drawn
    per second while it moves, and whether the final value ended drawn."""
    curve = session.lift.curve
    curve.worker.wait_idle(60)
    kinds: list[str] = []  # "draft" or "checked", in the order the panel drew them
    partial, deliver = curve.worker._on_partial, curve.worker._on_result
    curve.worker._on_partial = lambda r: (partial(r), kinds.append("draft"))
    curve.worker._on_result = lambda r, s: (deliver(r, s), kinds.append("checked"))
    page.evaluate(B.WATCH_DATA_JS, "First-harmonic amplitude")
    thumb = visible_slider(page, "kp [A/m]")
    box = thumb.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    t0 = page.evaluate("performance.now()")
    moves = int(1000 * seconds / period_ms)
    for k in range(1, moves + 1):
        page.mouse.move(x + 60 * k / moves, y)
        page.wait_for_timeout(period_ms)
    t1 = page.evaluate("performance.now()")
    page.mouse.up()
    final = float(thumb.get_attribute("aria-valuenow"))
    curve.worker.wait_idle(60)
    curve.worker._on_partial, curve.worker._on_result = partial, deliver
    page.wait_for_timeout(1000)
    draws = page.evaluate("window.__maglevDraws")
    page.evaluate("window.__maglevDraws = null")
    during = [t for t in draws if t0 <= t <= t1]
    res = curve.result
    return {"drag_s": round((t1 - t0) / 1e3, 2), "updates_per_s": round(len(during) / ((t1 - t0) / 1e3), 1),
            "draws": len(draws), "drafts": kinds.count("draft"), "checked": kinds.count("checked"),
            "final_value_drawn": bool(res and res.request.params.kp == final),
            "final_checked": bool(res and res.curve.method_agreement is not None)}


def server_drag(seconds: float = 3.0, period_s: float = 0.05) -> dict:
    """The server's side of a drag alone (a real viser server, no browser): Study A's ``kp`` set every
    ``period_s`` for ``seconds``; the curves the panel drew per second (drafts and checked), and whether the
    last value ended checked. The browser's share is what ``measure_drag`` adds to this."""
    import viser

    from app.panels.lift import LiftPanel

    server = viser.ViserServer(host="127.0.0.1", port=0)
    panel = LiftPanel(server.gui, server.gui.add_folder("plots A"))
    try:
        panel.request_curve()
        panel.curve.worker.wait_idle(120)
        kinds: list[str] = []
        w = panel.curve.worker
        partial, deliver = w._on_partial, w._on_result
        w._on_partial = lambda r: (partial(r), kinds.append("draft"))
        w._on_result = lambda r, s: (deliver(r, s), kinds.append("checked"))
        kp0, moves = panel.controls.kp.value, int(seconds / period_s)
        t0, c0 = time.perf_counter(), time.process_time()
        for k in range(1, moves + 1):
            panel.controls.kp.value = kp0 + 50.0 * k  # the slider's step
            time.sleep(max(0.0, t0 + k * period_s - time.perf_counter()))
        t1 = time.perf_counter()
        drawn_while_moving = len(kinds)
        w.wait_idle(120)
        res = panel.curve.result
        return {"drag_s": round(t1 - t0, 2), "updates_per_s": round(drawn_while_moving / (t1 - t0), 1),
                "drafts": kinds.count("draft"), "checked": kinds.count("checked"),
                "cpu_s": round(time.process_time() - c0, 2),
                "final_checked": bool(res and not res.draft and res.request.params.kp == kp0 + 50.0 * moves
                                      and res.curve.method_agreement is not None)}
    finally:
        panel.close()
        server.stop()
