"""``maglev coupled ...``: Study C (Study A's vehicle on Study B's elastic guideway) from the command line.

Subcommands: ``params``, ``modes``, ``lqr``, ``periodic --f HZ``, ``frc --fmin --fmax``,
``sweep --param NAME --from --to --f HZ``, ``timesim --f HZ``, ``travel --v KMH``,
``speeds --from --to --n``. Every one takes ``--set NAME=VALUE`` (Study A's
names plus ``omega1 eta phi_a span n_spans n_modes guideway controller
f1..f4``), ``--params FILE``, ``--gain f1,f2,f3,f4`` (sets the state-feedback
gain and ``controller=state_feedback``), ``--json PATH|-`` and ``--csv PATH``;
the harmonic-balance ones also ``--force`` and ``--harmonics``. JSON carries
``status`` (its string value) beside ``success`` and ``message``. The exit
code is 0 for a result with a good status, 1 for a result that was computed
but is not a plain success (see its status), 2 for bad input.
"""

from __future__ import annotations

import argparse
from functools import partial

import numpy as np

from ..errors import NotConvergedError, ParameterError
from ..models.coupled import UNCERTAIN, CoupledParams
from ..models.magnet_force import FORCE_MODELS
from ..parameters import harmonics_count
from ..status import Status
from . import loops
from .boundary import register_boundary
from .common import (
    add_output_options,
    add_parameter_options,
    add_plot_option,
    emit,
    exit_code,
    number_list,
    parameters_from_args,
)
from .common import number as _number
from .periodic import add_method_option, curve_summary, solution_summary


def coupled_params(args, default: CoupledParams | None = None) -> CoupledParams:
    """Study C's parameters (or ``default``'s, e.g. the whole car's) with ``--params``, ``--set`` and ``--gain``."""
    p = parameters_from_args(CoupledParams() if default is None else default, args)
    if getattr(args, "gain", None):
        K = number_list(args.gain, "--gain")
        if len(K) != 4:
            raise ParameterError(f"--gain needs four numbers f1,f2,f3,f4, got {len(K)}")
        p = p.with_gains(K)
    return p


def _harmonics(args) -> int:
    return harmonics_count(args.harmonics, "--harmonics")


def _with_params(d: dict, p: CoupledParams) -> dict:
    out = dict(d)
    out["parameters"] = p.as_dict()
    out["derived"] = p.derived().to_dict()
    out["beam"] = p.beam().to_dict()
    return out


def _finish(args, result, p: CoupledParams, summary: str) -> int:
    table = result.table() if hasattr(result, "table") else None
    emit(args, _with_params(result.to_dict(), p), summary, table, plot=result)
    return exit_code(result.status)


def _cmd_params(args) -> int:
    p = coupled_params(args)
    info = CoupledParams.info()
    lines = [f"{n} = {getattr(p, n)} {info[n].unit}  ({info[n].origin}: {info[n].source})" for n in info]
    bd = p.beam()
    lines.append(f"beam at the levitation point: m_b = {bd.m_b:.6g} kg, k_b = {bd.k_b:.6g} N/m, "
                 f"f_beam = {bd.f_beam:.4g} Hz, static sag under F0 = {bd.static_sag * 1e3:.4g} mm")
    emit(args, _with_params({}, p), "\n".join(lines))
    return 0


def _cmd_modes(args) -> int:
    from ..studies.coupled import linear_modes

    p = coupled_params(args)
    m = linear_modes(p)
    lines = [m.message, "mode  f [Hz]     damping ratio  body"]
    lines += [f"{i:4d}  {f:9.4f}  {z:.4f}         {b}"
              for i, (f, z, b) in enumerate(zip(m.frequencies_hz, m.damping_ratios, m.labels, strict=True), 1)]
    return _finish(args, m, p, "\n".join(lines))


def _cmd_lqr(args) -> int:
    from ..studies.coupled import DEFAULT_Q, DEFAULT_R, lqr_design

    p = coupled_params(args)
    Q = DEFAULT_Q
    if args.Q:
        q = number_list(args.Q, "--Q")
        if len(q) not in (1, 4, 16):
            raise ParameterError(f"--Q needs 1, 4 (diagonal) or 16 numbers, got {len(q)}")
        Q = q[0] if len(q) == 1 else (np.array(q).reshape(4, 4) if len(q) == 16 else np.array(q))
    R = _number(args.R, "R", positive=True) if args.R else DEFAULT_R
    d = lqr_design(p, Q, R)
    gain = ",".join(f"{k:.6g}" for k in d.K)
    emit(args, _with_params(d.to_dict(), p), f"{d.message}\nuse it with --gain {gain}")
    return exit_code(d.status)


def _cmd_periodic(args) -> int:
    from ..studies.coupled import periodic_solution

    p = coupled_params(args)
    sol = periodic_solution(p, _number(args.f, "f", positive=True), force=args.force, harmonics=_harmonics(args),
                            stability=not args.no_stability, method=args.method)
    return _finish(args, sol, p, solution_summary(sol))


def _cmd_frc(args) -> int:
    from ..studies.coupled import frequency_response

    p = coupled_params(args)
    c = frequency_response(p, _number(args.fmin, "fmin", positive=True), _number(args.fmax, "fmax", positive=True),
                           force=args.force, harmonics=_harmonics(args), stability=not args.no_stability,
                           method=args.method)
    return _finish(args, c, p, curve_summary(c))


def _cmd_sweep(args) -> int:
    from ..studies.coupled import parameter_sweep

    p = coupled_params(args)
    c = parameter_sweep(p, args.param, _number(args.start, "from"), _number(args.stop, "to"),
                        f=_number(args.f, "f", positive=True), force=args.force, harmonics=_harmonics(args),
                        stability=not args.no_stability, method=args.method)
    return _finish(args, c, p, curve_summary(c))


def _cmd_timesim(args) -> int:
    from ..studies.coupled import periodic_solution, time_simulation

    p = coupled_params(args)
    f, H = _number(args.f, "f", positive=True), _harmonics(args)
    initial = None
    if args.from_hb:
        initial = periodic_solution(p, f, force=args.force, harmonics=H, stability=False, h_check=False,
                                    method="hb")
        if not initial.converged:
            raise NotConvergedError(f"no harmonic-balance solution to start from: {initial.message}")
    r = time_simulation(p, f, periods=_number(args.periods, "periods", positive=True), force=args.force,
                        harmonics=H, initial=initial)
    lines = [f"{r.message} ({r.seconds:.2f} s, {r.t.size} samples)"]
    if r.steady is not None:
        lines.append("last-period first-harmonic amplitude [mm]: " + ", ".join(
            f"{d} {a * 1e3:.4g}" for d, a in zip(r.dofs, r.steady["amplitude"][:, 0], strict=True)))
        if initial is not None:
            rel = np.abs(r.steady["amplitude"][:, 0] / np.maximum(initial.amplitude[:, 0], 1e-300) - 1)
            lines.append(f"largest relative difference from the harmonic balance: {float(rel.max()):.3g}")
    return _finish(args, r, p, "\n".join(lines))


def _cmd_travel(args) -> int:
    from ..studies.coupled import travel

    p = coupled_params(args)
    r = travel(p, _number(args.v, "v", positive=True), force=args.force, dt=_number(args.dt, "dt", positive=True))
    summary = (f"{r.message} ({r.seconds:.2f} s): max |s| = {r.max_gap * 1e3:.4g} mm, max deflection under the "
               f"vehicle {r.max_deflection * 1e3:.4g} mm, max midspan {r.max_midspan * 1e3:.4g} mm "
               f"(static sag {r.static_sag * 1e3:.4g} mm)")
    return _finish(args, r, p, summary)


def _cmd_speeds(args) -> int:
    from ..studies.coupled import speed_sweep

    p = coupled_params(args)
    sw = speed_sweep(p, _number(args.start, "from", positive=True), _number(args.stop, "to", positive=True),
                     _number(args.n, "n", positive=True, integer=True), force=args.force,
                     steps_per_span=_number(args.steps, "steps-per-span", positive=True, integer=True))
    i = int(np.nanargmax(sw.max_gap))
    res = ", ".join(f"{k} {v:.4g} km/h" for k, v in sw.resonance_kmh.items())
    lines = [f"{sw.message} ({sw.seconds:.1f} s): largest |s| {sw.max_gap[i] * 1e3:.4g} mm at "
             f"{sw.v_kmh[i]:.4g} km/h; span-passing resonances v = f L: {res}"]
    lines += [f"  {v:.4g} km/h [{st.value}]: {m}" for v, st, m in zip(sw.v_kmh, sw.statuses, sw.messages, strict=True)
              if st != Status.COMPLETE]
    return _finish(args, sw, p, "\n".join(lines))


def _cmd_boundary(args) -> int:
    from ..studies.coupled import CoupledModel
    from .boundary import run_boundary

    p = coupled_params(args)
    return run_boundary(args, CoupledModel(p, args.force), "coupled", _with_params({}, p))


def _boundary_extra(p: argparse.ArgumentParser) -> None:
    p.add_argument("--gain", metavar="f1,f2,f3,f4", help="state-feedback gain (sets controller=state_feedback)")
    p.add_argument("--force", default="taylor3", choices=FORCE_MODELS, help="magnet force model")


def _add(sub, name: str, help_: str, func, *, hb: bool = False, force: bool = False) -> argparse.ArgumentParser:
    p = sub.add_parser(name, help=help_)
    add_parameter_options(p)
    p.add_argument("--gain", metavar="f1,f2,f3,f4", help="state-feedback gain (sets controller=state_feedback)")
    if hb or force:
        p.add_argument("--force", default="taylor3", choices=FORCE_MODELS, help="magnet force model")
    if hb:
        p.add_argument("--harmonics", default="5", metavar="H", help="harmonics (default 5)")
        p.add_argument("--no-stability", action="store_true", help="skip the Floquet multipliers")
        add_method_option(p)
    add_output_options(p)
    p.set_defaults(func=func)
    return p


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add ``maglev coupled`` and its commands; returns the commands' subparsers (``record`` is added to them)."""
    c = sub.add_parser("coupled", help="Study C: the whole vehicle on the elastic guideway",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    cs = c.add_subparsers(dest="command", metavar="COMMAND", required=True)
    _add(cs, "params", "parameters with units and origins, and the beam as the magnet sees it", _cmd_params)
    _add(cs, "modes", "frequencies, damping ratios and stability of the linearised coupled loop", _cmd_modes)
    p = _add(cs, "lqr", "LQR state-feedback gain on the reduced plant, checked on the whole loop", _cmd_lqr)
    p.add_argument("--Q", metavar="q1,..,q4", help="weights on (z_g, z_g', z_e, z_e'): 1, 4 (diagonal) or 16 numbers "
                   "(default: Bryson's rule on the gap, its rate and the motions)")
    p.add_argument("--R", metavar="r", help="current weight (default 1/25 1/A^2)")
    p = _add(cs, "periodic", "one periodic solution at a lift frequency", _cmd_periodic, hb=True)
    p.add_argument("--f", required=True, metavar="HZ", help="lift frequency [Hz]")
    p = _add(cs, "frc", "amplitude-frequency curve by arc-length continuation", _cmd_frc, hb=True)
    p.add_argument("--fmin", default="0.2", metavar="HZ", help="start frequency [Hz] (default 0.2)")
    p.add_argument("--fmax", default="30", metavar="HZ", help="end frequency [Hz] (default 30)")
    p = _add(cs, "sweep", "continuation in C_L, kp, kd, A0, f1..f4 or omega1 at a fixed frequency", _cmd_sweep,
             hb=True)
    p.add_argument("--param", required=True, metavar="NAME", help="parameter to sweep (C_L kp kd A0 f1..f4 omega1)")
    p.add_argument("--from", dest="start", required=True, metavar="VALUE", help="start value (SI)")
    p.add_argument("--to", dest="stop", required=True, metavar="VALUE", help="end value (SI)")
    p.add_argument("--f", default="1.0", metavar="HZ", help="lift frequency [Hz] (default 1)")
    p = _add(cs, "timesim", "time integration (solve_ivp) and the steady state of the last period", _cmd_timesim,
             force=True)
    p.add_argument("--f", required=True, metavar="HZ", help="lift frequency [Hz]")
    p.add_argument("--periods", default="50", metavar="N", help="forcing periods (default 50)")
    p.add_argument("--harmonics", default="5", metavar="H", help="harmonics of the steady state (default 5)")
    p.add_argument("--from-hb", action="store_true", help="start on the harmonic-balance orbit (validates it)")
    p = _add(cs, "travel", "the vehicle travelling over n_spans spans at one speed", _cmd_travel, force=True)
    p.add_argument("--v", default="300", metavar="KMH", help="speed [km/h] (default 300)")
    p.add_argument("--dt", default="1e-3", metavar="S", help="time step [s] (default 1e-3)")
    p = _add(cs, "speeds", "travel runs over a range of speeds: the largest gap and beam deflections", _cmd_speeds,
             force=True)
    p.add_argument("--from", dest="start", default="50", metavar="KMH", help="lowest speed [km/h] (default 50)")
    p.add_argument("--to", dest="stop", default="600", metavar="KMH", help="highest speed [km/h] (default 600)")
    p.add_argument("--n", default="50", metavar="N", help="number of speeds (default 50)")
    p.add_argument("--steps-per-span", dest="steps", default="450", metavar="N",
                   help="time steps per span at every speed (default 450: 1 ms at 200 km/h)")
    for name in ("frc", "sweep", "timesim", "travel", "speeds"):  # the curve and run commands draw their figure
        add_plot_option(cs.choices[name])
    _gain(loops.add_margins(cs, _cmd_margins, "stability margins of the controller broken at the magnet's current"))
    _gain(loops.add_locus(cs, _cmd_locus, ("gain", "kp", "kd", "f1", "f2", "f3", "f4"), "gain"))
    _gain(loops.add_robust(cs, _cmd_robust, UNCERTAIN))
    register_boundary(cs, "coupled", _cmd_boundary, extra=_boundary_extra)
    return cs


def _gain(p: argparse.ArgumentParser) -> None:
    p.add_argument("--gain", metavar="f1,f2,f3,f4", help="state-feedback gain (sets controller=state_feedback)")


def _cmd_margins(args) -> int:
    from ..studies.coupled import loop

    p = coupled_params(args)
    a = loop.margins(p)
    return loops.finish(args, a, f"{p.controller}, {p.guideway} guideway\n" + loops.margins_text(a))


def _cmd_locus(args) -> int:
    from ..studies.coupled import loop

    return loops.locus_command(args, partial(loop.locus, coupled_params(args)))


def _cmd_robust(args) -> int:
    from ..studies.coupled import loop

    return loops.robust_command(args, partial(loop.robustness, coupled_params(args)))


#: ``maglev coupled --help``: plain text for a terminal (the module docstring is for the reader of the code)
HELP = """\
Study C: Study A's vehicle (car body, frame, magnet) on Study B's elastic
guideway, under PD or full-state feedback.

  maglev coupled params | modes | lqr
  maglev coupled periodic --f HZ                     one periodic solution
  maglev coupled frc --fmin 0.2 --fmax 30            amplitude-frequency curve
  maglev coupled sweep --param NAME --from A --to B --f HZ
  maglev coupled timesim --f HZ                      time integration
  maglev coupled travel --v KMH                      the vehicle crossing n_spans spans
  maglev coupled speeds --from 50 --to 600 --n 50    travel runs over a range of speeds
  maglev coupled record --v KMH --out run.rrd        a rerun recording
  maglev coupled margins [--gain f1,f2,f3,f4]        margins of the PD or state-feedback loop
  maglev coupled locus --over gain|kp|kd|f1..f4      root locus
  maglev coupled robust --vary m_e=540:660 --vary omega1=7:9.5
  maglev coupled boundary --vary A0 --vmin A --vmax B  stability boundaries (folds, period
                                                     doubling, Neimark-Sacker, equilibrium)

Every command takes --set NAME=VALUE (Study A's names plus omega1 eta phi_a
span n_spans n_modes guideway controller f1..f4; guideway=flexible|rigid),
--params FILE, --gain f1,f2,f3,f4 (sets controller=state_feedback),
--json PATH (or - for standard output) and --csv PATH; the harmonic-balance
ones (periodic, frc, sweep) also --force, --harmonics and --method
hb|shooting|auto (auto: harmonic balance while it converges in H, shooting
where the orbit switches: current clipped, rail contact, set-down). The JSON has status beside success and
message. Exit code: 0 success, 1 computed but doubtful (see its status),
2 bad input, 3 the computation failed."""
