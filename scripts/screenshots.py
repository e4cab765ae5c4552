"""Screenshots of both dashboard panels for the README, taken in headless Chromium.

    python scripts/screenshots.py [--out docs/screenshots]

Starts the dashboard on a free port, opens it, sets a few controls through
the client's session (the same handles the GUI drives) and saves
``study_a.png`` (a kp family: the default curve pinned as a grey reference
under the curve for a smaller kp, with the periodic solution at 1 Hz) and
``study_b.png`` (preset K1 lift-off run, pole map, the 3D scene mid-run).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.support import browser as B  # noqa: E402

HIDE_NOTICES = ".mantine-Notifications-root { display: none !important; }"


def settle(page, worker) -> None:
    worker.wait_idle(120)
    page.wait_for_timeout(1200)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "screenshots"), help="output folder")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from playwright.sync_api import sync_playwright

    with B.running_dashboard() as dash, sync_playwright() as pw:
        browser = B.launch(pw)
        page = B.open_dashboard(browser, f"http://127.0.0.1:{dash.port}")
        page.add_style_tag(content=HIDE_NOTICES)
        session = next(iter(dash.sessions.values()))
        lift = session.lift

        # Study A: pin the default curve, then lower kp (the paper's figures are such families)
        settle(page, lift.curve.worker)
        lift.curve.pin_curve("Pin curve")
        lift.controls.set_values(kp=float(lift.controls.kp.value) - 500.0)
        settle(page, lift.curve.worker)
        lift.selection.f_pick.value = 1.0
        session.animator.time.value = 0.25 * session.animator.time.max
        page.wait_for_timeout(1500)
        page.screenshot(path=str(out / "study_a.png"))

        # Study B: preset K1, the scene stopped mid-run so the beam is bent
        page.get_by_role("button", name="B - Guideway").click()
        gw = session.guideway
        gw.apply_preset("K1")
        settle(page, gw.sim_worker)
        session.animator.exaggeration.value = 200.0  # makes the beam's first-mode bending visible
        session.animator.time.value = 0.37
        page.mouse.move(760, 700)  # no tooltip in the picture
        page.wait_for_timeout(1500)
        page.screenshot(path=str(out / "study_b.png"))
        browser.close()
    for name in ("study_a.png", "study_b.png"):
        print(out / name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
