"""``maglev map ...``: a study over a grid of parameters (design maps); the terminal help is :data:`HELP`.

Dask, xarray and Zarr are imported by :mod:`maglev.maps` when a map runs, not here.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import time

from ..errors import ParameterError
from ..results import write_json
from .common import add_parameter_options, add_plot_option, parameters_from_args, status_line, write_plot

EXIT_INTERRUPTED = 130

#: ``maglev map --help``: plain text for a terminal
HELP = """\
Design maps: one study over a grid of parameters.

  maglev map lift|guideway|coupled|coupled-travel --grid NAME=SPEC ... --out STORE
      [--set NAME=VALUE ...] [--metrics a,b] [--scheduler tcp://HOST:PORT]
      [--workers N] [--resume | --no-resume] [--yes] [--json -]
  maglev map show STORE [--csv [PATH]] [--json PATH] [--plot FILE [--boundary FILE]]

A run computes every cell on a local Dask cluster (one worker per core) or on
the cluster at --scheduler (or $MAGLEV_DASK_SCHEDULER), and writes each cell to
the Zarr store as it finishes; the same command again resumes. The run settings
of each study (--fmin, --harmonics, --gain, --t-end ...) are options of its
subcommand. show prints a summary table, or one CSV row per cell.

Grid specs: kp=700:7000:10 (10 values, linear), A0=1e3:3e4:8:log (logarithmic),
kd=10,40,70 (a list)."""


def _positive_int(value, name: str) -> int:
    try:
        n = float(value)
    except (TypeError, ValueError):
        n = math.nan
    if not (n >= 1 and n == int(n)):
        raise ParameterError(f"--{name} must be a positive integer, not {value!r}")
    return int(n)


class _ProgressPrinter:
    """Progress on stderr: one rewritten line on a terminal, a line every few seconds otherwise."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.last = 0.0
        self.pending = ""

    def __call__(self, p) -> None:
        if self.quiet:
            return
        now = time.monotonic()
        self.pending = p.line()
        if self.tty:
            print("\r" + self.pending, end="", file=sys.stderr, flush=True)
        elif now - self.last >= 2.0:
            print(self.pending, file=sys.stderr, flush=True)
            self.last = now

    def finish(self) -> None:
        if self.quiet or not self.pending:
            return
        print("\r" + self.pending if self.tty else self.pending, file=sys.stderr, flush=True)


def _spec_from_args(args):
    from ..maps import get_study, make_spec

    study = get_study(args.map_study)
    params = parameters_from_args(study.params(), args)
    settings = {name: getattr(args, f"setting_{name}") for name in study.settings
                if getattr(args, f"setting_{name}") is not None}
    metrics = None if args.metrics is None else args.metrics.split(",")
    return make_spec(study.name, args.grid, params=params, settings=settings, metrics=metrics,
                     confirm=args.yes)


def _boundaries(args, spec) -> None:
    """``--boundaries``/``--boundaries-only``: the map's boundaries by continuation, kept in its store."""
    from ..maps.boundaries import map_boundaries, store_boundaries

    b = map_boundaries(spec)
    store_boundaries(args.out, b)
    print(status_line(b["status"], f"{b['message']}; kept with the map in {args.out} (map show --plot draws them)"))


def _cmd_run(args) -> int:
    from ..maps import run_map

    spec = _spec_from_args(args)
    if args.boundaries or args.boundaries_only:
        from ..maps.boundaries import check_boundaries

        check_boundaries(spec)
    if args.boundaries_only:
        from ..maps.store import create_store, empty_buffers, read_identity

        if read_identity(args.out) is None:
            create_store(spec, args.out, empty_buffers(spec))
        _boundaries(args, spec)
        return 0
    if getattr(args, "plot_path", None) and len(spec.grid.names) != 2:
        raise ParameterError(f"--plot draws a map over two axes, not {len(spec.grid.names)}")
    workers = None if args.workers is None else _positive_int(args.workers, "workers")
    chunk = None if args.chunk is None else _positive_int(args.chunk, "chunk")
    printer = _ProgressPrinter(args.quiet or args.json_path == "-")
    run = run_map(spec, args.out, resume=args.resume, scheduler=args.scheduler, workers=workers, chunk=chunk,
                  on_progress=printer, handle_sigint=True)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the map is saved: a late Ctrl-C changes nothing
    printer.finish()
    if args.json_path:
        write_json(run.to_dict(), args.json_path)
    write_plot(args, run.dataset)
    if args.json_path != "-":
        where = f" on {run.workers} workers ({run.scheduler})" if run.cells_computed else ""
        print(status_line(run, f"{run.message} in {run.seconds:.1f} s{where}; store {run.store}"))
    if args.boundaries and run.status.value != "cancelled":
        _boundaries(args, spec)
    if run.status.value == "cancelled":
        print(f"maglev: interrupted: {run.cells_reused + run.cells_computed} of {run.cells_total} cells are in "
              f"{run.store}; run the same command again to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def _summary_text(s: dict) -> str:
    lines = [f"{s['title']}", f"cells: {s['cells_done']} of {s['cells_total']} computed"]
    lines.append("axis        size  min          max          unit")
    for a in s["axes"]:
        lines.append(f"{a['name']:<10}  {a['size']:4d}  {a['min']:<11.6g}  {a['max']:<11.6g}  {a['units']}")
    lines.append("status: " + ", ".join(f"{c} {n}" for c, n in s["status_counts"].items()))
    lines.append("metric (over complete cells)  min          max          unit")
    for name, m in s["metrics"].items():
        lo = "-" if m["min"] is None else f"{m['min']:.6g}"
        hi = "-" if m["max"] is None else f"{m['max']:.6g}"
        lines.append(f"{name:<28}  {lo:<11}  {hi:<11}  {m['units']}")
    return "\n".join(lines)


def _cmd_show(args) -> int:
    from ..maps import open_map
    from ..maps.store import flat_csv, summarise

    if args.boundary and not args.plot_path:
        raise ParameterError("--boundary draws the boundary over the map's figure: give --plot FILE too")
    ds = open_map(args.store)
    summary = summarise(ds)
    if args.json_path:
        write_json(summary, args.json_path)
    from ..maps.boundaries import stored_boundaries

    if args.boundary:
        _plot_with_boundary(args, ds)
    elif args.plot_path and stored_boundaries(ds):
        _plot_with_boundary(args, ds, stored_boundaries(ds))
    else:
        write_plot(args, ds)
    if args.csv_path:
        text = flat_csv(ds)
        if args.csv_path == "-":
            sys.stdout.write(text)
        else:
            with open(args.csv_path, "w", encoding="utf-8") as fh:
                fh.write(text)
    if args.json_path != "-" and args.csv_path != "-":
        print(_summary_text(summary))
    return 0


def _plot_with_boundary(args, ds, boundary: dict | None = None) -> None:
    import json

    from ..figures import save
    from ..figures.boundary import map_with_boundary

    if boundary is not None:
        save(map_with_boundary(ds, boundary), args.plot_path)
        print(f"maglev: figure written to {args.plot_path} (with the boundaries kept in the store)", file=sys.stderr)
        return
    try:
        with open(args.boundary, encoding="utf-8") as fh:
            boundary = json.load(fh)
    except (OSError, ValueError) as exc:
        raise ParameterError(f"--boundary {args.boundary}: not a boundary's JSON ({exc})") from None
    if not isinstance(boundary, dict) or "curves" not in boundary:
        raise ParameterError(f"--boundary {args.boundary}: not a boundary's JSON (no curves)")
    save(map_with_boundary(ds, boundary), args.plot_path)
    print(f"maglev: figure written to {args.plot_path}", file=sys.stderr)


def _add_study(msub, study) -> None:
    p = msub.add_parser(study.name, help=study.title)
    p.add_argument("--grid", action="append", required=True, metavar="NAME=SPEC",
                   help="one grid axis (repeatable): kp=700:7000:10, A0=1e3:3e4:8:log, kd=10,40,70")
    add_parameter_options(p)
    for name, default in study.settings.items():
        p.add_argument("--" + name.replace("_", "-"), dest=f"setting_{name}", metavar="VALUE",
                       help=f"{study.settings_help.get(name, 'run setting ' + name)} (default {default})")
    p.add_argument("--metrics", metavar="A,B,...",
                   help="metrics to keep (default all: " + ", ".join(study.metric_names) + ")")
    p.add_argument("--out", required=True, metavar="STORE", help="Zarr store directory (created or resumed)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="an existing Dask scheduler (default $MAGLEV_DASK_SCHEDULER, else a local cluster)")
    p.add_argument("--workers", metavar="N", help="local worker processes (default: one per core)")
    p.add_argument("--chunk", metavar="N",
                   help="cells per task (default: at least 16 tasks per worker, at most 16 cells)")
    p.add_argument("--resume", action=argparse.BooleanOptionalAction, default=True,
                   help="compute only the cells missing from a store of the same map (default); "
                        "--no-resume overwrites it")
    p.add_argument("--yes", action="store_true", help="compute a grid larger than the cell limit")
    p.add_argument("--boundaries", action="store_true",
                   help="also trace the plane's stability boundaries by continuation (equilibrium, fold count) and "
                        "keep them with the map (lift and coupled maps)")
    p.add_argument("--boundaries-only", action="store_true",
                   help="trace the boundaries instead of computing the grid's cells")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--json", dest="json_path", metavar="PATH", help="write the run summary as JSON ('-': stdout)")
    add_plot_option(p)
    p.set_defaults(func=_cmd_run, map_study=study.name)


def register(sub: argparse._SubParsersAction) -> None:
    from ..maps import STUDIES

    m = sub.add_parser("map", help="design maps: a study over a grid of parameters, on Dask",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    msub = m.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for study in STUDIES.values():
        _add_study(msub, study)
    p = msub.add_parser("show", help="summary of a map store, or one CSV row per cell")
    p.add_argument("store", metavar="STORE")
    p.add_argument("--csv", dest="csv_path", nargs="?", const="-", metavar="PATH",
                   help="one row per cell as CSV (to PATH, or stdout without PATH)")
    p.add_argument("--json", dest="json_path", metavar="PATH", help="the summary as JSON ('-': stdout)")
    add_plot_option(p)
    p.add_argument("--boundary", metavar="FILE", help="draw a boundary (the JSON of maglev ... boundary, in the "
                   "map's two parameters) over the map's figure (with --plot)")
    p.set_defaults(func=_cmd_show)
