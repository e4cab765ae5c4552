"""Screenshots of the dashboard for the README, taken in headless Chromium.

    python scripts/screenshots.py [--out docs/screenshots]

Starts the dashboard on a free port, opens it, drives the client's session
(the same handles the GUI drives) and saves:

- ``study_a.png``: Study A's opening state (A0 = 5 kN) with the picked orbit at 1 Hz marked;
- ``lesson.png``: the lesson "kp family at 5 kN" (four labelled, coloured pins and its caption);
- ``paper_25kN.png``: the lesson "paper: A0 = 25 kN" (the bounded magnet; the contact orbits by shooting, marked);
- ``study_b.png``: the lesson "pole-zero cancellation" (K3 pinned against the cancelled design);
- ``closeup_3d.png``: the 3D scene full-screen, the camera close to the vehicle;
- ``travel_3d.png``: Study C's travel run (300 km/h over 10 spans) paused mid-run;
- ``design_map.png``: a finished design map (kp against kd, the magnet's amplitude in mm);
- ``boundaries.png``: Study A's fold boundary in the (f, A0) plane at kp 5000, kd 40 (where the jump is born);
- ``loop_analysis.png``: Study B's loop analysis (margins, Bode, Nyquist, root locus) beside its design.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.support import browser as B  # noqa: E402

HIDE_NOTICES = ".mantine-Notifications-root { display: none !important; }"
NAMES = ("study_a.png", "lesson.png", "paper_25kN.png", "study_b.png", "closeup_3d.png", "travel_3d.png",
         "design_map.png", "boundaries.png", "loop_analysis.png")


def settle(page, *workers) -> None:
    for w in workers:
        w.wait_idle(180)
    page.wait_for_timeout(1500)


def lesson(session, title: str):
    from app.panels.lessons import LESSONS

    session.lessons.menu.value = title
    session.lessons.open(next(les for les in LESSONS if les.title == title))


def shoot(page, session, out: Path) -> None:
    lift, gw = session.lift, session.guideway
    settle(page, lift.curve.worker, lift.selection.pick_worker)
    page.screenshot(path=str(out / "study_a.png"))

    lesson(session, "kp family at 5 kN")
    settle(page, lift.curve.worker, lift.curve.family_worker, lift.selection.pick_worker)
    page.screenshot(path=str(out / "lesson.png"))

    lesson(session, "pole-zero cancellation")
    settle(page, gw.sim_worker, gw.compare_worker)
    page.mouse.move(700, 700)  # no tooltip in the picture
    page.wait_for_timeout(800)
    page.screenshot(path=str(out / "study_b.png"))

    session.open(session.active)  # the scene of the active study
    session.full_3d.value = True
    cam = session.client.camera
    from maglev import geometry as geo

    cam.position = (geo.SPAN / 2 + 4.0, -9.0, 2.5)
    cam.look_at = (geo.SPAN / 2, 0.0, 0.3)
    page.wait_for_timeout(2500)
    page.screenshot(path=str(out / "closeup_3d.png"))
    session.full_3d.value = False
    travel(page, session, out)
    design_map(page, session, out)
    boundaries(page, session, out)
    loop_analysis(page, session, out)
    lesson(session, "paper: A0 = 25 kN")  # last: a design map takes the Study A sliders it sets (bounded, 25 kN)
    settle(page, lift.curve.worker, lift.selection.pick_worker)
    page.screenshot(path=str(out / "paper_25kN.png"))


def travel(page, session, out: Path) -> None:
    """Study C's travel run paused at 45 % of the way (mid-span), from the front left: the guideway moves."""
    session.open("C - Coupled")
    c = session.coupled
    settle(page, c.curve_worker)
    c.speed.value, c.n_spans.value = 300.0, 10
    c.request_travel()
    settle(page, c.travel_worker)
    anim = session.animator
    track = anim.track()
    anim.set_camera("opening")
    anim.seek(float(track.t[0]) + 0.45 * track.duration)  # mid-span: the span bends under it
    page.wait_for_timeout(3000)
    page.screenshot(path=str(out / "travel_3d.png"))


def design_map(page, session, out: Path) -> None:
    """The default Study A map (kp 700:7000:12 against kd 10:80:8), finished."""
    session.open("Design map")
    session.animator.set_camera("opening")
    view = session.panels["Design map"]
    job = view.request()
    job.wait(600)
    page.wait_for_timeout(2500)  # the finished state and the heatmap reach the browser
    page.mouse.move(700, 700)
    page.screenshot(path=str(out / "design_map.png"))


def expand(page, folder: str) -> None:
    """Open a folder of the page by its title (no-op when it is open) and bring it into view."""
    title = page.get_by_text(folder, exact=True).first
    title.scroll_into_view_if_needed()
    title.click()
    page.wait_for_timeout(800)


def boundaries(page, session, out: Path) -> None:
    """The fold curve in (f, A0) at kp 5000, kd 40: the lowest A0 with folds, marked."""
    session.open("A - Lift")
    lift = session.lift
    lift.controls.kp.value, lift.controls.kd.value = 5000.0, 40.0
    settle(page, lift.curve.worker, lift.selection.pick_worker)
    b = lift.boundaries
    b.kind.value, b.p1.value, b.p2.value = "fold", "f", "A0"
    b.range1.value, b.range2.value = (0.6, 1.4), (15_000.0, 32_000.0)
    b.request()
    settle(page, b.worker)
    page.get_by_text("Stability boundaries (P1, P2)", exact=True).first.scroll_into_view_if_needed()
    page.mouse.move(700, 700)
    page.wait_for_timeout(1200)
    page.screenshot(path=str(out / "boundaries.png"))


def loop_analysis(page, session, out: Path) -> None:
    """Study B's loop analysis next to its controller, the folder opened in both panels."""
    session.open("B - Guideway")
    gw = session.guideway
    settle(page, gw.sim_worker, gw.loop.worker)
    for _ in range(2):  # the control folder and the charts' folder share the title
        for title in page.get_by_text("Loop analysis", exact=True).all():
            if title.is_visible():
                title.click()
                page.wait_for_timeout(400)
        if page.locator(".uplot .u-title", has_text="Root locus").filter(visible=True).count():
            break
    page.get_by_text("Root locus", exact=False).first.scroll_into_view_if_needed()
    page.mouse.move(700, 700)
    page.wait_for_timeout(1500)
    page.screenshot(path=str(out / "loop_analysis.png"))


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
        shoot(page, next(iter(dash.sessions.values())), out)
        browser.close()
    for name in NAMES:
        print(out / name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
