"""``maglev duffing ...`` subcommands (being written)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("duffing", help="(not yet available)")
