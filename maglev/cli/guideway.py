"""``maglev guideway ...`` subcommands (being written)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("guideway", help="(not yet available)")
