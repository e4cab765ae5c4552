"""Dashboard latency in a real headless Chromium: slider change -> new curve drawn.

Four cases in one dashboard and one page: Study A (a key press on ``kp``, one step, alternating up and
down), Study B (``f1``), Study C (``kp``) and the ride view (``speed``). Each is timed in the page from the
``keydown`` event to uPlot's draw hook after the chart received new data (the request went to the server,
the worker computed, the data came back and uPlot drew it); the server's part is stamped in stages
(:class:`StageClock`), and the CPU per step of the server process and of the browser's processes is read
from ``/proc`` (the work done, where the wall clock mostly measures the load; the idle browser's 3D
heartbeat still adds to it per second of wall time). The baseline, run in the same process, is the engine
call alone for the same parameters. Targets (issue 25): median <= 150 ms,
p90 <= 300 ms, ratio to the engine <= 2.5. After Study A's steps, ``kp`` is dragged with the mouse: the
curves drawn per second while it moves, the drafts (a curve before its checks) and checked curves among
them, and whether the final value ended drawn and checked.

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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from maglev.models.guideway import GuidewayParams  # noqa: E402
from maglev.models.lift import LiftParams  # noqa: E402
from maglev.studies import guideway as gstudy  # noqa: E402
from maglev.studies import lift as lstudy  # noqa: E402
from tests.support import browser as B  # noqa: E402

TARGET_MS = 150.0  # issue 25: every study's slider -> chart median
TARGET_P90_MS = 300.0
TARGET_RATIO = 2.5  # to the engine alone, in the same run

from dashboard_probes import (  # noqa: E402  (bench/ is on the path when run as a script)
    StageClock,
    browser_cpu_s,
    measure,
    measure_drag,
    server_drag,
    visible_slider,
)

__all__ = ["measure", "summary", "visible_slider"]  # bench_rerun.py and bench_ride.py use these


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


def _timed(n: int, call) -> tuple[list[float], float]:
    """``call(i)`` ``n`` times: the wall ms of each, and the median CPU ms."""
    wall, cpu = [], []
    for i in range(n):
        t0, c0 = time.perf_counter(), time.process_time()
        call(i)
        wall.append(1e3 * (time.perf_counter() - t0))
        cpu.append(1e3 * (time.process_time() - c0))
    return wall, statistics.median(cpu)


def baseline_lift(n: int) -> tuple[list[float], float]:
    p = LiftParams()  # the dashboard's opening state: the library's defaults

    def call(i):
        kp = p.kp + (50.0 if i % 2 == 0 else 0.0)
        lstudy.frequency_response(p.replace(kp=kp), 0.2, 30.0, force="taylor3", harmonics=5, stability=True)

    return _timed(n, call)


def baseline_guideway(n: int, K) -> tuple[list[float], float]:
    p = GuidewayParams()

    def call(i):
        k = K.copy()
        k[0] += 1.0 if i % 2 == 0 else 0.0
        gstudy.closed_loop(p, k)
        gstudy.open_loop(p)
        gstudy.simulate(p, k, scenario="liftoff", t_end=3.0)

    return _timed(n, call)


def baseline_coupled(n: int, panel) -> tuple[list[float], float]:
    """The panel's own engine call (the linear modes and the curve with its checks) at its request, kp
    stepped."""
    import dataclasses

    from app.panels.coupled import trace_curves

    req = panel.result.request

    def call(i):
        trace_curves(dataclasses.replace(req, params=req.params.replace(kp=req.params.kp + 10.0 * (i % 2))))

    return _timed(n, call)


def baseline_ride(n: int, panel) -> tuple[list[float], float]:
    """The ride view's live path (spectral indices, the speed curve kept, one sample's response), speed
    stepped."""
    import dataclasses

    from app.panels.ride import live

    prev = panel.live_result
    req = prev.request

    def call(i):
        live(dataclasses.replace(req, v_kmh=req.v_kmh + 5.0 * (i % 2)), prev)

    return _timed(n, call)


@dataclass
class Case:
    name: str
    study: str | None  # the study button to open (None: Study A, open at the start)
    slider: str
    plot: str
    clock: tuple  # StageClock's (worker, widget, flush owner)
    idle: Callable[[], object]
    baseline: Callable[[int], tuple[list[float], float]]


def cases(session) -> list[Case]:
    """The four slider cases: Study A ``kp``, Study B ``f1``, Study C ``kp`` and the ride view's speed."""
    a, b, c, r = session.lift.curve, session.guideway, session.coupled, session.ride
    return [
        Case("Study A: kp step -> amplitude-frequency curve redrawn", None, "kp [A/m]", "First-harmonic amplitude",
             (a.worker, a.amp_plot, a), lambda: a.worker.wait_idle(60), baseline_lift),
        Case("Study B: f1 step -> lift-off simulation redrawn", "B - Guideway", "f1 [A/m]", "Air gap",
             (b.sim_worker, b.gap_plot, b), lambda: b.sim_worker.wait_idle(60),
             lambda n: baseline_guideway(n, b.K)),
        Case("Study C: kp step -> coupled curves redrawn", "C - Coupled", "kp [A/m]", c.curve_plots[0].title,
             (c.curve_worker, c.curve_plots[0], None), lambda: c.curve_worker.wait_idle(120),
             lambda n: baseline_coupled(n, c)),
        Case("Ride view: speed step -> acceleration redrawn", "Ride quality", "speed [km/h]",
             "Car-body vertical acceleration", (r.live_worker, r.acc_plot, None), lambda: r.live_worker.wait_idle(60),
             lambda n: baseline_ride(n, r)),
    ]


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
        "meets_target": (med <= target and (target_p90 is None or p90 <= target_p90)
                         and base_med > 0 and med / base_med <= TARGET_RATIO),
    }


def run_cases(args) -> list[dict]:
    """Every slider case in one dashboard and one page (and the drag of Study A's kp)."""
    results = []
    from playwright.sync_api import sync_playwright

    with B.running_dashboard(autoplay=args.autoplay) as dash, sync_playwright() as pw:
        browser = B.launch(pw)
        page = B.open_dashboard(browser, f"http://127.0.0.1:{dash.port}", timeout=120)
        session = next(iter(dash.sessions.values()))
        for case in cases(session):
            print(f"measuring {case.name} ...", flush=True)
            if case.study is not None:
                page.get_by_role("button", name=case.study).click()
                B.wait_for_plot(page, case.plot, min_points=3, timeout=120)
            case.idle()
            page.wait_for_timeout(1000)
            clock = StageClock(*case.clock)

            def idle(case=case):
                case.idle()
                page.wait_for_timeout(400)  # let the browser finish the previous update (scene, animation slider)

            cpu = (time.process_time(), browser_cpu_s())
            ui = measure(page, case.slider, case.plot, args.n, idle, drawn=True)
            cpu = ((time.process_time() - cpu[0]) / args.n, (browser_cpu_s() - cpu[1]) / args.n)
            case.idle()
            base, base_cpu = case.baseline(args.n)
            results.append(summary(case.name, ui, base, TARGET_MS, TARGET_P90_MS))
            results[-1]["stages_ms"] = clock.shares(ui)
            results[-1]["cpu_ms_per_step"] = {"server": round(1e3 * cpu[0], 1), "browser": round(1e3 * cpu[1], 1),
                                              "engine alone": round(base_cpu, 1)}
            if case.study is None:  # Study A: the drag
                drag = measure_drag(page, session)
                print(f"drag of kp ({drag['drag_s']} s, a move every 50 ms): {drag['updates_per_s']} curves drawn "
                      f"per s while moving (target >= 10), drafts {drag['drafts']}, checked {drag['checked']}, "
                      f"final value drawn: {drag['final_value_drawn']}, checked: {drag['final_checked']}", flush=True)
                results[-1]["drag"] = drag
            if case.study == "B - Guideway" and args.redraw_all:
                _, ui_all = measure_redraw_all(page, session, args.n, idle)
                results.append(summary("Study B, every chart and the 3D track redrawn at every step (before)",
                                       ui_all, base, TARGET_MS, TARGET_P90_MS))
        browser.close()

    return results


def report(results: list[dict]) -> None:
    for r in results:
        if "median_ms" not in r:
            continue
        for name, ms in r.get("stages_ms", {}).items():
            print(f"    {name}: {ms:.1f} ms")
        if "cpu_ms_per_step" in r:
            c = r["cpu_ms_per_step"]
            print(f"    CPU per step (with its 0.4 s settle): server {c['server']} ms, browser {c['browser']} ms; "
                  f"the engine alone {c['engine alone']} ms")
        flag = "OK " if r["meets_target"] else "MISS"
        print(
            f"[{flag}] {r['case']}: median {r['median_ms']:.0f} ms (p90 {r['p90_ms']:.0f} ms, n={r['n']}), "
            f"engine alone {r['baseline_engine_median_ms']:.0f} ms -> x{r['ratio_to_engine']}; "
            f"target <= {r['target_ms']:.0f} ms"
            + (f" (p90 <= {r['target_p90_ms']:.0f} ms)" if r["target_p90_ms"] else "")
            + f", ratio <= {TARGET_RATIO}"
        )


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
    server_drag(1.0)  # warm-up: the first curves of a process load the kernels and fill the caches
    sdrag = server_drag()
    print(f"server alone, kp set every 50 ms for {sdrag['drag_s']} s: {sdrag['updates_per_s']} curves drawn per s "
          f"(drafts {sdrag['drafts']}, checked {sdrag['checked']}; {sdrag['cpu_s']} s of CPU), final value checked: "
          f"{sdrag['final_checked']}", flush=True)
    results = run_cases(args)
    results.append({"case": "server alone: drag", **sdrag})
    report(results)
    if args.json:
        Path(args.json).write_text(json.dumps({"autoplay": args.autoplay, "results": results, "first_start": first},
                                              indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
