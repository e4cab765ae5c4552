"""The "Stability boundaries" view of Study A and Study C: the (P1, P2) plane with the fold, period-doubling,
Neimark-Sacker and equilibrium curves (:mod:`maglev.boundaries`), their special points, and the current
setting as a dot that follows the sliders (P1 = f: the picked frequency).

A study panel hands the view a :class:`BoundarySource`: how to build its orbit model from its controls, its
sliders by name, how to set them, and its picked-frequency slider.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from maglev.boundaries import KIND_WORDS, stability_boundary
from maglev.boundaries.results import QUIET

from .. import plots
from ..jobs import LatestWorker
from .common import PlotWidget, esc, status_html

KIND_CHOICES = ("fold", "pd", "ns", "equilibrium")
PARAMETERS = ("kp", "kd", "C_L", "A0")  # the sliders both studies have
P1_CHOICES = ("f",) + PARAMETERS[:3]  # the frequency, or kp, kd, C_L (at a fixed f)
RANGES = {"f": (0.5, 2.0), "kp": (700.0, 7000.0), "kd": (10.0, 100.0), "C_L": (-1.6, 1.6), "A0": (15000.0, 30000.0)}
COLORS = {"fold": plots.BLUE, "pd": plots.RED, "ns": plots.PURPLE, "equilibrium": plots.GREEN, "period2": plots.ORANGE}
UNITS = {"f": "Hz", "kp": "A/m", "kd": "A s/m", "C_L": "", "A0": "N"}


def _label(name: str) -> str:
    return f"{name} [{UNITS[name]}]" if UNITS.get(name) else name


def boundary_layers(b, dot: tuple[float, float] | None) -> list[plots.Layer]:
    """The curves of ``b`` (one colour per kind), its special points and the current setting ``dot``."""
    out = []
    for c in b.curves:
        if c.kind == "period2":  # (at its P2: dashed where the period-2 orbit is unstable)
            out += _period2_layers(c)
            continue
        out.append(plots.Layer(np.asarray(c.p1, float), np.asarray(c.p2, float), color=COLORS[c.kind],
                               label=KIND_WORDS[c.kind]))
    special = [q for q in b.codim2 if q.kind not in QUIET]
    if special:
        out.append(plots.Layer(np.array([q.p1 for q in special]), np.array([q.p2 for q in special]),
                               color=plots.ORANGE, markers=True, label="special points"))
    if dot is not None:
        out.append(plots.Layer(np.array([dot[0]]), np.array([dot[1]]), color=plots.DARK, markers=True,
                               label="current setting"))
    return out


def _period2_layers(c) -> list[plots.Layer]:
    stable = np.array([bool(x) for x in c.extra.get("stable", [])], dtype=bool)
    x, y = np.asarray(c.p1, float), np.asarray(c.p2, float)
    out = []
    for want, label, dash in ((True, "period-2 orbit (stable)", None), (False, "period-2 orbit (unstable)", (4, 4))):
        if stable.size == x.size and np.any(stable == want):
            out.append(plots.Layer(np.where(stable == want, x, np.nan), y, color=COLORS["period2"], label=label,
                                   dash=dash))
    return out


@dataclass(frozen=True)
class BoundarySource:
    """What the view needs of a study panel: ``model()`` -> ``(orbit model, harmonics)`` from its controls (or
    ``None`` when a control is bad, the panel saying why), its sliders by name (``slider("kp")``), ``set_values``
    (several sliders, one curve), ``on_change(callback)`` and its picked-frequency slider."""

    study: str
    model: Callable[[], tuple | None]
    slider: Callable[[str], object]
    set_values: Callable[..., None]
    on_change: Callable[[Callable[[], None]], None]
    f_pick: object


class BoundaryPanel:
    """The boundary widgets, the plane's chart and the worker."""

    def __init__(self, gui, plot_area, source: BoundarySource) -> None:
        self._lock = threading.Lock()
        self.source, self.f_pick = source, source.f_pick
        self.boundary = None
        with gui.add_folder("Stability boundaries", expand_by_default=False):
            self.kind = gui.add_dropdown("kind", KIND_CHOICES, initial_value="fold",
                                         hint="fold, period doubling, Neimark-Sacker, or the equilibrium's boundary")
            self.p1 = gui.add_dropdown("P1 (x axis)", P1_CHOICES, initial_value="f")
            self.range1 = gui.add_vector2("P1 range", RANGES["f"])
            self.p2 = gui.add_dropdown("P2 (y axis)", PARAMETERS, initial_value="A0")
            self.range2 = gui.add_vector2("P2 range", RANGES["A0"])
            self.f = gui.add_number("at f [Hz] (P1 a parameter)", 1.0, min=0.05, max=60.0, step=0.01)
            self.button = gui.add_button("Trace boundary")
            self.goto = gui.add_button("Sliders to the special point",
                                       hint="set the sliders (and the picked f) to the boundary's first special point")
            self.info = gui.add_html("")
        with plot_area, gui.add_folder("Stability boundaries (P1, P2)", expand_by_default=True):
            hint = "choose the plane under <i>Stability boundaries</i> and press <b>Trace boundary</b>."
            self.plot = PlotWidget(gui, "Stability boundaries", _label("f"), _label("A0"), placeholder=hint)
        self.worker = LatestWorker("lift-boundary", self._done, self._failed)
        self.button.on_click(lambda _e: self.request())
        self.goto.on_click(lambda _e: self.go_to_special())
        self.p1.on_update(lambda _e: setattr(self.range1, "value", RANGES[str(self.p1.value)]))
        self.p2.on_update(lambda _e: setattr(self.range2, "value", RANGES[str(self.p2.value)]))
        source.on_change(self.redraw)
        self.f_pick.on_update(lambda _e: self.redraw())

    def request(self) -> None:
        """Trace the boundaries of the chosen kind in the chosen plane at the current sliders (non-blocking)."""
        built = self.source.model()
        if built is None:
            return
        model, harmonics = built
        kind, p1, p2 = str(self.kind.value), str(self.p1.value), str(self.p2.value)
        r1, r2 = tuple(float(v) for v in self.range1.value), tuple(float(v) for v in self.range2.value)
        f, study = float(self.f.value), self.source.study
        self.info.content = status_html(f"Tracing the {esc(KIND_WORDS.get(kind, kind))} boundary in ({p1}, {p2}) ...")
        self.worker.submit(lambda _t: stability_boundary(model, kind, p2, *r2, p1=p1, range1=r1, f=f,
                                                         harmonics=harmonics, study=study))

    def dot(self, b) -> tuple[float, float] | None:
        """The current setting in the plane of ``b``: (picked f or the P1 slider, the P2 slider)."""
        try:
            x = float(self.f_pick.value) if b.param1 == "f" else float(self.source.slider(b.param1).value)
            return x, float(self.source.slider(b.param2).value)
        except (AttributeError, KeyError):
            return None

    def redraw(self) -> None:
        """Draw the boundary with the dot at the current setting (after a slider moved: the dot only moves)."""
        with self._lock:
            b = self.boundary
        if b is None:
            return
        self.plot.set_x_label(_label(b.param1))
        self.plot.set_y_label(_label(b.param2))
        self.plot.show(plots.compose(boundary_layers(b, self.dot(b)), x_label=_label(b.param1)))

    def go_to_special(self) -> None:
        """Set the sliders (and the picked frequency) to the boundary's first special point."""
        with self._lock:
            b = self.boundary
        special = [] if b is None else [q for q in b.codim2 if q.kind not in QUIET]
        if not special:
            self.info.content = status_html("No special point to go to.", "warn")
            return
        q = special[0]
        values = {b.param2: q.p2} if b.param1 == "f" else {b.param1: q.p1, b.param2: q.p2}
        if b.param1 == "f":
            self.f_pick.value = float(q.p1)
        self.source.set_values(**values)

    def clear(self) -> None:
        """Drop the boundary (a running trace too): the chart shows its hint again."""
        self.worker.submit(lambda _t: None)
        with self._lock:
            self.boundary = None
        self.plot.clear()
        self.info.content = ""

    def _done(self, b, seconds: float) -> None:
        if b is None:  # cleared
            return
        with self._lock:
            self.boundary = b
        self.redraw()
        self.info.content = status_html(f"{esc(b.message)} ({seconds:.2f} s)", "ok" if b.success else "warn")

    def _failed(self, message: str) -> None:
        self.info.content = status_html(f"<b>Cannot trace the boundary:</b> {esc(message)}", "error")

    def close(self) -> None:
        self.worker.close()
