"""``maglev lift ...``: Study A from the command line (the terminal help is :data:`HELP`).

``record`` is grafted on by :mod:`maglev.cli.record` onto the sub-commands
:func:`register` returns.
"""

from __future__ import annotations

import argparse
import sys
from functools import partial

from ..errors import NotConvergedError
from ..models.lift import DOFS, UNCERTAIN, LiftParams
from ..models.magnet_force import FORCE_MODELS
from ..parameters import harmonics_count, number
from . import loops
from .boundary import register_boundary
from .common import add_output_options, add_parameter_options, add_plot_option, emit, exit_code, parameters_from_args
from .periodic import add_method_option, curve_summary, solution_summary

#: ``maglev lift --help``: plain text for a terminal
HELP = """\
Study A: the two-stage suspension (car body, magnet frame, electromagnet) under
aerodynamic lift F_L0 + A0 sin(2 pi f t), with a PD-controlled magnet current.

  maglev lift modes                                  linearised loop: frequencies, damping
  maglev lift periodic --f 2                         one periodic solution
  maglev lift frc --fmin 0.2 --fmax 30               amplitude-frequency curve
  maglev lift sweep --param kp --from 2000 --to 7000 --f 2
  maglev lift timesim --f 2 --periods 20 --from-hb   time integration from the orbit
  maglev lift record --f 2 --out lift.rrd            a rerun recording
  maglev lift margins                                margins of the PD loop at the magnet current
  maglev lift locus --over kp|kd|gain                root locus of the PD loop
  maglev lift robust --vary m_c=4000:6000 --vary delta0=0.009:0.011
  maglev lift boundary --vary A0 --vmin 15000 --vmax 30000 --fmin 0.5 --fmax 2
                                                     fold curve in (f, A0), its cusps
  maglev lift boundary --kind equilibrium --param kp --vary kd --vmin 5 --vmax 120

Every command takes --set NAME=VALUE (repeatable, SI units), --params FILE,
--json PATH (or - for standard output) and --csv PATH; all but modes also
--force, and the periodic ones (periodic, frc, sweep) --harmonics and
--method hb|shooting|auto (auto: harmonic balance while it converges in H,
shooting where the orbit switches: current clipped, rail contact, set-down). The defaults are the
library's parameter set (maglev lift modes --json - lists them).
Exit code: 0 success, 1 computed but doubtful (see its status), 2 bad input,
3 the computation failed."""


def add_lift_options(p: argparse.ArgumentParser, *, hb: bool = True) -> None:
    """``--set``/``--params``, ``--force``, ``--harmonics`` (with ``hb``), ``--json`` and ``--csv``."""
    add_parameter_options(p)
    p.add_argument("--force", default="taylor3", choices=FORCE_MODELS,
                   help="magnet force model: linear (mu1, mu2), taylor3 (paper eq. 6/7), exact (rational), "
                        "bounded (rational, current in [0, i_max], rail contact and set-down)")
    if hb:
        p.add_argument("--harmonics", default="5", metavar="H", help="harmonics incl. the constant term (default 5)")
        add_method_option(p)
    add_output_options(p)


def harmonics(args: argparse.Namespace) -> int:
    """``--harmonics`` as an integer in 1..50 (one clear error otherwise)."""
    return harmonics_count(args.harmonics, "--harmonics")


def lift_params(args: argparse.Namespace) -> LiftParams:
    """The lift parameters: defaults, then ``--params FILE``, then each ``--set``."""
    return parameters_from_args(LiftParams(), args)


def _with_params(d: dict, params: LiftParams) -> dict:
    out = dict(d)
    out["parameters"] = params.as_dict()
    out["derived"] = params.derived().to_dict()
    return out


def _cmd_modes(args) -> int:
    from ..studies import lift as study

    params = lift_params(args)
    m = study.linear_modes(params)
    lines = [m.message, "mode  f [Hz]     damping ratio"]
    for i, (f, z) in enumerate(zip(m.frequencies_hz, m.damping_ratios, strict=True), 1):
        lines.append(f"{i:4d}  {f:9.4f}  {z:.4f}")
    emit(args, _with_params(m.to_dict(), params), "\n".join(lines), m.table())
    return 0


def _cmd_periodic(args) -> int:
    from ..studies import lift as study

    params = lift_params(args)
    f = number(args.f, "--f", positive=True)
    sol = study.periodic_solution(params, f, force=args.force, harmonics=harmonics(args),
                                  stability=not args.no_stability, method=args.method)  # checked in H, as in C
    emit(args, _with_params(sol.to_dict(), params), solution_summary(sol), sol.table())
    if not sol.converged:
        raise NotConvergedError(sol.message)
    return exit_code(sol.status)


def _cmd_frc(args) -> int:
    from ..studies import lift as study

    params = lift_params(args)
    fmin = number(args.fmin, "--fmin", positive=True)
    fmax = number(args.fmax, "--fmax", positive=True)
    curve = study.frequency_response(params, fmin, fmax, force=args.force, harmonics=harmonics(args),
                                     stability=not args.no_stability, h_check=not args.no_h_check,
                                     method=args.method)
    emit(args, _with_params(curve.to_dict(), params), curve_summary(curve), curve.table(), plot=curve)
    return exit_code(curve.status)


def _cmd_sweep(args) -> int:
    from ..studies import lift as study

    params = lift_params(args)
    curve = study.parameter_sweep(params, args.param, number(args.start, "--from"), number(args.stop, "--to"),
                                  f=number(args.f, "--f", positive=True), force=args.force,
                                  harmonics=harmonics(args), stability=not args.no_stability,
                                  h_check=not args.no_h_check, method=args.method)
    emit(args, _with_params(curve.to_dict(), params), curve_summary(curve), curve.table(), plot=curve)
    return exit_code(curve.status)


def _cmd_timesim(args) -> int:
    from ..studies import lift as study

    params = lift_params(args)
    f = number(args.f, "--f", positive=True)
    periods = number(args.periods, "--periods", positive=True)
    H = harmonics(args)
    initial = None
    if args.from_hb:
        initial = study.periodic_solution(params, f, force=args.force, harmonics=H, stability=False,
                                          method=args.method)
        if not initial.converged:
            raise NotConvergedError(f"no harmonic-balance solution to start from: {initial.message}")
    sim = study.time_simulation(params, f, periods=periods, force=args.force, initial=initial, harmonics=H)
    d = sim.to_dict()
    lines = [f"f = {f:g} Hz, {args.force}: {sim.message} ({sim.seconds:.2f} s, {sim.t.size} samples)"]
    if initial is not None:
        agreement = study.compare_with_time_integration(initial, sim)
        d["agreement"] = agreement.to_dict()
        d["hb_first_harmonic_relative_difference"] = agreement.first_harmonic_difference
        lines.append(agreement.message)
    if sim.steady is not None:
        lines.append("last-period first-harmonic amplitude [mm]: " + ", ".join(
            f"{n} {a * 1e3:.4g}" for n, a in zip(DOFS, sim.steady["amplitude"][:, 0], strict=True)))
        lines.append("last-period offset a0 [mm]: " + ", ".join(
            f"{n} {a * 1e3:.4g}" for n, a in zip(DOFS, sim.steady["a0"], strict=True)))
    emit(args, _with_params(d, params), "\n".join(lines), sim.table(), plot=sim)
    if not sim.success:
        print(f"maglev: {sim.status.value}: {sim.message}", file=sys.stderr)
    return exit_code(sim.status)


def _cmd_boundary(args) -> int:
    from ..studies.lift import LiftModel
    from .boundary import run_boundary

    params = lift_params(args)
    return run_boundary(args, LiftModel(params, args.force), "lift", _with_params({}, params))


def _force_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--force", default="taylor3", choices=FORCE_MODELS, help="magnet force model")


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add ``maglev lift ...``; returns the lift sub-commands (``maglev.cli.record`` adds ``record`` to them)."""
    lift = sub.add_parser("lift", help="Study A: two-stage suspension under aerodynamic lift (harmonic balance)",
                          description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    lsub = lift.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = lsub.add_parser("modes", help="eigenvalues, frequencies and damping of the linearised loop")
    add_parameter_options(p)
    add_output_options(p)
    p.set_defaults(func=_cmd_modes)

    p = lsub.add_parser("periodic", help="one periodic solution at a lift frequency")
    p.add_argument("--f", required=True, metavar="HZ", help="lift frequency [Hz]")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
    add_lift_options(p)
    p.set_defaults(func=_cmd_periodic)

    p = lsub.add_parser("frc", help="amplitude-frequency curve by arc-length continuation")
    p.add_argument("--fmin", default="0.2", metavar="HZ", help="start frequency [Hz] (default 0.2)")
    p.add_argument("--fmax", default="30", metavar="HZ", help="end frequency [Hz] (default 30)")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
    p.add_argument("--no-h-check", action="store_true", help="skip the re-solve of peak and folds with H + 2")
    add_lift_options(p)
    p.set_defaults(func=_cmd_frc)

    p = lsub.add_parser("sweep", help="continuation in C_L, kp, kd or A0 at a fixed frequency")
    p.add_argument("--param", required=True, choices=("C_L", "kp", "kd", "A0"), help="parameter to sweep")
    p.add_argument("--from", dest="start", required=True, metavar="VALUE", help="start value (SI)")
    p.add_argument("--to", dest="stop", required=True, metavar="VALUE", help="end value (SI)")
    p.add_argument("--f", default="1.0", metavar="HZ", help="lift frequency [Hz] (default 1)")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
    p.add_argument("--no-h-check", action="store_true", help="skip the re-solve of peak and folds with H + 2")
    add_lift_options(p)
    p.set_defaults(func=_cmd_sweep)

    p = lsub.add_parser("timesim", help="time integration (solve_ivp), steady state of the last period")
    p.add_argument("--f", required=True, metavar="HZ", help="lift frequency [Hz]")
    p.add_argument("--periods", default="50", metavar="N", help="number of forcing periods (default 50)")
    p.add_argument("--from-hb", action="store_true", help="start on the periodic orbit (--method; validates it)")
    add_lift_options(p)
    p.set_defaults(func=_cmd_timesim)
    for name in ("frc", "sweep", "timesim"):  # the curve and run commands draw their figure
        add_plot_option(lsub.choices[name])
    loops.add_margins(lsub, _cmd_margins, "stability margins of the PD loop broken at the magnet's current")
    loops.add_locus(lsub, _cmd_locus, ("kp", "kd", "gain"), "kp")
    loops.add_robust(lsub, _cmd_robust, UNCERTAIN)
    register_boundary(lsub, "lift", _cmd_boundary, extra=_force_option)
    return lsub


def _cmd_margins(args) -> int:
    from ..studies.lift import loop

    params = lift_params(args)
    a = loop.margins(params)
    return loops.finish(args, a, f"kp = {params.kp:g} A/m, kd = {params.kd:g} A s/m\n" + loops.margins_text(a))


def _cmd_locus(args) -> int:
    from ..studies.lift import loop

    return loops.locus_command(args, partial(loop.locus, lift_params(args)))


def _cmd_robust(args) -> int:
    from ..studies.lift import loop

    return loops.robust_command(args, partial(loop.robustness, lift_params(args)))
