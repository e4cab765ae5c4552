"""End-to-end: the ride view in a real headless Chromium: its charts draw, a slider redraws the speed chart,
and the 3D scene shows the vehicle over the rough rail (its factor labelled)."""

from __future__ import annotations

import pytest

from tests.support import browser as B

pytestmark = [pytest.mark.browser, pytest.mark.slow]


def in_own_thread(fn):
    """Run ``fn`` on a fresh thread (playwright's sync API refuses a thread whose asyncio loop runs, as the
    browser tests' session-wide driver leaves the main thread) and re-raise what it raised."""
    import threading

    out = {}

    def target():
        try:
            fn()
        except BaseException as exc:  # noqa: BLE001 - re-raised on the test's thread
            out["error"] = exc

    t = threading.Thread(target=target, name="ride-browser-test")
    t.start()
    t.join(600)
    if "error" in out:
        raise out["error"]
    assert not t.is_alive(), "the browser test did not finish in 10 minutes"


def test_the_ride_view_draws_and_follows_its_slider():
    in_own_thread(_drive)


def _drive():
    from playwright.sync_api import sync_playwright

    with B.running_dashboard() as dash, sync_playwright() as pw:
        browser = B.launch(pw)
        try:
            page = B.open_dashboard(browser, f"http://127.0.0.1:{dash.port}")
            page.get_by_role("button", name="Ride quality").click()
            for title in ("Rail profile under the magnet", "Car-body vertical acceleration",
                          "Car-body acceleration PSD", "Wk-weighted acceleration against speed"):
                assert B.wait_for_plot(page, title, min_points=5, timeout=60)["visible"], title
            session = dash.sessions[max(dash.sessions)]
            assert session.ride.live_worker.wait_idle(30)
            before = B.plot(page, "Wk-weighted acceleration against speed")["checksum"]
            v = B.press_slider(page, "speed [km/h]", "ArrowRight", 2)
            B.wait_for_plot(page, "Wk-weighted acceleration against speed", differs_from=before, timeout=30)
            assert session.ride.live_worker.wait_idle(30)
            assert session.ride.live_result.request.v_kmh == v == 310.0
            assert page.get_by_text("not uncomfortable").first.is_visible()
            # the 3D scene: the ride track is the active one and the rough rail is drawn with its factor
            assert B.wait_until(lambda: session.animator.active == "ride" and session.scene.travel is not None,
                                timeout=20)
            assert B.wait_until(lambda: "rail roughness x" in session.scene.labels["beam"].text, timeout=20)
            png = page.screenshot()
            assert B.screenshot_not_blank(png) > 0.2
        finally:
            browser.close()
