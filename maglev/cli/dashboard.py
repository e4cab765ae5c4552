"""``maglev dashboard``: start the viser dashboard (imports the GUI lazily); the terminal help is :data:`HELP`."""

from __future__ import annotations

import argparse
import os

from ..parameters import port_number

DEFAULT_RERUN_GRPC_PORT = 9876
DEFAULT_RERUN_WEB_PORT = 9090
DEFAULT_RERUN_MEMORY = "256MiB"

#: ``maglev dashboard --help``: plain text for a terminal
HELP = """\
Start the browser dashboard: Studies A, B and C, the Duffing oscillator, design
maps and lessons, each browser with its own state, at http://127.0.0.1:8080.

It listens on this machine only unless --host says otherwise (0.0.0.0 shares it
on the network). Every finished run of each browser is also logged to its own
rerun recording, served by rerun's web viewer on the same host (--no-rerun
turns that off). The viewer's server keeps the newest --rerun-memory-limit of
all browsers' runs together and drops older ones (the viewer's run log says
which); each browser's session export keeps its newest 256 MiB."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("dashboard", help="start the browser dashboard (http://localhost:8080)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only; 0.0.0.0 shares it on the network)")
    p.add_argument("--port", type=int, default=8080,
                   help="port (default 8080; a port in use is an error, not silently changed)")
    p.add_argument("--params", dest="params_file", metavar="FILE", default=None,
                   help="open on this state file (the dashboard's 'Export state', or a plain --params file of "
                        "either study)")
    g = p.add_argument_group("rerun lab notebook")
    g.add_argument("--rerun", action=argparse.BooleanOptionalAction, default=True,
                   help="serve a rerun web viewer on --host and log every finished run of each browser session "
                        "to its own recording (default: on; --no-rerun turns it off)")
    g.add_argument("--rerun-grpc-port", type=int, default=DEFAULT_RERUN_GRPC_PORT, metavar="P",
                   help=f"port of rerun's gRPC server (default {DEFAULT_RERUN_GRPC_PORT}; 0: any free port)")
    g.add_argument("--rerun-web-port", type=int, default=DEFAULT_RERUN_WEB_PORT, metavar="P",
                   help=f"port of rerun's web viewer (default {DEFAULT_RERUN_WEB_PORT}; 0: any free port)")
    g.add_argument("--rerun-memory-limit", default=DEFAULT_RERUN_MEMORY, metavar="SIZE",
                   help=f"logged data the rerun server keeps for the viewer, e.g. 128MiB, 2GiB, 10%% (default "
                        f"{DEFAULT_RERUN_MEMORY}); beyond it rerun drops the oldest runs (the server itself "
                        f"takes about twice this)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..recording.live import check_memory_limit

    # every bad value is one line before anything starts (a port viser cannot bind would fail in its thread)
    for flag, port in (("--port", args.port), ("--rerun-grpc-port", args.rerun_grpc_port),
                       ("--rerun-web-port", args.rerun_web_port)):
        port_number(port, flag)
    check_memory_limit(args.rerun_memory_limit)
    # rerun warns once per session file that it has no footer (on purpose: see maglev.recording.session_io);
    # its Rust logger reads RUST_LOG when rerun is first imported, which is below
    os.environ.setdefault("RUST_LOG", "warn,re_log_encoding::rrd::file_sink=error")
    # the GUI is imported only here: maglev itself has no GUI imports
    from app.main import serve
    from app.panels.state import read

    state = read(args.params_file) if args.params_file else None  # a bad file: one line, exit 2, before serving
    serve(host=args.host, port=args.port, state=state, rerun=args.rerun, rerun_grpc_port=args.rerun_grpc_port,
          rerun_web_port=args.rerun_web_port, rerun_memory_limit=args.rerun_memory_limit)
    return 0
