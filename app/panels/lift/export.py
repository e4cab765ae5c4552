"""Study A export: the plotted curve as CSV or JSON, or the picked solution as a rerun recording.

The CSV is the curve's one table (``Curve.table().csv()``, byte for byte what
``maglev lift frc --csv`` writes) and the JSON the curve's own ``to_dict()``
form, as ``maglev lift frc --json`` writes it, plus the picked solution.
"""

from __future__ import annotations

from collections.abc import Callable

from maglev.results import dumps
from maglev.studies import lift as study

from ..common import send_export
from .curve import CurvePanel, LiftResult
from .selection import SelectionPanel

KINDS = ("CSV", "JSON", "Recording (.rrd)")


class ExportPanel:
    """The export buttons; reads the curve and the selection, owns no computation."""

    def __init__(
        self,
        gui,
        curve: CurvePanel,
        selection: SelectionPanel,
        *,
        send_file: Callable[[str, bytes], None] | None = None,
        exaggeration: Callable[[], float] | None = None,
    ) -> None:
        self.curve = curve
        self.selection = selection
        self._send_file = send_file
        self._exaggeration = exaggeration or (lambda: 100.0)
        with gui.add_folder("Export", expand_by_default=False):
            self.buttons = gui.add_button_group(
                "export", KINDS, hint="download the plotted curves (units in the headers) or a rerun recording"
            )
            self.info = gui.add_html("")
        self.buttons.on_click(lambda e: self.export_as(e.target.value))

    def export_as(self, kind: str) -> tuple[str, bytes] | None:
        """Build the download for ``kind`` ("CSV", "JSON", "Recording (.rrd)") and send it."""
        return send_export(
            lambda: self._bytes(kind), self.info, self._send_file, "Nothing to export yet: wait for the first curve."
        )

    def _bytes(self, kind: str) -> tuple[str, bytes] | None:
        res = self.curve.result
        sol, sim = self.selection.picked()
        if res is None:
            return None
        if kind == "CSV":
            return ("lift_curve.csv", curve_csv(res.curve).encode())
        if kind == "JSON":
            return ("lift_curve.json", dumps(curve_json(res, sol)).encode())
        from maglev.recording import lift_recording

        if sol is None:
            return None
        return (
            "lift.rrd",
            lift_recording(sol, res.request.params, curve=res.curve, sim=sim, exaggeration=self._exaggeration()),
        )


def curve_csv(curve: study.Curve) -> str:
    """The curve's one table as CSV: byte for byte what ``maglev lift frc --csv`` writes."""
    return curve.table().csv()


def curve_json(res: LiftResult, sol: study.PeriodicSolution | None) -> dict:
    """The curve's own JSON form (``Curve.to_dict()``, as ``maglev lift frc --json``) with the
    parameters, the request's numerics and the picked solution."""
    r = res.request
    out = {"parameters": r.params.as_dict(), "fmin": r.fmin, "fmax": r.fmax, **res.curve.to_dict()}
    if sol is not None:
        out["selected"] = sol.to_dict()
    return out
