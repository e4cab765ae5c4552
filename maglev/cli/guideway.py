"""``maglev guideway ...``: Study B (elastic guideway, full-state feedback); the terminal help is :data:`HELP`."""

from __future__ import annotations

import argparse
from functools import partial

import numpy as np

from ..errors import ParameterError
from ..models.guideway import PRESETS, UNCERTAIN, GuidewayParams
from ..status import Status
from ..studies import guideway as study
from . import loops
from .common import (
    add_output_options,
    add_parameter_options,
    add_plot_option,
    emit,
    exit_code,
    number_list,
    parameters_from_args,
)

#: ``maglev guideway --help``: plain text for a terminal
HELP = """\
Study B: one levitation point under a simply supported elastic guideway beam,
with full-state feedback and precompensation.

  maglev guideway params
  maglev guideway poles [--gain K|f1,f2,f3,f4] [--current ideal|coil]
  maglev guideway lqr --Q q1,q2,q3,q4 --R r [--margins]
  maglev guideway margins --gain K|K1|K2|K3|f1,f2,f3,f4 [--current ideal|coil]
  maglev guideway locus --gain K2 --over gain|rho|f1..f4 [--points 200]
  maglev guideway step-info --gain K1 [--spec reference.rise_time=0.1 ...]
  maglev guideway robust --gain K --vary m_e=540:660 --vary z0=0.009:0.011 [--samples 200]
  maglev guideway place --poles=p1,p2,p3,p4 | --cancel-zeros [--gain K]
  maglev guideway sim --gain K1 [--scenario liftoff|step|disturbance] [--initial-gap M]
                      [--t-end S] [--current ideal|coil]
  maglev guideway sweep --index 1..4|f1..f4 --from A --to B --n N [--gain K]
  maglev guideway record --gain K1 --out run.rrd     a rerun recording of sim

Every command takes --set NAME=VALUE, --params FILE and --json PATH (or - for
standard output); sim and sweep also --csv PATH. A gain is a preset name (K,
K1, K2, K3) or four numbers. Negative first numbers need =, as in
--poles=-60,-70,-80,-90."""


def _fmt_c(z: complex) -> str:
    z = complex(z)
    if abs(z.imag) < 1e-12:
        return f"{z.real:.4f}"
    return f"{z.real:.4f}{'+' if z.imag >= 0 else '-'}{abs(z.imag):.4f}i"


def _mm(v) -> str:
    return "n/a (the run ended before)" if v is None else f"{v * 1e3:.3f} mm"


def _fmt_K(K) -> str:
    return "[" + ", ".join(f"{k:.6g}" for k in np.asarray(K)) + "]"


def _common(p: argparse.ArgumentParser, csv: bool = False) -> None:
    add_parameter_options(p)
    add_output_options(p, csv=csv)


def _gain_option(p: argparse.ArgumentParser, required: bool = False, default: str | None = None) -> None:
    p.add_argument("--gain", required=required, default=default, metavar="K|f1,f2,f3,f4",
                   help=f"gain vector: a preset ({', '.join(PRESETS)}) or four numbers")


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add ``maglev guideway ...``; returns the guideway subcommands (``record`` is added to them by the caller)."""
    gp = sub.add_parser("guideway", help="Study B: elastic guideway, LQR full-state feedback, nonlinear closed loop",
                        description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    gsub = gp.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = gsub.add_parser("params", help="list the parameters with unit, origin and source")
    _common(p)
    p.set_defaults(func=cmd_params)

    p = gsub.add_parser("poles", help="open-loop poles, zeros, ranks (and closed-loop poles for --gain)")
    _gain_option(p)
    p.add_argument("--current", choices=study.CURRENT_SOURCES, default="ideal",
                   help="closed loop on the ideal current source (default) or the coil with a current loop")
    _common(p)
    p.set_defaults(func=cmd_poles)

    p = gsub.add_parser("lqr", help="LQR gain on the reduced model from Q and R")
    p.add_argument("--Q", required=True, metavar="q1,..,q4|16 numbers",
                   help="state weight: 4 diagonal entries or a full 4x4 matrix row by row")
    p.add_argument("--R", required=True, metavar="r", help="input weight (positive, A^-2)")
    p.add_argument("--margins", action="store_true", help="also the design's margins at the plant input")
    _common(p)
    p.set_defaults(func=cmd_lqr)
    _register_loop(gsub)

    p = gsub.add_parser("place", help="pole placement, or the paper's pole-zero cancellation")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--poles", metavar="p1,..,p4",
                   help="four closed-loop poles, complex as -0.2+8.3j (use --poles=... if the first is negative)")
    g.add_argument("--cancel-zeros", action="store_true",
                   help="move the two closed-loop poles of --gain nearest the zeros onto the zeros")
    _gain_option(p, default="K")
    _common(p)
    p.set_defaults(func=cmd_place)

    p = gsub.add_parser("sim", help="nonlinear closed-loop simulation")
    add_sim_options(p)
    _common(p, csv=True)
    p.set_defaults(func=cmd_sim)

    p = gsub.add_parser("sweep", help="one gain swept, the others held: indices alpha, beta, gamma")
    p.add_argument("--index", required=True, metavar="1..4|f1..f4", help="which gain (paper numbering)")
    p.add_argument("--from", dest="start", type=float, required=True, metavar="A")
    p.add_argument("--to", dest="stop", type=float, required=True, metavar="B")
    p.add_argument("--n", type=int, default=200, metavar="N", help="number of gains (default 200)")
    _gain_option(p, default="K")
    p.add_argument("--scenario", choices=("liftoff", "step"), default="liftoff")
    p.add_argument("--initial-gap", type=float, default=None, metavar="M")
    p.add_argument("--t-end", type=float, default=3.0, metavar="S")
    p.add_argument("--dt", type=float, default=2e-3, metavar="S", help="fixed step of the batched integrator")
    _common(p, csv=True)
    p.set_defaults(func=cmd_sweep)
    for name in ("sim", "sweep"):  # the run and the sweep draw their figure
        add_plot_option(gsub.choices[name])
    return gsub


def add_sim_options(p: argparse.ArgumentParser) -> None:
    """Options of a nonlinear run, shared by ``guideway sim`` and ``guideway record``.

    :func:`simulate_kwargs` turns them into :func:`~maglev.studies.guideway.simulate` arguments.
    """
    _gain_option(p, default="K")
    p.add_argument("--scenario", choices=study.SCENARIOS, default="liftoff")
    p.add_argument("--initial-gap", type=float, default=None, metavar="M",
                   help=f"lift-off start gap in m (default {study.DEFAULT_INITIAL_GAP:g})")
    p.add_argument("--t-end", type=float, default=3.0, metavar="S", help="duration in s (default 3)")
    p.add_argument("--current", choices=study.CURRENT_SOURCES, default="ideal",
                   help="ideal current source (paper) or coil voltage with an inner current loop")
    p.add_argument("--step", type=float, default=1e-3, metavar="M",
                   help="gap reference step in m for --scenario step (default 0.001)")
    p.add_argument("--disturbance", type=float, default=None, metavar="N",
                   help="force on the magnet in N, positive down (default -10%% of the weight: a lift gust)")
    p.add_argument("--disturbance-start", type=float, default=0.5, metavar="S")
    p.add_argument("--disturbance-duration", type=float, default=None, metavar="S",
                   help="gust length in s (default: held)")
    p.add_argument("--i-max", type=float, default=None, metavar="A", help="upper current limit")
    p.add_argument("--u-max", type=float, default=None, metavar="V", help="coil voltage limit (--current coil)")
    p.add_argument("--ripple-start", type=float, default=None, metavar="S",
                   help="ripple is measured from this time on (default 0.5 s, or t_end/2 if shorter)")


def simulate_kwargs(args: argparse.Namespace) -> dict:
    """Keyword arguments of :func:`~maglev.studies.guideway.simulate` (after ``params, K``).

    The one place that maps the options of :func:`add_sim_options` to the call.
    """
    return {
        "scenario": args.scenario, "initial_gap": args.initial_gap, "t_end": args.t_end,
        "current": args.current, "i_max": args.i_max, "u_max": args.u_max, "reference_step": args.step,
        "disturbance": args.disturbance, "disturbance_start": args.disturbance_start,
        "disturbance_duration": args.disturbance_duration, "ripple_start": args.ripple_start,
    }


def guideway_params(args: argparse.Namespace) -> GuidewayParams:
    """The parameters from ``--params FILE`` and ``--set NAME=VALUE`` over the defaults."""
    return parameters_from_args(GuidewayParams(), args)


def cmd_params(args) -> int:
    params = guideway_params(args)
    d = params.derived()
    info = params.info()
    rows = []
    for name, inf in info.items():
        rows.append({"name": name, "value": getattr(params, name), "unit": inf.unit,
                     "origin": inf.origin, "source": inf.source})
    derived = {k: getattr(d, k) for k in d.__dataclass_fields__}
    def val(v):
        return f"{v:.8g}" if isinstance(v, float) else str(v)

    lines = [f"{r['name']:>11} = {val(r['value']):<14} {r['unit']:<8} {r['origin']}" for r in rows]
    lines += [f"{k:>17} = {v:.7g} (derived)" for k, v in derived.items()]
    emit(args, {"status": Status.COMPLETE.value, "parameters": rows, "derived": derived}, "\n".join(lines),
         lead=False)
    return 0


def cmd_poles(args) -> int:
    params = guideway_params(args)
    ol = study.open_loop(params)
    out = ol.to_dict()
    out["derived"] = {k: getattr(params.derived(), k) for k in params.derived().__dataclass_fields__}
    lines = [
        "open-loop poles: " + ", ".join(_fmt_c(p) for p in ol.poles),
        "zeros (voltage -> gap): " + ", ".join(_fmt_c(z) for z in ol.zeros),
        f"controllability rank {ol.controllability_rank}, observability rank {ol.observability_rank}",
    ]
    if args.gain:
        cl = study.closed_loop(params, args.gain, current=args.current)
        out.update({"status": cl.status.value, "success": cl.success, "K": cl.K, "closed_loop_poles": cl.poles,
                    "stable": cl.stable, "stability_margin": cl.stability_margin, "current": cl.current})
        lines.append(f"closed loop ({cl.current} current) K = {_fmt_K(cl.K)}: "
                     + ", ".join(_fmt_c(p) for p in cl.poles) + f"; {cl.message}")
    emit(args, out, "\n".join(lines))
    return 0


def _design_summary(d) -> str:
    return (f"{d.method}: K = {_fmt_K(d.K)}\nclosed-loop poles: "
            + ", ".join(_fmt_c(p) for p in d.poles) + f"\n{d.message}")


def _register_loop(gsub) -> None:
    def gain_current(p: argparse.ArgumentParser) -> None:
        _gain_option(p, default="K")
        p.add_argument("--current", choices=study.CURRENT_SOURCES, default="ideal",
                       help="loop on the ideal current source (default) or the coil with its current loop")

    gain_current(loops.add_margins(gsub, cmd_margins))
    p = loops.add_locus(gsub, cmd_locus, ("gain", "rho", *study.GAIN_NAMES), "gain")
    gain_current(p)
    p.add_argument("--Q", metavar="q1,..,q4", help="LQR state weight of --over rho (default: the preset's weights)")
    p.add_argument("--R", metavar="r", help="LQR input weight of --over rho (default: the preset's)")
    p = gsub.add_parser("step-info", help="rise, settling, overshoot and steady-state error against a specification")
    gain_current(p)
    p.add_argument("--spec", action="append", default=[], metavar="NAME=LIMIT|off",
                   help="change a row of the default specification (repeatable); rows: "
                        "reference.rise_time, reference.settling_time, reference.overshoot, "
                        "reference.steady_state_error, disturbance.peak, disturbance.settling_time, "
                        "disturbance.steady_state_error")
    p.add_argument("--disturbance", default=None, metavar="N", help="force step on the magnet in N "
                   "(default -10%% of the weight: a lift gust)")
    p.add_argument("--t-end", default="5", metavar="S", help="length of the step responses in s (default 5; a "
                   "response not settled by then fails its settling row)")
    loops._outputs(p)
    p.set_defaults(func=cmd_step_info)
    gain_current(loops.add_robust(gsub, cmd_robust, UNCERTAIN))


def cmd_margins(args) -> int:
    from ..studies.guideway import loop

    params = guideway_params(args)
    a = loop.margins(params, args.gain, args.current)
    return loops.finish(args, a, f"K = {_fmt_K(study.resolve_gain(args.gain))}, {args.current} current\n"
                        + loops.margins_text(a), {"K": study.resolve_gain(args.gain), "current": args.current})


def _weights(args):
    if (args.Q is None) != (args.R is None):
        raise ParameterError("--over rho with your own weights needs both --Q and --R")
    if args.Q is None:
        return None, None
    return _q_weight(args.Q), _r_weight(args.R)


def cmd_locus(args) -> int:
    from ..studies.guideway import loop

    params = guideway_params(args)
    Q, R = _weights(args)
    lq = loop.locus(params, args.gain, args.over, current=args.current, points=loops.points_of(args), Q=Q, R=R)
    return loops.finish(args, lq, loops.locus_text(lq))


def cmd_step_info(args) -> int:
    from ..studies.guideway import loop

    params = guideway_params(args)
    spec = loop.DEFAULT_SPEC.with_limits(loops.spec_changes(args.spec)) if args.spec else loop.DEFAULT_SPEC
    d = None if args.disturbance is None else loops.number(args.disturbance, "disturbance")
    rep = loop.step_info(params, args.gain, spec, current=args.current, disturbance=d,
                         t_final=loops.number(args.t_end, "t-end", positive=True))
    code = loops.finish(args, rep, loops.step_text(rep))
    return code or (0 if rep.passed else 1)


def cmd_robust(args) -> int:
    from ..studies.guideway import loop

    return loops.robust_command(args, partial(loop.robustness, guideway_params(args), args.gain,
                                              current=args.current))


def _q_weight(text: str):
    q = number_list(text, "--Q")
    if len(q) == 16:
        return np.array(q).reshape(4, 4)
    if len(q) in (1, 4):
        return np.array(q) if len(q) == 4 else q[0]
    raise ParameterError(f"--Q needs 4 diagonal entries or 16 matrix entries, got {len(q)}")


def _r_weight(text: str) -> float:
    r = number_list(text, "--R")
    if len(r) != 1:
        raise ParameterError(f"--R needs one number (single input), got {len(r)}")
    return r[0]


def cmd_lqr(args) -> int:
    params = guideway_params(args)
    d = study.lqr_design(params, _q_weight(args.Q), _r_weight(args.R))
    if not args.margins:
        emit(args, d, _design_summary(d))
        return 0
    from ..studies.guideway import loop

    a = loop.margins(params, d.K)
    out = d.to_dict()
    out["margins"] = a.to_dict()
    out.update({k: out["margins"][k] for k in ("gain_margin", "phase_margin_deg", "crossover_hz", "delay_margin_s",
                                                "disk_margin", "sensitivity_peak", "complementary_peak")})
    emit(args, out, _design_summary(d) + "\n" + loops.margins_text(a))
    return 0


def cmd_place(args) -> int:
    params = guideway_params(args)
    if args.cancel_zeros:
        d = study.cancel_zeros(params, args.gain)
    else:
        poles = number_list(args.poles, "--poles", kind=lambda s: complex(s.replace("i", "j")))
        d = study.place_design(params, poles)
    emit(args, d, _design_summary(d))
    return 0


def cmd_sim(args) -> int:
    params = guideway_params(args)
    s = study.simulate(params, args.gain, **simulate_kwargs(args))
    st = "n/a" if s.settling_time is None else f"{s.settling_time:.3f} s"
    rt = "n/a" if s.reach_time is None else f"{s.reach_time:.3f} s"
    summary = (
        f"{s.scenario}, {s.current_source} current, K = {_fmt_K(s.K)}\n"
        f"gap within ±{s.settle_band * 1e3:g} mm of {s.reference * 1e3:g} mm at {rt}, settled {st}\n"
        f"alpha {s.indices['alpha']:.5g}  beta {s.indices['beta']:.5g}  gamma {s.indices['gamma']:.5g} m*s\n"
        f"ripple after {s.ripple_start:g} s: magnet {_mm(s.ripple['magnet'])}, "
        f"gap {_mm(s.ripple['gap'])}, beam {_mm(s.ripple['beam'])} "
        f"(static deflection {s.g0 * 1e3:.3f} mm)\n{s.message}"
    )
    emit(args, s, summary, s.table(), plot=s)
    return exit_code(s.status)


def cmd_sweep(args) -> int:
    params = guideway_params(args)
    idx = args.index.strip().lower()
    if idx in ("1", "2", "3", "4"):
        j = int(idx) - 1
    elif idx in study.GAIN_NAMES:
        j = study.GAIN_NAMES.index(idx)
    else:
        raise ParameterError(f"--index must be 1..4 or f1..f4 (paper numbering), not {args.index!r}")
    sw = study.gain_sweep(params, args.gain, j, args.start, args.stop, args.n, scenario=args.scenario,
                          initial_gap=args.initial_gap, t_end=args.t_end, dt=args.dt)
    v = sw.valid
    lines = [f"sweep {sw.name} from {args.start:g} to {args.stop:g} ({args.n} gains), others {_fmt_K(sw.K)}",
             sw.message, f"{sw.seconds:.3f} s"]
    if v.any():
        for name in ("alpha", "beta", "gamma"):
            a = np.asarray(getattr(sw, name).data)[v]
            lines.append(f"{name}: {a.min():.4g} .. {a.max():.4g} m*s")
    emit(args, sw, "\n".join(lines), sw.table(), plot=sw)
    return 0
