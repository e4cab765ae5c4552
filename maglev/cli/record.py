"""``maglev lift record`` and ``maglev guideway record``: write rerun ``.rrd`` files.

The study CLIs (:mod:`maglev.cli.lift`, :mod:`maglev.cli.guideway`) call
:func:`register_lift` / :func:`register_guideway` with their own subparsers
action so that ``record`` takes the same options as the study commands.
"""

from __future__ import annotations

import argparse


def register_lift(lift_sub: argparse._SubParsersAction) -> None:
    """Add ``record`` under ``maglev lift`` (being written)."""


def register_guideway(guideway_sub: argparse._SubParsersAction) -> None:
    """Add ``record`` under ``maglev guideway`` (being written)."""
