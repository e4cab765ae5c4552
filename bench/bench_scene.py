"""Frame rate of the 3D scene in a real headless Chromium (software WebGL, SwiftShader).

Opens the dashboard with the animation playing and counts, over a few
seconds, the browser's animation frames in which WebGL drew something (a
``clear`` of the canvas: three.js clears once per render), and the CPU time
the browser's processes spent per rendered frame (less sensitive than the
frame rate to other work on a shared machine). The baseline, in the same
page, is the paused scene redrawn as fast as the browser can (the camera
nudged at 60 Hz): the static scene's redraw capacity, so the ratio says what
the animation's messages cost on top of drawing. Reported at 1500x940 and
1024x768, for both studies.

    python bench/bench_scene.py [--seconds 5] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench._common import machine_info  # noqa: E402
from tests.support import browser as B  # noqa: E402

TARGET_FPS = 20.0
VIEWPORTS = ((1500, 940), (1024, 768))

#: counts WebGL clears; every animation frame notes whether one happened since the last
COUNT_RENDERS_JS = """
(() => {
  window.__maglevClears = 0;
  const wrap = (proto) => {
    if (!proto || proto.__maglevWrapped) return;
    const clear = proto.clear;
    proto.clear = function (...args) { window.__maglevClears += 1; return clear.apply(this, args); };
    proto.__maglevWrapped = true;
  };
  wrap(window.WebGLRenderingContext && WebGLRenderingContext.prototype);
  wrap(window.WebGL2RenderingContext && WebGL2RenderingContext.prototype);
})();
"""

MEASURE_JS = """
(ms) => new Promise((resolve) => {
  let last = window.__maglevClears, rendered = 0, ticks = 0;
  const t0 = performance.now();
  const tick = () => {
    ticks += 1;
    if (window.__maglevClears !== last) { rendered += 1; last = window.__maglevClears; }
    const dt = performance.now() - t0;
    if (dt < ms) requestAnimationFrame(tick);
    else resolve({fps: rendered * 1000 / dt, raf: ticks * 1000 / dt});
  };
  requestAnimationFrame(tick);
})
"""


def browser_cpu_seconds() -> float:
    """User + system CPU time of this process's Chromium children (psutil comes with rerun-sdk)."""
    import psutil

    total = 0.0
    for proc in psutil.Process(os.getpid()).children(recursive=True):
        try:
            if "chrom" in proc.name():
                t = proc.cpu_times()
                total += t.user + t.system
        except psutil.Error:
            continue
    return total


def _frames(page, seconds: float) -> tuple[float, float]:
    """Rendered frames per second and browser CPU milliseconds per rendered frame."""
    c0 = browser_cpu_seconds()
    r = page.evaluate(MEASURE_JS, seconds * 1000)
    cpu = browser_cpu_seconds() - c0
    return r["fps"], 1000.0 * cpu / max(r["fps"] * seconds, 1.0)


def _static_capacity(page, session, seconds: float) -> float:
    """Frames per second of the paused scene redrawn on every camera nudge (60 Hz)."""
    cam = session.client.camera
    pos = tuple(cam.position)
    stop = threading.Event()

    def nudge() -> None:
        i = 0
        while not stop.is_set():
            i += 1
            cam.position = (pos[0] + 0.001 * (i % 2), pos[1], pos[2])
            time.sleep(1 / 60)

    th = threading.Thread(target=nudge, daemon=True)
    th.start()
    try:
        page.wait_for_timeout(500)
        return _frames(page, seconds)[0]
    finally:
        stop.set()
        th.join()
        cam.position = pos


def measure(page, session, seconds: float) -> dict:
    """Rendered fps and CPU per frame while playing; the static scene's redraw capacity (the baseline)."""
    anim = session.animator
    if not anim.playing:
        anim.toggle_play()
    page.wait_for_timeout(1500)
    fps, cpu_ms = _frames(page, seconds)
    anim.toggle_play()
    page.wait_for_timeout(500)
    capacity = _static_capacity(page, session, seconds)
    return {
        "playing_fps": round(fps, 1),
        "cpu_ms_per_frame": round(cpu_ms, 1),
        "static_fps": round(capacity, 1),
        "frames_sent": anim.frames,
    }


def run(seconds: float) -> list[dict]:
    from playwright.sync_api import sync_playwright

    rows = []
    with B.running_dashboard(autoplay=True) as dash, sync_playwright() as pw:
        browser = B.launch(pw)
        for w, h in VIEWPORTS:
            page = browser.new_page(viewport={"width": w, "height": h})
            page.add_init_script(COUNT_RENDERS_JS)
            page.set_default_timeout(60_000)
            page.goto(f"http://127.0.0.1:{dash.port}")
            page.get_by_role("button", name="A - Lift").wait_for()
            page.evaluate("1")
            B.wait_for_plot(page, "First-harmonic amplitude", min_points=3, timeout=60)
            session = dash.sessions[max(dash.sessions)]
            for study, button in (("A", "A - Lift"), ("B", "B - Guideway")):
                session.open(button)
                page.wait_for_timeout(3000)
                rows.append({"viewport": f"{w}x{h}", "study": study, **measure(page, session, seconds)})
            page.close()
        browser.close()
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="measuring time per case")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    info = machine_info()
    print(" ".join(f"{k}={v}" for k, v in info.items()))
    rows = run(args.seconds)
    print(
        f"{'viewport':>10} {'study':>5} {'fps playing':>12} {'CPU ms/frame':>13} {'static fps':>11} {'ratio':>6}"
        f"  target >= {TARGET_FPS:g} fps"
    )
    for r in rows:
        ratio = r["playing_fps"] / r["static_fps"] if r["static_fps"] > 0 else float("inf")
        ok = "ok" if r["playing_fps"] >= TARGET_FPS else "BELOW"
        print(
            f"{r['viewport']:>10} {r['study']:>5} {r['playing_fps']:>12.1f} {r['cpu_ms_per_frame']:>13.1f}"
            f" {r['static_fps']:>11.1f} {ratio:>6.2f}  {ok}"
        )
    if args.json:
        Path(args.json).write_text(json.dumps({"machine": info, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
