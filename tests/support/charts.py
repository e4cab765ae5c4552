"""Check charts as drawn in the browser: every series over its whole x range, readable axes (tests, scripts).

:data:`PROBE_JS` reads each visible uPlot chart's canvas pixels and, for every line series, walks its
polyline as the data say it should be drawn (in canvas pixels, every few pixels along it) and looks for the
series' colour near each point: a segment uPlot failed to draw shows as points without their colour.
It also reads each axis' labelled ticks, measures them, and checks that the axis title is not cut off.
:func:`defects` turns that into plain sentences (an empty list: the picture is right).
"""

from __future__ import annotations

import time
from typing import Any

FOUND = 0.95  #: share of a series' polyline that must show its colour
MIN_TICKS = 3  #: labelled ticks on every axis

PROBE_JS = r"""
(opts) => {
  const dpr = window.devicePixelRatio;
  const hex = c => { const m = /^#([0-9a-f]{6})$/i.exec(c || ''); if (!m) return null;
    const v = parseInt(m[1], 16); return [v >> 16 & 255, v >> 8 & 255, v & 255]; };
  const out = [];
  for (const tp of Object.values((window.__viserTestpoints || {}).uplots || {})) {
    const u = tp.chart;
    if (u.root.offsetParent === null) continue;
    const title = (u.root.querySelector('.u-title') || {}).textContent || '';
    const cv = u.ctx.canvas, W = cv.width, H = cv.height;
    if (!W || !H) continue;
    const img = u.ctx.getImageData(0, 0, W, H).data;
    const px = (x, y) => { const i = 4 * (y * W + x); return [img[i], img[i + 1], img[i + 2]]; };
    const near = (cx, cy, rgb, R = Math.round(opts.radius * dpr)) => {
      for (let dy = -R; dy <= R; dy++) for (let dx = -R; dx <= R; dx++) {
        const x = Math.round(cx + dx), y = Math.round(cy + dy);
        if (x < 0 || y < 0 || x >= W || y >= H) continue;
        const p = px(x, y);
        if (Math.abs(p[0] - rgb[0]) + Math.abs(p[1] - rgb[1]) + Math.abs(p[2] - rgb[2]) < opts.tol) return true;
      }
      return false;
    };
    const xs = u.data && u.data[0];
    if (!xs || u.data.length !== u.series.length) continue;  // being rebuilt: looked at again later
    if (u.axes.every(a => !(a._values || []).length)) {
      // no axis has ticks: ask uPlot to draw the chart again and look at it on the next round
      // (seen once, after a long sequence of lessons, on the ride view's speed chart; see settled_defects)
      u.redraw(true, true);
      out.push({title, redrawn: true});
      continue;
    }
    const [xmin, xmax] = [u.scales.x.min, u.scales.x.max], [ymin, ymax] = [u.scales.y.min, u.scales.y.max];
    const groups = {};
    // marker colours drawn after series s (on top of it): a sample under a marker is drawn, only covered;
    // a line hidden under another line is not (it must show, e.g. as a dashed line on top)
    const colours = u.series.map((se, s) => {
      if (s === 0 || !se.show) return [];
      if (!(se.points && se.points.show)) return [];  // only markers may cover a line
      const c = [se.points.stroke, se.points.fill];
      return c.map(v => typeof v === 'function' ? v(u, s) : v).map(hex).filter(v => v);
    });
    for (let s = 1; s < u.series.length; s++) {
      const se = u.series[s];
      if (!se.show) continue;
      const stroke = typeof se.stroke === 'function' ? se.stroke(u, s) : se.stroke;
      const rgb = hex(stroke);
      if (!rgb || !(se.width > 0) || (se.points && se.points.show && se.width === 0)) continue;
      const ys = u.data[s];
      const g = (groups[stroke] ??= {label: se.label, rgb, samples: 0, found: 0, missing: []});
      const above = colours.slice(s + 1).flat(), seen = new Set();
      // a dashed line: look across half its longest gap too
      const Rs = Math.round((opts.radius + (se.dash && se.dash.length ? Math.max(...se.dash) / 2 + 0.5 : 0)) * dpr);
      let prev = null;
      for (let i = 0; i < xs.length; i++) {
        const y = ys[i];
        if (y == null || !isFinite(y) || xs[i] < xmin || xs[i] > xmax) continue;
        if (y < ymin || y > ymax) { prev = null; continue; }  // off the chart: not drawn
        const p = [u.valToPos(xs[i], 'x', true), u.valToPos(y, 'y', true)];
        if (prev) {
          const d = Math.hypot(p[0] - prev[0], p[1] - prev[1]);
          const n = Math.floor(d / (4 * dpr));
          for (let k = 0; k <= n; k++) {
            const f = n ? k / n : 0;
            const q = [prev[0] + f * (p[0] - prev[0]), prev[1] + f * (p[1] - prev[1])];
            const key = Math.round(q[0] / dpr) + ',' + Math.round(q[1] / dpr);
            if (seen.has(key)) continue;  // one sample per CSS pixel
            seen.add(key);
            g.samples++;
            if (near(q[0], q[1], rgb, Rs) || above.some(c => near(q[0], q[1], c))) g.found++;
            else if (g.missing.length < 5) g.missing.push(u.posToVal((q[0] - u.bbox.left) / dpr, 'x').toPrecision(3)
              + (opts && opts.debug ? ' @' + q.map(Math.round) + ' ' + px(Math.round(q[0]), Math.round(q[1])) : ''));
          }
        }
        prev = p;
      }
    }
    const measure = (font, texts) => {
      u.ctx.save(); u.ctx.font = font;
      const w = Math.max(0, ...texts.map(v => u.ctx.measureText(v).width));
      u.ctx.restore(); return w / dpr;  // uPlot scales its fonts by the pixel ratio
    };
    const axes = u.axes.map((a, i) => {
      const vals = (a._values || []).map(v => v == null ? '' : String(v));
      const labelled = vals.filter(v => v.trim() !== '');
      const horizontal = a.side % 2 === 0;
      // uPlot draws the axis title on the canvas along the plot area: longer than it, it is cut off
      const title = a.label || '';
      const titleW = title ? measure(a.labelFont && a.labelFont[0] || '13px sans-serif', [title]) : 0;
      // centred on the plot area, it must fit on the canvas
      const [c, extent] = horizontal ? [(u.bbox.left + u.bbox.width / 2) / dpr, W / dpr]
        : [(u.bbox.top + u.bbox.height / 2) / dpr, H / dpr];
      const room = 2 * Math.min(c, extent - c);
      return {side: a.side, values: labelled, minus0: labelled.some(v => /^[-\u2212]0(\.0*)?$/.test(v.trim())),
              widest: measure(a.font && a.font[0] || '12px sans-serif', labelled), size: a._size,
              label: title, titleW, room, clipped: titleW > room};
    });
    const r = u.root.getBoundingClientRect();
    out.push({title, w: r.width, h: r.height, plotW: u.bbox.width / dpr, plotH: u.bbox.height / dpr,
              groups: Object.values(groups).map(g => ({label: g.label, samples: g.samples, found: g.found,
                                                       missing: g.missing})), axes});
  }
  return out;
}
"""


def workers(session) -> list[Any]:
    """Every background worker of a dashboard session's panels (to wait until all are idle)."""
    from app.jobs import LatestWorker

    found, seen = [], set()

    def walk(obj, depth):
        if id(obj) in seen or depth > 3:
            return
        seen.add(id(obj))
        if isinstance(obj, LatestWorker):
            found.append(obj)
            return
        for v in getattr(obj, "__dict__", {}).values():
            if isinstance(v, LatestWorker) or (hasattr(v, "__dict__") and type(v).__module__.startswith("app.")):
                walk(v, depth + 1)

    for panel in [*session.panels.values(), session.lessons]:
        walk(panel, 0)
    return found


def settle(page, session, timeout: float = 180.0) -> None:
    """Wait until every worker is idle and the browser's charts have stopped changing."""
    deadline = time.monotonic() + timeout
    for w in workers(session):
        w.wait_idle(max(1.0, deadline - time.monotonic()))
    last = None
    while time.monotonic() < deadline:
        page.wait_for_timeout(400)
        now = [(p["title"], p["checksum"], p["points"]) for p in _plots(page)]
        if now == last:
            return
        last = now


def _plots(page) -> list[dict]:
    from tests.support import browser as B

    return [p for p in B.plots(page) if p["visible"]]


RADIUS = 1.0  #: CSS px around the ideal polyline where the series' colour must be found
TOLERANCE = 120  #: largest sum of RGB differences that still counts as the series' colour (anti-aliasing)


def probe(page, debug: bool = False, radius: float = RADIUS, tol: float = TOLERANCE) -> list[dict]:
    return page.evaluate(PROBE_JS, {"debug": debug, "radius": radius, "tol": tol})


def defects(page, where: str = "", debug: bool = False) -> list[str]:
    """What is wrong with the visible charts' pictures, one sentence each."""
    out = []
    for c in probe(page, debug):
        name = f"{where}: {c['title'] or '(untitled chart)'}"
        if c.get("redrawn"):
            out.append(f"{name}: drawn without ticks on any axis (redrawn; looked at again)")
            continue
        for g in c["groups"]:
            if g["samples"] >= 5 and g["found"] < FOUND * g["samples"]:
                out.append(f"{name}: series {g['label']!r} drawn over only {g['found']}/{g['samples']} of its "
                           f"polyline (missing near x = {', '.join(g['missing'])})")
        for a, side in zip(c["axes"], ("x", "y"), strict=False):
            vals = a["values"]
            if len(vals) < MIN_TICKS:
                out.append(f"{name}: {side} axis has {len(vals)} labelled ticks {vals} (chart {c['w']:.0f} x "
                           f"{c['h']:.0f} px, plot {c['plotW']:.0f} x {c['plotH']:.0f} px)")
            if a["minus0"]:
                out.append(f"{name}: {side} axis labels a tick -0 ({vals})")
            if a["clipped"]:
                out.append(f"{name}: {side} axis title {a['label']!r} ({a['titleW']:.0f} px) longer than its "
                           f"room ({a['room']:.0f} px): cut off")
            if side == "y" and a["widest"] > a["size"] - 14:
                out.append(f"{name}: y tick labels {vals} ({a['widest']:.0f} px) wider than the axis")
    return out


def settled_defects(page, where: str = "", timeout: float = 20.0) -> list[str]:
    """:func:`defects` once the charts are drawn: a chart being rebuilt (no ticks yet) is looked at again."""
    deadline = time.monotonic() + timeout
    while True:
        found = defects(page, where)
        if not found or time.monotonic() > deadline:
            return found
        page.wait_for_timeout(500)
