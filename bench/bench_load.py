"""The whole dashboard under load: N headless Chromium clients drive every view for M minutes.

One dashboard runs in a child process with the rerun session log on (its own resident memory, nothing else
loaded; logging WARNING and above, Python warnings and every uncaught thread exception are captured there).
One Chromium with ``--clients`` contexts (each a separate browser: its own session) cycles, each client on
its own, through every view until ``--minutes`` have passed:

Study A's ``kp`` slider, Study B's ``f1`` slider, Study C's ``kd`` slider, a ride run (the speed slider),
a 2 x 2 design map, two lessons (the kp family, pole-zero cancellation), a stability boundary traced, the
loop analysis following Study B's gains, a PNG export of the map and a session ``.rrd`` download.

Each step waits until its chart shows new data (or its file arrives); a step that does not is counted as
failed with its reason. At the end every client moves ``kp`` once more and the run reports:

- the dashboard's resident memory (VmRSS) sampled every few seconds, from the moment every client is open
  to the end (target: at most +150 MiB), and that of its whole process tree (the design maps' Dask workers);
- whether every client's chart settled: in the browser the curve changed after the last key press and then
  stayed unchanged for 3 s, and on the server every session's last curve is for its slider's value with its
  worker idle;
- the number of server problems (target 0): log records at WARNING and above, warnings and uncaught
  exceptions, with the first of each kind;
- that every downloaded ``.rrd`` passes ``rerun rrd verify``.

    python bench/bench_load.py [--clients 10] [--minutes 10] [--limit 256MiB] [--viewport 1500x940]
                               [--steps boundaries,loop] [--json out.json]

Exit code 0 when every target is met, 1 otherwise (2 for bad arguments).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from _common import machine_line  # noqa: E402
from bench_rerun_load import rss_mib  # noqa: E402

from tests.support import browser as B  # noqa: E402
from tests.support.sockets import children  # noqa: E402

TARGET_RSS_GROWTH_MIB = 150.0
#: a new client's page load and first scene render, in the one Chromium beside the other clients' pages (software
#: WebGL: each open page makes the next one slower; the dashboard's own CPU per new client is 1-5 s)
OPEN_TIMEOUT_S = 300
AMP, GAP, BEAM = "First-harmonic amplitude", "Air gap", "Beam z_g at the magnet"
RIDE_WK, BODE, BOUNDARY = "Wk-weighted acceleration against speed", "Bode: |L(jw)|", "Stability boundaries"

#: the child: a dashboard with the session log on; stdin "state" prints every session's state (and how many
#: problems so far), EOF stops it and prints every problem
SERVER = r"""
import json, logging, sys, threading, traceback
problems = []
class Catch(logging.Handler):
    def emit(self, r):
        problems.append({"kind": f"log {r.levelname} {r.name}", "text": r.getMessage()[:300],
                         "trace": (self.format(r) if r.exc_info else "")[-1500:]})
catch = Catch(level=logging.WARNING)
logging.captureWarnings(True)
for name in ("", "distributed", "py.warnings"):
    logging.getLogger(name).addHandler(catch)
def hook(a):
    problems.append({"kind": "thread exception", "text": f"{a.exc_type.__name__}: {a.exc_value}",
                     "trace": "".join(traceback.format_exception(a.exc_type, a.exc_value, a.exc_traceback))[-1500:]})
threading.excepthook = hook
from app.dashboard import Dashboard
from maglev.recording.live import serve_viewer
viewer = serve_viewer(grpc_port=0, web_port=0, memory_limit=sys.argv[1])
sessions = []
dash = Dashboard(port=0, autoplay=False, rerun=viewer, on_session=sessions.append)
print("PORT", dash.port, flush=True)
def state():
    out = []
    for s in list(sessions):
        c = s.lift.curve
        idle = c.worker.wait_idle(60)
        res = c.result
        out.append({"idle": bool(idle), "kp_slider": float(s.lift.controls.kp.value),
                    "kp_drawn": None if res is None else float(res.request.params.kp),
                    "runs_logged": getattr(s.session_log, "runs", None), "closed": bool(s._closed)})
    return {"sessions": out, "problems_so_far": len(problems)}
for line in sys.stdin:
    if line.strip() == "state":
        print("STATE " + json.dumps(state()), flush=True)
dash.stop()
viewer.close()
print("PROBLEMS " + json.dumps(problems), flush=True)
"""

#: the control of the visible label ``label`` (the same label can sit in a hidden study's folder)
_VISIBLE_CONTROL_JS = """
(label) => {
  for (const l of document.querySelectorAll('label')) {
    if (l.innerText.trim() === label && l.offsetParent !== null) return l.getAttribute('for');
  }
  return null;
}
"""


class Client:
    """One browser context (one dashboard session) and its tally of steps."""

    def __init__(self, index: int, page, outdir: Path) -> None:
        self.index, self.page, self.outdir = index, page, outdir
        self.ok: Counter = Counter()
        self.failed: Counter = Counter()
        self.reasons: dict[str, str] = {}
        self.rrds: list[Path] = []
        self.cycle = 0

    async def plot(self, title: str) -> dict | None:
        found = [p for p in await self.page.evaluate(B.PLOTS_JS) if p["title"].startswith(title)]
        visible = [p for p in found if p["visible"]]
        return (visible or found or [None])[0]

    async def wait_plot(self, title: str, *, differs_from: float | None = None, min_points: int = 2,
                        timeout: float = 60.0) -> dict:
        deadline, last = time.monotonic() + timeout, None
        while time.monotonic() < deadline:
            last = await self.plot(title)
            if last and last["visible"] and last["points"] >= min_points and (
                    differs_from is None or last["checksum"] != differs_from):
                return last
            await asyncio.sleep(0.05)
        raise TimeoutError(f"chart {title!r} did not show new data in {timeout:g} s (last: {last})")

    async def press(self, label: str, key: str) -> None:
        cid = await self.page.evaluate(_VISIBLE_CONTROL_JS, label)
        if cid is None:
            raise LookupError(f"no visible control {label!r}")
        await self.page.locator(f'[id="{cid}"] [role=slider]').first.focus()
        await self.page.keyboard.press(key)

    async def open(self, study: str) -> None:
        await self.page.get_by_role("button", name=study, exact=True).click()

    async def slider_step(self, study: str, label: str, chart: str, timeout: float = 60.0) -> None:
        """Open ``study``, move ``label`` one step (five cycles up, five down) and wait for ``chart`` to change."""
        await self.open(study)
        before = await self.wait_plot(chart, timeout=timeout)
        await self.press(label, "ArrowRight" if (self.cycle // 5) % 2 == 0 else "ArrowLeft")
        await self.wait_plot(chart, differs_from=before["checksum"], timeout=timeout)

    async def expand(self, folder: str, shown) -> None:
        """Click the visible folder title(s) ``folder`` when ``shown()`` says its content is hidden."""
        if await shown():
            return
        titles = self.page.get_by_text(folder, exact=True)
        for i in range(await titles.count()):
            if await titles.nth(i).is_visible():
                await titles.nth(i).click()

    async def download(self, button: str) -> bytes:
        buttons = self.page.get_by_role("button", name=button, exact=True)
        for i in range(await buttons.count()):
            if await buttons.nth(i).is_visible():
                async with self.page.expect_download(timeout=90_000) as d:
                    await buttons.nth(i).click()
                path = await (await d.value).path()
                return Path(path).read_bytes()
        raise LookupError(f"no visible button {button!r}")


async def _fill(page, label: str, value: str) -> None:
    box = page.locator("label", has_text=re.compile(f"^{re.escape(label)}$")).locator("xpath=../../..").locator("input")
    box = box.first
    if await box.input_value() != value:
        await box.fill(value)
        await box.press("Enter")
        await page.wait_for_timeout(400)  # viser sends a text box a moment after the last keystroke


async def step_map(c: Client) -> None:
    """A 2 x 2 design map of Study A (kp by C_L), then its PNG export."""
    await c.open("Design map")
    await _fill(c.page, "x values", "1000,3000" if c.cycle % 2 == 0 else "1500,3500")
    await _fill(c.page, "y values", "0,1")
    status = c.page.get_by_text(re.compile("^finished:|^computing:"))
    before = await status.first.inner_text() if await status.count() else ""
    await c.page.get_by_role("button", name="Compute map", exact=True).click()
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        now = await status.first.inner_text() if await status.count() else ""
        if now.startswith("finished:") and now != before:
            break
        await asyncio.sleep(0.2)
    else:
        raise TimeoutError(f"the map did not finish in 180 s (status {now!r})")
    png = await c.download("PNG")
    if not png.startswith(b"\x89PNG"):
        raise ValueError(f"the map's PNG export is not a PNG ({png[:8]!r})")
    c.ok["PNG export"] += 1


async def step_lesson(c: Client, title: str, chart: str) -> None:
    before = await c.plot(chart)
    await c.page.get_by_role("combobox", name="lesson").click()
    await c.page.get_by_role("option", name=title, exact=True).click()
    await c.page.get_by_role("button", name="Open lesson").click()
    await c.wait_plot(chart, differs_from=before["checksum"] if before else None, timeout=90)


async def step_boundary(c: Client) -> None:
    """Study A's fold boundary in (f, A0), traced at this cycle's kp (a new kp each cycle: a new curve)."""
    await c.open("A - Lift")
    trace = c.page.get_by_role("button", name="Trace boundary", exact=True)
    await c.expand("Stability boundaries", trace.is_visible)
    before = await c.plot(BOUNDARY)
    await trace.click()
    await c.wait_plot(BOUNDARY, differs_from=before["checksum"] if before else None, timeout=120)


async def step_loop(c: Client) -> None:
    """Study B's loop analysis follows its gains: move f1, the Bode chart changes."""
    await c.open("B - Guideway")

    async def shown() -> bool:
        p = await c.plot(BODE)
        return bool(p and p["visible"])

    await c.expand("Loop analysis", shown)
    before = await c.wait_plot(BODE, timeout=60)
    await c.press("f1 [A/m]", "ArrowLeft" if (c.cycle // 5) % 2 == 0 else "ArrowRight")
    await c.wait_plot(BODE, differs_from=before["checksum"], timeout=60)


async def step_rrd(c: Client) -> None:
    button = c.page.get_by_role("button", name="Export session (.rrd)", exact=True)
    await c.expand("Lab notebook (rerun)", button.is_visible)
    data = await c.download("Export session (.rrd)")
    path = c.outdir / f"client{c.index:02d}-{c.cycle:03d}.rrd"
    path.write_bytes(data)
    c.rrds.append(path)


STEPS = (
    ("Study A slider", lambda c: c.slider_step("A - Lift", "kp [A/m]", AMP)),
    ("Study B slider", lambda c: c.slider_step("B - Guideway", "f1 [A/m]", GAP)),
    ("Study C slider", lambda c: c.slider_step("C - Coupled", "kd [A s/m]", BEAM, timeout=120)),
    ("ride run", lambda c: c.slider_step("Ride quality", "speed [km/h]", RIDE_WK, timeout=120)),
    ("design map", step_map),
    ("lesson: kp family at 5 kN", lambda c: step_lesson(c, "kp family at 5 kN", AMP)),
    ("lesson: pole-zero cancellation", lambda c: step_lesson(c, "pole-zero cancellation", GAP)),
    ("boundaries", step_boundary),
    ("loop analysis", step_loop),
    ("session .rrd", step_rrd),
)


async def drive(c: Client, until: float, steps=STEPS) -> None:
    """Every step in turn until the deadline (a step is never cut: the run ends after the cycle's step)."""
    while time.monotonic() < until:
        for name, step in steps:
            if time.monotonic() >= until:
                return
            try:
                await step(c)
                c.ok[name] += 1
            except Exception as exc:  # noqa: BLE001 - a failed step is a finding, reported with its reason
                c.failed[name] += 1
                c.reasons.setdefault(name, f"{type(exc).__name__}: {str(exc)[:900]}")  # with playwright's call log
        c.cycle += 1


async def settle(c: Client) -> dict:
    """The last move: Study A, kp one step; the chart must change, then stay unchanged for 3 s."""
    try:
        await c.open("A - Lift")
        before = await c.wait_plot(AMP, timeout=60)
        await c.press("kp [A/m]", "ArrowRight")
        last = await c.wait_plot(AMP, differs_from=before["checksum"], timeout=90)
        t_same = time.monotonic()
        while time.monotonic() - t_same < 3.0:
            await asyncio.sleep(0.2)
            now = await c.plot(AMP)
            if now["checksum"] != last["checksum"]:
                last, t_same = now, time.monotonic()
        return {"settled": True}
    except Exception as exc:  # noqa: BLE001
        return {"settled": False, "why": f"{type(exc).__name__}: {exc}"[:1200]}


def start_server(limit: str) -> tuple[subprocess.Popen, int]:
    child = subprocess.Popen([sys.executable, "-c", SERVER, limit], cwd=HERE.parent, stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    line = ""
    while not line.startswith("PORT"):  # viser prints its own banner first
        line = child.stdout.readline()
        if not line:
            raise RuntimeError("the dashboard did not start")
    return child, int(line.split()[1])


def ask(child: subprocess.Popen, word: str) -> object:
    child.stdin.write(word + "\n")
    child.stdin.flush()
    while True:
        line = child.stdout.readline()
        if not line:
            raise RuntimeError("the dashboard ended before answering")
        if line.startswith(word.upper() + " "):
            return json.loads(line.split(" ", 1)[1])


def tree_rss_mib(pid: int) -> float:
    total = 0.0
    for p in children(pid):
        try:
            total += rss_mib(p)
        except (OSError, StopIteration):
            pass
    return total


async def sample_memory(pid: int, t0: float, samples: list, stop: asyncio.Event, every: float = 5.0) -> None:
    while True:
        samples.append((round(time.monotonic() - t0, 1), rss_mib(pid), tree_rss_mib(pid)))
        try:
            await asyncio.wait_for(stop.wait(), every)
            return
        except TimeoutError:
            pass


async def run(args, outdir: Path) -> dict:
    from playwright.async_api import async_playwright

    child, port = start_server(args.limit)
    url = f"http://127.0.0.1:{port}"
    try:
        async with async_playwright() as pw:
            browser = await pw.chromium.launch(executable_path=B.chromium_path(), args=B.CHROMIUM_ARGS)
            clients, opened = [], []
            for i in range(args.clients):  # one after another: each first page load renders the 3D scene
                t_open = time.monotonic()
                ctx = await browser.new_context(viewport=args.viewport, accept_downloads=True)
                page = await ctx.new_page()
                page.set_default_timeout(90_000)
                await page.goto(url, timeout=OPEN_TIMEOUT_S * 1000)
                await page.get_by_role("button", name="A - Lift").wait_for(timeout=OPEN_TIMEOUT_S * 1000)
                clients.append(Client(i, page, outdir))
                await clients[-1].wait_plot(AMP, min_points=3, timeout=OPEN_TIMEOUT_S)
                opened.append(round(time.monotonic() - t_open, 1))
            samples, stop = [], asyncio.Event()
            t0 = time.monotonic()
            sampler = asyncio.create_task(sample_memory(child.pid, t0, samples, stop))
            until = t0 + 60 * args.minutes
            steps = [(n, f) for n, f in STEPS if not args.steps or any(n.startswith(k) for k in args.steps)]
            await asyncio.gather(*(drive(c, until, steps) for c in clients))
            settled = await asyncio.gather(*(settle(c) for c in clients))
            server_state = ask(child, "state")
            stop.set()
            await sampler
            drove_s = time.monotonic() - t0
            await browser.close()
    finally:
        out, _ = child.communicate("", timeout=180)
    problems = next((json.loads(x.split(" ", 1)[1]) for x in out.splitlines() if x.startswith("PROBLEMS ")), None)
    return {"clients": clients, "settled": settled, "server": server_state["sessions"], "samples": samples,
            "problems": problems, "problems_during": server_state["problems_so_far"], "drove_s": drove_s,
            "opened_s": opened}


def verify(paths: list[Path]) -> list[tuple[str, bool, str]]:
    rerun = Path(sys.executable).with_name("rerun")
    out = []
    for p in paths:
        r = subprocess.run([str(rerun), "rrd", "verify", str(p)], capture_output=True, text=True, timeout=300)
        out.append((p.name, r.returncode == 0, (r.stderr or r.stdout).strip().splitlines()[-1:] or [""]))
    return [(n, ok, msg[0][:200]) for n, ok, msg in out]


def report(args, res: dict, verified: list) -> dict:
    s = res["samples"]
    rss0, rss_peak, rss_end = s[0][1], max(r for _, r, _ in s), s[-1][1]
    growth = max(rss_peak, rss_end) - rss0
    print(f"\n{args.clients} clients drove every view for {res['drove_s'] / 60:.1f} min (session log on, "
          f"rerun server limit {args.limit})")
    print(f"  opening each client (page load to the first curve, one after another) [s]: {res['opened_s']}")
    steps = Counter()
    fails = Counter()
    for c in res["clients"]:
        steps.update(c.ok)
        fails.update(c.failed)
    print("  step                              done  failed")
    for name in [n for n, _ in STEPS] + ["PNG export"]:
        print(f"  {name:32s} {steps[name]:5d}  {fails[name]:6d}")
    for c in res["clients"]:
        for name, why in c.reasons.items():
            print(f"    client {c.index}: {name}: {why}")
    print("  t [s]  dashboard RSS [MiB]  process tree [MiB]")
    every = max(1, len(s) // 15)
    for t, r, tr in s[::every] + [s[-1]]:
        print(f"  {t:5.0f}  {r:19.0f}  {tr:18.0f}")
    print(f"  dashboard: start {rss0:.0f} MiB, peak {rss_peak:.0f}, end {rss_end:.0f}: +{growth:.0f} MiB "
          f"(target <= +{TARGET_RSS_GROWTH_MIB:.0f})")
    browser_ok = all(x["settled"] for x in res["settled"])
    server_ok = all(x["idle"] and x["kp_drawn"] == x["kp_slider"] for x in res["server"] if not x["closed"])
    print(f"  charts settled at the end: browser {sum(x['settled'] for x in res['settled'])}/{len(res['settled'])}"
          f", server (last curve = slider, worker idle) "
          f"{sum(x['idle'] and x['kp_drawn'] == x['kp_slider'] for x in res['server'])}/{len(res['server'])}")
    for x in res["settled"]:
        if not x["settled"]:
            print(f"    not settled: {x['why']}")
    problems = res["problems"]
    n_problems = len(problems) if problems is not None else -1
    during = res["problems_during"]
    print(f"  server problems (log WARNING+, warnings, thread exceptions): {n_problems}, of which {during} while "
          f"the clients drove it and {n_problems - during} while it stopped")
    for kind, n in Counter(f"{p['kind']}: {p['text'][:120]}" for p in problems or []).most_common(10):
        print(f"    {n} x {kind}")
    for p in (problems or [])[:3]:
        if p["trace"]:
            print("    ---\n    " + p["trace"].replace("\n", "\n    "))
    bad = [v for v in verified if not v[1]]
    print(f"  .rrd downloads passing `rerun rrd verify`: {len(verified) - len(bad)}/{len(verified)}")
    for name, _, msg in bad[:5]:
        print(f"    {name}: {msg}")
    met = (growth <= TARGET_RSS_GROWTH_MIB and browser_ok and server_ok and n_problems == 0 and not bad
           and bool(verified) and not sum(fails.values()))
    print(f"  every target met: {met}")
    return {"met": met, "rss_start_mib": rss0, "rss_peak_mib": rss_peak, "rss_end_mib": rss_end,
            "growth_mib": growth, "steps": dict(steps), "failed": dict(fails), "problems": problems,
            "settled": res["settled"], "server": res["server"], "rrd": verified, "samples": s}


def _size(text: str) -> dict:
    m = re.fullmatch(r"(\d+)x(\d+)", text.strip())
    if not m:
        raise argparse.ArgumentTypeError(f"{text!r} is not WIDTHxHEIGHT, e.g. 1024x768")
    return {"width": int(m[1]), "height": int(m[2])}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clients", type=int, default=10, help="browser contexts (default 10)")
    ap.add_argument("--minutes", type=float, default=10.0, help="how long they drive the views (default 10)")
    ap.add_argument("--limit", default="256MiB", help="the rerun server's memory limit (default 256MiB)")
    ap.add_argument("--viewport", type=_size, default=dict(B.VIEWPORT),
                    help="each client's window, WxH (default 1500x940, the browser tests'; at 1024x768 viser's "
                         "'software WebGL' notice covers the study buttons until it is closed)")
    ap.add_argument("--steps", type=lambda v: [k.strip() for k in v.split(",") if k.strip()], default=[],
                    help="only the steps whose names start with these (comma-separated), for a short check")
    ap.add_argument("--json", help="write the figures as JSON")
    args = ap.parse_args(argv)
    unknown = [k for k in args.steps if not any(n.startswith(k) for n, _ in STEPS)]
    if unknown:
        ap.error(f"--steps: no step starts with {', '.join(map(repr, unknown))} (the steps: "
                 f"{', '.join(n for n, _ in STEPS)})")
    if args.clients < 1 or not args.minutes > 0:
        ap.error("--clients must be at least 1 and --minutes above 0")
    print(machine_line())
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="maglev-load-") as tmp:
        res = asyncio.run(run(args, Path(tmp)))
        verified = verify([p for c in res["clients"] for p in c.rrds])
    load1 = os.getloadavg()
    print(f"load average (1, 5, 15 min): {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} before, "
          f"{load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} after")
    summary = report(args, res, verified)
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=2, default=str))
    return 0 if summary["met"] else 1


if __name__ == "__main__":
    sys.exit(main())
