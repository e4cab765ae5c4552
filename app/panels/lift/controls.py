"""Study A controls: the parameter, numerics and display widgets, read as one request.

The other sub-panels read the controls (``params()``, ``request()``) and
subscribe to their changes (``on_change``, ``on_display``); they never reach
into the widgets themselves.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from maglev.models.lift import DOFS, FORCE_MODELS, LiftParams

from ... import plots
from ...quiet import Quiet
from ..common import esc, status_html, widen_to_value

S, ZF, ZC = DOFS.index("s"), DOFS.index("z_f"), DOFS.index("z_c")  # the engine's DOF axis
DOF_COLORS = {S: plots.BLUE, ZF: plots.PURPLE, ZC: plots.ORANGE}
DOF_NAMES = {S: "magnet s", ZF: "frame z_f", ZC: "car body z_c"}
#: line widths of the bodies, drawn car body first and magnet last: where their curves coincide (the
#: offsets at 25 kN, a stiff suspension's periods) each shows as a band around the one drawn over it
DOF_WIDTHS = {S: 2.0, ZF: 4.5, ZC: 7.0}
PARAMETERS = ("kp", "kd", "C_L", "A0")  # the sliders of "Controller and load"
ORBIT_METHODS = ("auto", "hb", "shooting")  # maglev.periodic's methods
#: Every slider opens on the library's parameter set (``LiftParams()``), as the command line and
#: Study C do: there is no dashboard-only default.


@dataclass
class LiftRequest:
    """What one curve trace needs (read from the widgets on the GUI thread)."""

    params: LiftParams
    fmin: float
    fmax: float
    force: str
    harmonics: int
    linear_overlay: bool
    method: str = "auto"  #: periodic orbits by "hb", "shooting" or "auto" (maglev.periodic)


class LiftControls:
    """Sliders of the model parameters, the numerics and the display options."""

    def __init__(self, gui) -> None:
        self.defaults = defaults = LiftParams()
        with gui.add_folder("Controller and load"):
            self.kp = gui.add_slider(
                "kp [A/m]",
                min=100.0,
                max=8000.0,
                step=50.0,
                initial_value=float(defaults.kp),
                hint="proportional gain of the current controller (paper: 700-7000)",
            )
            self.kd = gui.add_slider(
                "kd [A·s/m]",
                min=0.0,
                max=120.0,
                step=1.0,
                initial_value=float(defaults.kd),
                hint="derivative gain (paper: 10-70, 70 best)",
            )
            self.C_L = gui.add_slider(
                "C_L",
                min=-1.6,
                max=1.6,
                step=0.05,
                initial_value=float(defaults.C_L),
                hint="lift coefficient, > 0 is upward lift",
            )
            self.A0 = gui.add_slider(
                "A0 [N]",
                min=0.0,
                max=50000.0,
                step=500.0,
                initial_value=float(defaults.A0),
                hint="amplitude of the periodic lift (the paper's 25 kN: lesson 'paper: A0 = 25 kN')",
            )
        self._add_numerics(gui)
        self.display_folder = gui.add_folder("Display")
        with self.display_folder:
            self.linear_overlay = gui.add_checkbox(
                "overlay linear model", False, hint="trace the linearised model too (no offset, no harmonics)"
            )
            self.show_bodies = gui.add_checkbox(
                "show frame and car body",
                False,
                hint="the car body moves ~100 times more than the magnet: use the log axis to read all three",
            )
            self.log_amp = gui.add_checkbox(
                "log amplitude axis",
                False,
                hint="logarithmic amplitude axis, so the 2 mm magnet and the 400 mm car body are both readable",
            )
        self._suspended = Quiet()  # per thread: the values being set are the panel's own
        self._on_change: list[Callable[[], None]] = []
        for h in (self.kp, self.kd, self.C_L, self.A0):
            h.on_update(lambda e: widen_to_value(e.target))  # a typed value beyond the range widens it
        for h in (self.kp, self.kd, self.C_L, self.A0, self.frange, self.harmonics, self.force, self.method,
                  self.linear_overlay):
            h.on_update(lambda _e: self._changed())

    def _add_numerics(self, gui) -> None:
        """The "Numerics" folder: frequency range, harmonics, force model and orbit method."""
        with gui.add_folder("Numerics", expand_by_default=False):
            self.frange = gui.add_multi_slider(
                "f range [Hz]",
                min=0.2,
                max=30.0,
                step=0.1,
                initial_value=(0.2, 30.0),
                hint="frequency range of the curve",
            )
            self.harmonics = gui.add_slider("harmonics H", min=1, max=9, step=1, initial_value=5)
            self.force = gui.add_dropdown(
                "force model",
                FORCE_MODELS,
                initial_value="taylor3",
                hint="linear: mu1, mu2 only; taylor3: the paper's cubic expansion; exact: rational magnet force; "
                "bounded: the physical magnet (current clipped at 0 and i_max, rail contact, set-down)",
            )
            self.method = gui.add_dropdown(
                "orbit method",
                ORBIT_METHODS,
                initial_value="auto",
                hint="auto: harmonic balance while it converges in H, shooting where the orbit switches (clipped "
                "current, contact) or more harmonics move it; hb or shooting: that method only",
            )

    # -- reading -------------------------------------------------------------------
    def params(self) -> LiftParams:
        """Current parameters from the sliders (raises ``ParameterError`` for bad values)."""
        return self.defaults.replace(**{name: float(getattr(self, name).value) for name in PARAMETERS})

    def request(self) -> LiftRequest:
        lo, hi = (float(v) for v in self.frange.value)
        return LiftRequest(
            params=self.params(),
            fmin=lo,
            fmax=hi,
            force=str(self.force.value),
            harmonics=int(self.harmonics.value),
            linear_overlay=bool(self.linear_overlay.value),
            method=str(self.method.value),
        )

    def request_or_say(self, info) -> LiftRequest | None:
        """:meth:`request`, or ``None`` with the bad parameter's message shown in the ``info`` widget."""
        try:
            return self.request()
        except ValueError as exc:
            info.content = status_html(esc(exc), "error")
            return None

    @property
    def bodies(self) -> bool:
        """Whether the frame and the car body are drawn beside the magnet."""
        return bool(self.show_bodies.value)

    @property
    def log_amplitude(self) -> bool:
        """Whether the amplitude chart has a logarithmic axis."""
        return bool(self.log_amp.value)

    @property
    def linear(self) -> bool:
        return bool(self.linear_overlay.value)

    def dofs(self) -> list[int]:
        """The DOFs to draw, magnet first."""
        return [S] + ([ZF, ZC] if self.bodies else [])

    # -- writing -------------------------------------------------------------------
    def on_change(self, callback: Callable[[], None]) -> None:
        """Call ``callback()`` after any control that changes the curve moved."""
        self._on_change.append(callback)

    def on_display(self, callback: Callable[[], None]) -> None:
        """Call ``callback()`` when a display-only option changed (no new curve)."""
        self.show_bodies.on_update(lambda _e: callback())
        self.log_amp.on_update(lambda _e: callback())

    def set_values(self, *, force: str | None = None, **values: float) -> None:
        """Set several parameter sliders (``kp=..., C_L=...``) and, with ``force``, the force model; trace one
        curve, not one per slider."""
        unknown = set(values) - set(PARAMETERS)
        if unknown:
            raise KeyError(f"not a Study A slider: {', '.join(sorted(unknown))}")
        if force is not None and force not in FORCE_MODELS:
            raise ValueError(f"force model must be one of {', '.join(FORCE_MODELS)}, got {force!r}")
        with self._suspended():
            if force is not None:
                self.force.value = force
            for name, value in values.items():
                getattr(self, name).value = float(value)
        self._changed()

    def apply(
        self,
        params: LiftParams,
        *,
        force: str | None = None,
        harmonics: int | None = None,
        frange: tuple[float, float] | None = None,
    ) -> None:
        """Take every parameter from ``params`` (the sliders show kp, kd, C_L, A0) and the numerics; one curve."""
        if force is not None and force not in FORCE_MODELS:
            raise ValueError(f"force model must be one of {', '.join(FORCE_MODELS)}, got {force!r}")
        with self._suspended():
            self.defaults = params
            for name in PARAMETERS:
                getattr(self, name).value = float(getattr(params, name))
            if force is not None:
                self.force.value = force
            if harmonics is not None:
                self.harmonics.value = int(harmonics)
            if frange is not None:
                self.frange.value = (float(frange[0]), float(frange[1]))
        self._changed()

    def _changed(self) -> None:
        if self._suspended:
            return
        for cb in self._on_change:
            cb()
