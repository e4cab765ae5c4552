"""What rerun logging costs the dashboard: slider change -> redrawn curve, with and without ``--rerun``.

Two dashboards run in this process, one without rerun logging (the baseline)
and one logging every run to a served rerun viewer; one browser tab on each.
The Study A ``kp`` slider is stepped on both in alternating rounds (so
drift on a shared machine hits both alike) and the latency is timed in the
page, from the key press to the frame after the chart received new data
(as ``bench_dashboard.py``). Between steps the bench waits for the curve
worker only, not for the session log, so the log's writing overlaps the next
step as it does when a user keeps moving sliders. The report gives both
medians and their ratio.

    python bench/bench_rerun.py [--n 12] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from bench_dashboard import measure  # noqa: E402

from tests.support import browser as B  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=12, help="slider changes per dashboard (default 12)")
    ap.add_argument("--json", help="write the results as JSON")
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    from app.dashboard import Dashboard
    from maglev.recording.live import serve_viewer

    viewer = serve_viewer(grpc_port=0, web_port=0)
    off, on = Dashboard(port=0, autoplay=False), Dashboard(port=0, autoplay=False, rerun=viewer)
    times: dict[str, list[float]] = {"off": [], "on": []}
    try:
        with sync_playwright() as pw:
            browser = B.launch(pw)
            pages = {k: B.open_dashboard(browser, f"http://127.0.0.1:{d.port}") for k, d in (("off", off), ("on", on))}
            sessions = {"off": next(iter(off.sessions.values())), "on": next(iter(on.sessions.values()))}
            for _ in range(args.n):
                for key in ("off", "on"):
                    s = sessions[key]

                    def settle(s=s, page=pages[key]):
                        s.lift.curve.worker.wait_idle(30)
                        page.wait_for_timeout(400)

                    times[key] += measure(pages[key], "kp [A/m]", "First-harmonic amplitude", 1, settle)
            logged = sessions["on"].session_log
            logged.wait()
            runs, failures = logged.runs, logged.failures
            browser.close()
    finally:
        off.stop()
        on.stop()
        viewer.close()
    med = {k: statistics.median(v) for k, v in times.items()}
    out = {"n": args.n, "median_ms_without_rerun": round(med["off"], 1), "median_ms_with_rerun": round(med["on"], 1),
           "ratio_with_to_without": round(med["on"] / med["off"], 3), "runs_logged": runs, "log_failures": failures,
           "all_ms": {k: [round(x, 1) for x in v] for k, v in times.items()}}
    print(json.dumps(out, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
