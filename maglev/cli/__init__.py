"""The ``maglev`` command.

``maglev lift ...``, ``maglev guideway ...``, ``maglev duffing ...`` and
``maglev dashboard``. Each study registers its subcommands from its own module
(:mod:`maglev.cli.lift`, :mod:`maglev.cli.guideway`, ...), and
:mod:`maglev.cli.record` adds ``record`` to the subcommands the lift and
guideway modules return; this module only dispatches and turns every expected error into one line on stderr and a
non-zero exit code (never a traceback).

Help texts are plain text for a terminal (each module's ``HELP``; a command
without its own description shows its one-line help), never the docstrings.
Importing this package must stay cheap (``maglev --help``): the modules here
import numpy and the parameter sets only; studies, python-control, matplotlib,
Dask, xarray, Zarr, viser and rerun are imported inside the commands that use
them (``tests/test_cli_startup.py`` checks it).
"""

from __future__ import annotations

import argparse
import sys

from ..errors import MaglevError
from . import coupled, dashboard, duffing, guideway, lift, map, record, vehicle
from .common import check_outputs

EXIT_BAD_INPUT = 2
EXIT_FAILED = 3


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="maglev",
        description="Maglev Studio: parameter studies of EMS maglev vehicle dynamics.",
    )
    sub = parser.add_subparsers(dest="study", metavar="STUDY", required=True)
    record.register_lift(lift.register(sub))
    record.register_guideway(guideway.register(sub))
    record.register_coupled(coupled.register(sub))
    from . import ride  # registered here: its study and numba load only when a ride command runs

    ride.register(sub)
    vehicle.register(sub)
    duffing.register(sub)
    dashboard.register(sub)
    map.register(sub)
    _describe(parser)
    return parser


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """Every command below ``parser`` by its full name (``"lift frc"``), depth first."""
    out: dict[str, argparse.ArgumentParser] = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                out[name] = child
                out.update({f"{name} {k}": v for k, v in subcommands(child).items()})
    return out


def command_parser(parser: argparse.ArgumentParser, args: argparse.Namespace) -> argparse.ArgumentParser:
    """The parser of the command ``args`` ran (``maglev ride speeds``), the top level's if none."""
    name = " ".join(str(n) for n in (getattr(args, "study", None), getattr(args, "command", None)) if n)
    return subcommands(parser).get(name, parser)


def _describe(parser: argparse.ArgumentParser) -> None:
    """A command without a description of its own shows its one-line help as one (``maglev lift frc --help``)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, child in action.choices.items():
                if not child.description and helps.get(name):
                    child.description = helps[name][0].upper() + helps[name][1:] + "."
                _describe(child)


#: the studies whose commands trace periodic orbits with the compiled kernels (:mod:`maglev.kernels.switch`)
KERNEL_STUDIES = ("lift", "coupled", "duffing")


def prepare_kernels(args: argparse.Namespace) -> None:
    """On an empty numba cache (a first run after installing), run this command by the Python route and
    compile the kernels for the next runs in a background process, instead of compiling for a minute first."""
    if getattr(args, "study", None) not in KERNEL_STUDIES:
        return
    from maglev.kernels import switch

    if switch.cache_filled():
        return
    switch.use_compiled(False)
    try:
        switch.build_cache(wait=False)
        later = "they are being compiled in the background for the next runs"
    except OSError as exc:
        later = f"compiling them in the background failed ({exc})"
    print(f"maglev: note: the numerical kernels are not compiled yet (a first run after installing): this run "
          f"takes the slower Python route and skips the shooting check; {later}", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # refused by the command that was given, with its usage (argparse would show the top level's)
        command_parser(parser, args).error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        check_outputs(args)  # an unwritable --json/--csv/--plot is bad input, found before computing
        prepare_kernels(args)
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("maglev: interrupted", file=sys.stderr)
        return 130
    except (MaglevError, ValueError) as exc:
        print(f"maglev: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (OSError, RuntimeError) as exc:
        print(f"maglev: error: {exc}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
