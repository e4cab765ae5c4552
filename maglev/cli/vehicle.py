"""``maglev vehicle ...``: the whole car (a body that bounces and pitches on levitation modules) from the command
line; the terminal help is :data:`HELP`."""

from __future__ import annotations

import argparse

from ..parameters import harmonics_count
from .common import add_output_options, add_parameter_options, add_plot_option, emit, exit_code
from .common import number as _number
from .ride import add_irregularity_options, irregularity_from_args

HELP = """\
The whole car: a car body that bounces and pitches on several levitation
modules, each magnet with its own gap loop and load, on a rigid or the elastic
multi-span guideway (Study C's levitation point, arranged as a car).

  maglev vehicle modes                        the linearised modes (bounce, pitch, modules', magnets')
  maglev vehicle periodic --f 1               the nonlinear orbit under the periodic lift at one frequency
  maglev vehicle frc --fmin 0.2 --fmax 30     the same against frequency (continuation)
  maglev vehicle travel --v 500               one passage over the multi-span guideway
  maglev vehicle ride --v 300                 ride at the body's front, centre and rear, every magnet's margins
  maglev vehicle speeds --from 50 --to 600    the ride against speed (spectral)

The layout is set like any parameter: --set modules=N, --set magnets_per_module=M,
--set module_spacing=6, --set magnet_spacing=1.6, --set body_length=24.8,
--set body_gyration=7.16, --set lift_front=0.6, --set guideway=rigid|flexible
(ride and speeds use the rigid guideway unless told otherwise). periodic and frc
solve every magnet's own force (--force linear|taylor3|exact|bounded) by
harmonic balance or shooting (--method hb|shooting|auto), or the linearised
car (--method linear). JSON keys:
modes -> modes (kind, f_hz, damping); ride -> positions (front, centre, rear:
acc_rms, acc_wk_rms, sperling_wz, gap_rms, ...) and magnets (every magnet's
margins). Exit code: 0 success, 1 computed but doubtful (see its status), 2 bad
input, 3 the computation failed."""


def vehicle_params(args, *, guideway: str | None = None):
    from ..models.vehicle import VehicleParams
    from .coupled import coupled_params

    return coupled_params(args, VehicleParams() if guideway is None else VehicleParams(guideway=guideway))


def _out(args, result, p, *, plot: bool = True) -> int:
    d = dict(result.to_dict())
    d["parameters"] = p.as_dict()
    emit(args, d, f"[{result.status.value}] {result.message} ({getattr(result, 'seconds', 0.0):.2f} s)",
         result.table(), plot=result if plot else None)
    return exit_code(result.status)


def _cmd_modes(args) -> int:
    from ..studies.vehicle import linear_modes

    p = vehicle_params(args)
    m = linear_modes(p)
    lines = [f"[{m.status.value}] {m.message}", "kind      #   f [Hz]    damping"]
    lines += [f"{x.kind:8s} {x.number:2d} {x.f_hz:9.4g} {x.damping:9.3g}" for x in m.modes]
    d = m.to_dict()
    d["parameters"] = p.as_dict()
    emit(args, d, "\n".join(lines), m.table())
    return exit_code(m.status)


def _cmd_periodic(args) -> int:
    from ..studies.vehicle import lift_response
    from ..studies.vehicle.periodic import periodic_solution, solution_dict
    from .periodic import solution_summary

    p = vehicle_params(args)
    f = _number(args.f, "f", positive=True)
    if args.method == "linear":
        return _out(args, lift_response(p, f), p)
    sol = periodic_solution(p, f, force=args.force, harmonics=harmonics_count(args.harmonics, "--harmonics"),
                            stability=not args.no_stability, method=args.method)
    d = solution_dict(sol)
    d["parameters"] = p.as_dict()
    emit(args, d, solution_summary(sol) + _margins_line(d["magnets"]), sol.table(), plot=sol)
    return exit_code(sol.status)


def _margins_line(margins: list[dict]) -> str:
    worst = min(margins, key=lambda m: m["gap_margin"])
    line = (f"\nevery magnet: the least gap margin is magnet {worst['magnet']}'s, {100 * worst['gap_margin']:.3g} % of "
            f"delta0 left")
    phases = {"current_zero": "its current at zero", "saturated": "its current saturated",
              "rail_contact": "on the rail", "set_down": "set down"}
    for key, words in phases.items():
        hit = [m["magnet"] for m in margins if m[key] > 0]
        if hit:
            line += f"; {words}: magnet{'s' if len(hit) > 1 else ''} {', '.join(hit)}"
    return line


def _cmd_frc(args) -> int:
    from ..studies.vehicle import frequency_response
    from ..studies.vehicle.periodic import frequency_response as nonlinear_frc
    from .periodic import curve_summary

    p = vehicle_params(args)
    lo, hi = _number(args.fmin, "fmin", positive=True), _number(args.fmax, "fmax", positive=True)
    if args.method == "linear":
        return _out(args, frequency_response(p, lo, hi, _number(args.n, "n", positive=True, integer=True)), p)
    c = nonlinear_frc(p, lo, hi, force=args.force, harmonics=harmonics_count(args.harmonics, "--harmonics"),
                      stability=not args.no_stability, method=args.method)
    d = dict(c.to_dict())
    d["parameters"] = p.as_dict()
    emit(args, d, curve_summary(c), c.table(), plot=c)
    return exit_code(c.status)


def _add_orbit_options(p: argparse.ArgumentParser, default: str) -> None:
    from ..models.magnet_force import FORCE_MODELS

    p.add_argument("--method", default=default, choices=("linear", "hb", "shooting", "auto"),
                   help=f"hb (harmonic balance), shooting, auto (shooting where a magnet clips or H is not enough) "
                        f"or linear (the linearised car); default {default}")
    p.add_argument("--force", default="taylor3", choices=FORCE_MODELS, help="every magnet's force model")
    p.add_argument("--harmonics", default="5", metavar="H", help="harmonics (default 5)")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")


def _cmd_travel(args) -> int:
    from ..studies.vehicle import travel

    p = vehicle_params(args)
    rail = None
    if args.spectrum != "none" or args.profile:
        irr = irregularity_from_args(args)
        length = p.span * p.n_spans + p.body_length + 1.0
        rail = irr.sample(length, int(_number(args.seed, "seed", integer=True)), repeat=True)
    r = travel(p, _number(args.v, "v", positive=True), dt=_number(args.dt, "dt", positive=True), rail=rail,
               force=args.force)
    return _out(args, r, p)


def _cmd_ride(args) -> int:
    from ..studies.vehicle import ride

    p = vehicle_params(args, guideway="rigid")
    r = ride(p, irregularity_from_args(args), _number(args.v, "v", positive=True), method=args.method,
             seeds=int(_number(args.seeds, "seeds", positive=True, integer=True)),
             length=_number(args.length, "length", positive=True),
             seed0=int(_number(args.seed, "seed", integer=True)), force=args.force)
    lines = [f"[{r.status.value}] {r.message} ({r.seconds:.2f} s)"]
    for k, ind in r.positions.items():
        lines.append(f"{k:6s}: Wk-weighted {ind.acc_wk_rms:.4g} m/s^2, Sperling Wz {ind.sperling_wz:.3g}")
    d = r.to_dict()
    d["parameters"] = p.as_dict()
    emit(args, d, "\n".join(lines), r.table(), plot=r if r.method == "spectral" else None)
    return exit_code(r.status)


def _cmd_speeds(args) -> int:
    from ..studies.vehicle import speed_curve

    p = vehicle_params(args, guideway="rigid")
    c = speed_curve(p, irregularity_from_args(args), _number(args.start, "from", positive=True),
                    _number(args.stop, "to", positive=True), _number(args.n, "n", positive=True, integer=True))
    return _out(args, c, p)


def _add(sub, name: str, help_: str, func) -> argparse.ArgumentParser:
    p = sub.add_parser(name, help=help_)
    add_parameter_options(p)
    p.add_argument("--gain", metavar="f1,f2,f3,f4", help="state-feedback gain (sets controller=state_feedback)")
    add_output_options(p)
    p.set_defaults(func=func)
    return p


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``maglev vehicle`` and its commands."""
    r = sub.add_parser("vehicle", help="the whole car: body bounce and pitch on several modules, each magnet's loop",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    rs = r.add_subparsers(dest="command", metavar="COMMAND", required=True)
    _add(rs, "modes", "the linearised modes with their kind, frequency and damping", _cmd_modes)
    p = _add(rs, "periodic", "the orbit under the periodic lift at one frequency", _cmd_periodic)
    p.add_argument("--f", default="1", metavar="HZ", help="the lift's frequency [Hz] (default 1)")
    _add_orbit_options(p, "hb")
    add_plot_option(p)
    p = _add(rs, "frc", "the response to the periodic lift against frequency", _cmd_frc)
    _add_orbit_options(p, "auto")
    p.add_argument("--fmin", default="0.2", metavar="HZ", help="lowest frequency [Hz] (default 0.2)")
    p.add_argument("--fmax", default="30", metavar="HZ", help="highest frequency [Hz] (default 30)")
    p.add_argument("--n", default="300", metavar="N", help="number of frequencies of --method linear (default 300)")
    add_plot_option(p)
    p = _add(rs, "travel", "one passage over the multi-span guideway", _cmd_travel)
    p.add_argument("--v", default="500", metavar="KMH", help="speed [km/h] (default 500)")
    p.add_argument("--dt", default="0.001", metavar="S", help="largest time step [s] (default 0.001)")
    p.add_argument("--force", default="linear", choices=("linear", "taylor3", "exact", "bounded"),
                   help="every magnet's force model (default linear: the linearised magnets)")
    add_irregularity_options(p, default="none")
    p.add_argument("--seed", default="0", metavar="S", help="seed of the rough rail's sample (default 0)")
    add_plot_option(p)
    p = _add(rs, "ride", "ride at the body's front, centre and rear, and every magnet's margins", _cmd_ride)
    add_irregularity_options(p)
    p.add_argument("--v", default="300", metavar="KMH", help="speed [km/h] (default 300)")
    p.add_argument("--method", default="spectral", choices=("spectral", "montecarlo"),
                   help="spectral (default) or Monte Carlo samples through the linearised car")
    p.add_argument("--seeds", default="8", metavar="N", help="Monte Carlo samples (default 8)")
    p.add_argument("--force", default="linear", choices=("linear", "taylor3", "exact", "bounded"),
                   help="every magnet's force model in the Monte Carlo samples (default linear; the others step "
                        "in Python, about 10 s of CPU per 300 m at 100 km/h)")
    p.add_argument("--length", default="2000", metavar="M", help="metres per sample (default 2000)")
    p.add_argument("--seed", default="0", metavar="S", help="seed of the first sample (default 0)")
    add_plot_option(p)
    p = _add(rs, "speeds", "the spectral ride against speed", _cmd_speeds)
    add_irregularity_options(p)
    p.add_argument("--from", dest="start", default="50", metavar="KMH", help="lowest speed [km/h] (default 50)")
    p.add_argument("--to", dest="stop", default="600", metavar="KMH", help="highest speed [km/h] (default 600)")
    p.add_argument("--n", default="50", metavar="N", help="number of speeds (default 50)")
    add_plot_option(p)
