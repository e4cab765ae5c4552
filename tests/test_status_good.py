"""One definition of a good status: a map counts, ranges, draws (dashboard and figure) and lists its cells alike."""

from __future__ import annotations

import numpy as np

from maglev.status import GOOD, Status, good_cells, is_good


def _map_with(statuses, values):
    """A 3 x 1 Study A map whose cells carry ``statuses`` and ``amp1_s`` ``values`` (nothing computed)."""
    from maglev.maps import make_spec
    from maglev.maps.engine import MapState

    state = MapState(make_spec("lift", ["kp=1000:3000:3", "kd=40"]))
    state.buffers["status"][:, 0] = statuses
    state.buffers["amp1_s"][:, 0] = values
    return state.dataset()


def test_good_cells_is_is_good_element_by_element():
    codes = np.array([s.value for s in Status] + [""])
    np.testing.assert_array_equal(good_cells(codes), [is_good(s) for s in Status] + [False])
    assert GOOD == {Status.COMPLETE}


def test_an_h_not_converged_cell_is_counted_ranged_and_drawn_as_not_good():
    from app.panels.map import GOOD as DRAWN
    from app.panels.map import heatmap_svg, status_table
    from maglev.figures import map_figure
    from maglev.maps.store import summarise

    statuses = [Status.COMPLETE.value, Status.H_NOT_CONVERGED.value, Status.INVALID.value]
    ds = _map_with(statuses, [1e-3, 5e-3, 9e-3])
    # the store's summary: the metric's range over the good cells only
    amp = summarise(ds)["metrics"]["amp1_s"]
    assert amp["min"] == amp["max"] == 1e-3
    # the figure: the same cells hatched
    hm = map_figure(ds, "amp1_s").charts[0].heatmap
    np.testing.assert_array_equal(hm.bad[:, 0], [False, True, True])
    # the dashboard: drawn in colour only where good, and listed as not good
    status = ds["status"].transpose("kp", "kd").values.astype(str)
    svg = heatmap_svg(ds["kp"].values, ds["kd"].values, ds["amp1_s"].values * 1e3, status, ("kp", "kd", "amp1_s"),
                      good_status=tuple(DRAWN))
    assert svg.count('fill="url(#hatch)"') == 2
    table = status_table(ds["kp"].values, ds["kd"].values, status, ("kp", "kd"))
    assert "h_not_converged" in table and "invalid" in table and "complete" not in table
