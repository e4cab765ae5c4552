"""Study A panel: amplitude-frequency curves of the two-stage suspension under aerodynamic lift.

:class:`LiftPanel` only arranges its sub-panels, each of which owns its
widgets, state and worker:

- :mod:`.controls` - the parameter, numerics and display widgets (``LiftControls``);
- :mod:`.curve` - the traced curve, its plots and the reference pins (``CurvePanel``);
- :mod:`.selection` - the picked periodic solution and its time-integration check (``SelectionPanel``);
- :mod:`.sweep` - parameter curves at a fixed frequency (``SweepPanel``);
- :mod:`app.panels.boundary` - stability boundaries in two parameters (``BoundaryPanel``, shared with Study C);
- :mod:`.export` - CSV, JSON and rerun downloads (``ExportPanel``).
"""

from __future__ import annotations

from collections.abc import Callable

from ...animation import Track
from .. import help as help_text
from ..boundary import BoundaryPanel, BoundarySource
from ..common import help_box
from ..loop_analysis import LoopAnalysisView, lift_source
from ..state import DashboardState
from .controls import DOF_COLORS, DOF_NAMES, ZC, ZF, LiftControls, LiftRequest, S
from .curve import CurvePanel, LiftResult, two_branches
from .export import ExportPanel, curve_csv, curve_json
from .selection import SelectionPanel
from .sweep import SweepPanel

__all__ = [
    "LiftPanel",
    "LiftControls",
    "LiftRequest",
    "LiftResult",
    "CurvePanel",
    "SelectionPanel",
    "SweepPanel",
    "ExportPanel",
    "curve_csv",
    "curve_json",
    "two_branches",
    "S",
    "ZF",
    "ZC",
    "DOF_COLORS",
    "DOF_NAMES",
]


class LiftPanel:
    """Study A for one client: the folder with its sub-panels, and the plot area."""

    def __init__(
        self,
        gui,
        plot_area,
        *,
        on_track: Callable[[Track | None], None] | None = None,
        send_file: Callable[[str, bytes], None] | None = None,
        exaggeration: Callable[[], float] | None = None,
        flush: Callable[[], None] | None = None,
    ) -> None:
        self.folder = gui.add_folder("Study A - aerodynamic lift", expand_by_default=True)
        with self.folder:
            gui.add_markdown(
                "Car body, magnet frame and electromagnet under periodic lift "
                "`F_L0 + A0 sin(2 pi f t)`, PD-controlled magnet current. Curves by incremental "
                "harmonic balance with arc-length continuation, and by shooting where the orbit clips the current "
                "or strikes the rail (small squares)."
            )
            self.help = help_box(gui, help_text.LIFT)
            self.controls = LiftControls(gui)
            self.curve = CurvePanel(gui, plot_area, self.controls, flush=flush)
            self.selection = SelectionPanel(gui, plot_area, self.controls, self.curve, on_track=on_track)
            self.sweep = SweepPanel(gui, plot_area, self.controls)
            self.boundaries = BoundaryPanel(gui, plot_area, self.boundary_source())
            self.export = ExportPanel(gui, self.curve, self.selection, send_file=send_file, exaggeration=exaggeration)
            self.loop = LoopAnalysisView(gui, plot_area, lift_source(self.controls), default_over="kp")
        self._parts = (self.curve, self.selection, self.sweep, self.boundaries, self.loop)
        self.loop.request()

    def boundary_source(self) -> BoundarySource:
        """The Stability boundaries view's handle on this panel (its model, sliders and picked frequency)."""
        from maglev.studies.lift import LiftModel

        c = self.controls

        def model():
            req = c.request_or_say(self.boundaries.info)
            return None if req is None else (LiftModel(req.params, req.force), req.harmonics)

        return BoundarySource("lift", model, lambda name: getattr(c, name), c.set_values, c.on_change,
                              self.selection.f_pick)

    def request_curve(self) -> None:
        """Trace the curve of the current controls (non-blocking)."""
        self.curve.request()

    def track(self) -> Track | None:
        """The picked solution's animation track (``None`` before the first curve)."""
        return self.selection.track()

    def export_as(self, kind: str) -> tuple[str, bytes] | None:
        return self.export.export_as(kind)

    def state_file(self) -> DashboardState:
        """The panel's state for a state file (parameters and numerics)."""
        r = self.controls.request()
        return DashboardState(
            "A",
            r.params,
            {
                "force": r.force,
                "harmonics": r.harmonics,
                "fmin": r.fmin,
                "fmax": r.fmax,
                "f_pick": float(self.selection.f_pick.value),
            },
        )

    def apply_state(self, st: DashboardState) -> None:
        """Open on a state file's Study A parameters and numerics (one curve trace)."""
        s = st.settings
        frange = (s["fmin"], s["fmax"]) if "fmin" in s and "fmax" in s else None
        if "f_pick" in s:
            self.selection.f_pick.value = float(s["f_pick"])
        self.controls.apply(st.params, force=s.get("force"), harmonics=s.get("harmonics"), frange=frange)

    def close(self) -> None:
        for part in self._parts:
            part.close()
