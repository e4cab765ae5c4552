"""``maglev dashboard``: start the viser dashboard (imports the GUI lazily)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("dashboard", help="start the browser dashboard (http://localhost:8080)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only; 0.0.0.0 shares it on the network)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080; a port in use is an error, not silently changed)")
    p.add_argument("--params", dest="params_file", metavar="FILE", default=None,
                   help="open on this state file (the dashboard's 'Export state', or a plain --params file of either study)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    # the GUI is imported only here: maglev itself has no GUI imports
    from app.main import serve
    from app.panels.state import read

    state = read(args.params_file) if args.params_file else None  # a bad file: one line, exit 2, before serving
    serve(host=args.host, port=args.port, state=state)
    return 0
