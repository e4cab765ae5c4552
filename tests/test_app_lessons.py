"""Every lesson's caption against what its charts show (no browser; the browser twin is in tests/browser).

The lessons are opened one after the other in one set of panels, as a lecturer would click through them,
so a lesson also proves that nothing of the one before it stays on screen. Each claim
(:mod:`tests.browser.lesson_claims`) is checked on the data sent to the charts and their axes, the numbers
against the library called directly where the caption names them.
"""

from __future__ import annotations

import types

import numpy as np
import pytest

from app.panels.coupled import CoupledPanel
from app.panels.duffing import DuffingPanel
from app.panels.guideway import GuidewayPanel
from app.panels.lessons import LESSONS, LessonsPanel
from app.panels.lift import LiftPanel
from app.panels.ride import RidePanel
from app.panels.vehicle import VehiclePanel
from tests.browser.lesson_claims import CLAIMS, ChartView, settle


@pytest.fixture(scope="module")
def session(request):
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    gui = server.gui
    s = types.SimpleNamespace(opened=[])
    s.lift = LiftPanel(gui, gui.add_folder("A plots"))
    s.guideway = GuidewayPanel(gui, gui.add_folder("B plots"))
    s.duffing = DuffingPanel(gui, gui.add_folder("D plots"))
    s.coupled = CoupledPanel(gui, gui.add_folder("C plots"))
    s.ride = RidePanel(gui, gui.add_folder("Ride plots"))
    s.vehicle = VehiclePanel(gui, gui.add_folder("Whole car plots"))
    s.lessons = LessonsPanel(gui, lift=s.lift, guideway=s.guideway, duffing=s.duffing, coupled=s.coupled,
                             ride=s.ride, vehicle=s.vehicle, open_study=s.opened.append)
    s.lift.request_curve()
    s.guideway.request_simulation()
    yield s
    for p in (s.lift, s.guideway, s.duffing, s.coupled, s.ride, s.vehicle, s.lessons):
        p.close()
    server.stop()


def test_every_lesson_has_a_claim_check():
    assert set(CLAIMS) == {lesson.title for lesson in LESSONS}


@pytest.mark.parametrize("lesson", LESSONS, ids=[lesson.title for lesson in LESSONS])
def test_the_caption_is_what_the_charts_show(session, lesson):
    session.lessons.open(lesson)
    settle(session, lesson)
    assert session.opened[-1] == lesson.study
    CLAIMS[lesson.title](session, ChartView.of_widget)
    assert session.lessons.chart_folder.visible == (lesson.chart is not None)


def test_the_kd_lessons_numbers_are_the_librarys():
    from maglev.models.lift import LiftParams
    from maglev.studies import lift

    base = LiftParams().replace(kp=2000.0, C_L=1.6, A0=5000.0)
    at20 = []
    for kd in (10.0, 40.0, 70.0):
        c = lift.frequency_response(base.replace(kd=kd), 0.2, 30.0)
        at20.append(float(np.interp(20.0, c.values, c.amplitude1[:, 2])) * 1e6)
    np.testing.assert_allclose(at20, [4.4, 1.3, 0.85], rtol=0.1)  # um, the caption's "4.4, 1.3 and 0.8"


def test_the_margin_lessons_numbers_are_the_librarys():
    """The numbers the three loop-analysis captions name that their charts do not show."""
    from app.panels.lessons import margin_designs
    from maglev.models.guideway import PRESETS, GuidewayParams
    from maglev.models.lift import LiftParams
    from maglev.studies.guideway import loop as gl
    from maglev.studies.lift import loop as ll

    d = margin_designs(GuidewayParams())
    assert d["lqr"].phase_margin_deg == pytest.approx(63.5, abs=0.05)
    assert d["lqr"].gain_margin == {"upper": None, "lower": pytest.approx(0.39, abs=0.005)}
    assert d["placed"].phase_margin_deg == pytest.approx(23.5, abs=0.05)
    assert d["placed"].gain_margin["lower"] == pytest.approx(0.83, abs=0.005)
    k = [gl.margins(GuidewayParams(), PRESETS[n]) for n in ("K", "K1", "K2", "K3")]
    np.testing.assert_allclose([a.phase_margin_deg for a in k[::3]], (60.0, 70.6), atol=0.05)
    np.testing.assert_allclose([a.crossover_hz for a in k[::3]], (14.8, 32.1), atol=0.05)
    np.testing.assert_allclose([a.delay_margin_s * 1e3 for a in k[::3]], (11.3, 6.1), atol=0.05)
    assert all(a.gain_margin["upper"] is None for a in k)
    p = LiftParams(kp=2000.0)
    lowers = {ll.margins(p.replace(kd=kd)).gain_margin["lower"] for kd in (10.0, 40.0, 70.0)}
    assert max(lowers) - min(lowers) < 1e-9 and min(lowers) == pytest.approx(p.derived().kp_min / 2000.0)
    assert round(min(lowers), 2) == 0.26
