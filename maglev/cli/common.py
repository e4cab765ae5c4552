"""Options and helpers shared by every study's subcommands."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any, TypeVar

from ..errors import ParameterError
from ..parameters import ParameterSet, load_parameter_file, parse_assignments, with_overrides
from ..parameters import number as check_number
from ..results import Table, write_json
from ..status import Status, is_good

P = TypeVar("P", bound=ParameterSet)


def number(value: Any, name: str, *, positive: bool = False, integer: bool = False) -> float:
    """The option ``--name``'s text as a finite number (``> 0`` with ``positive``; an int with ``integer``).

    Anything else is a :class:`~maglev.errors.ParameterError` naming the option
    (the check itself is :func:`maglev.parameters.number`).
    """
    return check_number(value, f"--{name}", positive=positive, integer=integer)


def number_list(text: str, name: str, kind=float) -> list:
    """``--name``'s comma-separated numbers (``kind`` converts each, e.g. ``complex``); one clear error otherwise."""
    try:
        return [kind(v.strip().replace(" ", "")) for v in str(text).replace(";", ",").split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"{name} must be comma-separated numbers, not {text!r}") from None


#: the options that name a file a command writes (argparse dest -> option), checked before any computation
OUTPUT_OPTIONS = {"json_path": "--json", "csv_path": "--csv", "plot_path": "--plot", "series_path": "--series"}


def check_output_path(path: str | Path, option: str) -> Path:
    """A file a command will write: not a folder, in a folder that exists and may be written.

    Anything else is one :class:`~maglev.errors.ParameterError` naming ``option``, raised before the
    computation rather than an ``OSError`` after it.
    """
    out = Path(path)
    if out.is_dir():
        raise ParameterError(f"{option} {str(out)!r} is a folder, not a file name")
    folder = out.parent
    if not folder.is_dir():
        raise ParameterError(f"{option}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK) or (out.exists() and not os.access(out, os.W_OK)):
        raise ParameterError(f"{option}: {str(out)!r} cannot be written (no permission)")
    return out


def check_outputs(args: argparse.Namespace) -> None:
    """Every output file ``args`` names (:data:`OUTPUT_OPTIONS`; ``-`` is standard output) can be written."""
    for dest, option in OUTPUT_OPTIONS.items():
        path = getattr(args, dest, None)
        if path and path != "-":
            check_output_path(path, option)


def stdout_taken(args: argparse.Namespace) -> bool:
    """Whether ``--json -`` or ``--csv -`` writes to standard output (other lines then go to stderr)."""
    return getattr(args, "json_path", None) == "-" or getattr(args, "csv_path", None) == "-"


def add_parameter_options(p: argparse.ArgumentParser) -> None:
    """``--set NAME=VALUE`` (repeatable) and ``--params FILE`` (TOML or JSON)."""
    p.add_argument(
        "--set",
        dest="assignments",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override one parameter (repeatable), e.g. --set kp=2000",
    )
    p.add_argument(
        "--params",
        dest="params_file",
        metavar="FILE",
        help="read parameter overrides from a flat TOML or JSON table (applied before --set)",
    )


def add_output_options(p: argparse.ArgumentParser, csv: bool = True) -> None:
    """``--json PATH|-`` and ``--csv PATH``."""
    p.add_argument(
        "--json",
        dest="json_path",
        metavar="PATH",
        help="write the result as JSON to PATH ('-' for standard output)",
    )
    if csv:
        p.add_argument("--csv", dest="csv_path", metavar="PATH", help="write the main table as CSV")


def _plot_file(text: str) -> str:
    from ..figures.chart import figure_format

    try:
        figure_format(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def add_plot_option(p: argparse.ArgumentParser) -> None:
    """``--plot FILE.png|FILE.svg``: also draw the result, the chart the dashboard shows (:mod:`maglev.figures`)."""
    p.add_argument("--plot", dest="plot_path", metavar="FILE.png|FILE.svg", type=_plot_file,
                   help="also draw the result as a figure for slides: PNG or SVG, by the file's suffix")


def write_plot(args: argparse.Namespace, result: Any) -> None:
    """Draw ``result`` to ``--plot FILE`` when given (:func:`maglev.figures.figure_of`); says where on stderr."""
    path = getattr(args, "plot_path", None)
    if not path or result is None:
        return
    from ..figures import figure_of, save

    save(figure_of(result), path)
    print(f"maglev: figure written to {path}", file=sys.stderr)


def parameters_from_args(default: P, args: argparse.Namespace) -> P:
    """Defaults, then ``--params FILE``, then each ``--set``; validated."""
    params = default
    if getattr(args, "params_file", None):
        params = with_overrides(params, load_parameter_file(args.params_file))
    assignments = parse_assignments(getattr(args, "assignments", None))
    if assignments:
        params = with_overrides(params, assignments)
    return params


def status_line(result: Any, text: str) -> str:
    """``text`` led by the result's status, ``"[complete] ..."``: the one format of every study's summary
    (``result`` a result object, its JSON dict or a :class:`~maglev.status.Status`; none: ``text`` alone)."""
    status = result if isinstance(result, (Status, str)) else (
        result.get("status") if isinstance(result, dict) else getattr(result, "status", None))
    lead = f"[{getattr(status, 'value', status)}] "
    if status is None or text.startswith(lead):  # a summary that already leads with it
        return text
    return lead + text


def emit(args: argparse.Namespace, result: Any, summary: str, table: Table | None = None, *, plot: Any = None,
         lead: bool = True) -> None:
    """Write JSON/CSV where asked (the CSV is the result's one :class:`~maglev.results.Table`) and the
    figure of ``plot`` (the result object) to ``--plot FILE``; print the one-paragraph summary, led by
    the result's status (:func:`status_line`; not with ``lead=False``: a listing, nothing computed), unless
    JSON or CSV goes to stdout."""
    json_path = getattr(args, "json_path", None)
    if json_path:
        write_json(result, json_path)
    csv_path = getattr(args, "csv_path", None)
    if csv_path and table is not None:
        table.write(csv_path)
    write_plot(args, plot)
    if json_path != "-" and csv_path != "-":
        print(status_line(result, summary) if lead else summary)


#: statuses whose computation ran but failed outright (exit code 3); other doubtful ones exit 1
FAILED_STATUSES = frozenset({Status.DIVERGED, Status.GAP_CLOSED, Status.FAILED, Status.UNSTABLE})


def exit_code(status: Status) -> int:
    """The command's exit code for a result's status, the same for every study.

    0: a plain success; 1: computed, but not to be believed as it stands (a gap in a
    curve, not converged in H, spurious, outside the model's range, a point limit...);
    3: the computation failed (diverged, gap closed, unstable, solver failure).
    2 (bad input) is returned by :func:`maglev.cli.main` for a raised error.
    """
    status = Status(status)
    if is_good(status):
        return 0
    return 3 if status in FAILED_STATUSES else 1
