"""Lessons: one-click presets that reproduce the papers' figures, each with a short caption.

A lesson is plain data (:class:`Lesson`): which study it opens, the values
of every slider, what it pins for comparison and a two-to-four-sentence
caption saying what to look at. :data:`LESSONS` is the menu; a new lesson
is one more entry.
:class:`LessonsPanel` applies a lesson through the panels' public methods
(``LiftControls.set_values``, ``CurvePanel.request_family``,
``GuidewayPanel.set_gains``, ``CoupledPanel.set_values`` ...), so a lesson sets the sliders the user sees
and the run uses exactly them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from maglev.models.guideway import PRESETS

from .. import plots
from ..jobs import LatestWorker
from .common import DelayedProgress, PlotWidget, esc, status_html

NYQUIST_POINTS = 121  # per curve of the margins lessons' Nyquist chart (see its drawing)

#: Study A sliders every lesson sets (so a lesson never inherits the previous one's values)
LIFT_BASE = {"kp": 2000.0, "kd": 40.0, "C_L": 0.0, "A0": 5000.0}


@dataclass(frozen=True)
class Lesson:
    """One teaching preset (plain data)."""

    title: str
    study: str  #: "A" (lift), "B" (guideway), "C" (coupled), "ride", "vehicle" (the whole car) or "duffing"
    caption: str  #: two to four sentences: what to look at
    #: slider values (Study A: kp, kd, C_L, A0; Study C: controller, kp, kd, C_L, A0, f_range, f_show;
    #: Duffing: c, k3, F)
    sliders: dict = field(default_factory=dict)
    family: tuple[str, tuple[float, ...]] | None = None  #: Study A: pin one curve per value of this slider
    display: dict = field(default_factory=dict)  #: Study A display options: bodies, log
    sweep: tuple[str, float, float, float] | None = None  #: Study A parameter curve (name, start, stop, f)
    preset: str | None = None  #: Study B gain preset applied first
    cancel: bool = False  #: Study B: then the pole-zero cancellation of that preset
    compare: tuple[str, ...] = ()  #: Study B presets simulated and pinned on the gap plot
    duffing_sweep: bool = False  #: Duffing: run the up/down time-integration sweep
    chart: str | None = None  #: a chart of the lesson's own under its caption (:data:`LESSON_CHARTS`)
    force: str = "taylor3"  #: Study A: the force model (every lesson sets it, like the sliders)
    #: Study A: the stability boundary traced in its view: (kind, P1, P1 range, P2, P2 range)
    boundary: tuple | None = None


LESSONS: tuple[Lesson, ...] = (
    Lesson(
        "kp family at 5 kN",
        "A",
        "Four proportional gains at the same 5 kN lift. A larger kp stiffens the magnet's "
        "suspension: its resonant amplitude falls from about 2 mm (kp = 700) to 0.1 mm (kp = 7000), "
        "while the peak stays at the car body's mode near 1 Hz. Each pinned curve is labelled with its kp; "
        "the amplitude axis is logarithmic.",
        sliders={"kp": 2000.0},
        family=("kp", (700.0, 2000.0, 4000.0, 7000.0)),
        display={"log": True},
    ),
    Lesson(
        "kd as a compromise",
        "A",
        "Three derivative gains under upward lift (C_L = 1.6), the amplitude on a log axis. At the car body's "
        "resonance near 1 Hz kd hardly matters (0.62, 0.61 and 0.60 mm: the curves lie on top of each other), "
        "but above it more kd lowers the magnet's amplitude several times (about 4.4, 1.3 and 0.8 µm at 20 Hz). "
        "The offset chart barely changes (-0.030 to -0.031 mm), so the paper's compromise at kd = 70 is about "
        "what damping costs elsewhere (current and sensor noise), which this model does not show.",
        sliders={"C_L": 1.6},
        family=("kd", (10.0, 40.0, 70.0)),
        display={"log": True},
    ),
    Lesson(
        "the offset's sign switch",
        "A",
        "Look at the offset chart (a0, on a signed log axis: 0, then decades either way). Below kp = 3 "
        "I0/delta0 (about 1560 A/m) the magnet's vibration centre moves to a larger gap (positive a0, up to "
        "+0.1 mm at kp = 700), above it to a smaller one (negative, about -0.004 mm at kp = 2000 and 4000): "
        "the quadratic term of the magnet force changes sign there.",
        family=("kp", (700.0, 1200.0, 2000.0, 4000.0)),
        display={"log": True},
    ),
    Lesson(
        "C_L from -1.6 to 1.6",
        "A",
        "The lift coefficient from downforce (-1.6) to strong upward lift (+1.6). Upward lift unloads "
        "the magnet, which then runs on less current and is less stiff: the resonant amplitude grows "
        "(about 0.38 mm at -1.6, 0.62 mm at +1.6) and the offset deepens (-0.0005 to -0.030 mm). The "
        "parameter curves at 2 Hz show offset and amplitude against C_L.",
        family=("C_L", (-1.6, 0.0, 1.6)),
        sweep=("C_L", -1.6, 1.6, 2.0),
    ),
    Lesson(
        "paper: A0 = 25 kN",
        "A",
        "The paper's own forcing, 25 kN, on the physical magnet (force model bounded: the current clipped at "
        "zero and at i_max, the skids striking the rail). Near the car-body resonance (about 1 Hz) the coil "
        "current sits at zero for up to a quarter of each period and the magnet strikes the rail for up to 6 %: "
        "such an orbit is not smooth, harmonic balance does not settle in H there, and those points are solved "
        "by shooting (the small squares). The status says complete, with the shares along the curve; frame and "
        "car body on the log axis show all three bodies.",
        sliders={"A0": 25000.0},
        display={"bodies": True, "log": True},
        force="bounded",
    ),
    Lesson(
        "where the jump is born",
        "A",
        "The fold curve in the (f, A0) plane at kp 5000, kd 40 (chart Stability boundaries): every point is a "
        "fold of the frequency curve at its A0. Its lowest point, about 21.25 kN at 1.007 Hz, is where the folds "
        "are born: not a cusp, but two branches of the frequency curve touching and reconnecting, so that above "
        "it each half of the response turns back at its own fold (the two folds at the slider's 22 kN, 0.96 and "
        "1.05 Hz, lie on different branches). The dark dot is the current setting; every orbit on this curve "
        "has its coil current reversing, outside the cubic force's validity.",
        sliders={"kp": 5000.0, "A0": 22000.0},
        boundary=("fold", "f", (0.5, 2.0), "A0", (15000.0, 30000.0)),
    ),
    Lesson(
        "the jump at a softening fold",
        "duffing",
        "A softening spring (k3 < 0): the resonance leans to the left and folds over. The sweeps "
        "by time integration follow one stable branch until it ends at a fold and then jump; "
        "up and down they jump at different frequencies (hysteresis).",
        sliders={"c": 0.03, "k3": -0.1, "F": 0.05, "wrange": (0.5, 1.5)},
        duffing_sweep=True,
    ),
    Lesson(
        "K vs K1/K2/K3: the ripple trade-off",
        "B",
        "The paper's four gain vectors in the lift-off, their gaps pinned and labelled. K holds the gap "
        "tightest (ripple 0.02 mm) and K1, K2, K3 let it follow more and more of the beam's vibration (gap "
        "ripple 0.15, 0.61, 0.95 mm) for a stiller magnet (its ripple falls from 1.0 to 0.06 mm): the lesson's "
        "chart shows both ripples side by side. The beam vibrates the same under all four (ripple 1.0 mm, "
        "gamma 1.72 mm s): the gains decide whether the gap or the magnet takes its motion.",
        preset="K",
        compare=("K1", "K2", "K3"),
        chart="ripple",
    ),
    Lesson(
        "pole-zero cancellation",
        "B",
        "Start from K3 and move the two closed-loop poles nearest the zeros onto them. The "
        "beam mode then no longer shows in the gap: compare the gap with K3 (pinned). The "
        "designed f1 = 12753 lies beyond the slider's usual range, so the slider widens.",
        preset="K3",
        cancel=True,
        compare=("K3",),
    ),
    Lesson(
        "the beam and car resonances interacting",
        "C",
        "The vehicle on the elastic beam at 5 kN, PD control (kp = 2000, kd = 40). Two resonances "
        "show in every curve: the car body's near 1.0 Hz (about 90 mm, its largest) and the beam's "
        "near 1.34 Hz (about 10 mm, the beam's largest), and each body also moves at the other's "
        "frequency because the magnet couples them. The gap change stays near 0.5 mm or less, largest at "
        "the car body's resonance, while the magnet follows the beam (nearly equal amplitudes at 1.34 Hz).",
        sliders={
            "controller": "pd",
            "kp": 2000.0,
            "kd": 40.0,
            "C_L": 0.0,
            "A0": 5000.0,
            "f_range": (0.5, 3.0),
            "f_show": 1.0,
        },
    ),
    Lesson(
        "why the guideway's quality limits speed",
        "ride",
        "The rigid guideway with the German high-disturbance spectrum at 500 km/h: the weighted car-body "
        "acceleration (about 0.31 m/s^2) has just reached ISO 2631-1's 'not uncomfortable' limit. But the status "
        "is invalid from about 345 km/h already: the rail makes the coil current swing so far that it would "
        "reverse, which no magnet can do. On german-low both limits move up (comfort beyond 600 km/h, the current "
        "to about 500 km/h). The gains hardly move the comfort, because the car body rides on its 1 Hz secondary "
        "suspension; a better guideway does.",
        sliders={"spectrum": "german-high", "level": 1.0, "band": (1.0, 100.0), "speed": 500.0,
                 "controller": "pd", "kp": 2000.0, "kd": 40.0},
    ),
    Lesson(
        "LQR's guaranteed margins",
        "B",
        "An LQR design seen from the plant input keeps |1 + L| >= 1: its Nyquist curve (the design from K2's "
        "weights, blue) never enters the unit circle about -1 (grey), and that alone guarantees a phase margin "
        "of at least 60 deg, a downward gain margin of 1/2 or less and an unbounded upward one (here 63.5 deg, "
        "0.39 and unbounded). A pole-placement design (poles -20, -30, -0.17 +- 8.35i, red) enters the circle and "
        "loses the guarantee: 23.5 deg and a downward margin of 0.83. The Loop analysis folder shows the sliders' K.",
        preset="K2",
        chart="lqr",
    ),
    Lesson(
        "the paper's K1, K2, K3 compared by their margins",
        "B",
        "The four gain vectors by their margins at the plant input. From K to K3 the downward gain margin falls "
        "from 0.50 to 0.20 and the disk margin (gain and phase changing together) grows from 0.67 to 1.19, the "
        "phase margin from 60 to 71 deg: K3 is the more robust loop. Its crossover moves from 15 to 32 Hz, so its "
        "delay margin shrinks from 11 to 6 ms. Every upward gain margin is unbounded.",
        preset="K",
        compare=("K1", "K2", "K3"),
        chart="margins",
    ),
    Lesson(
        "why kd buys phase",
        "A",
        "Study A's PD loop at kp = 2000: the phase margin at the plant input against kd. The derivative term adds "
        "phase lead at the crossover, so the margin climbs from 37 deg at kd = 10 to 86 deg at kd = 40 and 90 deg "
        "at kd = 70, while the downward gain margin stays at (I0/delta0)/kp = 0.26 whatever kd (it is set by the "
        "magnet's negative stiffness, at zero frequency).",
        sliders={"kd": 40.0},
        chart="kd",
    ),
    Lesson(
        "why the car pitches: the rail seen twice",
        "vehicle",
        "Two modules 12 m apart, one magnet each, at 300 km/h: the rear magnet meets the front one's rail 0.14 s "
        "later. On the rail-to-body chart the bounce input vanishes at 3.5, 10.4 and 17.4 Hz, where half a "
        "wavelength fits the spacing, and the pitch input at 6.9 and 13.9 Hz, where a whole one does. So the "
        "rail drives the pitch where it spares the bounce: the front (about 0.20 m/s^2 Wk-weighted) and the rear "
        "(about 0.17) ride worse than the centre (about 0.11).",
        sliders={"modules": 2, "magnets_per_module": 1, "module_spacing": 12.0, "speed": 300.0,
                 "spectrum": "german-low"},
    ),
)


#: the lessons' own charts: name -> (title, x label, y label, x ticks)
RIPPLE_PRESETS = ("K", "K1", "K2", "K3")
LESSON_CHARTS = {
    "ripple": ("Lift-off ripple after 0.5 s", "gain vector", "ripple [mm]",
               ([0.0, 1.0, 2.0, 3.0], list(RIPPLE_PRESETS))),
    "margins": ("Margins at the plant input", "gain vector", "factor", ([0.0, 1.0, 2.0, 3.0], list(RIPPLE_PRESETS))),
    "lqr": ("Nyquist: LQR against pole placement", "Re L", "Im L", None),
    "kd": ("Study A: phase margin against kd (kp = 2000)", "kd [A·s/m]", "phase margin [deg]", None),
}
#: the lesson charts' legends
LESSON_LEGENDS = {
    "ripple": [(plots.BLUE, "gap", False), (plots.PURPLE, "magnet", False), (plots.ORANGE, "beam", False)],
    "margins": [(plots.BLUE, "lower gain margin", False), (plots.GREEN, "disk margin", False)],
    "lqr": [(plots.BLUE, "LQR (K2's weights)", False), (plots.RED, "pole placement", False),
            (plots.GREY, "|1 + L| = 1", False)],
    "kd": [(plots.BLUE, "phase margin", False)],
}
PLACED_POLES = (-20.0, -30.0, -0.17 + 8.35j, -0.17 - 8.35j)  #: the lesson's pole-placement design
KD_VALUES = tuple(float(v) for v in np.linspace(5.0, 100.0, 39))


def ripple_runs(params, t_end: float) -> list:
    """The lift-off of each paper gain vector (:data:`RIPPLE_PRESETS`), for the ripple chart."""
    from maglev.studies import guideway as gstudy

    return [gstudy.simulate(params, PRESETS[name], scenario="liftoff", t_end=t_end) for name in RIPPLE_PRESETS]


def margin_designs(params) -> dict:
    """The lesson charts' margins: K..K3, the LQR design from K2's weights and a pole placement."""
    from maglev.studies import guideway as gstudy
    from maglev.studies.guideway import loop as gl

    q, r = gstudy.PAPER_LQR_WEIGHTS["K2"]
    lqr = gstudy.lqr_design(params, q, r).K
    placed = gstudy.place_design(params, PLACED_POLES).K
    return {"presets": [gl.margins(params, PRESETS[k]) for k in RIPPLE_PRESETS],
            "lqr": gl.margins(params, lqr), "placed": gl.margins(params, placed)}


def kd_margins(params) -> list:
    """Study A's PD loop margins at each of :data:`KD_VALUES`."""
    from maglev.studies.lift import loop as ll

    return [ll.margins(params.replace(kd=kd)) for kd in KD_VALUES]


def lesson_chart_data(name: str, guideway_params, t_end: float, lift_params):
    """The data of the lesson chart ``name`` (computed on the chart worker)."""
    if name == "ripple":
        return ripple_runs(guideway_params, t_end)
    if name == "kd":
        return kd_margins(lift_params)
    return margin_designs(guideway_params)


def lesson_chart_layers(name: str, data) -> tuple[list[plots.Layer], dict]:
    """Layers and ``compose`` ranges of the lesson chart ``name``."""
    if name == "ripple":
        return ripple_layers(data), {"x_range": (-0.3, len(data) - 0.7), "include_zero": True}
    if name == "kd":
        pm = np.array([a.phase_margin_deg for a in data], dtype=float)
        return [plots.Layer(np.array(KD_VALUES), pm, color=plots.BLUE, label="phase margin")], {"include_zero": True}
    if name == "margins":
        x = np.arange(len(data["presets"]), dtype=float)
        out = []
        for key, color, label in ((lambda a: a.gain_margin["lower"], plots.BLUE, "lower gain margin"),
                                  (lambda a: a.disk_margin, plots.GREEN, "disk margin")):
            y = np.array([key(a) for a in data["presets"]], dtype=float)
            out += [plots.Layer(x, y, color=color, label=label), plots.Layer(x, y, color=color, markers=True,
                                                                             label=label)]
        return out, {"x_range": (-0.3, len(x) - 0.7), "include_zero": True}
    # parametric curves on uPlot's one sorted x grid: few enough points that no pixel column is thinned to its
    # min/max (which loses a turning point's vertical run at device-pixel ratio 1)
    th = np.linspace(0.0, 2 * np.pi, NYQUIST_POINTS)
    out = [plots.Layer(-1.0 + np.cos(th), np.sin(th), color=plots.GREY, label="|1 + L| = 1")]
    for key, color, label in (("lqr", plots.BLUE, "LQR"), ("placed", plots.RED, "pole placement")):
        L = data[key].response.L
        keep = np.linspace(0, L.size - 1, NYQUIST_POINTS).round().astype(int)
        L = L[np.unique(np.append(keep, np.argmin(np.abs(1.0 + L))))]  # the closest approach to -1 is kept
        out.append(plots.Layer(L.real, L.imag, color=color, label=label))
    return out, {"x_range": (-4.0, 1.0), "y_range": (-2.5, 2.5)}


def ripple_layers(runs) -> list[plots.Layer]:
    """Gap, magnet and beam ripple [mm] against the gain vector (0 = K ... 3 = K3): the trade-off."""
    x = np.arange(len(runs), dtype=float)
    out = []
    for key, color, label in (("gap", plots.BLUE, "gap ripple"), ("magnet", plots.PURPLE, "magnet ripple"),
                              ("beam", plots.ORANGE, "beam ripple")):
        y = np.array([np.nan if r.ripple[key] is None else r.ripple[key] * plots.MM for r in runs])
        out += [plots.Layer(x, y, color=color, label=label), plots.Layer(x, y, color=color, markers=True,
                                                                         label=label)]
    return out


class LessonsPanel:
    """The lessons menu: pick one, read its caption, press "Open lesson"."""

    def __init__(self, gui, *, lift, guideway, duffing, open_study: Callable[[str], None], coupled=None,
                 ride=None, vehicle=None) -> None:
        self.lift, self.guideway, self.duffing, self.coupled, self.ride = lift, guideway, duffing, coupled, ride
        self.vehicle = vehicle
        self._open_study = open_study
        # the widgets go where the caller opened them (the dashboard's "Lessons" folder)
        self.menu = gui.add_dropdown(
            "lesson",
            tuple(lesson.title for lesson in LESSONS),
            initial_value=LESSONS[0].title,
            hint="one-click presets reproducing the papers' figures",
        )
        self.button = gui.add_button(
            "Open lesson", hint="set every slider, open the right study and pin the comparison curves"
        )
        self.caption = gui.add_html(caption_html(LESSONS[0], opened=False))
        self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
        self._progress = DelayedProgress(self.progress, delay=0.25)
        self.chart_folder = gui.add_folder("The lesson's chart", expand_by_default=True, visible=False)
        with self.chart_folder:  # one chart per kind, the lesson's own shown
            self.charts = {name: PlotWidget(gui, title, xl, yl, aspect=1.0, x_ticks=ticks, legend=LESSON_LEGENDS[name])
                           for name, (title, xl, yl, ticks) in LESSON_CHARTS.items()}
        self.chart = self.charts["ripple"]
        self.chart_worker = LatestWorker("lesson-chart", self._chart_done, self._chart_failed,
                                         self._progress.progress, self._progress.busy)
        self.menu.on_update(lambda _e: setattr(self.caption, "content", caption_html(self.lesson(), opened=False)))
        self.button.on_click(lambda _e: self.open(self.lesson()))

    def lesson(self) -> Lesson:
        return next(lesson for lesson in LESSONS if lesson.title == self.menu.value)

    def open(self, lesson: Lesson) -> None:
        """Apply ``lesson``: open its study, set its sliders, pin its comparisons, draw its own chart."""
        if self.menu.value != lesson.title:
            self.menu.value = lesson.title  # the menu shows the opened lesson
        self._open_study(lesson.study)
        {"A": self._lift, "B": self._guideway, "C": self._coupled, "ride": self._ride,
         "duffing": self._duffing, "vehicle": self._vehicle}[lesson.study](lesson)
        self.caption.content = caption_html(lesson, opened=True)
        self.chart_folder.visible = lesson.chart is not None
        if lesson.chart is not None:
            self.chart = self.charts[lesson.chart]
            for name, widget in self.charts.items():
                widget.handle.visible = name == lesson.chart
                widget.legend.visible = name == lesson.chart
                if widget.figure is not None:
                    widget.figure.visible = name == lesson.chart
            self.chart.clear()
            self.request_chart(lesson)

    def request_chart(self, lesson: Lesson) -> None:
        """Compute and draw the lesson's own chart (non-blocking)."""
        name = lesson.chart
        params, t_end = self.guideway.params(), float(self.guideway.t_end.value)
        lift_params = self.lift.controls.params().replace(**{**LIFT_BASE, **lesson.sliders})
        self.chart_worker.submit(lambda _t: (name, lesson_chart_data(name, params, t_end, lift_params)))

    def _chart_done(self, out, _seconds: float) -> None:
        name, data = out
        layers, ranges = lesson_chart_layers(name, data)
        self.charts[name].show(plots.compose(layers, x_label=LESSON_CHARTS[name][1], **ranges))

    def _chart_failed(self, message: str) -> None:
        self.caption.content += status_html(f"<b>The lesson's chart failed:</b> {esc(message)}", "error")

    def _lift(self, lesson: Lesson) -> None:
        controls, curve = self.lift.controls, self.lift.curve
        controls.show_bodies.value = bool(lesson.display.get("bodies", False))
        controls.log_amp.value = bool(lesson.display.get("log", False))
        curve.pin_curve("Clear pins")
        controls.set_values(force=lesson.force, **{**LIFT_BASE, **lesson.sliders})
        if lesson.family is not None:
            name, values = lesson.family
            curve.request_family(name, list(values))
        self._boundary(lesson)
        sw = self.lift.sweep
        if lesson.sweep is None:  # the previous lesson's parameter curves do not stay on screen
            sw.clear()
        else:
            name, start, stop, f = lesson.sweep
            sw.name.value = name
            sw.range.value = (start, stop)
            sw.f.value = f
            sw.request()

    def _boundary(self, lesson: Lesson) -> None:
        """Trace the lesson's stability boundary in Study A's view (or clear the previous lesson's)."""
        view = self.lift.boundaries
        if lesson.boundary is None:
            view.clear()
            return
        kind, p1, range1, p2, range2 = lesson.boundary
        view.kind.value, view.p1.value, view.p2.value = kind, p1, p2
        view.range1.value, view.range2.value = range1, range2
        view.request()

    def _guideway(self, lesson: Lesson) -> None:
        g = self.guideway
        g.clear_comparison()
        g.scenario.value = "liftoff"
        if lesson.preset is not None:
            g.apply_preset(lesson.preset)
        if lesson.cancel:
            g.apply_preset("Pole-zero cancel")
        if lesson.compare:
            g.request_comparison([(name, PRESETS[name]) for name in lesson.compare])

    def _coupled(self, lesson: Lesson) -> None:
        if self.coupled is None:
            raise ValueError("this dashboard has no Study C panel")
        self.coupled.set_values(**lesson.sliders)  # one curve with every slider set

    def _ride(self, lesson: Lesson) -> None:
        if self.ride is None:
            raise ValueError("this dashboard has no ride-quality view")
        self.ride.set_values(**lesson.sliders)

    def _vehicle(self, lesson: Lesson) -> None:
        if self.vehicle is None:
            raise ValueError("this dashboard has no whole-car view")
        self.vehicle.set_values(**lesson.sliders)

    def _duffing(self, lesson: Lesson) -> None:
        d = self.duffing
        for name, value in lesson.sliders.items():
            getattr(d, name).value = tuple(float(v) for v in value) if isinstance(value, tuple) else float(value)
        if lesson.duffing_sweep:
            d.request_sweep()

    def close(self) -> None:
        self.chart_worker.close()


def caption_html(lesson: Lesson, *, opened: bool) -> str:
    """The lesson's caption in a blue box (green is kept for results that can be believed)."""
    head = f"<b>{esc(lesson.title)}</b>" + (" (opened)" if opened else "")
    return status_html(f"{head}<br>{esc(lesson.caption)}", "info")  # a caption, never a green result
