"""The "Design map" view: a study over two axes, computed in the background on a local Dask cluster.

Choose a study, two axes (grid specs such as ``700:7000:12``) and a metric;
every other parameter and the run settings are taken from the current
sliders of that study's panel. Cells fill in as they finish (the heatmap is
redrawn after every finished task), a new request cancels the running map
(latest request wins), and *Cancel* stops it. The heatmap is an SVG drawn
here with numpy (fast, crisp at any size, no plotting library in the
browser): a colour bar with the metric's unit, cells that failed or are
invalid hatched grey with their status on hover and in a table. A cell is
chosen with two index sliders; *Open in panel* sets that study's sliders to
it and traces it.

The cluster (:class:`MapCluster`) is started on the first map and kept for
the dashboard's lifetime, so later maps do not pay for starting it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from maglev.errors import MaglevError
from maglev.maps import MapJob, get_study, make_spec, start_map
from maglev.status import Status

from .common import esc, status_html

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
#: statuses drawn in colour (their metric is a number); every other status is hatched grey
GOOD = frozenset({Status.COMPLETE.value, Status.H_NOT_CONVERGED.value})
#: metrics computed only when they are the one shown (Floquet stability, a second solve per curve)
COSTLY = frozenset({"unstable_fraction", "h_check"})
_VIRIDIS = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float)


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


def colour(t: float) -> str:
    """Viridis at ``t`` in [0, 1] as ``#rrggbb`` (linear between five stops)."""
    x = min(max(float(t), 0.0), 1.0) * (len(_VIRIDIS) - 1)
    k = min(int(x), len(_VIRIDIS) - 2)
    rgb = _VIRIDIS[k] + (x - k) * (_VIRIDIS[k + 1] - _VIRIDIS[k])
    return "#" + "".join(f"{int(round(c)):02x}" for c in rgb)


def _fmt(v: float) -> str:
    return f"{v:.3g}"


def heatmap_svg(xs, ys, values: np.ndarray, status: np.ndarray, labels: tuple[str, str, str], pick=None) -> str:
    """The SVG heatmap: ``values``/``status`` of shape (len(xs), len(ys)); labels (x, y, metric with unit)."""
    nx, ny = len(xs), len(ys)
    cw, ch, left, top = 32, 24, 70, 10
    w, h = left + nx * cw + 90, top + ny * ch + 50
    good = (np.isin(status, list(GOOD))) & np.isfinite(values)
    lo, hi = (float(values[good].min()), float(values[good].max())) if good.any() else (0.0, 1.0)
    span = hi - lo or 1.0
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="100%" viewBox="0 0 {w} {h}" font-size="10">',
           '<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" '
           'patternTransform="rotate(45)"><rect width="6" height="6" fill="#ccc"/>'
           '<line x1="0" y1="0" x2="0" y2="6" stroke="#888" stroke-width="2"/></pattern></defs>']
    for i in range(nx):
        for j in range(ny):
            x0, y0 = left + i * cw, top + (ny - 1 - j) * ch
            st = str(status[i, j])
            if st == "":
                fill, tip = "#f4f4f4", "not computed yet"
            elif good[i, j]:
                fill, tip = colour((values[i, j] - lo) / span), f"{_fmt(values[i, j])} ({st})"
            else:
                fill, tip = "url(#hatch)", st
            out.append(f'<rect x="{x0}" y="{y0}" width="{cw}" height="{ch}" fill="{fill}" stroke="#fff">'
                       f'<title>{esc(labels[0])}={_fmt(xs[i])}, {esc(labels[1])}={_fmt(ys[j])}: '
                       f'{esc(tip)}</title></rect>')
    if pick is not None:
        i, j = pick
        out.append(f'<rect x="{left + i * cw}" y="{top + (ny - 1 - j) * ch}" width="{cw}" height="{ch}" '
                   'fill="none" stroke="red" stroke-width="2"/>')
    for i in range(0, nx, max(1, nx // 6)):
        out.append(f'<text x="{left + (i + 0.5) * cw}" y="{top + ny * ch + 12}" text-anchor="middle">'
                   f'{_fmt(xs[i])}</text>')
    for j in range(0, ny, max(1, ny // 6)):
        out.append(f'<text x="{left - 4}" y="{top + (ny - 1 - j + 0.6) * ch}" text-anchor="end">{_fmt(ys[j])}</text>')
    out.append(f'<text x="{left + nx * cw / 2}" y="{top + ny * ch + 28}" text-anchor="middle">{esc(labels[0])}</text>')
    out.append(f'<text x="12" y="{top + ny * ch / 2}" transform="rotate(-90 12 {top + ny * ch / 2})" '
               f'text-anchor="middle">{esc(labels[1])}</text>')
    bx = left + nx * cw + 12
    for k in range(20):  # colour bar, high at the top
        out.append(f'<rect x="{bx}" y="{top + k * ny * ch / 20}" width="14" height="{ny * ch / 20 + 0.5}" '
                   f'fill="{colour(1 - k / 19)}"/>')
    out.append(f'<text x="{bx + 18}" y="{top + 8}">{_fmt(hi)}</text>'
               f'<text x="{bx + 18}" y="{top + ny * ch}">{_fmt(lo)}</text>'
               f'<text x="{bx}" y="{top + ny * ch + 28}">{esc(labels[2])}</text></svg>')
    return "".join(out)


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
            self.info = gui.add_html("")
            self.pick_x = gui.add_slider("cell x index", min=0, max=1, step=1, initial_value=0)
            self.pick_y = gui.add_slider("cell y index", min=0, max=1, step=1, initial_value=0)
            self.cell_info = gui.add_html("")
            self.open_button = gui.add_button("Open in panel")
        with plot_area:
            self.heatmap = gui.add_html("<p>Choose two axes and press <b>Compute map</b>.</p>")
            self.table = gui.add_html("")
        self.study.on_update(lambda _e: self._study_changed())
        self.x_name.on_update(lambda _e: self._axis_changed(self.x_name, self.x_spec))
        self.y_name.on_update(lambda _e: self._axis_changed(self.y_name, self.y_spec))
        self.metric.on_update(lambda _e: self.redraw())
        for h in (self.pick_x, self.pick_y):
            h.on_update(lambda _e: self.redraw())
        self.compute_button.on_click(lambda _e: self._request_in_background())
        self.cancel_button.on_click(lambda _e: self.cancel())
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
        with self._lock:
            self.job = job = start_map(spec, client=client or self.cluster.client(),
                                       on_progress=lambda _p: self._progress(job))
        return job

    def cancel(self) -> None:
        with self._lock:
            job = self.job
        if job is not None and not job.done:
            job.cancel()

    def _progress(self, job: MapJob) -> None:
        if job is self.job and not self._closed:  # a map of a closed browser draws nothing
            self.redraw()

    # -- drawing ---------------------------------------------------------------------
    def heatmap_data(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """``(xs, ys, values, status)`` of the current map and metric (values shape (len(xs), len(ys)))."""
        job = self.job
        if job is None:
            return None
        ds = job.dataset()
        x, y = job.spec.grid.names
        metric = str(self.metric.value)
        if metric not in ds:
            metric = job.spec.metrics[0]
        return (ds[x].values, ds[y].values, ds[metric].transpose(x, y).values,
                ds["status"].transpose(x, y).values.astype(str))

    def redraw(self) -> None:
        data, job = self.heatmap_data(), self.job
        if data is None:
            return
        xs, ys, values, status = data
        ds_metric = str(self.metric.value) if str(self.metric.value) in job.spec.metrics else job.spec.metrics[0]
        unit = job.spec.definition.metrics[job.spec.definition.metric_names.index(ds_metric)].unit
        pick = (min(int(self.pick_x.value), len(xs) - 1), min(int(self.pick_y.value), len(ys) - 1))
        x, y = job.spec.grid.names
        self.heatmap.content = heatmap_svg(xs, ys, values, status, (x, y, f"{ds_metric} [{unit}]"), pick)
        self.table.content = status_table(xs, ys, status, (x, y))
        i, j = pick
        self.cell_info.content = (f"cell {x} = {_fmt(xs[i])}, {y} = {_fmt(ys[j])}: "
                                  f"{esc(str(status[i, j]) or 'not computed yet')}, "
                                  f"{ds_metric} = {_fmt(values[i, j])} {unit}")
        p = job.progress
        done = int(np.count_nonzero(status != ""))
        state = "finished" if job.done else "computing"
        if job.done and job.result is not None and job.result.status == Status.CANCELLED:
            state = "cancelled"
        rate = f", {p.rate:.2g} cells/s" if p is not None and getattr(p, "rate", None) else ""
        self.info.content = status_html(f"{state}: {done} of {values.size} cells{rate}", "ok" if job.done else "info")

    def open_cell(self) -> dict | None:
        """Set the chosen study's sliders to the picked cell and trace it; returns the values set."""
        data, job = self.heatmap_data(), self.job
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
