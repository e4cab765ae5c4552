"""The "Whole car" view: a car body that bounces and pitches on its levitation modules, on the bending guideway.

Sliders set the layout (modules, magnets per module, module spacing), the speed, the rail's spectrum, the
periodic lift and the magnets' force model. One job computes the car's modes, the rail-to-body transfer
functions (the module spacing's zeros), the spectral ride at the front, centre and rear (rigid guideway), the
nonlinear response to the periodic lift (every magnet's own force, by the periodic-orbit layer; the view says
where a magnet clips or touches the rail), and a travel run over three spans whose instant at the middle span
is drawn in 3D: the body, every module and magnet and the bending guideway, ×20 as everywhere
(:mod:`maglev.geometry`). The library does the work (:mod:`maglev.studies.vehicle`); this panel arranges it.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from maglev import geometry as geo
from maglev.errors import MaglevError
from maglev.models.irregularity import irregularity
from maglev.models.vehicle import VehicleParams
from maglev.studies import vehicle as study
from maglev.studies.vehicle import periodic as nonlinear_lift

from .. import plots
from ..jobs import LatestWorker
from . import vehicle_view as view
from .common import PlotWidget, esc, help_box, status_html

F_RANGE = (0.3, 30.0)  # [Hz] of the charts
LIFT_RANGE = (0.3, 5.0)  # [Hz] of the nonlinear lift response (the body's and the beam's modes)
TRAVEL_SPANS = 3.0
HELP = (
    "The car body rests on its modules; every magnet meets the rail at its own time. Two modules L apart "
    "see the same rail twice: their bounce inputs cancel where half a wavelength fits L, f = (2k+1) v / (2L), "
    "their pitch inputs where a whole one does, f = k v / L. So the front and the rear ride differently from "
    "the centre. The 3D picture is the travel run over three spans at the instant the car crosses the middle "
    "span, displacements ×20."
)


@dataclass
class VehicleResult:
    params: VehicleParams
    modes: object
    ride: object
    lin: object
    travel: object
    lift: object = None  # the nonlinear amplitude-frequency curve (maglev.periodic.results.Curve)
    lift_linear: object = None  # the linearised car's (VehicleLiftResponse)


def compute(p: VehicleParams, spectrum: str, force: str = "bounded") -> VehicleResult:
    """Everything the view shows, for the car ``p`` at its speed ``p.v`` (library calls only)."""
    rigid = p.replace(guideway="rigid")
    v_kmh = float(p.v) * 3.6
    ride = study.spectral_ride(rigid, irregularity(spectrum), v_kmh)
    run = study.travel(p.replace(guideway="flexible", n_spans=TRAVEL_SPANS), v_kmh)
    # harmonic balance alone (a curve in about a second); where a magnet clips the view says so, and
    # ``maglev vehicle frc --method auto`` solves those orbits by shooting
    lift = nonlinear_lift.frequency_response(rigid, *LIFT_RANGE, force=force, method="hb", h_check=False,
                                             agreement=False, stability=False)
    lin = study.frequency_response(rigid, *LIFT_RANGE, n=120)
    return VehicleResult(p, study.linear_modes(p), ride, study.VehicleLinear(rigid), run, lift, lin)


class VehiclePanel:
    """Widgets, 3D nodes and the worker of the whole-car view for one client."""

    def __init__(self, gui, plot_area, *, scene: Callable | None = None, visible: bool = False) -> None:
        self._lock = threading.Lock()
        self._scene = scene or (lambda: None)
        self._suspend = False
        self._requested = False
        self._nodes: dict[str, object] = {}
        self.result: VehicleResult | None = None
        d = VehicleParams()
        self.folder = gui.add_folder("Whole car", expand_by_default=True, visible=visible)
        with self.folder:
            help_box(gui, HELP)
            self.modules = gui.add_slider("modules", min=2, max=6, step=1, initial_value=int(d.modules))
            self.magnets_per_module = gui.add_slider("magnets per module", min=1, max=4, step=1,
                                                     initial_value=int(d.magnets_per_module))
            self.module_spacing = gui.add_slider("module spacing [m]", min=2.0, max=12.0, step=0.5,
                                                 initial_value=float(d.module_spacing),
                                                 hint="between neighbouring module centres")
            self.speed = gui.add_slider("speed [km/h]", min=50.0, max=600.0, step=10.0, initial_value=300.0)
            self.spectrum = gui.add_dropdown("rail spectrum", ("german-low", "german-high"),
                                             initial_value="german-low")
            self.lift = gui.add_slider("lift A0 per magnet [kN]", min=1.0, max=30.0, step=1.0,
                                       initial_value=float(d.A0) / 1e3,
                                       hint="periodic lift per levitation point, on the body (split front/rear)")
            self.force = gui.add_dropdown("magnet force", ("bounded", "exact", "taylor3"), initial_value="bounded")
            self.status = gui.add_html(status_html("Open the view to compute the car.", "info"))
            self.table = gui.add_html("")
        with plot_area:
            self.tf_plot = PlotWidget(gui, "Rail to body, per unit rail (rigid guideway)", "f [Hz]", "log10 |H| [-]",
                                      aspect=1.8, log_x=True,
                                      legend=[(plots.BLUE, "bounce", False), (plots.ORANGE, "pitch at the ends",
                                                                              False)])
            self.psd_plot = PlotWidget(gui, "Body acceleration PSD [(m/s^2)^2/Hz]", "f [Hz]", "log10 PSD",
                                       aspect=1.8, log_x=True,
                                       legend=[(c, k, False) for k, c in view.COLOURS.items()])
            self.lift_plot = PlotWidget(gui, "Lift response: a magnet's gap amplitude [mm] (rigid guideway)",
                                        "f [Hz]", "gap amplitude [mm]", aspect=1.8, log_x=True,
                                        legend=[(plots.BLUE, "nonlinear", False), (plots.GREY, "linearised", False)])
        self.worker = LatestWorker("vehicle", self._done, self._failed)
        for h in (self.modules, self.magnets_per_module, self.module_spacing, self.speed, self.spectrum, self.lift,
                  self.force):
            h.on_update(lambda _e: None if self._suspend else self.request())

    def params(self) -> VehicleParams:
        return VehicleParams(modules=float(self.modules.value), magnets_per_module=float(self.magnets_per_module.value),
                             module_spacing=float(self.module_spacing.value), v=float(self.speed.value) / 3.6,
                             A0=float(self.lift.value) * 1e3)

    def set_values(self, **values) -> None:
        """Set several sliders (``modules``, ``module_spacing``, ``speed``, ...) and compute once."""
        self._suspend = True
        try:
            for name, v in values.items():
                getattr(self, name).value = v
        finally:
            self._suspend = False
        self.request()

    def ensure_live(self) -> None:
        if not self._requested:
            self.request()

    def request(self) -> None:
        self._requested = True
        try:
            p = self.params()
        except MaglevError as exc:
            self.status.content = status_html(f"<b>Cannot build this car:</b> {esc(exc)}", "error")
            return
        spectrum, force = str(self.spectrum.value), str(self.force.value)
        self.status.content = status_html("Computing the car ...", "info")
        self.worker.submit(lambda _t: compute(p, spectrum, force))

    def _failed(self, message: str) -> None:
        self.status.content = status_html(f"<b>The car could not be computed:</b> {esc(message)}", "error")

    def _done(self, r: VehicleResult, seconds: float) -> None:
        with self._lock:
            self.result = r
        f = np.geomspace(*F_RANGE, view.TF_POINTS)
        self.tf_plot.show(plots.compose(view.transfer_layers(r.lin, f), x_label="f [Hz]"))
        self.psd_plot.show(plots.compose(view.psd_layers(r.ride), x_label="f [Hz]"))
        self.table.content = view.ride_table(r.ride, r.modes)
        self.lift_plot.show(plots.compose(view.lift_layers(r.lift, r.lift_linear), x_label="f [Hz]"))
        clips = any(p.validity.switches or p.validity.warnings for p in r.lift.points)
        kind = "ok" if r.ride.success and r.travel.success and r.lift.success and not clips else "warn"
        v = float(r.params.v)
        zb, zp = view.zeros(v, float(r.params.module_spacing), F_RANGE[1])
        words = (f"{esc(r.ride.message)}. Travel: {esc(r.travel.message)}, largest gap change "
                 f"{r.travel.max_gap * 1e3:.3g} mm. Neighbouring modules {r.params.module_spacing:g} m apart filter "
                 f"bounce at {', '.join(f'{x:.3g}' for x in zb[:3])} Hz and pitch at "
                 f"{', '.join(f'{x:.3g}' for x in zp[:3])} Hz. {esc(view.lift_words(r.lift))} ({seconds:.2f} s)")
        self.status.content = status_html(words, kind)
        self.draw_scene(r)

    # -- 3D ------------------------------------------------------------------------
    def draw_scene(self, r: VehicleResult) -> None:
        """The car at the travel run's middle-span instant on the bending spans (shifted so the middle span
        lies where the other studies draw theirs)."""
        scene = self._scene()
        if scene is None:
            return
        run = r.travel
        k = view.snapshot_index(run)
        shift = -(int(TRAVEL_SPANS) // 2) * run.span
        for name in list(self._nodes):
            self._nodes.pop(name).remove()
        # its own lights: the other studies' picture (and its lights) is hidden while this one shows
        self._nodes["sky"] = scene.add_light_hemisphere("/whole_car/sky", sky_color=(255, 255, 255),
                                                        ground_color=(140, 136, 126), intensity=1.3)
        self._nodes["sun"] = scene.add_light_directional("/whole_car/sun", intensity=2.0, cast_shadow=False,
                                                         wxyz=(0.924, -0.383, 0.0, 0.0))
        for b in view.car_boxes(run, k, r.params):
            c = (b.center[0] + shift, b.center[1], b.center[2])
            wxyz = (math.cos(b.pitch / 2), 0.0, math.sin(b.pitch / 2), 0.0)
            self._nodes[b.name] = scene.add_box(f"/whole_car/{b.name}", dimensions=tuple(2 * h for h in b.half_size),
                                                color=b.color, position=c, wxyz=wxyz, cast_shadow=False,
                                                receive_shadow=False)
        pts = view.beam_points(run, k, (0, int(TRAVEL_SPANS)))
        pts[:, 0] += shift
        for side in (-1.0, 1.0):
            line = pts.copy()
            line[:, 1] = side * 1.1
            self._nodes[f"rail_{side}"] = scene.add_spline_catmull_rom(f"/whole_car/rail_{'lr'[side > 0]}",
                                                                       points=line, color=geo.RAIL_COLOR)

    def set_active(self, active: bool) -> None:
        """Show the car's 3D nodes only while the view is open."""
        for node in self._nodes.values():
            node.visible = bool(active)

    def close(self) -> None:
        self.worker.close()


__all__ = ["VehicleResult", "compute", "VehiclePanel"]
