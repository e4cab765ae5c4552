"""Dashboard latency in a real headless Chromium: slider change -> new curve drawn.

For Study A a key press on the ``kp`` slider (one step, alternating up and
down) and for Study B on the ``f1`` gain slider is timed in the page, from
the ``keydown`` event to the first animation frame after the chart received
new data (the request went to the server, the worker computed, the new data
came back and uPlot drew it). The baseline, run in the same process, is the
engine call alone for the same parameters; the report gives the median
and 90th-percentile latency, their ratio to the baseline and the targets
(Study A from the opening state: median <= 200 ms, p90 <= 350 ms; Study B
lift-off simulation: median <= 150 ms).

    python bench/bench_dashboard.py [--n 15] [--autoplay] [--redraw-all] [--first-start] [--json out.json]

``--first-start`` also starts ``maglev dashboard`` as a user does, with an empty numba cache (a fresh
``NUMBA_CACHE_DIR``): the seconds from its printed URL to the opening curve on screen in a new page, the
``kp`` slider's latency while the kernels compile in their own process (the Python route), and the same
slider in the same page once they are compiled: the same-run ratio.

``--redraw-all`` also times Study B as it was before it redrew only what
changed (every chart and the 3D track at every step, all in one message
batch), in alternating steps with the current behaviour: the same-run ratio.

``--autoplay`` keeps the 3D animation playing (software WebGL redraws at
30 fps on the same cores); by default it is paused, as on a loaded page
whose viewer is idle.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from maglev.models.guideway import GuidewayParams  # noqa: E402
from maglev.models.lift import LiftParams  # noqa: E402
from maglev.studies import guideway as gstudy  # noqa: E402
from maglev.studies import lift as lstudy  # noqa: E402
from tests.support import browser as B  # noqa: E402

TARGET_A_MS = 200.0
TARGET_A_P90_MS = 350.0
TARGET_B_MS = 150.0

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
      requestAnimationFrame(() => { window.__maglevResult = performance.now() - window.__maglevKeyT0; });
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
    s = B.slider(page, slider_label)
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
    """Time stamps of one Study A slider step on the server (patched onto one session's curve panel):
    callback (the slider's request reaches the worker), job start, engine done, result delivered, chart data
    set, messages flushed."""

    def __init__(self, curve) -> None:
        self.rows: list[dict] = []
        self.cur: dict | None = None
        submit, deliver, show, flush = curve.worker.submit, curve.worker._on_result, curve.amp_plot.show, curve._flush

        def timed_submit(fn):
            self.cur = {"callback": time.perf_counter()}
            row = self.cur

            def job(ticket):
                row.setdefault("start", time.perf_counter())
                out = fn(ticket)
                row["engine"] = time.perf_counter()
                return out

            return submit(job)

        def timed_deliver(result, seconds):
            if self.cur is not None:
                self.cur["delivered"] = time.perf_counter()
            deliver(result, seconds)

        def timed_show(*a, **k):
            show(*a, **k)
            if self.cur is not None and "delivered" in self.cur:
                self.cur.setdefault("data", time.perf_counter())

        def timed_flush():
            flush()
            if self.cur is not None and "data" in self.cur and "sent" not in self.cur:
                self.cur["sent"] = time.perf_counter()
                self.rows.append(self.cur)

        curve.worker.submit, curve.worker._on_result = timed_submit, timed_deliver
        curve.amp_plot.show, curve._flush = timed_show, timed_flush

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
    page.evaluate(B.WATCH_DATA_JS, "First-harmonic amplitude")
    thumb = B.slider(page, "kp [A/m]")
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
    page.wait_for_timeout(1000)
    draws = page.evaluate("window.__maglevDraws")
    page.evaluate("window.__maglevDraws = null")
    during = [t for t in draws if t0 <= t <= t1]
    res = curve.result
    return {"drag_s": round((t1 - t0) / 1e3, 2), "updates_per_s": round(len(during) / ((t1 - t0) / 1e3), 1),
            "draws": len(draws), "final_value_drawn": bool(res and res.request.params.kp == final),
            "final_checked": bool(res and res.curve.method_agreement is not None)}


def measure_redraw_all(page, session, n: int, settle) -> tuple[list[float], list[float]]:
    """Study B in alternating steps: as now, and redrawing everything at once (the behaviour before)."""
    from app.panels import guideway_view

    panel = session.guideway
    flush, period = panel._flush, panel._track_later.period
    now, before = [], []
    try:
        for i in range(n):
            for redraw_all, out in ((False, now), (True, before)):
                guideway_view.REDRAW_ALL = redraw_all
                panel._flush = (lambda: None) if redraw_all else flush
                panel._track_later.period = 0.0 if redraw_all else period
                out += measure(page, "f1 [A/m]", "Air gap", 1, settle, start=2 * i + int(redraw_all))
    finally:
        guideway_view.REDRAW_ALL = False
        panel._flush, panel._track_later.period = flush, period
    return now, before


def baseline_lift(n: int) -> list[float]:
    p = LiftParams()  # the dashboard's opening state: the library's defaults
    out = []
    for i in range(n):
        kp = p.kp + (50.0 if i % 2 == 0 else 0.0)
        t0 = time.perf_counter()
        lstudy.frequency_response(p.replace(kp=kp), 0.2, 30.0, force="taylor3", harmonics=5, stability=True)
        out.append(1e3 * (time.perf_counter() - t0))
    return out


def baseline_guideway(n: int, K) -> list[float]:
    p = GuidewayParams()
    out = []
    for i in range(n):
        k = K.copy()
        k[0] += 1.0 if i % 2 == 0 else 0.0
        t0 = time.perf_counter()
        gstudy.closed_loop(p, k)
        gstudy.open_loop(p)
        gstudy.simulate(p, k, scenario="liftoff", t_end=3.0)
        out.append(1e3 * (time.perf_counter() - t0))
    return out


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def first_start(pw, n: int) -> dict:
    """``maglev dashboard`` on an empty numba cache: URL -> opening curve, and ``kp`` steps while compiling
    against the same steps once compiled (same page, same run)."""
    import os
    import subprocess
    import tempfile
    import threading

    cache = tempfile.mkdtemp(prefix="maglev-numba-")
    port = _free_port()
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "maglev", "dashboard", "--port", str(port), "--no-rerun"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[tuple[float, str]] = []
    url_seen, compiled = threading.Event(), threading.Event()

    def read():
        for line in proc.stdout:
            lines.append((time.perf_counter(), line.rstrip()))
            if "dashboard: http" in line:
                url_seen.set()
            if "compiled the numerical kernels" in line:
                compiled.set()

    threading.Thread(target=read, daemon=True).start()
    t_start = time.perf_counter()
    out: dict = {"case": "first start, empty numba cache"}
    try:
        if not url_seen.wait(120):
            raise RuntimeError("the dashboard printed no URL: " + " | ".join(t for _, t in lines))
        t_url = next(t for t, line in lines if "dashboard: http" in line)
        browser = B.launch(pw)
        page = browser.new_page(viewport=B.VIEWPORT)
        page.set_default_timeout(120000)
        page.goto(f"http://127.0.0.1:{port}")
        B.wait_for_plot(page, "First-harmonic amplitude", min_points=3, timeout=120)
        out["url_s"] = round(t_url - t_start, 2)
        out["url_to_curve_s"] = round(time.perf_counter() - t_url, 2)
        out["compiled_before_curve"] = compiled.is_set()
        print(f"first start: URL {out['url_s']} s after the start, opening curve {out['url_to_curve_s']} s after "
              f"the URL", flush=True)

        def settle():
            page.wait_for_timeout(800)

        during = measure(page, "kp [A/m]", "First-harmonic amplitude", n, settle) if not compiled.is_set() else []
        out["compiling_after_steps"] = not compiled.is_set()
        if during:
            out["during_compile_ms"] = [round(x, 1) for x in during]
            print(f"first start: kp steps while compiling {out['during_compile_ms']} ms", flush=True)
        if not compiled.wait(1800):
            raise RuntimeError("the kernels were not compiled within 30 minutes")
        out["compile_s"] = round(next(t for t, line in lines if "compiled the numerical" in line) - t_start, 1)
        page.wait_for_timeout(3000)  # the curve traced again by the compiled kernels
        after = measure(page, "kp [A/m]", "First-harmonic amplitude", n, settle, start=n)
        browser.close()
    finally:
        proc.terminate()
        proc.wait(30)
    if during:
        out["during_compile_median_ms"] = round(statistics.median(during), 1)
    out["compiled_median_ms"] = round(statistics.median(after), 1)
    if during:
        out["ratio_compiling_to_compiled"] = round(statistics.median(during) / statistics.median(after), 2)
    return out


def summary(name: str, ui: list[float], base: list[float], target: float, target_p90: float | None = None) -> dict:
    med, base_med = statistics.median(ui), statistics.median(base)
    q = sorted(ui)
    p90 = q[min(len(q) - 1, int(0.9 * len(q)))]
    return {
        "case": name,
        "n": len(ui),
        "median_ms": round(med, 1),
        "p90_ms": round(p90, 1),
        "baseline_engine_median_ms": round(base_med, 1),
        "ratio_to_engine": round(med / base_med, 2) if base_med > 0 else None,
        "target_ms": target,
        "target_p90_ms": target_p90,
        "meets_target": med <= target and (target_p90 is None or p90 <= target_p90),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=15, help="slider changes per study (default 15)")
    ap.add_argument("--autoplay", action="store_true", help="keep the 3D animation playing")
    ap.add_argument("--redraw-all", action="store_true",
                    help="also time Study B redrawing everything at every step (alternating; the same-run ratio)")
    ap.add_argument("--first-start", action="store_true",
                    help="also start `maglev dashboard` on an empty numba cache: URL -> first curve, slider while "
                         "compiling against compiled")
    ap.add_argument("--only-first-start", action="store_true", help="only the first-start measurement")
    ap.add_argument("--json", help="write the results as JSON")
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    first = None
    if args.first_start or args.only_first_start:
        with sync_playwright() as pw:
            first = first_start(pw, args.n)
        print(f"first start (empty numba cache): URL after {first['url_s']} s, opening curve "
              f"{first['url_to_curve_s']} s after the URL (target <= 10 s); kp step while compiling "
              f"{first.get('during_compile_median_ms')} ms, compiled {first['compiled_median_ms']} ms "
              f"(ratio {first.get('ratio_compiling_to_compiled')}, target <= 2); kernels compiled after "
              f"{first['compile_s']} s", flush=True)
        if args.only_first_start:
            if args.json:
                Path(args.json).write_text(json.dumps({"first_start": first}, indent=2) + "\n")
            return 0
    results = []
    with B.running_dashboard(autoplay=args.autoplay) as dash, sync_playwright() as pw:
        browser = B.launch(pw)
        page = B.open_dashboard(browser, f"http://127.0.0.1:{dash.port}")
        session = next(iter(dash.sessions.values()))

        def idle_a():
            session.lift.curve.worker.wait_idle(30)
            page.wait_for_timeout(400)  # let the browser finish the previous update (scene, animation slider)

        def idle_b():
            session.guideway.sim_worker.wait_idle(30)
            page.wait_for_timeout(400)  # let the browser finish the previous update (scene, animation slider)

        clock = StageClock(session.lift.curve)
        ui_a = measure(page, "kp [A/m]", "First-harmonic amplitude", args.n, idle_a, drawn=True)
        idle_a()
        base_a = baseline_lift(args.n)
        results.append(
            summary("Study A: kp step -> amplitude-frequency curve redrawn", ui_a, base_a, TARGET_A_MS, TARGET_A_P90_MS)
        )
        results[-1]["stages_ms"] = clock.shares(ui_a)
        drag = measure_drag(page, session)
        print(f"drag of kp ({drag['drag_s']} s, a move every 50 ms): {drag['updates_per_s']} curves drawn per s "
              f"while moving (target >= 10), final value drawn: {drag['final_value_drawn']}, checked: "
              f"{drag['final_checked']}", flush=True)
        results[-1]["drag"] = drag

        page.get_by_role("button", name="B - Guideway").click()
        B.wait_for_plot(page, "Air gap", min_points=100)
        if args.redraw_all:
            ui_b, ui_all = measure_redraw_all(page, session, args.n, idle_b)
        else:
            ui_b = measure(page, "f1 [A/m]", "Air gap", args.n, idle_b)
        idle_b()
        base_b = baseline_guideway(args.n, session.guideway.K)
        results.append(summary("Study B: f1 step -> lift-off simulation redrawn", ui_b, base_b, TARGET_B_MS))
        if args.redraw_all:
            results.append(summary("Study B, every chart and the 3D track redrawn at every step (before)", ui_all,
                                   base_b, TARGET_B_MS))
        browser.close()

    for r in results:
        for name, ms in r.get("stages_ms", {}).items():
            print(f"    {name}: {ms:.1f} ms")
        flag = "OK " if r["meets_target"] else "MISS"
        print(
            f"[{flag}] {r['case']}: median {r['median_ms']:.0f} ms (p90 {r['p90_ms']:.0f} ms, n={r['n']}), "
            f"engine alone {r['baseline_engine_median_ms']:.0f} ms -> x{r['ratio_to_engine']}; "
            f"target <= {r['target_ms']:.0f} ms"
            + (f" (p90 <= {r['target_p90_ms']:.0f} ms)" if r["target_p90_ms"] else "")
        )
    if args.json:
        Path(args.json).write_text(json.dumps({"autoplay": args.autoplay, "results": results, "first_start": first},
                                              indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
