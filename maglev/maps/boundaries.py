"""A design map's boundaries by continuation: where, in the map's own plane, the cells' fold count or the
equilibrium's stability changes, computed from the stability boundaries (:mod:`maglev.boundaries`) instead of
read off the grid, and kept with the map (the store's ``maglev_boundaries`` attribute, the JSON of a
boundary request; ``maglev map show --plot`` draws it).

For a frequency-response map (Study A or C) over two axes ``(X, Y)``:

- **the equilibrium's boundary**, when both are parameters of the linearised loop (``kp``, ``kd``, ``C_L``;
  Study C: also ``f1..f4``): traced in the plane itself by continuation;
- **the fold-count boundary**, when ``Y`` is a parameter an orbit's boundary can vary: at every value of ``X``
  on the map's axis, the fold curve in ``(f, Y)`` over the map's frequency range, and its turning points in
  ``Y`` (where its folds are born or die: a cusp, or two branches joining). Between two cells of one column
  that differ in fold count, such a point lies; its ``Y`` is exact, not a cell size.
"""

from __future__ import annotations

import json

import numpy as np

from ..errors import ParameterError
from ..status import Status

ORBIT_STUDIES = ("lift", "coupled")
ATTR = "maglev_boundaries"
TURNS = ("cusp", "branches_join", "isola", "turning_point")  # where a fold curve turns in its P2


def _model(spec, params=None):
    if spec.study == "lift":
        from ..studies.lift import LiftModel

        return LiftModel(params or spec.params, spec.settings["force"])
    from ..studies.coupled import CoupledModel

    return CoupledModel(params or spec.params, spec.settings["force"])


def check_boundaries(spec) -> None:
    """Refuse (:class:`ParameterError`, one line) a map whose boundaries cannot be traced, before any cell."""
    if spec.study not in ORBIT_STUDIES:
        raise ParameterError(f"--boundaries: the {spec.study} map has no stability boundaries (a map of "
                             f"{' or '.join(ORBIT_STUDIES)} has)")
    if len(spec.grid.axes) != 2:
        raise ParameterError(f"--boundaries needs a map over two axes, not {len(spec.grid.axes)}")


def map_boundaries(spec) -> dict:
    """The boundaries of ``spec``'s plane (see the module doc), as one boundary JSON: ``param`` and ``vary``
    the map's two axes, ``curves`` (``equilibrium``, and ``fold`` through the fold-count changes), ``status``
    and ``message``. Raises :class:`ParameterError` for a map without boundaries to trace."""
    from ..boundaries import stability_boundary

    check_boundaries(spec)
    ax, ay = spec.grid.axes
    x, y = ax.name, ay.name
    xs, ys = np.asarray(ax.values, float), np.asarray(ay.values, float)
    model = _model(spec)
    out = {"study": spec.study, "param": x, "vary": y, "curves": [], "codim2": [], "notes": [],
           "units": {x: model.sweep_units.get(x, ""), y: model.sweep_units.get(y, "")}}
    eq = tuple(model.equilibrium_parameters)
    if x in eq and y in eq:
        b = stability_boundary(model, "equilibrium", y, float(ys.min()), float(ys.max()), p1=x,
                               range1=(float(xs.min()), float(xs.max())), study=spec.study)
        d = b.to_dict()
        out["curves"] += d["curves"]
        out["notes"].append(f"equilibrium: [{d['status']}] {d['message']}")
    if y in model.sweep_scales and x in spec.params.names():
        _fold_columns(spec, out, xs, ys)
    if not out["curves"] and not out["notes"]:
        raise ParameterError(f"--boundaries: no boundary to trace in ({x}, {y}) (the equilibrium's needs two of "
                             f"{', '.join(eq)}; the fold count's needs its second axis one of "
                             f"{', '.join(model.sweep_scales)})")
    answers = ("[complete]", "[unstable]")  # (a column whose equilibrium is unstable has no orbit to fold)
    bad = [n for n in out["notes"] if not n.split(": ", 1)[-1].startswith(answers)]
    out["status"] = Status.COMPLETE.value if not bad else Status.STOPPED.value
    n = len(out["curves"])
    out["message"] = (f"{n} boundary curve{'' if n == 1 else 's'} in ({x}, {y}) by continuation"
                      + (f"; {len(bad)} request(s) not complete" if bad else ""))
    return out


def _fold_columns(spec, out: dict, xs: np.ndarray, ys: np.ndarray) -> None:
    """At each ``X`` of the map's axis, the fold curve's turning points in ``Y`` (interior of its range): the
    points where the map's fold count changes along the column, joined across the columns in order."""
    from ..boundaries import stability_boundary

    x, y = out["param"], out["vary"]
    s = spec.settings
    rows: list[list[float]] = []
    for xv in xs:
        model = _model(spec, spec.params.replace(**{x: float(xv)}))
        b = stability_boundary(model, "fold", y, float(ys.min()), float(ys.max()),
                               range1=(float(s["fmin"]), float(s["fmax"])), harmonics=int(s["harmonics"]),
                               study=spec.study)
        out["notes"].append(f"{x} = {xv:g}: [{b.status.value}] {b.message}")
        rows.append(sorted({round(float(q.p2), 9) for q in b.codim2 if q.kind in TURNS}))
        for q in b.codim2:
            if q.kind in TURNS:
                out["codim2"].append({"kind": q.kind, x: float(xv), y: float(q.p2), "f": float(q.p1),
                                      "message": q.message})
    for k in range(max((len(r) for r in rows), default=0)):
        pts = [{x: float(xv), y: r[k]} for xv, r in zip(xs, rows, strict=True) if len(r) > k]
        if pts:
            out["curves"].append({"kind": "fold", "status": "complete", "message": f"where the fold count changes "
                                  f"(turning point {k + 1} of the fold curve in {y}, per {x} of the map)",
                                  "points": pts})


def store_boundaries(path, boundaries: dict) -> None:
    """Keep ``boundaries`` with the map stored at ``path`` (the group's ``maglev_boundaries`` attribute)."""
    import zarr

    zarr.open_group(str(path), mode="a").attrs[ATTR] = json.dumps(boundaries)


def stored_boundaries(ds) -> dict | None:
    """The boundaries kept with a loaded map, or None."""
    text = ds.attrs.get(ATTR)
    return json.loads(text) if text else None


__all__ = ["check_boundaries", "map_boundaries", "store_boundaries", "stored_boundaries", "ATTR"]
