"""What each lesson's caption claims, checked on what its charts show (shared by the Python and browser tests).

A claim is checked on a :class:`ChartView`: the data a chart draws and its y axis, either as the server sent
them (:meth:`ChartView.of_widget`) or as the browser's uPlot holds them (:meth:`ChartView.of_browser`).
Values come back in the chart's unit (mm, mm·s) whatever the axis (linear, log, signed log), and
:meth:`ChartView.frac` is a value's height on the axis (0 at the bottom, 1 at the top). "Visible" is stated
in pixels: a difference a claim rests on must be at least :data:`VISIBLE_PX` high on the chart (the
browser's plot height, or on the server an estimate from the chart's aspect ratio in the 340 px plot panel).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

VISIBLE_PX = 6.0  # px: the smallest difference a claim may rest on
SAME_PX = 3.0  # px: "on top of each other"


@dataclass
class ChartView:
    labels: list[str]
    data: list[np.ndarray]  # x, then each series as drawn (transformed on a log axis)
    y_range: tuple[float, float]  # the drawn y scale
    kind: str = "linear"  # linear, log, symlog
    t: float = 1.0  # symlog: the linear threshold
    height: float = 100.0  # px of the plot area

    def seen(self, d_frac: float) -> bool:
        """Whether a difference of ``d_frac`` of the axis is visible (at least VISIBLE_PX high)."""
        return d_frac * self.height >= VISIBLE_PX

    def same(self, d_frac: float) -> bool:
        return abs(d_frac) * self.height <= SAME_PX

    @classmethod
    def of_widget(cls, widget) -> ChartView:
        from app.panels.common import YAxis

        h = widget.handle
        t = YAxis.of("symlog", widget.last).t if widget.last is not None else 1.0
        height = 300.0 / h.aspect - 75.0  # about the browser's: a 340 px plot panel, axes and title off
        return cls([s["label"] for s in h.series[1:]], [np.asarray(d, dtype=float) for d in h.data],
                   tuple(h.scales["y"]["range"]), widget.y_scale, t, height)

    @classmethod
    def of_browser(cls, page, widget) -> ChartView:
        """The chart titled like ``widget`` as the browser holds it (its data and its y scale's min and max)."""
        js = """(title) => { for (const tp of Object.values((window.__viserTestpoints || {}).uplots || {})) {
          const u = tp.chart, t = u.root.querySelector('.u-title');
          if (t && t.textContent === title && u.root.offsetParent !== null)
            return {labels: u.series.slice(1).map(s => s.label), data: u.data.map(a => Array.from(a, v => v ?? NaN)),
                    min: u.scales.y.min, max: u.scales.y.max, height: u.bbox.height / devicePixelRatio};
          } return null; }"""
        got = page.evaluate(js, widget.handle.title)
        assert got is not None, f"no visible chart titled {widget.handle.title!r} in the browser"
        assert got["min"] is not None and got["max"] is not None, "the chart's y scale is not set yet"
        assert got["height"] >= 50, f"the chart {widget.handle.title!r} is only {got['height']} px high"
        assert len(got["data"]) == len(got["labels"]) + 1, "the chart is being rebuilt (series and data differ)"
        own = cls.of_widget(widget)
        return cls(got["labels"], [np.asarray(d, dtype=float) for d in got["data"]], (got["min"], got["max"]),
                   own.kind, own.t, float(got["height"]))

    def value(self, drawn: np.ndarray) -> np.ndarray:
        """A drawn (transformed) y back in the chart's unit."""
        d = np.asarray(drawn, dtype=float)
        if self.kind == "log":
            return 10.0 ** d
        if self.kind == "symlog":
            return np.sign(d) * self.t * (10.0 ** np.abs(d) - 1.0)
        return d

    def drawn(self, value: float) -> float:
        v = float(value)
        if self.kind == "log":
            return float(np.log10(v))
        if self.kind == "symlog":
            return float(np.sign(v) * np.log10(1.0 + abs(v) / self.t))
        return v

    def frac(self, value: float) -> float:
        lo, hi = self.y_range
        return (self.drawn(value) - lo) / (hi - lo)

    def series(self, prefix: str) -> tuple[np.ndarray, np.ndarray]:
        """Every point of the series labelled ``prefix`` or ``prefix ...`` (all pieces), sorted by x, in the unit."""
        xs, ys = [], []
        for lab, y in zip(self.labels, self.data[1:], strict=True):
            if str(lab) == prefix or str(lab).startswith(prefix + " "):
                ok = np.isfinite(y)
                xs.append(self.data[0][ok])
                ys.append(self.value(y[ok]))
        assert xs, f"no series {prefix!r} on the chart (series: {sorted(set(self.labels))})"
        x, y = np.concatenate(xs), np.concatenate(ys)
        order = np.argsort(x, kind="stable")
        return x[order], y[order]

    def at(self, prefix: str, x: float) -> float:
        xs, ys = self.series(prefix)
        return float(ys[np.argmin(np.abs(xs - x))])


View = Callable[[object], ChartView]


def _peak(view: ChartView, prefix: str) -> tuple[float, float]:
    x, y = view.series(prefix)
    i = int(np.argmax(y))
    return float(x[i]), float(y[i])


def kp_family(s, view: View) -> None:
    """Resonant amplitude from about 2 mm (kp = 700) to 0.1 mm (kp = 7000), peaks near 1 Hz, log axis."""
    amp = view(s.lift.curve.amp_plot)
    assert amp.kind == "log"
    peaks = [_peak(amp, f"kp = {kp}") for kp in (700, 2000, 4000, 7000)]
    assert 1.8 <= peaks[0][1] <= 2.3 and 0.08 <= peaks[-1][1] <= 0.13, peaks
    assert all(0.8 <= f <= 1.3 for f, _ in peaks), peaks
    heights = [amp.frac(a) for _, a in peaks]
    assert all(amp.seen(h1 - h2) for h1, h2 in zip(heights, heights[1:], strict=False)), heights


def kd_compromise(s, view: View) -> None:
    """kd hardly matters at the resonance (curves on top of each other), lowers the amplitude several times
    above it (4.4, 1.3, 0.8 um at 20 Hz); the offset barely changes (-0.030 to -0.031 mm)."""
    amp, off = view(s.lift.curve.amp_plot), view(s.lift.curve.offset_plot)
    at_res = [amp.frac(_peak(amp, f"kd = {kd}")[1]) for kd in (10, 40, 70)]
    assert amp.same(max(at_res) - min(at_res)), at_res
    at20 = [amp.at(f"kd = {kd}", 20.0) * 1e3 for kd in (10, 40, 70)]  # um
    for got, want in zip(at20, (4.4, 1.3, 0.8), strict=True):
        assert abs(got - want) <= 0.2 * want, at20
    h20 = [amp.frac(v / 1e3) for v in at20]
    assert h20[0] > h20[1] > h20[2] and amp.seen(h20[0] - h20[2]) and amp.seen((h20[0] - h20[1]) / 2), h20
    lows = [float(off.series(f"kd = {kd}")[1].min()) for kd in (10, 40, 70)]
    assert all(-0.0325 <= v <= -0.0295 for v in lows), lows


def offset_sign(s, view: View) -> None:
    """Positive offsets below kp = 1560 (up to +0.1 mm), negative above (about -0.004 mm), both visible."""
    off = view(s.lift.curve.offset_plot)
    zero = off.frac(0.0)
    for kp, sign in ((700, 1), (1200, 1), (2000, -1), (4000, -1)):
        _, y = off.series(f"kp = {kp}")
        extreme = float(y.max()) if sign > 0 else float(y.min())
        assert off.seen(sign * (off.frac(extreme) - zero) / 2), (kp, extreme, off.frac(extreme), zero)  # twice
    assert 0.09 <= float(off.series("kp = 700")[1].max()) <= 0.12
    for kp in (2000, 4000):
        assert -0.005 <= float(off.series(f"kp = {kp}")[1].min()) <= -0.0035


def cl_range(s, view: View) -> None:
    """Resonant amplitude 0.38 mm at C_L = -1.6 to 0.62 mm at +1.6, the offset deepening; the parameter
    curves at 2 Hz against C_L."""
    amp, off = view(s.lift.curve.amp_plot), view(s.lift.curve.offset_plot)
    lo, hi = _peak(amp, "C_L = -1.6")[1], _peak(amp, "C_L = 1.6")[1]
    assert abs(lo - 0.38) <= 0.02 and abs(hi - 0.62) <= 0.02 and amp.seen(amp.frac(hi) - amp.frac(lo))
    deep = [float(off.series(f"C_L = {c}")[1].min()) for c in ("-1.6", "0", "1.6")]
    assert deep[0] > deep[1] > deep[2] and off.seen(off.frac(deep[0]) - off.frac(deep[2])), deep
    sw = view(s.lift.sweep.offset_plot)
    x, y = sw.series("magnet s")
    assert x.min() == -1.6 and x.max() == 1.6 and sw.seen(sw.frac(y[0]) - sw.frac(y[-1]))


def paper_25kN(s, view: View) -> None:
    """The bounded magnet at 25 kN: a complete (green) curve, the contact points by shooting (marked), the
    shares of clipped current (about a quarter) and rail contact (about 6 %) in the status; all three bodies
    on the log axis; nothing of the previous lesson's charts remains."""
    amp = view(s.lift.curve.amp_plot)
    assert amp.kind == "log"
    for body in ("magnet s", "frame z_f", "car body z_c"):
        assert amp.series(body)[0].size > 10
    f_shot, _ = amp.series("shooting")
    assert f_shot.size > 10 and f_shot.min() < 1.0 < f_shot.max(), f_shot  # the resonance is solved by shooting
    status = s.lift.curve.status.content
    assert "maglev-ok" in status and "Complete." in status, status
    for words, lo, hi in (("current at zero up to", 15.0, 35.0), ("rail contact up to", 3.0, 10.0)):
        share = float(status.split(words, 1)[1].split("%", 1)[0])
        assert lo <= share <= hi, (words, share)
    assert "by shooting" in status
    for widget in (s.lift.sweep.offset_plot, s.lift.sweep.amp_plot):  # the C_L parameter curves are gone
        assert widget.last is None and not widget.handle.visible


def duffing_jump(s, view: View) -> None:
    """Up and down the sweeps jump at different frequencies (hysteresis), both jumps visible."""
    plot = view(s.duffing.plot)
    jumps = {}
    for d in ("up", "down"):
        w, a = plot.series(f"sweep {d}")
        steps = np.diff(a)
        k = int(np.argmin(steps)) if d == "up" else int(np.argmax(steps))  # up: drops; down: jumps up
        jumps[d] = (float(w[k]), abs(plot.frac(a[k + 1]) - plot.frac(a[k])))
    assert abs(jumps["up"][0] - jumps["down"][0]) >= 0.05, jumps
    assert plot.seen(min(jumps["up"][1], jumps["down"][1])), jumps


def k_ripple(s, view: View) -> None:
    """Gap ripple 0.02, 0.15, 0.61, 0.95 mm against magnet ripple 1.0 to 0.06 mm; the beam's 1.0 mm in all."""
    chart = view(s.lessons.chart)
    gap, mag, beam = (np.array([chart.at(f"{k} ripple", x) for x in range(4)]) for k in ("gap", "magnet", "beam"))
    for got, want in zip(gap, (0.024, 0.15, 0.61, 0.95), strict=True):
        assert abs(got - want) <= max(0.15 * want, 0.01), gap
    assert abs(mag[0] - 0.99) <= 0.1 and abs(mag[-1] - 0.063) <= 0.02, mag
    assert all(chart.seen(d) for d in np.diff([chart.frac(g) for g in gap])) and np.all(np.diff(mag) < 0)
    assert np.ptp(beam) <= 0.03 * beam.mean() and abs(beam.mean() - 1.01) <= 0.05
    gaps = view(s.guideway.gap_plot)
    for label in ("gap", "K1", "K2", "K3"):
        assert gaps.series(label)[0].size > 50


def pole_zero(s, view: View) -> None:
    """The cancelled design's gap shows no beam mode, the pinned K3 gap does (after 0.5 s)."""
    gaps = view(s.guideway.gap_plot)
    ripple = {}
    for label in ("gap", "K3"):
        t, g = gaps.series(label)
        late = g[t > 0.5]
        ripple[label] = float(np.ptp(late))
    assert ripple["gap"] < 0.3 * ripple["K3"], ripple
    lo, hi = gaps.y_range
    assert gaps.seen((gaps.drawn(ripple["K3"]) - gaps.drawn(0.0)) / (hi - lo)), ripple


def coupled_resonances(s, view: View) -> None:
    """Car body about 90 mm near 1.0 Hz, beam about 10 mm near 1.34 Hz, gap change 0.5 mm or less, the magnet
    following the beam at 1.34 Hz."""
    car, mag, gap, beam = (view(w) for w in s.coupled.curve_plots)
    fc, ac = _peak(car, "Car body")
    fb, ab = _peak(beam, "Beam")
    assert abs(fc - 1.0) <= 0.05 and 80 <= ac <= 100, (fc, ac)
    assert abs(fb - 1.34) <= 0.05 and 8.5 <= ab <= 11.5, (fb, ab)
    assert _peak(gap, "Gap")[1] <= 0.55
    assert abs(mag.at("Magnet", fb) - beam.at("Beam", fb)) <= 0.05 * ab


def ride_limits(s, view: View) -> None:
    """german-high on the rigid guideway: about 0.31 m/s^2 at 500 km/h, at the 0.315 m/s^2 limit drawn on the
    chart, and the speeds marked not complete (the current would reverse) from about 345 km/h on."""
    curve = view(s.ride.curve_plot)
    a500 = curve.at("not complete", 500.0)  # (beyond the current's limit the curve goes on as red markers)
    assert 0.28 <= a500 <= 0.34, a500
    vb, ab = curve.series("a little uncomfortable from 0.315 m/s^2")
    assert np.allclose(ab, 0.315) and vb.min() <= 500.0 <= vb.max()
    lo, hi = curve.y_range
    assert curve.seen(curve.frac(0.315) - curve.frac(0.0))  # the limit stands clear of the axis
    bad, _ = curve.series("not complete")
    assert bad.size and 320.0 <= bad.min() <= 370.0 and bad.max() >= 500.0, bad


def lqr_guarantee(s, view: View) -> None:
    """The LQR curve stays outside the unit circle about -1, the pole-placement curve enters it."""
    chart = view(s.lessons.chart)
    dist = {}
    for label in ("LQR", "pole placement"):
        x, y = chart.series(label)
        dist[label] = float(np.min(np.hypot(x + 1.0, y)))
    assert dist["LQR"] >= 0.99 and dist["pole placement"] <= 0.9, dist
    x, y = chart.series("|1 + L| = 1")
    from app.panels.lessons import NYQUIST_POINTS

    # the circle's own points lie on it; the points bridged in between (plots.bridge) on its chords, no closer
    # to -1 than the chord's middle, cos(half the angle step)
    r = np.hypot(x + 1.0, y)
    assert np.all(r <= 1.0 + 1e-9) and np.all(r >= np.cos(np.pi / (NYQUIST_POINTS - 1)) - 1e-9), (r.min(), r.max())


def k_margins(s, view: View) -> None:
    """Lower gain margin 0.50 -> 0.20 and disk margin 0.67 -> 1.19 from K to K3, each step visible."""
    chart = view(s.lessons.chart)
    lower = np.array([chart.at("lower gain margin", x) for x in range(4)])
    disk = np.array([chart.at("disk margin", x) for x in range(4)])
    np.testing.assert_allclose(lower, (0.50, 0.48, 0.39, 0.20), atol=0.01)
    np.testing.assert_allclose(disk, (0.67, 0.70, 0.86, 1.19), atol=0.01)
    assert np.all(np.diff(lower) < 0) and np.all(np.diff(disk) > 0)
    assert chart.seen(chart.frac(disk[-1]) - chart.frac(disk[0]))


def kd_phase(s, view: View) -> None:
    """Phase margin 37 deg at kd = 10, 86 at 40, 90 at 70, rising."""
    chart = view(s.lessons.chart)
    for kd, want in ((10.0, 37.0), (40.0, 86.0), (70.0, 90.0)):
        assert abs(chart.at("phase margin", kd) - want) <= 1.5, (kd, chart.at("phase margin", kd))
    assert chart.seen(chart.frac(chart.at("phase margin", 40.0)) - chart.frac(chart.at("phase margin", 10.0)))


def rail_seen_twice(s, view: View) -> None:
    """Two modules 12 m apart at 300 km/h (0.14 s between the magnets): the bounce input's dips at 3.5, 10.4,
    17.4 Hz and the pitch input's at 6.9, 13.9 Hz, visible on the chart; front about 0.20, rear about 0.17,
    centre about 0.11 m/s^2 Wk-weighted."""
    p = s.vehicle.params()
    assert abs(p.module_spacing / p.v - 0.14) <= 0.005
    tf = view(s.vehicle.tf_plot)
    for prefix, dips in (("bounce z_b", (3.5, 10.4, 17.4)), ("pitch at the ends", (6.9, 13.9))):
        f, y = tf.series(prefix)
        for f0 in dips:
            near = (f >= 0.9 * f0) & (f <= 1.1 * f0)
            i = int(np.argmin(np.where(near, y, np.inf)))
            assert abs(f[i] / f0 - 1) <= 0.015, (prefix, f0, f[i])
            edge = min(y[near][0], y[near][-1])  # log10 |H|: the dip against the window's edges
            assert tf.seen(tf.frac(edge) - tf.frac(y[i])), (prefix, f0)
    pos = s.vehicle.result.ride.positions
    for k, claimed in (("front", 0.20), ("rear", 0.17), ("centre", 0.11)):
        assert abs(pos[k].acc_wk_rms - claimed) <= 0.012, (k, pos[k].acc_wk_rms)


def jump_born(s, view: View) -> None:
    """The fold curve in (f, A0) at kp 5000, kd 40: its lowest point about 21.25 kN at 1.007 Hz is a branch
    junction (a special point there), folds at 22 kN near 0.96 and 1.05 Hz, the dot at the sliders' 22 kN."""
    plane = view(s.lift.boundaries.plot)
    f, A0 = plane.series("fold (saddle-node of cycles)")
    i = int(np.argmin(A0))
    assert 21200.0 <= A0[i] <= 21300.0 and 0.99 <= f[i] <= 1.02, (f[i], A0[i])
    fs, As = plane.series("special points")
    assert np.any((np.abs(As - 21255.0) < 10.0) & (np.abs(fs - 1.0066) < 2e-3)), (fs, As)
    for side, want in ((f < f[i], 0.96), (f > f[i], 1.05)):  # the curve's two sides at the slider's 22 kN
        order = np.argsort(A0[side])
        at22 = float(np.interp(22000.0, A0[side][order], f[side][order]))
        assert abs(at22 - want) < 0.01, (want, at22)
    _, dot = plane.series("current setting")
    assert np.allclose(dot, 22000.0)
    assert "branches_join" in s.lift.boundaries.info.content
    b = s.lift.boundaries.boundary
    assert any(q.kind == "branches_join" for q in b.codim2) and not any(q.kind == "cusp" for q in b.codim2)
    assert not any(any(c.extra["validity_ok"]) for c in b.curves)  # the current reverses on every orbit


CLAIMS: dict[str, Callable[[object, View], None]] = {
    "where the jump is born": jump_born,
    "kp family at 5 kN": kp_family,
    "kd as a compromise": kd_compromise,
    "the offset's sign switch": offset_sign,
    "C_L from -1.6 to 1.6": cl_range,
    "paper: A0 = 25 kN": paper_25kN,
    "the jump at a softening fold": duffing_jump,
    "K vs K1/K2/K3: the ripple trade-off": k_ripple,
    "pole-zero cancellation": pole_zero,
    "the beam and car resonances interacting": coupled_resonances,
    "why the guideway's quality limits speed": ride_limits,
    "LQR's guaranteed margins": lqr_guarantee,
    "the paper's K1, K2, K3 compared by their margins": k_margins,
    "why kd buys phase": kd_phase,
    "why the car pitches: the rail seen twice": rail_seen_twice,
}


def settle(s, lesson, timeout: float = 300.0) -> None:
    """Wait for every worker a lesson starts."""
    workers = {"A": [s.lift.curve.worker, s.lift.curve.family_worker, s.lift.sweep.worker,
                     s.lift.selection.pick_worker, s.lift.boundaries.worker, s.lessons.chart_worker],
               "B": [s.guideway.sim_worker, s.guideway.compare_worker, s.lessons.chart_worker],
               "C": [s.coupled.curve_worker], "duffing": [s.duffing.worker, s.duffing.sweep_worker],
               "ride": [s.ride.live_worker, s.ride.run_worker, s.ride.curve_worker],
               "vehicle": [s.vehicle.worker]}[lesson.study]
    for w in workers:
        assert w.wait_idle(timeout), f"{w.name} still busy"
