"""The figure of a stability boundary: its curves in the (P1, P2) plane, one colour per kind, and the
codimension-two points marked (the dashboard's "Stability boundaries" chart)."""

from __future__ import annotations

import numpy as np

from .chart import Chart, Figure, Line
from .units import with_unit

COLORS = {"fold": "#1f6fd1", "pd": "#d1352b", "ns": "#7d4cc2", "equilibrium": "#2b3138"}
WORDS = {"fold": "fold", "pd": "period doubling", "ns": "Neimark-Sacker", "equilibrium": "equilibrium"}
MARKED = "#e08a1e"


def boundary_figure(b, *, title: str = "") -> Figure:
    """Every curve of ``b`` (a :class:`maglev.boundaries.Boundary`) and its special points."""
    lines, seen = [], set()
    for c in b.curves:
        label = "" if c.kind in seen else WORDS[c.kind]
        seen.add(c.kind)
        lines.append(Line(np.asarray(c.p1) * b.scale1, c.p2, color=COLORS[c.kind], label=label))
    special = [p for p in b.codim2 if p.kind not in ("leaves_validity", "enters_validity")]
    if special:
        lines.append(Line([p.p1 * b.scale1 for p in special], [p.p2 for p in special], color=MARKED, markers=True,
                          marker_size=9.0, label=", ".join(sorted({p.kind.replace("_", " ") for p in special}))))
    note = f"[{b.status.value}] {b.message}"
    chart = Chart("Stability boundaries", with_unit(b.key1, "rad/s" if b.scale1 != 1.0 else b.units[0]),
                  with_unit(b.param2, b.units[1]), lines, log_x=b.param1 == "f", note=note[:300])
    return Figure([chart], title=title)


__all__ = ["boundary_figure"]
