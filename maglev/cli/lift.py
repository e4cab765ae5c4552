"""``maglev lift ...`` subcommands (being written)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("lift", help="(not yet available)")
