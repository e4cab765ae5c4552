"""``maglev duffing frc``: the Duffing oscillator's frequency response (teaching, engine check).

The terminal help is :data:`HELP`.
"""

from __future__ import annotations

import argparse

from ..models.duffing import DuffingParams, single_harmonic_amplitudes
from ..parameters import frequency_range, harmonics_count
from .boundary import register_boundary
from .common import add_output_options, add_parameter_options, add_plot_option, emit, parameters_from_args

#: ``maglev duffing --help``: plain text for a terminal
HELP = """\
The forced Duffing oscillator m x'' + c x' + k x + k3 x^3 = F cos(w t), by the
same harmonic balance and continuation as the studies (teaching, engine check);
frequencies in rad/s.

  maglev duffing frc --wmin 0.5 --wmax 3 --closed-form
  maglev duffing boundary --vary F --vmin 0.005 --vmax 0.3     fold curve, cusp

The JSON has points (omega, a0, amplitude1, stable, ...), folds, complete,
message, seconds and, with --closed-form, the single-harmonic closed-form
amplitudes at the same frequencies."""


def _cmd_frc(args) -> int:
    from ..studies.duffing import frequency_response

    params = parameters_from_args(DuffingParams(), args)
    H = harmonics_count(args.harmonics, "--harmonics")
    wmin, wmax = frequency_range(args.wmin, args.wmax, "rad/s", ("--wmin", "--wmax"))
    curve = frequency_response(params, wmin, wmax, harmonics=H, stability=not args.no_stability)
    d = curve.to_dict()
    d["parameters"] = params.as_dict()
    lines = [f"{len(curve.points)} points in {curve.seconds * 1e3:.0f} ms (H = {H}): {curve.message}"]
    for fd in curve.folds:
        lines.append(f"fold ({fd.direction}) at omega = {fd.value:.5g} rad/s")
    table = curve.table()
    if args.closed_form:
        d["closed_form"] = [{"omega": w, "amplitudes": single_harmonic_amplitudes(params, w)} for w in curve.omega]
    emit(args, d, "\n".join(lines), table, plot=curve)
    return 0


def _cmd_boundary(args) -> int:
    from ..studies.duffing import DuffingModel
    from .boundary import run_boundary

    params = parameters_from_args(DuffingParams(), args)
    return run_boundary(args, DuffingModel(params), "duffing", params.as_dict(), duffing=True)


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    duff = sub.add_parser("duffing", help="the forced Duffing oscillator (harmonic balance, teaching)",
                          description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    dsub = duff.add_subparsers(dest="command", metavar="COMMAND", required=True)
    p = dsub.add_parser("frc", help="amplitude-frequency curve by arc-length continuation")
    p.add_argument("--wmin", default="0.5", metavar="RAD_S", help="start frequency [rad/s] (default 0.5)")
    p.add_argument("--wmax", default="3.0", metavar="RAD_S", help="end frequency [rad/s] (default 3)")
    p.add_argument("--harmonics", default="1", metavar="H", help="harmonics (default 1: closed-form comparable)")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
    p.add_argument("--closed-form", action="store_true", help="add the single-harmonic closed form to the JSON")
    add_parameter_options(p)
    add_output_options(p)
    add_plot_option(p)
    p.set_defaults(func=_cmd_frc)
    register_boundary(dsub, "duffing", _cmd_boundary, duffing=True)
    return dsub
