"""A chart's series and data reach the browser so that it never holds fewer data arrays than series.

uPlot, through uplot-react in viser's client, rebuilds a chart whose series changed with the data it holds
at that moment. If those are fewer arrays than series, the new chart's first commit reads a missing array
and throws, and uPlot's commit flag stays set: the chart never draws again (no ticks on any axis, its y
scale never set), whatever data follow. Whichever renders the client splits the messages into, every
intermediate state must have at least as many data arrays as series.
"""

from __future__ import annotations

import numpy as np

from app import plots
from app.panels.common import PlotWidget


class Recorder:
    """Stands in for the uPlot handle: records the series and data counts after every assignment."""

    def __init__(self, handle):
        object.__setattr__(self, "counts", {"series": len(handle.series), "data": len(handle.data)})
        object.__setattr__(self, "states", [])
        object.__setattr__(self, "title", handle.title)

    def __setattr__(self, name, value):
        if name in ("series", "data"):
            self.counts[name] = len(value)
            self.states.append(dict(self.counts))
        object.__setattr__(self, name, value)


def layers(n: int) -> list[plots.Layer]:
    x = np.linspace(0.0, 1.0, 20)
    return [plots.Layer(x + 0.01 * k, np.sin(x * (k + 1)), label=f"curve {k}") for k in range(n)]


def test_more_series_follow_their_data_and_fewer_go_first_and_a_cleared_chart_stays_whole(server):
    w = PlotWidget(server.gui, "order", "x", "y")
    rec = Recorder(w.handle)
    w.handle = rec
    for n in (1, 6, 2, 6):
        w.show(plots.compose(layers(n), x_label="x"))
        assert rec.counts["series"] == n + 1 and rec.counts["data"] == n + 1
    w.clear()  # an empty chart: one series, and the data to match
    assert rec.counts["series"] == rec.counts["data"] == 2
    w.show(plots.compose(layers(6), x_label="x"))  # the same series as before the clear
    assert rec.counts["series"] == rec.counts["data"] == 7
    bad = [s for s in rec.states if s["data"] < s["series"]]
    assert not bad, bad
    assert len(rec.states) >= 8  # series and data were sent along the way (the check saw them)
