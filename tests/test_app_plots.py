"""app.plots: layer merging for uPlot, runs, stems, pole maps (pure functions)."""

from __future__ import annotations

import numpy as np
import pytest

from app import plots as P


def _points_of(pd: P.PlotData, k: int) -> tuple[np.ndarray, np.ndarray]:
    x = pd.data[0]
    y = pd.data[k + 1]
    m = np.isfinite(y)
    return x[m], y[m]


def test_compose_sorts_x_and_keeps_every_point_of_every_layer():
    rng = np.random.default_rng(1)
    a = P.Layer(np.linspace(0, 10, 37), rng.normal(size=37), color=P.BLUE)
    b = P.Layer(np.linspace(2, 7, 11), rng.normal(size=11), color=P.RED)
    pd = P.compose([a, b])
    x = pd.data[0]
    assert np.all(np.diff(x) >= 0), "uPlot's aligned mode needs ascending x"
    assert len(pd.series) == len(pd.data) == 3
    for k, layer in enumerate((a, b)):
        xs, ys = _points_of(pd, k)
        # the layer keeps its points and every value lies on its segments
        assert np.all(np.isin(layer.x, xs))
        np.testing.assert_allclose(ys, np.interp(xs, layer.x, layer.y), rtol=0, atol=1e-12)


def test_x_window_is_strictly_wider_than_the_data():
    pd = P.compose([P.Layer([1.0, 2.0, 3.0], [0.0, 1.0, 0.0])], x_range=(1.0, 3.0))
    lo, hi = pd.x_range
    assert lo < 1.0 and hi > 3.0
    assert hi - lo == pytest.approx(2.0, rel=1e-5)


def test_y_range_pads_and_includes_zero_when_asked():
    pd = P.compose([P.Layer([0, 1], [2.0, 4.0])])
    lo, hi = pd.y_range
    assert lo < 2.0 and hi > 4.0
    pd0 = P.compose([P.Layer([0, 1], [2.0, 4.0])], include_zero=True)
    assert pd0.y_range[0] == 0.0 < 4.0 < pd0.y_range[1]  # non-negative data: the axis starts at 0
    neg = P.compose([P.Layer([0, 1], [-3.0, 1.0])])
    lo, hi = neg.y_range
    assert lo < -3.0 and hi > 1.0
    # the bounds are multiples of a 1-2-5 step, so small data changes keep the range
    step = P.nice_step(hi - lo)
    assert lo / step == pytest.approx(round(lo / step)) and hi / step == pytest.approx(round(hi / step))
    assert P.compose([P.Layer([0, 1], [-3.01, 1.0])]).y_range == neg.y_range


def test_empty_compose_still_gives_valid_uplot_data():
    pd = P.compose([])
    assert len(pd.data) == 2 and pd.data[0].size == 1
    assert pd.y_range == (0.0, 1.0)


def test_folded_curve_is_split_into_monotone_pieces_that_cover_it():
    # a curve that goes right, turns back (fold), then goes right again
    x = np.concatenate([np.linspace(0, 2, 21), np.linspace(2, 1, 11)[1:], np.linspace(1, 3, 21)[1:]])
    y = np.arange(x.size, dtype=float)
    pieces = P.monotone_pieces(P.Layer(x, y))
    assert len(pieces) == 3
    for p in pieces:
        assert np.all(np.diff(p.x) >= 0)
    # every original point is in some piece with its own y
    got = {(float(a), float(b)) for p in pieces for a, b in zip(p.x, p.y, strict=True)}
    assert {(float(a), float(b)) for a, b in zip(x, y, strict=True)} <= got


def test_bridge_fills_a_series_gaps_on_its_own_segments_and_nothing_outside():
    x = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0])
    y = np.array([np.nan, 1.0, np.nan, np.nan, 3.0, 5.0, np.nan])
    b = P.bridge(x, y)
    assert np.isnan(b[0]) and np.isnan(b[-1])  # outside the series' extent: still no value
    np.testing.assert_allclose(b[1:6], np.interp(x[1:6], [0.5, 2.0, 3.0], [1.0, 3.0, 5.0]))
    # on a log axis the segments are straight in log10 x
    xl = np.array([1.0, 10.0, 100.0])
    np.testing.assert_allclose(P.bridge(xl, np.array([0.0, np.nan, 4.0]), log_x=True), [0.0, 2.0, 4.0])


def test_compose_keeps_a_gap_in_a_layer_as_a_gap():
    x = np.arange(6.0)
    pd = P.compose([P.Layer(x, np.array([1.0, 2.0, np.nan, np.nan, 5.0, 6.0]), color=P.BLUE)])
    assert len(pd.series) == 3  # x, then one series per finite run
    for k, want in ((0, [0.0, 1.0]), (1, [4.0, 5.0])):
        xs, _ = _points_of(pd, k)
        np.testing.assert_array_equal(xs, want)


def test_runs_share_boundary_points():
    mask = np.array([True, True, False, False, True])
    r = P.runs(mask)
    assert r == [(0, 3, True), (2, 5, False), (4, 5, True)]


def test_branch_layers_style_unstable_runs_dashed_red():
    x = np.linspace(0, 1, 6)
    layers = P.branch_layers(x, x**2, np.array([1, 1, 0, 0, 1, 1], bool), color=P.BLUE)
    assert [lay.color for lay in layers] == [P.BLUE, P.RED, P.BLUE]
    assert layers[1].dash is not None and layers[0].dash is None


def test_pole_layers_put_right_half_plane_poles_in_the_unstable_layer():
    poles = np.array([-1 + 2j, -1 - 2j, 0.5, -3.0])
    zeros = np.array([-0.2 + 8j, -0.2 - 8j])
    layers = {lay.label: lay for lay in P.pole_layers(poles, zeros)}
    np.testing.assert_array_equal(layers["unstable poles"].x, [0.5])
    assert sorted(layers["poles"].x.tolist()) == [-3.0, -1.0, -1.0]
    assert layers["zeros"].hollow
    # the imaginary axis is drawn taller than every pole and zero
    assert layers["Re = 0"].y.max() > 8.0


def test_masked_layers_only_draw_stable_runs():
    x = np.arange(8.0)
    y = x * 2
    ok = np.array([1, 1, 0, 1, 1, 1, 0, 1], bool)
    layers = P.masked_layers(x, y, ok, color=P.BLUE, label="alpha")
    assert [lay.x.tolist() for lay in layers] == [[0, 1], [3, 4, 5], [7]]


class _Sol:
    """A hand-made periodic solution: s = a0 + c1 cos(wt) + s2 sin(2wt)."""

    def __init__(self):
        self.f = 2.0
        self.omega = 2 * np.pi * 2.0
        self.a0 = np.array([0.0, 0.0, -3e-4])
        self.cos = np.zeros((3, 3))
        self.sin = np.zeros((3, 3))
        self.cos[2, 0] = 2e-3
        self.sin[2, 1] = 5e-4

    @property
    def amplitude(self):
        return np.hypot(self.cos, self.sin)

    def displacement(self, t):
        t = np.asarray(t)
        k = np.arange(1, 4)[:, None]
        ph = self.omega * k * t[None, :]
        return self.a0[:, None] + self.cos @ np.cos(ph) + self.sin @ np.sin(ph)


def test_period_trace_and_spectrum_match_the_fourier_series():
    sol = _Sol()
    t, q = P.period_trace(sol, n=101)
    assert t[-1] == pytest.approx(0.5)
    np.testing.assert_allclose(q[2], -3e-4 + 2e-3 * np.cos(4 * np.pi * t) + 5e-4 * np.sin(8 * np.pi * t), atol=1e-15)
    # the spectrum recovered by an FFT of the sampled trace equals the one plotted
    t2 = np.linspace(0, 0.5, 64, endpoint=False)
    s = sol.displacement(t2)[2]
    fft = np.fft.rfft(s) / s.size
    k, amp = P.spectrum(sol, 2)
    np.testing.assert_allclose(amp, [abs(fft[0]), 2 * abs(fft[1]), 2 * abs(fft[2]), 2 * abs(fft[3])], atol=1e-12)
    assert k.tolist() == [0, 1, 2, 3]


class _Curve:
    def __init__(self, values, stable):
        self.values = np.asarray(values, float)
        self.stable = np.asarray(stable, dtype=object)


def test_nearest_point_prefers_a_stable_point_at_the_same_frequency():
    # a fold: f = 1.0 appears on an unstable (index 2) and a stable branch (index 4)
    c = _Curve([0.8, 0.95, 1.0, 0.97, 1.0, 1.2], [True, True, False, False, True, True])
    assert P.nearest_point(c, 1.0) == 4
    assert P.nearest_point(c, 0.79) == 0
    with pytest.raises(ValueError):
        P.nearest_point(_Curve([], []), 1.0)


def test_stem_layers_draw_one_vertical_stem_per_harmonic():
    layers = P.stem_layers(np.array([0.0, 1.0, 2.0]), np.array([0.1, 2.0, 0.3]))
    stems = [lay for lay in layers if not lay.markers]
    assert len(stems) == 3
    for k, lay in enumerate(stems):
        assert lay.x.tolist() == [k, k] and lay.y[0] == 0.0


def test_decimate_keeps_endpoints_and_every_buckets_extremes():
    t = np.linspace(0, 3, 3001)
    y = np.exp(-t) * np.cos(40 * t) + 1e-3 * np.sin(900 * t)
    tx, ty = P.decimate(t, y, 400)
    assert tx.size <= 400 and tx[0] == 0 and tx[-1] == 3
    assert np.all(np.diff(tx) > 0)
    np.testing.assert_array_equal(ty, y[np.searchsorted(t, tx)])  # only original samples
    assert ty.max() == y.max() and ty.min() == y.min()
    # short series pass through unchanged
    sx, sy = P.decimate(t[:10], y[:10], 400)
    np.testing.assert_array_equal(sx, t[:10])


def test_log_and_signed_log_axes_place_decades_and_keep_the_values():
    from app.panels.common import YAxis, decade_ticks, log_range

    pd = P.compose([P.Layer(np.linspace(0.2, 30, 40), np.geomspace(2.05, 0.0006, 40))])
    assert log_range(pd) == (0.001, 10.0)  # whole decades, four at most (0.0006 mm is below them)
    splits, values = decade_ticks((0.01, 1.0))
    assert values == ["0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1"]  # in the unit, never "1e-02"
    np.testing.assert_allclose(splits, np.log10([0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]))
    # signed log: offsets of +0.1 mm and -0.004 mm both far from zero, 0 in the middle, values recoverable
    y = np.array([0.1055, 0.01, 0.0, -0.0044])
    sym = YAxis.of("symlog", P.compose([P.Layer(np.arange(4.0), y)]))
    drawn = sym.transform(y)
    assert drawn[2] == 0 and drawn[0] > 2.5 and drawn[3] < -1.5
    np.testing.assert_allclose(np.sign(drawn) * sym.t * (10.0 ** np.abs(drawn) - 1), y, atol=1e-15)
    lo, hi = sym.range()
    assert lo < drawn.min() and hi > drawn.max()
    ticks, labels = sym.ticks()
    assert "0" in labels and "0.1" in labels and "-0.001" in labels and all("e" not in v for v in labels)


@pytest.mark.parametrize("lo, hi", [(-0.0004, 0.0001), (9.0, 16.0), (0.0, 2.2), (-1.6, 1.6), (0.0, 50000.0),
                                    (9.5, 10.5), (-1e-16, 3.0), (1.389, 60.0)])
def test_linear_ticks_are_three_to_six_rounded_multiples_of_one_step_inside_the_range(lo, hi):
    from app.axes import MAX_TICKS, MIN_TICKS, linear_ticks

    splits, labels = linear_ticks(lo, hi)
    assert MIN_TICKS <= len(splits) <= MAX_TICKS
    assert lo - 1e-9 <= min(splits) and max(splits) <= hi + 1e-9
    steps = np.diff(splits)
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)
    mantissa = steps[0] / 10.0 ** np.floor(np.log10(steps[0]))
    assert min(abs(mantissa - m) for m in (1.0, 2.0, 5.0)) < 1e-9
    assert all(not lab.startswith("-0") or float(lab) != 0 for lab in labels)  # never "-0"
    np.testing.assert_allclose([float(lab) for lab in labels], splits, atol=steps[0] * 1e-6)


@pytest.mark.parametrize("lo, hi, want", [(0.2, 30.0, ["0.5", "1", "5", "10"]), (0.5, 3.0, ["0.5", "1", "2"]),
                                          (1.389, 60.0, ["5", "10", "50"]), (0.001, 10.0, None)])
def test_log_ticks_label_at_least_three_values_a_log_axis_can_show(lo, hi, want):
    from app.axes import log_ticks

    splits, labels = log_ticks(lo, hi)
    labelled = [lab for lab in labels if lab]
    assert len(labelled) >= 3
    if want is not None:
        assert labelled == want
    assert all(lo <= s * (1 + 1e-9) and s <= hi * (1 + 1e-9) for s in splits)
    for s, lab in zip(splits, labels, strict=True):
        if lab:
            assert float(lab) == pytest.approx(s)
