"""Study A export: the plotted curve as CSV or JSON, or the picked solution as a rerun recording.

TO MOVE to the library: ``curve_csv`` becomes ``curve.table().csv()`` (with the
``branch`` column, byte for byte what ``maglev lift frc --csv`` writes) and
``curve_json`` the curve's own JSON form; the panel calls only these two
functions, so the switch is a change here and nowhere else.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from maglev.models.lift import DOFS
from maglev.results import csv_text, dumps
from maglev.studies import lift as study

from ..common import send_export
from .curve import CurvePanel, LiftResult
from .selection import SelectionPanel

KINDS = ("CSV", "JSON", "Recording (.rrd)")


class ExportPanel:
    """The export buttons; reads the curve and the selection, owns no computation."""

    def __init__(self, gui, curve: CurvePanel, selection: SelectionPanel, *, send_file: Callable[[str, bytes], None] | None = None, exaggeration: Callable[[], float] | None = None) -> None:
        self.curve = curve
        self.selection = selection
        self._send_file = send_file
        self._exaggeration = exaggeration or (lambda: 100.0)
        with gui.add_folder("Export", expand_by_default=False):
            self.buttons = gui.add_button_group("export", KINDS, hint="download the plotted curves (units in the headers) or a rerun recording")
            self.info = gui.add_html("")
        self.buttons.on_click(lambda e: self.export_as(e.target.value))

    def export_as(self, kind: str) -> tuple[str, bytes] | None:
        """Build the download for ``kind`` ("CSV", "JSON", "Recording (.rrd)") and send it."""
        return send_export(lambda: self._bytes(kind), self.info, self._send_file,
                           "Nothing to export yet: wait for the first curve.")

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
        return ("lift.rrd", lift_recording(sol, res.request.params, curve=res.curve, sim=sim, exaggeration=self._exaggeration()))


def curve_csv(curve: study.Curve) -> str:
    """The curve as CSV with units in the header."""
    amp = np.asarray(curve.amplitude1, dtype=float)
    a0 = np.asarray(curve.a0, dtype=float)
    stable = np.asarray([np.nan if s is None else float(bool(s)) for s in curve.stable])
    header = [f"{curve.parameter} [{curve.unit}]", "stable [1/0]"]
    cols = [np.asarray(curve.values, dtype=float), stable]
    for j, d in enumerate(DOFS):
        header.append(f"amplitude1_{d} [m]")
        cols.append(amp[:, j])
    for j, d in enumerate(DOFS):
        header.append(f"a0_{d} [m]")
        cols.append(a0[:, j])
    return csv_text(header, cols)


def curve_json(res: LiftResult, sol: study.PeriodicSolution | None) -> dict:
    """The curve, its request and the picked solution as a JSON-ready dict."""
    c = res.curve
    r = res.request
    out = {
        "study": "A (aerodynamic lift)",
        "parameters": r.params.as_dict(),
        "units": {"f": "Hz", "amplitude1": "m", "a0": "m"},
        "force": r.force,
        "harmonics": r.harmonics,
        "curve": {
            "parameter": c.parameter,
            "unit": c.unit,
            "dofs": list(DOFS),
            "values": np.asarray(c.values, float),
            "amplitude1": np.asarray(c.amplitude1, float),
            "a0": np.asarray(c.a0, float),
            "stable": [None if s is None else bool(s) for s in c.stable],
            "folds": [{"index": int(fd.index), "value": float(fd.value), "kind": str(fd.kind)} for fd in c.folds],
            "complete": bool(c.complete),
            "message": str(c.message),
        },
    }
    if sol is not None:
        out["selected"] = sol.to_dict()
    return out
