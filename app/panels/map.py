"""The "Design map" view: a study over two axes, computed in the background on a local Dask cluster.

Choose a study, two axes (grid specs such as ``700:7000:12``) and a metric;
every other parameter and the run settings are taken from the current
sliders of that study's panel. Cells fill in as they finish (the heatmap is
redrawn after every finished task, and once more when the map has finished,
so the status always ends on "finished", "cancelled" or the error), a new
request cancels the running map (latest request wins), and *Cancel* stops
it. The heatmap (:mod:`.map_svg`) fills the map's plot panel, which is
widened to :data:`PANEL_WIDTH` for it: values in mm, mm·s or Hz, plain or
SI-prefixed ticks, a labelled colour bar, a cell's value and status on hover,
and PNG/SVG of the map for slides (:func:`maglev.figures.map_figure`). A
cell is chosen with two index sliders; *Open in panel* sets that study's
sliders to it and traces it.

The cluster (:class:`MapCluster`) is started on the first map and kept for
the dashboard's lifetime, so later maps do not pay for starting it.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from maglev.errors import MaglevError
from maglev.figures.units import display_unit, number
from maglev.maps import MapJob, get_study, make_spec, start_map
from maglev.status import GOOD as GOOD_STATUSES
from maglev.status import Status

from .common import FIGURE_FORMATS, esc, status_html
from .map_svg import colour, heatmap_svg

log = logging.getLogger(__name__)

STUDY_A, STUDY_B, STUDY_C = "A - Lift", "B - Guideway", "C - Coupled"  # the dashboard's study labels


@dataclass(frozen=True)
class MapChoice:
    """What the view offers per study: its map study, axes with default specs, default metric."""

    study: str
    axes: dict[str, str]  # axis name -> default spec
    metric: str


CHOICES = {
    STUDY_A: MapChoice("lift", {"kp": "700:7000:12", "kd": "10:80:8", "C_L": "0:2:6", "A0": "1e3:3e4:6:log"},
                       "amp1_s"),
    STUDY_B: MapChoice("guideway", {f"f{k}": "" for k in range(1, 5)}, "ripple_gap"),
    STUDY_C: MapChoice("coupled", {"kp": "700:7000:8", "kd": "10:80:6", "C_L": "0:2:6", "A0": "1e3:3e4:6:log"},
                       "amp1_gap"),
}
#: statuses drawn in colour: the good ones (maglev.status), as the map counts them; every other is hatched grey
GOOD = frozenset(s.value for s in GOOD_STATUSES)
#: metrics computed only when they are the one shown (Floquet stability, a second solve per curve)
COSTLY = frozenset({"unstable_fraction", "h_check"})
PANEL_WIDTH = 700  # px: the map's plot panel (the other studies' panels stay narrow for the 3D view)
STUDY_MAP = "Design map"  # the dashboard's label of this view
__all__ = ["CHOICES", "MapChoice", "MapCluster", "MapPanel", "colour", "heatmap_svg", "status_table"]


class MapCluster:
    """A local Dask cluster started on first use and closed by :meth:`close` (one per dashboard)."""

    def __init__(self, workers: int | None = None) -> None:
        self._lock = threading.Lock()
        self._client = None
        self._closer: Callable[[], None] | None = None
        self.workers = workers

    @property
    def started(self) -> bool:
        with self._lock:
            return self._client is not None

    def client(self):
        from maglev.maps import connect

        with self._lock:
            if self._client is None:
                self._client, self._closer, _ = connect(None, self.workers)
            return self._client

    def close(self) -> None:
        with self._lock:
            closer, self._client, self._closer = self._closer, None, None
        if closer is not None:
            closer()


def _fmt(v: float) -> str:
    return number(v, 4)


def status_table(xs, ys, status: np.ndarray, names: tuple[str, str]) -> str:
    """An HTML table of the cells whose status is not drawn in colour."""
    rows = [f"<tr><td>{_fmt(xs[i])}</td><td>{_fmt(ys[j])}</td><td>{esc(str(status[i, j]))}</td></tr>"
            for i in range(len(xs)) for j in range(len(ys))
            if status[i, j] != "" and str(status[i, j]) not in GOOD]
    if not rows:
        return ""
    head = f"<tr><th>{esc(names[0])}</th><th>{esc(names[1])}</th><th>status</th></tr>"
    return f"<table style='font-size:0.8em'>{head}{''.join(rows[:40])}</table>" + (
        f"<p>... and {len(rows) - 40} more</p>" if len(rows) > 40 else "")


def _around(v: float, n: int = 8) -> str:
    a, b = sorted((0.5 * v, 1.5 * v)) if v else (-1.0, 1.0)
    return f"{a:.4g}:{b:.4g}:{n}"


class MapPanel:
    """The "Design map" folder (controls) and its plot tab (heatmap, status table) for one browser."""

    def __init__(self, gui, plot_area, session, *, cluster: MapCluster | None = None, visible: bool = False) -> None:
        self.session = session
        self._own_cluster = cluster is None
        self._request_lock = threading.Lock()
        self.cluster = cluster or MapCluster()
        self.job: MapJob | None = None
        self._closed = False
        self._lock = threading.Lock()
        self._draw_lock = threading.Lock()
        self.folder = gui.add_folder("Design map", expand_by_default=True, visible=visible)
        with self.folder:
            gui.add_markdown("A study over two axes: every other parameter and the run settings come from the "
                             "current sliders of that study. Axes: `start:stop:n` (`:log` for log spacing) or a list.")
            self.study = gui.add_dropdown("study", tuple(CHOICES), initial_value=STUDY_A)
            self.x_name = gui.add_dropdown("x axis", ("kp",), initial_value="kp")
            self.x_spec = gui.add_text("x values", "")
            self.y_name = gui.add_dropdown("y axis", ("kd",), initial_value="kd")
            self.y_spec = gui.add_text("y values", "")
            self.metric = gui.add_dropdown("metric", ("amp1_s",), initial_value="amp1_s")
            self.compute_button = gui.add_button("Compute map")
            self.cancel_button = gui.add_button("Cancel")
            self.boundary_button = gui.add_button("Trace boundaries", hint="the plane's stability boundaries by "
                                                  "continuation (Study A, Study C), drawn over the map")
            self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self.info = gui.add_html("")
            self.pick_x = gui.add_slider("cell x index", min=0, max=1, step=1, initial_value=0)
            self.pick_y = gui.add_slider("cell y index", min=0, max=1, step=1, initial_value=0)
            self.cell_info = gui.add_html("")
            self.open_button = gui.add_button("Open in panel")
        with plot_area:
            self.title = gui.add_html("")
            self.heatmap = gui.add_html("<p>Choose two axes and press <b>Compute map</b>.</p>")
            self.figure = gui.add_button_group("figure", FIGURE_FORMATS, visible=False,
                                               hint="the map as a PNG or SVG figure for slides")
            self.table = gui.add_html("")
        panel = getattr(session, "plot_panels", {}).get(STUDY_MAP)
        if panel is not None:  # the heatmap gets the room of a chart on a slide, not of a sidebar plot
            panel.set_width(PANEL_WIDTH)
        self.figure.on_click(lambda e: self._export_clicked(e))
        self.study.on_update(lambda _e: self._study_changed())
        self.x_name.on_update(lambda _e: self._axis_changed(self.x_name, self.x_spec))
        self.y_name.on_update(lambda _e: self._axis_changed(self.y_name, self.y_spec))
        self.metric.on_update(lambda _e: self.redraw())
        for h in (self.pick_x, self.pick_y):
            h.on_update(lambda _e: self.redraw())
        self.compute_button.on_click(lambda _e: self._request_in_background())
        self.cancel_button.on_click(lambda _e: self.cancel())
        self.boundaries: tuple | None = None  # (job, boundary JSON) of the shown map
        self.boundary_button.on_click(lambda _e: threading.Thread(target=self.trace_boundaries, daemon=True,
                                                                  name="map-boundaries").start())
        self.open_button.on_click(lambda _e: self.open_cell())
        self._study_changed()

    # -- choices ---------------------------------------------------------------------
    def _default_spec(self, name: str) -> str:
        if self.study.value == STUDY_B:
            return _around(float(self.session.guideway.K[int(name[1]) - 1]))
        return CHOICES[self.study.value].axes[name]

    def _axis_changed(self, name_handle, spec_handle) -> None:
        spec_handle.value = self._default_spec(str(name_handle.value))

    def _study_changed(self) -> None:
        choice = CHOICES[self.study.value]
        names = tuple(choice.axes)
        self.x_name.options, self.y_name.options = names, names
        self.x_name.value, self.y_name.value = names[0], names[1]
        self.metric.options = get_study(choice.study).metric_names
        self.metric.value = choice.metric
        if self.study.value != STUDY_B:  # Study B's defaults need its panel (read at request time)
            self.x_spec.value, self.y_spec.value = choice.axes[names[0]], choice.axes[names[1]]

    def base(self) -> tuple[object, dict]:
        """The fixed parameters and run settings: the current sliders of the chosen study."""
        s, which = self.session, self.study.value
        if which == STUDY_A:
            r = s.lift.controls.request()
            return r.params, {"fmin": r.fmin, "fmax": r.fmax, "harmonics": r.harmonics, "force": r.force}
        if which == STUDY_B:
            g = s.guideway
            return g.params(), {"gain": [float(k) for k in g.K], "scenario": str(g.scenario.value),
                                "current": str(g.current.value), "t_end": float(g.t_end.value)}
        c = s.coupled
        lo, hi = (float(v) for v in c.f_range.value)
        return c.params(), {"fmin": lo, "fmax": hi, "harmonics": int(c.harmonics.value)}

    # -- running ---------------------------------------------------------------------
    def _request_in_background(self) -> None:
        """The button: the first map also starts the local cluster (~2 s), so it runs off the GUI callback."""
        if not self.cluster.started:
            self.info.content = status_html("starting the local Dask cluster ...", "info")
        def run() -> None:
            with self._request_lock:  # presses in a row: each cancels the map before it, in order
                self.request()

        threading.Thread(target=run, name="map-request", daemon=True).start()

    def request(self, *, client=None) -> MapJob | None:
        """Start the map of the current choices (cancelling a running one); None with a message on bad input."""
        x, y = str(self.x_name.value), str(self.y_name.value)
        for name, spec in ((x, self.x_spec), (y, self.y_spec)):
            if not spec.value.strip():
                spec.value = self._default_spec(name)
        try:
            if x == y:
                raise ValueError("choose two different axes")
            params, settings = self.base()
            definition = get_study(CHOICES[self.study.value].study)
            metric = str(self.metric.value)
            metrics = [m for m in definition.metric_names if m not in COSTLY or m == metric]
            spec = make_spec(definition.name, [f"{x}={self.x_spec.value}", f"{y}={self.y_spec.value}"],
                             params=params, settings=settings, metrics=metrics)
        except (MaglevError, ValueError) as exc:
            self.info.content = status_html(f"<b>Cannot compute this map:</b> {esc(exc)}", "error")
            return None
        self.cancel()
        self.pick_x.max, self.pick_y.max = max(1, spec.grid.shape[0] - 1), max(1, spec.grid.shape[1] - 1)
        self.info.content = status_html(f"starting {spec.grid.size} cells ...", "info")
        started: list[MapJob] = []  # the job once start_map returns: a fast first task reports before that
        with self._lock:
            self.job = job = start_map(spec, client=client or self.cluster.client(),
                                       on_progress=lambda _p: self._progress(started[0] if started else None))
            started.append(job)
        self.progress.value, self.progress.visible = 0.0, True
        self.heatmap.content = status_html(f"Computing the map of {esc(x)} against {esc(y)}: {spec.grid.size} cells "
                                           "(they appear as they finish) ...", "info")
        threading.Thread(target=self._watch, args=(job,), name="map-watch", daemon=True).start()
        return job

    def trace_boundaries(self) -> dict | None:
        """The shown map's boundaries (:func:`maglev.maps.boundaries.map_boundaries`, off the GUI callback),
        drawn over it; a map changed meanwhile keeps none of them (the latest map wins)."""
        from maglev.maps.boundaries import map_boundaries

        job = self.current()
        if job is None:
            self.info.content = status_html("Compute a map first: its boundaries are traced in its plane.", "error")
            return None
        self.info.content = status_html("Tracing the map's boundaries by continuation ...", "info")
        try:
            b = map_boundaries(job.spec)
        except MaglevError as exc:
            self.info.content = status_html(f"<b>No boundaries:</b> {esc(exc)}", "error")
            return None
        if job is self.current() and not self._closed:
            self.boundaries = (job, b)
            self.info.content = status_html(f"[{esc(b['status'])}] {esc(b['message'])}",
                                            "info" if b["status"] == "complete" else "error")
            self.redraw()
        return b

    def current(self) -> MapJob | None:
        """The shown map (read once per use: a new request may replace it from another thread)."""
        with self._lock:
            return self.job

    def cancel(self) -> None:
        job = self.current()
        if job is not None and not job.done:
            job.cancel()

    def _progress(self, job: MapJob | None) -> None:
        if job is not None and job is self.current() and not self._closed:  # a map of a closed browser draws nothing
            self.redraw()

    def _watch(self, job: MapJob) -> None:
        """Draw the finished state once the map's thread ends (the last progress call comes before it)."""
        try:
            job.wait()
        except Exception:  # noqa: BLE001 - the error is in job.error, drawn below
            log.warning("design map failed", exc_info=job.error)
        if job is self.current() and not self._closed:
            try:
                self.redraw()
            except Exception:  # noqa: BLE001 - a browser gone between the check and the draw
                log.debug("final redraw of a design map failed", exc_info=True)

    # -- drawing ---------------------------------------------------------------------
    def heatmap_data(self, job: MapJob | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """``(xs, ys, values, status)`` of ``job`` (the current map) and metric (values shape (len(xs), len(ys)))."""
        job = self.current() if job is None else job
        if job is None:
            return None
        ds = job.dataset()
        x, y = job.spec.grid.names
        metric = str(self.metric.value)
        if metric not in ds:
            metric = job.spec.metrics[0]
        return (ds[x].values, ds[y].values, ds[metric].transpose(x, y).values,
                ds["status"].transpose(x, y).values.astype(str))

    def _metric(self, job: MapJob) -> tuple[str, float, str]:
        """The shown metric, the factor to its displayed unit and that unit (mm for m, mm·s for m s)."""
        name = str(self.metric.value) if str(self.metric.value) in job.spec.metrics else job.spec.metrics[0]
        unit = job.spec.definition.metrics[job.spec.definition.metric_names.index(name)].unit
        return (name, *display_unit(unit))

    def redraw(self) -> None:
        """Draw the current map (from the map's thread, the watcher or a GUI callback: one at a time)."""
        with self._draw_lock:
            self._redraw()

    def _redraw(self) -> None:
        job = self.current()
        data = self.heatmap_data(job)
        if data is None:
            return
        xs, ys, values, status = data
        name, factor, unit = self._metric(job)
        values = values * factor
        pick = (min(int(self.pick_x.value), len(xs) - 1), min(int(self.pick_y.value), len(ys) - 1))
        x, y = job.spec.grid.names
        d = job.spec.definition
        xu, yu = (display_unit(d.axis_attrs(n)["units"])[1] for n in (x, y))
        long = d.metrics[d.metric_names.index(name)].long_name
        self.title.content = (f'<div style="font-size:0.95em;font-weight:600;padding:4px 2px">{esc(name)}: '
                              f"{esc(long)}</div>")
        self.heatmap.content = heatmap_svg(xs, ys, values, status, (x, y, name), (xu, yu, unit), pick,
                                           good_status=tuple(GOOD), overlay=self._overlay(job, xs, ys))
        self.table.content = status_table(xs, ys, status, (x, y))
        i, j = pick
        state = esc(str(status[i, j]) or "not computed yet")
        self.cell_info.content = (f"cell {x} = {_fmt(xs[i])} {xu}, {y} = {_fmt(ys[j])} {yu}: {state}, "
                                  f"{name} = {_fmt(values[i, j])} {unit}")
        self._show_state(job, int(np.count_nonzero(status != "")), values.size)

    def _overlay(self, job: MapJob, xs, ys) -> list:
        from maglev.figures.boundary import COLORS, MARKED, boundary_in_cells

        got = self.boundaries
        if got is None or got[0] is not job:
            return []
        x, y = job.spec.grid.names
        return [(px, py, COLORS.get(kind, MARKED)) for kind, px, py in boundary_in_cells(got[1], xs, ys, x, y)
                if kind != "special"]

    def _show_state(self, job: MapJob, done: int, total: int) -> None:
        """computing (with rate and time left), finished, cancelled or failed: the words and the progress bar."""
        p = job.progress
        if not job.done:
            rate = f", {p.rate:.2g} cells/s" if p is not None and p.rate else ""
            left = f", about {p.eta:.0f} s left" if p is not None and p.rate and np.isfinite(p.eta) else ""
            text, kind = f"computing: {done} of {total} cells{rate}{left}", "info"
        elif job.error is not None:
            text, kind = f"<b>failed:</b> {esc(job.error)} ({done} of {total} cells)", "error"
        elif job.result is not None and job.result.status == Status.CANCELLED:
            text, kind = f"cancelled: {done} of {total} cells", "warn"
        else:
            r = job.result
            bad = sum(r.failed.values()) if r is not None else 0
            secs = f" in {r.seconds:.1f} s" if r is not None else ""
            text = f"<b>finished:</b> {done} of {total} cells{secs}" + (f", {bad} not complete" if bad else "")
            kind = "ok"
        self.progress.value = 100.0 * done / max(total, 1)
        self.progress.visible = not job.done
        self.figure.visible = done > 0
        self.info.content = status_html(text, kind)  # last: whoever reads "finished" sees the rest done

    # -- figures -------------------------------------------------------------------
    def figure_bytes(self, fmt: str) -> tuple[str, bytes] | None:
        """The map as a PNG or SVG figure (:func:`maglev.figures.map_figure`), or ``None`` without a map."""
        from maglev.figures import map_figure, render

        job = self.current()
        if job is None:
            return None
        name = self._metric(job)[0]
        fig = map_figure(job.dataset(), name)
        return f"map_{job.spec.study}_{name}.{fmt}", render(fig, fmt)

    def _export_clicked(self, event) -> None:
        fmt, client = str(event.target.value).lower(), event.client

        def run() -> None:
            try:
                out = self.figure_bytes(fmt)
                if out is not None and client is not None:
                    client.send_file_download(out[0], out[1], save_immediately=True)
            except Exception:  # noqa: BLE001 - logged; the map view stays usable
                log.exception("exporting the design map as %s failed", fmt)

        threading.Thread(target=run, name="map-figure", daemon=True).start()

    def open_cell(self) -> dict | None:
        """Set the chosen study's sliders to the picked cell and trace it; returns the values set."""
        job = self.current()
        data = self.heatmap_data(job)
        if data is None:
            return None
        xs, ys, _, _ = data
        i, j = min(int(self.pick_x.value), len(xs) - 1), min(int(self.pick_y.value), len(ys) - 1)
        x, y = job.spec.grid.names
        values = {x: float(xs[i]), y: float(ys[j])}
        label = {"lift": STUDY_A, "guideway": STUDY_B, "coupled": STUDY_C}[job.spec.study]
        s = self.session
        s.open(label)
        if label == STUDY_A:
            s.lift.controls.set_values(**values)
        elif label == STUDY_B:
            K = np.array(s.guideway.K, dtype=float)
            for name, v in values.items():
                K[int(name[1]) - 1] = v
            s.guideway.set_gains(K, source="design map")
        else:
            s.coupled.set_values(**values)
        return values

    def close(self) -> None:
        self._closed = True
        self.cancel()
        if self._own_cluster:
            self.cluster.close()
