"""The Study C lesson: the beam and car resonances interacting (no browser)."""

from __future__ import annotations

import numpy as np
import pytest

from app.panels.coupled import CoupledPanel
from app.panels.lessons import LESSONS, LessonsPanel
from maglev.models.coupled import CoupledParams
from maglev.status import Status
from maglev.studies import coupled as cstudy

TITLE = "the beam and car resonances interacting"



def _peaks(f: np.ndarray, a: np.ndarray) -> list[tuple[float, float]]:
    """Local maxima ``(f, a)`` of a sampled curve."""
    k = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] > a[2:])) + 1
    return [(float(f[j]), float(a[j])) for j in k]


def test_the_coupled_lesson_opens_study_c_and_shows_both_resonances(server):
    gui = server.gui
    coupled = CoupledPanel(gui, gui.add_folder("C plots"))
    opened = []
    lessons = LessonsPanel(gui, lift=None, guideway=None, duffing=None, coupled=coupled, open_study=opened.append)
    try:
        lesson = next(lesson for lesson in LESSONS if lesson.title == TITLE)
        lessons.open(lesson)
        assert coupled.curve_worker.wait_idle(300)
        assert opened == ["C"]
        assert str(coupled.controller.value) == "pd" and float(coupled.A0.value) == 5000.0
        assert tuple(float(v) for v in coupled.f_range.value) == (0.5, 3.0)
        res = coupled.result
        p = CoupledParams(A0=5000.0, kp=2000.0, kd=40.0, C_L=0.0)
        assert res.request.params == p.replace(n_spans=res.request.params.n_spans)
        c = res.curve
        assert c.status is Status.COMPLETE
        # independent: the linear modes (eigenvalues of the linearised loop) the caption names
        modes = cstudy.linear_modes(p)
        f_car = next(f for f, lab in zip(modes.frequencies_hz, modes.labels, strict=True) if lab == "z_c")
        f_beam = next(f for f, lab in zip(modes.frequencies_hz, modes.labels, strict=True) if lab == "z_g")
        assert f_car == pytest.approx(1.0, abs=0.05) and f_beam == pytest.approx(1.35, abs=0.05)
        f = np.asarray(c.values, float)
        amp = np.asarray(c.amplitude1, float)
        car, beam = _peaks(f, amp[:, 0]), _peaks(f, amp[:, 3])
        # both resonances show in the car body's and the beam's curves (the interaction)
        for peaks in (car, beam):
            assert any(abs(fp - f_car) < 0.08 for fp, _ in peaks) and any(abs(fp - f_beam) < 0.08 for fp, _ in peaks)
        # the caption's numbers: car body largest near 1.0 Hz (about 90 mm), beam largest near 1.34 Hz (about 10 mm)
        fc, ac = max(car, key=lambda q: q[1])
        fb, ab = max(beam, key=lambda q: q[1])
        assert fc == pytest.approx(f_car, abs=0.05) and ac == pytest.approx(0.090, rel=0.15)
        assert fb == pytest.approx(f_beam, abs=0.05) and ab == pytest.approx(0.010, rel=0.15)
        gap = np.asarray(c.gap_amplitude1, float)
        assert abs(f[np.argmax(gap)] - f_car) < 0.08 and gap.max() < 0.6e-3
        assert "(opened)" in lessons.caption.content
    finally:
        coupled.close()
        coupled.folder.remove()
