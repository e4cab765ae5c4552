"""Teaching features of the dashboard, Python side: lessons, state files, Study B's designed gains.

A real viser server (no browser): setting handle values runs the callbacks,
the panels compute on their workers and ``wait_idle`` waits. Numbers are
checked against the library called directly.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from app.panels.duffing import DuffingPanel
from app.panels.guideway import GAINS, GuidewayPanel
from app.panels.lessons import LESSONS, LIFT_BASE, LessonsPanel
from app.panels.lift import LiftPanel
from app.panels.state import parse, to_toml
from maglev.errors import ParameterError
from maglev.models.guideway import PRESETS, GuidewayParams
from maglev.models.lift import LiftParams
from maglev.parameters import load_parameter_file, with_overrides
from maglev.status import Status
from maglev.studies import guideway as gstudy
from maglev.studies import lift as lstudy


@pytest.fixture
def panels(server):
    gui = server.gui
    lift = LiftPanel(gui, gui.add_folder("A plots"))
    guideway = GuidewayPanel(gui, gui.add_folder("B plots"))
    duffing = DuffingPanel(gui, gui.add_folder("D plots"))
    opened = []
    lessons = LessonsPanel(gui, lift=lift, guideway=guideway, duffing=duffing, open_study=opened.append)
    lift.request_curve()
    guideway.request_simulation()
    assert lift.curve.worker.wait_idle(60) and guideway.sim_worker.wait_idle(60)
    yield lift, guideway, duffing, lessons, opened
    for p in (lift, guideway, duffing):
        p.close()
        p.folder.remove()


def _lesson(title: str):
    return next(lesson for lesson in LESSONS if lesson.title == title)


def test_every_lesson_has_a_caption_of_two_to_four_sentences():
    assert len(LESSONS) >= 7 and len({lesson.title for lesson in LESSONS}) == len(LESSONS)
    for lesson in LESSONS:
        n = lesson.caption.count(". ") + lesson.caption.endswith(".")
        assert 2 <= n <= 4, (lesson.title, n)
        assert lesson.study in ("A", "B", "C", "ride", "duffing", "vehicle")


def test_the_kp_lesson_sets_every_slider_and_pins_labelled_curves(panels):
    lift, _g, _d, lessons, opened = panels
    lift.controls.kd.value = 90.0  # the lesson must not inherit this
    assert lift.curve.worker.wait_idle(60)
    lesson = _lesson("kp family at 5 kN")
    lessons.open(lesson)
    assert lift.curve.worker.wait_idle(60) and lift.curve.family_worker.wait_idle(180)
    assert opened[-1] == "A"
    values = {**LIFT_BASE, **lesson.sliders}
    assert {n: getattr(lift.controls, n).value for n in values} == values
    pins = lift.curve.state.pins
    assert [p.label for p in pins] == [f"kp = {v:g}" for v in lesson.family[1]]
    # each pin is the library's curve for that kp at the lesson's other values
    direct = lstudy.frequency_response(LiftParams().replace(**{**values, "kp": 700.0}), 0.2, 30.0)
    np.testing.assert_allclose(pins[0].curve.amplitude1, direct.amplitude1, rtol=1e-9, atol=1e-12)
    legend = lift.curve.amp_plot.legend.content
    assert all(p.label in legend for p in pins) and len({p.color for p in pins}) == len(pins)
    assert "(opened)" in lessons.caption.content


def test_the_pole_zero_lesson_runs_the_designed_gain_not_a_clipped_one(panels):
    _l, guideway, _d, lessons, opened = panels
    lessons.open(_lesson("pole-zero cancellation"))
    assert guideway.sim_worker.wait_idle(60) and guideway.compare_worker.wait_idle(60)
    assert opened[-1] == "B"
    design = gstudy.cancel_zeros(GuidewayParams(), PRESETS["K3"])
    np.testing.assert_allclose(guideway.K, np.round(design.K, 1))
    assert guideway.K[0] == pytest.approx(12753.3) and guideway.gains["f1"].max >= guideway.K[0]
    np.testing.assert_allclose(guideway.result.request.K, guideway.K)  # the run uses what the sliders show
    assert "widened for f1" in guideway.gain_info.content
    assert [label for label, _c, _s in guideway.state.compare] == ["K3"]
    labels = [s["label"] for s in guideway.gap_plot.last.series[1:]]
    assert "K3" in labels


def test_lqr_with_a_small_R_widens_the_slider_and_R_le_0_is_refused(panels):
    _l, guideway, *_ = panels
    guideway.r.value = 1e-4
    guideway.design_lqr()
    assert guideway.sim_worker.wait_idle(60)
    direct = gstudy.lqr_design(GuidewayParams(), np.diag([1e5, 1.0, 1e5, 1.0]), 1e-4)
    np.testing.assert_allclose(guideway.K, np.round(direct.K, 1))
    assert guideway.K[2] < gstudy.GAIN_RANGES["f3"][0]  # outside the usual range: widened, not clipped
    before = guideway.K.copy()
    for r in (-1.0, 0.0):
        guideway.r.value = r
        guideway.design_lqr()
        assert "refused" in guideway.lqr_info.content and "maglev-error" in guideway.lqr_info.content
        np.testing.assert_array_equal(guideway.K, before)
    guideway.r.value = 1e-2
    guideway.q4.value = -1.0  # an indefinite Q
    guideway.design_lqr()
    assert "refused" in guideway.lqr_info.content
    np.testing.assert_array_equal(guideway.K, before)


@pytest.mark.parametrize("scenario", ["step", "disturbance"])
def test_the_cli_scenarios_run_in_the_panel(panels, scenario):
    _l, guideway, *_ = panels
    guideway.scenario.value = scenario
    assert guideway.sim_worker.wait_idle(60)
    res = guideway.result
    assert res.request.scenario == scenario
    direct = gstudy.simulate(GuidewayParams(), guideway.K, scenario=scenario, t_end=float(guideway.t_end.value))
    np.testing.assert_allclose(res.sim.gap, direct.gap, rtol=1e-9, atol=1e-12)
    assert res.status is direct.status


def test_gain_labels_carry_units():
    for name in GAINS:
        assert gstudy.GAIN_UNITS[name].replace("*", "·") in f"{name} [{gstudy.GAIN_UNITS[name].replace('*', '·')}]"


def test_state_file_round_trip_gives_the_same_curve(panels, tmp_path):
    lift, *_ = panels
    lift.controls.set_values(kp=3000.0, kd=55.0, C_L=0.4, A0=7000.0)
    assert lift.curve.worker.wait_idle(60)
    text = to_toml(lift.state_file())
    first = lift.curve.result.curve
    lift.controls.set_values(kp=1000.0)
    assert lift.curve.worker.wait_idle(60)
    lift.apply_state(parse(text))
    assert lift.curve.worker.wait_idle(60)
    np.testing.assert_allclose(lift.curve.result.curve.amplitude1, first.amplitude1, rtol=1e-12)
    # the same file is a valid --params file for the CLI
    path = tmp_path / "state.toml"
    path.write_text(text)
    p = with_overrides(LiftParams(), load_parameter_file(path))
    assert (p.kp, p.kd, p.C_L, p.A0) == (3000.0, 55.0, 0.4, 7000.0)


def test_guideway_state_round_trip_keeps_gains_and_scenario(panels):
    _l, guideway, *_ = panels
    guideway.apply_preset("K2")
    guideway.scenario.value = "step"
    assert guideway.sim_worker.wait_idle(60)
    st = parse(to_toml(guideway.state_file()))
    assert st.study == "B" and st.settings["scenario"] == "step"
    guideway.apply_preset("K")
    guideway.scenario.value = "liftoff"
    assert guideway.sim_worker.wait_idle(60)
    guideway.apply_state(st)
    assert guideway.sim_worker.wait_idle(60)
    np.testing.assert_allclose(guideway.K, np.round(PRESETS["K2"], 1))
    assert guideway.result.request.scenario == "step"


def test_a_bad_state_file_is_a_parameter_error():
    with pytest.raises(ParameterError):
        parse("kp = -5\n")
    with pytest.raises(ParameterError):
        parse("nonsense = 1\n")
    with pytest.raises(ParameterError):
        parse("kp = [\n")


def test_duffing_lesson_sweeps_up_and_down_and_jumps(panels):
    _l, _g, duffing, lessons, opened = panels
    lessons.open(_lesson("the jump at a softening fold"))
    assert duffing.worker.wait_idle(60) and duffing.sweep_worker.wait_idle(300)
    assert opened[-1] == "duffing"
    assert duffing.curve.status is Status.COMPLETE and len(duffing.curve.folds) == 2
    up, down = duffing.sweeps
    assert up.status is Status.COMPLETE and down.status is Status.COMPLETE
    # between the folds the two sweeps sit on different branches: hysteresis
    lo, hi = sorted(f.value for f in duffing.curve.folds)
    inside = (up.omega > lo + 0.03) & (up.omega < hi - 0.03)
    assert inside.any()
    a_down = np.interp(up.omega[inside], np.sort(down.omega), down.amplitude1[np.argsort(down.omega)])
    assert np.all(np.abs(up.amplitude1[inside] - a_down) > 0.2 * up.amplitude1[inside])


@pytest.mark.parametrize("preset", ["K", "K3"])
def test_the_pole_map_keeps_every_pole_and_zero_inside_its_axes(panels, preset):
    _l, guideway, *_ = panels
    guideway.apply_preset(preset)
    assert guideway.sim_worker.wait_idle(60)
    pd = guideway.pole_plot.last
    res = guideway.last_loop
    pts = np.concatenate([res.loop.poles, res.loop.zeros, res.open_poles])
    (x0, x1), (y0, y1) = pd.x_range, pd.y_range
    margin_x, margin_y = 0.02 * (x1 - x0), 0.02 * (y1 - y0)  # a marker's radius
    assert np.all((pts.real > x0 + margin_x) & (pts.real < x1 - margin_x))
    assert np.all((pts.imag > y0 + margin_y) & (pts.imag < y1 - margin_y))


def test_a_typed_value_beyond_a_slider_widens_it(panels):
    lift, *_ = panels
    lift.controls.kp.value = 9500.0
    assert lift.curve.worker.wait_idle(60)
    assert lift.controls.kp.max == 9500.0 and lift.curve.result.request.params.kp == 9500.0


def test_dashboard_params_with_a_bad_file_exits_2_in_one_line(tmp_path, capsys):
    from maglev.cli import main as cli_main

    bad = tmp_path / "bad.toml"
    bad.write_text("kp = -5\n")
    assert cli_main(["dashboard", "--params", str(bad), "--port", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "kp" in err


def test_the_time_cursor_is_drawn_on_the_one_period_plot_without_changing_its_axes(panels):
    lift, *_ = panels
    assert lift.selection.pick_worker.wait_idle(60)
    base = lift.selection.trace_plot.last
    t = 0.3 / float(lift.selection.selected.f)
    lift.selection.show_time(t)
    pd = lift.selection.trace_plot.last
    assert (pd.x_range, pd.y_range) == (base.x_range, base.y_range)
    now = [k for k, s in enumerate(pd.series[1:]) if s["label"] == "now"]
    assert len(now) == 1
    x = pd.data[0][np.isfinite(pd.data[now[0] + 1])]
    np.testing.assert_allclose(x, t)
    lift.selection.show_time(None)
    assert all(s["label"] != "now" for s in lift.selection.trace_plot.last.series)


def test_no_orbit_at_the_picked_frequency_is_said_in_words(panels, monkeypatch):
    import app.panels.lift.selection as selection

    lift, *_ = panels
    monkeypatch.setattr(selection, "solve_at", lambda res, f, near: [])  # e.g. f inside the curve's gap
    lift.selection.f_pick.value = 0.77
    assert lift.selection.pick_worker.wait_idle(60)
    assert "No periodic orbit at exactly f = 0.77 Hz" in lift.selection.pick_info.content
    assert "nearest point" in lift.selection.pick_info.content


def test_each_panel_has_a_how_to_read_box_in_plain_words():
    from app.panels import help as help_text

    for word in ("alpha", "beta", "gamma", "pole"):
        assert word in help_text.GUIDEWAY
    for phrase in ("gap", "Current reverses", "unstable", "fold"):
        assert phrase in help_text.LIFT


def test_the_log_amplitude_axis_has_decades_in_mm(panels):
    """Decades equally spaced and labelled in mm (0.001 ... 1), the same curve: log10 of its values on a linear
    scale whose ticks sit at the decades (uPlot's own log scale draws the aligned data's NaN gaps as lines)."""
    lift, *_ = panels
    lift.controls.log_amp.value = True
    widget = lift.curve.amp_plot
    deadline = time.monotonic() + 20
    while "splits" not in widget.handle.axes[1] and time.monotonic() < deadline:
        time.sleep(0.02)  # the checkbox's callback may run on viser's pool
    axis, (lo, hi) = widget.handle.axes[1], widget.handle.scales["y"]["range"]
    assert axis["label"] == "amplitude [mm]"
    decades = {v: s for s, v in zip(axis["splits"], axis["values"], strict=True) if v}
    assert decades["0.01"] == pytest.approx(-2.0) and decades["0.1"] == pytest.approx(-1.0)
    assert lo == min(axis["splits"]) and hi == max(axis["splits"]) and lo % 1 == 0 and hi % 1 == 0
    curve = lift.curve.result.curve
    sent = widget.handle.data
    magnet = [k for k, s in enumerate(widget.handle.series[1:]) if s["label"].startswith("magnet s")]
    drawn = np.concatenate([sent[k + 1][np.isfinite(sent[k + 1])] for k in magnet])
    want = curve.amplitude1[:, 2] * 1e3  # mm
    for v in want:
        if v >= 10.0 ** lo:  # below the axis' last decade is of no interest
            assert np.min(np.abs(10.0 ** drawn - v)) < 1e-9 * v
    assert 10.0 ** hi >= want.max() and hi - lo <= 4
    lift.controls.log_amp.value = False
    # back on a linear axis: evenly spaced ticks over the linear range, no decades
    assert wait_scale(widget, lambda sc: sc["range"][0] == 0.0 and len(widget.handle.axes[1]["splits"]) >= 3
                      and np.ptp(np.diff(widget.handle.axes[1]["splits"])) < 1e-9 * sc["range"][1])


def wait_scale(widget, ok, timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while not ok(widget.handle.scales["y"]) and time.monotonic() < deadline:
        time.sleep(0.02)
    return ok(widget.handle.scales["y"])
