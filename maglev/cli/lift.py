"""``maglev lift ...``: Study A from the command line.

Subcommands: ``modes``, ``periodic --f HZ``, ``frc --fmin --fmax``,
``sweep --param NAME --from --to --f HZ``, ``timesim --f HZ --periods N``
(and ``record``, registered by :mod:`maglev.cli.record`). Every one takes
``--set NAME=VALUE`` (repeatable), ``--params FILE``, ``--force``,
``--harmonics``, ``--json PATH|-`` and ``--csv PATH``.
"""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import NotConvergedError, ParameterError
from ..models.lift import DOFS, LiftParams
from ..models.magnet_force import FORCE_MODELS
from .common import add_output_options, add_parameter_options, emit, parameters_from_args
from .common import number as _number


def _common(p: argparse.ArgumentParser, *, hb: bool = True) -> None:
    add_parameter_options(p)
    p.add_argument("--force", default="taylor3", choices=FORCE_MODELS,
                   help="magnet force model: linear (mu1, mu2), taylor3 (paper eq. 6/7), exact (rational)")
    if hb:
        p.add_argument("--harmonics", default="5", metavar="H", help="harmonics incl. the constant term (default 5)")
    add_output_options(p)


def _harmonics(args) -> int:
    H = _number(args.harmonics, "harmonics", positive=True, integer=True)
    if H > 50:
        raise ParameterError("--harmonics must be at most 50")
    return H


def _params(args) -> LiftParams:
    return parameters_from_args(LiftParams(), args)


def _with_params(d: dict, params: LiftParams) -> dict:
    out = dict(d)
    out["parameters"] = params.as_dict()
    out["derived"] = params.derived().to_dict()
    return out


def _cmd_modes(args) -> int:
    from ..studies.lift import linear_modes

    params = _params(args)
    m = linear_modes(params)
    lines = [m.message, "mode  f [Hz]     damping ratio"]
    for i, (f, z) in enumerate(zip(m.frequencies_hz, m.damping_ratios), 1):
        lines.append(f"{i:4d}  {f:9.4f}  {z:.4f}")
    table = (["mode", "f [Hz]", "damping ratio"],
             [np.arange(1, len(m.frequencies_hz) + 1), m.frequencies_hz, m.damping_ratios])
    emit(args, _with_params(m.to_dict(), params), "\n".join(lines), table)
    return 0


def _solution_summary(sol) -> str:
    a1 = sol.amplitude[:, 0] * 1e3
    st = {True: "stable", False: "unstable", None: "stability not computed"}[sol.stable]
    lines = [
        f"f = {sol.f:g} Hz, force = {sol.force}, H = {sol.harmonics}: {sol.message}, {st}",
        "first-harmonic amplitude [mm]: " + ", ".join(f"{d} {a:.4g}" for d, a in zip(DOFS, a1)),
        "offset a0 [mm]: " + ", ".join(f"{d} {a * 1e3:.4g}" for d, a in zip(DOFS, sol.a0)),
    ]
    for w in sol.validity.warnings:
        lines.append("warning: " + w)
    return "\n".join(lines)


def _cmd_periodic(args) -> int:
    from ..studies.lift import periodic_solution

    params = _params(args)
    f = _number(args.f, "f", positive=True)
    sol = periodic_solution(params, f, force=args.force, harmonics=_harmonics(args),
                            stability=not args.no_stability)
    H = sol.harmonics
    cols = [np.arange(0, H + 1)]
    header = ["harmonic"]
    for j, d in enumerate(DOFS):
        header += [f"{d} cos [m]", f"{d} sin [m]", f"{d} amplitude [m]"]
        cols += [np.r_[sol.a0[j], sol.cos[j]], np.r_[0.0, sol.sin[j]], np.r_[abs(sol.a0[j]), sol.amplitude[j]]]
    emit(args, _with_params(sol.to_dict(), params), _solution_summary(sol), (header, cols))
    if not sol.converged:
        raise NotConvergedError(sol.message)
    return 0


def _curve_table(curve):
    name = curve.parameter
    unit = curve.unit
    header = [f"{name} [{unit}]"]
    cols = [curve.values]
    for j, d in enumerate(DOFS):
        header.append(f"{d} a0 [m]")
        cols.append(curve.a0[:, j] if len(curve.points) else np.zeros(0))
    for j, d in enumerate(DOFS):
        header.append(f"{d} amplitude1 [m]")
        cols.append(curve.amplitude1[:, j] if len(curve.points) else np.zeros(0))
    header.append("stable")
    cols.append([np.nan if s is None else float(bool(s)) for s in curve.stable])
    header.append("branch")  # 0: traced from the start of the range, 1: traced back from its end
    cols.append(np.asarray(curve.branch, dtype=float))
    return header, cols


def _curve_summary(curve) -> str:
    n_unst = sum(1 for s in curve.stable if s is False)
    lines = [
        f"{len(curve.points)} points in {curve.seconds * 1e3:.0f} ms ({curve.force}, H = {curve.harmonics}); "
        f"{'complete' if curve.complete else 'incomplete'}: {curve.message}",
    ]
    if len(curve.points):
        i = int(np.argmax(curve.amplitude1[:, 2]))
        lines.append(f"largest magnet amplitude {curve.amplitude1[i, 2] * 1e3:.4g} mm at {curve.parameter} = "
                     f"{curve.values[i]:.4g} {curve.unit}; {n_unst} unstable points")
    for fd in curve.folds:
        lines.append(f"fold ({fd.direction}) at {curve.parameter} = {fd.value:.5g} {curve.unit}")
    return "\n".join(lines)


def _cmd_frc(args) -> int:
    from ..studies.lift import frequency_response

    params = _params(args)
    fmin = _number(args.fmin, "fmin", positive=True)
    fmax = _number(args.fmax, "fmax", positive=True)
    curve = frequency_response(params, fmin, fmax, force=args.force, harmonics=_harmonics(args),
                               stability=not args.no_stability)
    emit(args, _with_params(curve.to_dict(), params), _curve_summary(curve), _curve_table(curve))
    return 0


def _cmd_sweep(args) -> int:
    from ..studies.lift import parameter_sweep

    params = _params(args)
    curve = parameter_sweep(params, args.param, _number(args.start, "from"), _number(args.stop, "to"),
                            f=_number(args.f, "f", positive=True), force=args.force, harmonics=_harmonics(args),
                            stability=not args.no_stability)
    emit(args, _with_params(curve.to_dict(), params), _curve_summary(curve), _curve_table(curve))
    return 0


def _cmd_timesim(args) -> int:
    from ..studies.lift import periodic_solution, time_simulation

    params = _params(args)
    f = _number(args.f, "f", positive=True)
    periods = _number(args.periods, "periods", positive=True)
    H = _harmonics(args)
    initial = None
    if args.from_hb:
        initial = periodic_solution(params, f, force=args.force, harmonics=H, stability=False)
        if not initial.converged:
            raise NotConvergedError(f"no harmonic-balance solution to start from: {initial.message}")
    sim = time_simulation(params, f, periods=periods, force=args.force, initial=initial, harmonics=H)
    d = sim.to_dict()
    if initial is not None and sim.steady is not None:
        a_hb = initial.amplitude[:, 0]
        a_ti = sim.steady["amplitude"][:, 0]
        d["hb_first_harmonic_relative_difference"] = np.abs(a_ti - a_hb) / np.maximum(np.abs(a_hb), 1e-300)
    lines = [f"f = {f:g} Hz, {args.force}: {sim.message} ({sim.seconds:.2f} s, {sim.t.size} samples)"]
    if sim.steady is not None:
        lines.append("last-period first-harmonic amplitude [mm]: " + ", ".join(
            f"{n} {a * 1e3:.4g}" for n, a in zip(DOFS, sim.steady["amplitude"][:, 0])))
        lines.append("last-period offset a0 [mm]: " + ", ".join(
            f"{n} {a * 1e3:.4g}" for n, a in zip(DOFS, sim.steady["a0"])))
    table = (["t [s]", "z_c [m]", "z_f [m]", "s [m]", "current [A]", "force [N]"],
             [sim.t, sim.q[0], sim.q[1], sim.q[2], sim.current, sim.force])
    emit(args, _with_params(d, params), "\n".join(lines), table)
    return 0


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add ``maglev lift`` and its commands; returns the lift sub-subparsers (``record`` is added to them)."""
    lift = sub.add_parser("lift", help="Study A: two-stage suspension under aerodynamic lift (harmonic balance)",
                          description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    lsub = lift.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = lsub.add_parser("modes", help="eigenvalues, frequencies and damping of the linearised loop")
    add_parameter_options(p)
    add_output_options(p)
    p.set_defaults(func=_cmd_modes)

    p = lsub.add_parser("periodic", help="one periodic solution at a lift frequency")
    p.add_argument("--f", required=True, metavar="HZ", help="lift frequency [Hz]")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
    _common(p)
    p.set_defaults(func=_cmd_periodic)

    p = lsub.add_parser("frc", help="amplitude-frequency curve by arc-length continuation")
    p.add_argument("--fmin", default="0.2", metavar="HZ", help="start frequency [Hz] (default 0.2)")
    p.add_argument("--fmax", default="30", metavar="HZ", help="end frequency [Hz] (default 30)")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
    _common(p)
    p.set_defaults(func=_cmd_frc)

    p = lsub.add_parser("sweep", help="continuation in C_L, kp, kd or A0 at a fixed frequency")
    p.add_argument("--param", required=True, choices=("C_L", "kp", "kd", "A0"), help="parameter to sweep")
    p.add_argument("--from", dest="start", required=True, metavar="VALUE", help="start value (SI)")
    p.add_argument("--to", dest="stop", required=True, metavar="VALUE", help="end value (SI)")
    p.add_argument("--f", default="1.0", metavar="HZ", help="lift frequency [Hz] (default 1)")
    p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
    _common(p)
    p.set_defaults(func=_cmd_sweep)

    p = lsub.add_parser("timesim", help="time integration (solve_ivp), steady state of the last period")
    p.add_argument("--f", required=True, metavar="HZ", help="lift frequency [Hz]")
    p.add_argument("--periods", default="50", metavar="N", help="number of forcing periods (default 50)")
    p.add_argument("--from-hb", action="store_true", help="start on the harmonic-balance orbit (validates it)")
    _common(p)
    p.set_defaults(func=_cmd_timesim)
    return lsub


# public names for the other CLI modules (maglev.cli.record)
lift_params = _params
harmonics = _harmonics
add_lift_options = _common
solution_summary = _solution_summary
curve_summary = _curve_summary
curve_table = _curve_table
