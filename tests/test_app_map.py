"""The "Design map" view without a browser: a map started from Python fills the heatmap with exactly the
cells computed one by one, failed cells show their status, a cell opens in its panel, a new map cancels the
running one."""

from __future__ import annotations

import types

import numpy as np
import pytest

from app.panels.lift import LiftPanel
from app.panels.map import STUDY_A, STUDY_B, MapCluster, MapPanel, colour, heatmap_svg
from maglev.figures import number
from maglev.maps import make_spec, serial_map
from maglev.status import Status
from tests.support.browser import wait_until


@pytest.fixture(scope="module")
def cluster():
    c = MapCluster(workers=2)
    yield c
    c.close()


class FakeGuideway:
    """Study B's panel as the map view reads it: parameters, gains, scenario, current, duration."""

    def __init__(self):
        from maglev.models.guideway import GuidewayParams
        from maglev.studies.guideway import resolve_gain

        self.K = np.array(resolve_gain("K"), dtype=float)
        self.scenario, self.current, self.t_end = (types.SimpleNamespace(value=v) for v in ("liftoff", "ideal", 0.5))
        self._params = GuidewayParams()
        self.gains_set = []

    def params(self):
        return self._params

    def set_gains(self, K, source=""):
        self.gains_set.append(np.array(K))


@pytest.fixture
def view(server, cluster):
    gui = server.gui
    lift = LiftPanel(gui, gui.add_folder("plots A"))
    session = types.SimpleNamespace(lift=lift, guideway=FakeGuideway(), coupled=None, opened=[])
    session.open = session.opened.append
    v = MapPanel(gui, gui.add_folder("plots map"), session, cluster=cluster)
    yield v
    v.close()
    v.folder.remove()
    lift.close()


def _cheap_lift(view):
    view.session.lift.controls.set_values(A0=5000.0)
    view.session.lift.controls.harmonics.value = 3
    view.session.lift.controls.frange.value = (0.5, 5.0)


def test_a_3x2_lift_map_equals_the_serial_cells_and_opens_a_cell(view):
    _cheap_lift(view)
    view.x_spec.value, view.y_spec.value = "1000:3000:3", "40,70"
    job = view.request()
    assert job is not None and job.wait(300).status == Status.COMPLETE
    # the finished state is drawn by the view itself once the last cell is in (no progress call follows it)
    assert wait_until(lambda: "finished" in view.info.content, timeout=20), view.info.content
    assert "6 of 6 cells" in view.info.content and not view.progress.visible and view.figure.visible
    params, settings = view.base()
    ref = serial_map(make_spec("lift", ["kp=1000:3000:3", "kd=40,70"], params=params, settings=settings,
                               metrics=list(job.spec.metrics)))
    xs, ys, values, status = view.heatmap_data()
    assert values.shape == (3, 2)
    np.testing.assert_array_equal(xs, [1000.0, 2000.0, 3000.0])
    np.testing.assert_array_equal(values, ref["amp1_s"])
    np.testing.assert_array_equal(status, ref["status"])
    # values in mm (the unit a user thinks in), each cell's value and status on hover, no exponent ticks
    svg = view.heatmap.content
    assert "<svg" in svg and "amp1_s [mm]" in svg and "kd [A·s/m]" in svg and "e+0" not in svg
    assert f"amp1_s = {number(ref['amp1_s'][2, 1] * 1e3, 4)} mm (complete)" in svg
    assert "kp = 3000 A/m, kd = 70 A·s/m" in svg
    name, data = view.figure_bytes("svg")
    assert name == "map_lift_amp1_s.svg" and b"amp1_s [mm]" in data
    view.pick_x.value, view.pick_y.value = 2, 1
    assert view.open_cell() == {"kp": 3000.0, "kd": 70.0}
    assert view.session.opened == [STUDY_A]
    c = view.session.lift.controls
    assert float(c.kp.value) == 3000.0 and float(c.kd.value) == 70.0


def test_a_failed_cell_shows_its_status(view):
    view.study.value = STUDY_B
    view._study_changed()
    view.x_name.value, view.y_name.value = "f3", "f1"
    view.x_spec.value, view.y_spec.value = "-6000,0", f"{view.session.guideway.K[0]:g}"
    view.metric.value = "stability_margin"
    job = view.request()
    assert job.wait(300) is not None
    view.redraw()
    ref = serial_map(job.spec)
    xs, ys, values, status = view.heatmap_data()
    np.testing.assert_array_equal(status, ref["status"])
    np.testing.assert_array_equal(values, ref["stability_margin"])
    assert Status.UNSTABLE.value in status
    assert "unstable" in view.table.content and "url(#hatch)" in view.heatmap.content
    view.open_cell()
    assert view.session.opened == [STUDY_B] and len(view.session.guideway.gains_set) == 1


def test_a_new_map_cancels_the_running_one(view):
    _cheap_lift(view)
    view.x_spec.value, view.y_spec.value = "700:7000:10", "10:80:8"
    first = view.request()
    view.x_spec.value, view.y_spec.value = "1000,2000", "40"
    second = view.request()
    assert first.wait(300).status == Status.CANCELLED
    assert second.wait(300).status == Status.COMPLETE and view.job is second


def test_bad_axes_are_a_message_not_a_map(view):
    before = view.job
    view.x_spec.value = "1,x"
    assert view.request() is None and view.job is before


def test_colour_bar_and_svg():
    assert colour(0) == "#440154" and colour(1) == "#fde725"
    svg = heatmap_svg([1850.0, 30000.0], [3.0], np.array([[1.0], [np.nan]]), np.array([["complete"], ["failed"]]),
                      ("kp", "kd", "amp1_s"), ("A/m", "A·s/m", "mm"))
    assert svg.count('class="cell"') == 2 and "failed" in svg and "url(#hatch)" in svg
    assert ">10000<" in svg and ">30000<" in svg and "e+0" not in svg  # plain, rounded ticks
    assert ">1850<" not in svg
    assert 'font-size="14"' in svg and "amp1_s [mm]" in svg  # readable text, the colour bar labelled


def test_map_axes_and_colour_bar_have_rounded_ticks_where_the_values_are():
    from app.panels.map_svg import grid_ticks

    xs = np.linspace(700.0, 7000.0, 12)  # cells at 700, 1272.7, 1845.5, ...
    ticks = grid_ticks(xs)
    assert [t for _, t in ticks] == ["2000", "4000", "6000"]
    for pos, text in ticks:  # each tick sits where its value lies between the cells' centres
        assert np.interp(pos, np.arange(xs.size), xs) == pytest.approx(float(text))
    logs = grid_ticks(np.geomspace(100.0, 10000.0, 9))
    assert [t for _, t in logs] == ["100", "1000", "10000"] and [p for p, _ in logs] == pytest.approx([0, 4, 8])
    values = np.linspace(0.0999, 3.59, 6).reshape(3, 2)
    svg = heatmap_svg([1.0, 2.0, 3.0], [1.0, 2.0], values, np.full((3, 2), "complete"), ("kp", "kd", "amp1_s"))
    for unrounded in (">3.59<", ">2.72<", ">0.0999<"):
        assert unrounded not in svg
    assert ">1<" in svg and ">2<" in svg and ">3<" in svg  # the colour bar's 1-2-5 ticks


@pytest.mark.slow
def test_the_maps_boundaries_are_traced_and_drawn_over_it(view):
    """A (kp, kd) map of Study A spanning the equilibrium's boundary (kp = I0/delta0 ~ 519 A/m): "Trace
    boundaries" traces it by continuation in the map's plane and draws it over the heatmap, between the
    unstable cells (kp 300) and the stable ones (kp 900)."""
    _cheap_lift(view)
    view.x_spec.value, view.y_spec.value = "300,900", "20,60"
    job = view.request()
    assert job is not None and job.wait(300) is not None
    b = view.trace_boundaries()
    assert b is not None and b["param"] == "kp" and b["vary"] == "kd"
    (eq,) = [c for c in b["curves"] if c["kind"] == "equilibrium"]
    assert all(300.0 < p["kp"] < 900.0 for p in eq["points"])
    svg = view.heatmap.content
    assert svg.count('class="boundary"') == len(b["curves"])
    line = svg.split('class="boundary" points="')[1].split('"')[0]
    xs = [float(pt.split(",")[0]) for pt in line.split()]
    from app.panels.map_svg import LEFT, RIGHT, WIDTH

    cw = (WIDTH - LEFT - RIGHT) / 2
    assert all(LEFT + 0.5 * cw < x < LEFT + 1.5 * cw for x in xs)  # between the two cells' centres
