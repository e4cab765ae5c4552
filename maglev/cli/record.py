"""``maglev lift record`` and ``maglev guideway record``: write rerun ``.rrd`` files.

:mod:`maglev.cli` hands :func:`register_lift` / :func:`register_guideway`
the subparsers that :func:`maglev.cli.lift.register` and
:func:`maglev.cli.guideway.register` return, so that ``record`` takes the
same options as the study commands: the ``record`` parser inherits every
option of the study's own command (``argparse`` parents), and adds
``--out PATH``, ``--spawn`` and ``--exaggeration X``.

    maglev guideway record [every option of `maglev guideway sim`] [--out PATH] [--spawn]
    maglev lift record     [every option of the lift study commands] [--out PATH] [--spawn]
    maglev coupled record  [every option of `maglev coupled travel`] [--f HZ --periods N] [--out PATH] [--spawn]

``--spawn`` opens the file in the rerun viewer when one can be started (the
``rerun`` executable of rerun-sdk and a display); otherwise it says so and
how to open the file later. ``--serve`` streams the recording to rerun's web
viewer served from this process (``--grpc-port``, ``--web-port``) and keeps
it open until Ctrl-C; a taken port is a one-line error. The file is written
either way.

The study and recording modules are imported inside the commands: they load
numpy, scipy and rerun, which ``maglev --help`` does not need.
"""

from __future__ import annotations

import argparse
import copy
import os
import shutil
import signal
import subprocess
import sys
import threading
from collections.abc import Callable
from pathlib import Path

from ..errors import NotConvergedError, ParameterError
from ..geometry import DRAWN_DISPLACEMENT, SCALE
from ..parameters import port_number
from ..status import is_good
from . import guideway as guideway_cli
from . import lift as lift_cli
from .common import check_output_path, emit, number, status_line, stdout_taken

DEFAULT_LIFT_OUT = "maglev-lift.rrd"
DEFAULT_GUIDEWAY_OUT = "maglev-guideway.rrd"
DEFAULT_COUPLED_OUT = "maglev-coupled.rrd"


# --------------------------------------------------------------------------- shared


def _add_record_options(p: argparse.ArgumentParser, default_out: str) -> None:
    g = p.add_argument_group("recording")
    g.add_argument("--out", default=default_out, metavar="PATH",
                   help=f"write the rerun recording to PATH (default {default_out})")
    g.add_argument("--spawn", action="store_true",
                   help="open the recording in the rerun viewer when one is available")
    g.add_argument("--serve", action="store_true",
                   help="also stream the recording to rerun's web viewer, served from here until Ctrl-C")
    g.add_argument("--grpc-port", type=int, default=9876, metavar="P",
                   help="with --serve: port of rerun's gRPC server (default 9876; 0: any free port)")
    g.add_argument("--web-port", type=int, default=9090, metavar="P",
                   help="with --serve: port of the web viewer (default 9090; 0: any free port)")
    g.add_argument("--exaggeration", type=float, default=None, metavar="X",
                   help=f"multiply the drawn 3D displacements by X (default: {SCALE:g}, the 10 mm gap drawn "
                        f"20 cm; smaller when the largest displacement would exceed {DRAWN_DISPLACEMENT:g} m)")


def _out_path(args) -> Path:
    out = check_output_path(args.out, "--out")
    if out.suffix.lower() != ".rrd":
        raise ParameterError(f"--out {str(out)!r} must end in .rrd")
    if args.serve:  # the viewer's ports are checked before the computation too
        port_number(args.grpc_port, "--grpc-port")
        port_number(args.web_port, "--web-port")
    return out


def viewer_command() -> list[str] | None:
    """The command that opens a file in the rerun viewer here, or ``None`` when none can run.

    The viewer is the ``rerun`` executable that ships with rerun-sdk; on Linux
    it needs a display (``DISPLAY`` or ``WAYLAND_DISPLAY``).
    """
    exe = shutil.which("rerun")
    if exe is None:
        return None
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return None
    return [exe]


def spawn_viewer(path: Path) -> str:
    """Open ``path`` in the rerun viewer (detached); returns the line to print."""
    cmd = viewer_command()
    if cmd is None:
        why = ("the `rerun` viewer is not on PATH" if shutil.which("rerun") is None
               else "there is no display (DISPLAY/WAYLAND_DISPLAY unset)")
        return f"--spawn: cannot open the viewer here: {why}; open the file later with: rerun {path}"
    try:
        subprocess.Popen(cmd + [str(path)], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True)
    except OSError as exc:
        return f"--spawn: cannot start {cmd[0]}: {exc}; open the file later with: rerun {path}"
    return f"opened {path} in the rerun viewer"


def _write(args, data: bytes) -> Path:
    from ..recording import save_recording

    out = save_recording(data, _out_path(args))
    print(f"wrote {out} ({len(data) / 1024:.0f} KiB)", file=sys.stderr if stdout_taken(args) else sys.stdout)
    if args.spawn:
        print(spawn_viewer(out), file=sys.stderr)
    return out


def serve(args, app_id: str, name: str, blueprint, write: Callable, *, stop: threading.Event | None = None) -> None:
    """Stream one recording (``write(stream)``) to a served web viewer; return on Ctrl-C (or ``stop``)."""
    from ..recording.live import live_stream, serve_viewer

    viewer = serve_viewer("127.0.0.1", args.grpc_port, args.web_port, grpc_flag="--grpc-port", web_flag="--web-port")
    rec, stream = live_stream(viewer, app_id, name)
    rec.send_blueprint(blueprint, make_active=True, make_default=True)
    write(stream)
    rec.flush()
    stop = stop or threading.Event()
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, lambda *_: stop.set()) if main else None  # Ctrl-C: a clean stop
    print(f"rerun web viewer: {viewer.web_url}  (Ctrl+C to stop)", file=sys.stderr, flush=True)
    try:
        while not stop.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
        rec.disconnect()
        viewer.close()


# --------------------------------------------------------------------------- Study B


def register_guideway(guideway_sub: argparse._SubParsersAction) -> None:
    """Add ``record`` under ``maglev guideway`` with the options of ``maglev guideway sim``."""
    p = guideway_sub.add_parser(
        "record", parents=[guideway_sub.choices["sim"]], add_help=False,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        help="run the nonlinear closed-loop simulation and write it as a rerun recording (.rrd)",
        description="Run 'maglev guideway sim' with the same options and write the run as a rerun "
                    "recording: gap, magnet and beam displacement, current, force, the 3D replay, "
                    "parameters and notes (entity layout: docs/recordings.md).",
    )
    _add_record_options(p, DEFAULT_GUIDEWAY_OUT)
    p.set_defaults(func=cmd_guideway_record)


def cmd_guideway_record(args) -> int:
    from ..recording import guideway_recording, write_guideway
    from ..recording.guideway import GUIDEWAY_APP_ID, guideway_blueprint, guideway_title
    from ..studies import guideway as study

    _out_path(args)  # fail on a bad --out before integrating
    params = guideway_cli.guideway_params(args)
    s = study.simulate(params, args.gain, **guideway_cli.simulate_kwargs(args))
    data = guideway_recording(s, params, exaggeration=args.exaggeration)
    _write(args, data)
    emit(args, s, f"{s.message}", s.table(), plot=s)
    if args.serve:
        serve(args, GUIDEWAY_APP_ID, guideway_title(s), guideway_blueprint(),
              lambda out: write_guideway(out, s, params, exaggeration=args.exaggeration))
    return 0 if s.success else 3


# --------------------------------------------------------------------------- Study A

#: the lift commands whose options ``maglev lift record`` takes (later ones win on a clash)
LIFT_PARENTS = ("periodic", "frc", "timesim")


def register_lift(lift_sub: argparse._SubParsersAction) -> None:
    """Add ``record`` under ``maglev lift`` with the options of ``periodic``, ``frc`` and ``timesim``.

    ``--f`` (and ``--force``, ``--harmonics``, ``--no-stability``, ``--set``,
    ``--params``) select the periodic solution; ``--fmin``/``--fmax`` the
    amplitude-frequency curve (``--no-curve`` skips it); ``--sim`` adds the
    time integration of ``--periods`` periods (``--from-hb`` starts it on the
    orbit); ``--show-periods`` sets how many periods of the solution are drawn.
    """
    # deep copies: conflict_handler="resolve" strips option strings from the parents' (shared) actions,
    # which would break `maglev lift periodic/frc/timesim` themselves
    parents = [copy.deepcopy(lift_sub.choices[n]) for n in LIFT_PARENTS]
    p = lift_sub.add_parser(
        "record", parents=parents, add_help=False, conflict_handler="resolve",
        help="periodic solution (+ curve, + time integration) as a rerun recording (.rrd)",
        description="Compute the periodic solution at --f (as 'maglev lift periodic'), its amplitude-frequency "
                    "curve (as 'maglev lift frc') and, with --sim, a time integration (as 'maglev lift timesim'), "
                    "and write them as a rerun recording (entity layout: docs/recordings.md).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    g = p.add_argument_group("what to record")
    g.add_argument("--no-curve", action="store_true", help="leave out the amplitude-frequency curve")
    g.add_argument("--sim", action="store_true", help="add the time integration (--periods, --from-hb)")
    g.add_argument("--show-periods", default=3, type=int, metavar="N",
                   help="periods of the periodic solution drawn (default 3)")
    _add_record_options(p, DEFAULT_LIFT_OUT)
    p.set_defaults(func=cmd_lift_record)


def cmd_lift_record(args) -> int:
    from ..recording import lift_recording, write_lift
    from ..recording.lift import LIFT_APP_ID, curve_timeline, lift_blueprint, lift_title
    from ..results import to_jsonable
    from ..studies import lift as study

    _out_path(args)
    if getattr(args, "plot_path", None) and args.no_curve and not args.sim:
        raise ParameterError("--plot draws the curve or the time integration: drop --no-curve or add --sim")
    params = lift_cli.lift_params(args)
    f = number(args.f, "f", positive=True)
    H = lift_cli.harmonics(args)
    stability = not args.no_stability
    sol = study.periodic_solution(params, f, force=args.force, harmonics=H, stability=stability)
    if not sol.converged:
        raise NotConvergedError(f"no periodic solution at f = {f:g} Hz to record: {sol.message}")
    curve = None
    if not args.no_curve:
        fmin = number(args.fmin, "fmin", positive=True)
        fmax = number(args.fmax, "fmax", positive=True)
        curve = study.frequency_response(params, fmin, fmax, force=args.force, harmonics=H, stability=stability)
    sim = None
    if args.sim:
        periods = number(args.periods, "periods", positive=True)
        sim = study.time_simulation(params, f, periods=periods, force=args.force, harmonics=H,
                                    initial=sol if args.from_hb else None)
    data = lift_recording(sol, params, curve=curve, sim=sim, periods=args.show_periods,
                          exaggeration=args.exaggeration)
    _write(args, data)
    result = {"periodic": sol.to_dict(), "parameters": params.as_dict(), "derived": params.derived().to_dict()}
    lines = [status_line(sol, lift_cli.solution_summary(sol))]
    table = None
    if curve is not None:
        result["curve"] = curve.to_dict()
        lines.append(status_line(curve, lift_cli.curve_summary(curve)))
        table = curve.table()
    if sim is not None:
        result["simulation"] = sim.to_dict()
        lines.append(f"time integration: {sim.message} ({sim.t.size} samples)")
    emit(args, to_jsonable(result), "\n".join(lines), table, plot=curve if curve is not None else sim)
    if args.serve:
        serve(args, LIFT_APP_ID, lift_title(sol, params),
              lift_blueprint(curve_timeline(curve.parameter) if curve is not None else None),
              lambda out: write_lift(out, sol, params, curve=curve, sim=sim, periods=args.show_periods,
                                     exaggeration=args.exaggeration))
    return 0


# --------------------------------------------------------------------------- Study C


def register_coupled(coupled_sub: argparse._SubParsersAction) -> None:
    """Add ``record`` under ``maglev coupled`` with the options of ``maglev coupled travel``.

    ``--v`` records a travel run (C2); ``--f`` instead records a time
    integration of ``--periods`` lift periods of the unit on one span (C1).
    """
    p = coupled_sub.add_parser(
        "record", parents=[copy.deepcopy(coupled_sub.choices["travel"])], add_help=False,
        conflict_handler="resolve", formatter_class=argparse.RawDescriptionHelpFormatter,
        help="a travel run (or, with --f, a time integration) as a rerun recording (.rrd)",
        description="Run 'maglev coupled travel' (or, with --f, 'maglev coupled timesim') and write it as a "
                    "rerun recording: every body, the gap, current, force, each span's midspan deflection "
                    "and the 3D replay of the vehicle moving along the deflecting guideway.",
    )
    p.add_argument("--v", default=None, metavar="KMH", help="speed of the travel run [km/h]")
    p.add_argument("--f", default=None, metavar="HZ", help="record a C1 time integration at this lift frequency")
    p.add_argument("--periods", default="20", metavar="N", help="lift periods of the time integration (default 20)")
    _add_record_options(p, DEFAULT_COUPLED_OUT)
    p.set_defaults(func=cmd_coupled_record)


def cmd_coupled_record(args) -> int:
    from ..recording.coupled import coupled_recording
    from ..studies import coupled as study
    from . import coupled as coupled_cli

    _out_path(args)
    if (args.v is None) == (args.f is None):
        raise ParameterError("give exactly one of --v KMH (a travel run) or --f HZ (a time integration)")
    params = coupled_cli.coupled_params(args)
    if args.v is not None:
        run = study.travel(params, number(args.v, "v", positive=True), force=args.force,
                           dt=number(args.dt, "dt", positive=True))
        data = coupled_recording(params, travel=run, exaggeration=args.exaggeration)
    else:
        run = study.time_simulation(params, number(args.f, "f", positive=True),
                                    periods=number(args.periods, "periods", positive=True), force=args.force)
        data = coupled_recording(params, sim=run, exaggeration=args.exaggeration)
    _write(args, data)
    emit(args, run.to_dict(), run.message, run.table(), plot=run)
    return 0 if is_good(run.status) else 1
