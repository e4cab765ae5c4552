"""``maglev lift boundary``, ``maglev coupled boundary``, ``maglev duffing boundary``: stability boundaries in
two parameters (:mod:`maglev.boundaries`), the same options for every study."""

from __future__ import annotations

import argparse
import math

from ..errors import ParameterError
from ..parameters import harmonics_count
from .common import add_output_options, add_parameter_options, add_plot_option, emit, exit_code
from .common import number as _number

KIND_HELP = ("fold (saddle-node of cycles), pd (period doubling), ns (Neimark-Sacker), equilibrium (an eigenvalue "
             "of the linearised loop on the imaginary axis) or all (every kind the study has)")


def add_boundary_options(p: argparse.ArgumentParser, *, duffing: bool = False) -> None:
    """The options of every ``boundary`` command (``--wmin/--wmax`` and ``--w`` in rad/s for Duffing)."""
    p.add_argument("--kind", default="fold", metavar="KIND", help=KIND_HELP + " (default fold)")
    p.add_argument("--vary", required=True, metavar="P2", help="the second parameter, along the curves")
    p.add_argument("--vmin", required=True, metavar="VALUE", help="lowest value of P2 (SI)")
    p.add_argument("--vmax", required=True, metavar="VALUE", help="highest value of P2 (SI)")
    first = "omega" if duffing else "f"
    p.add_argument("--param", default=first, metavar="P1",
                   help=f"the first parameter (default {first}, the forcing frequency; or a parameter, at the fixed "
                        "frequency; for --kind equilibrium one of the loop's parameters)")
    if duffing:
        p.add_argument("--wmin", default="0.5", metavar="RAD_S", help="lowest frequency [rad/s] (default 0.5)")
        p.add_argument("--wmax", default="3.0", metavar="RAD_S", help="highest frequency [rad/s] (default 3)")
        p.add_argument("--w", default="1.0", metavar="RAD_S", help="the fixed frequency when P1 is a parameter")
    else:
        p.add_argument("--fmin", default="0.2", metavar="HZ", help="lowest frequency [Hz] (default 0.2)")
        p.add_argument("--fmax", default="30", metavar="HZ", help="highest frequency [Hz] (default 30)")
        p.add_argument("--f", default="1.0", metavar="HZ", help="the fixed frequency [Hz] when P1 is a parameter")
    p.add_argument("--pmin", metavar="VALUE", help="lowest value of P1 when it is a parameter (default: the "
                   "study's range of it)")
    p.add_argument("--pmax", metavar="VALUE", help="highest value of P1 when it is a parameter")
    p.add_argument("--harmonics", default="1" if duffing else "5", metavar="H",
                   help=f"harmonics of the orbit (default {1 if duffing else 5})")
    p.add_argument("--method", default="hb", metavar="METHOD",
                   help="hb (harmonic balance, the default; auto is the same here) or shooting (fold curves by "
                        "shooting with the saltation monodromy: the bounded magnet, where harmonic balance does not "
                        "converge)")
    p.add_argument("--seeds", default="5", metavar="N",
                   help="values of P2 at which one-parameter curves look for starting points (default 5)")
    add_parameter_options(p)
    add_output_options(p)
    add_plot_option(p)


def _range1(args, duffing: bool):
    if args.param not in ("f", "omega"):
        if (args.pmin is None) != (args.pmax is None):
            raise ParameterError("give both --pmin and --pmax, or neither")
        if args.pmin is None:
            return None
        return _number(args.pmin, "pmin"), _number(args.pmax, "pmax")
    if duffing:
        lo, hi = _number(args.wmin, "wmin", positive=True), _number(args.wmax, "wmax", positive=True)
        return lo / (2 * math.pi), hi / (2 * math.pi)
    return _number(args.fmin, "fmin", positive=True), _number(args.fmax, "fmax", positive=True)


def run_boundary(args, model, study: str, params_dict: dict, *, duffing: bool = False) -> int:
    """Check the options, compute, write the JSON/CSV/figure and print the summary; the exit code."""
    from ..boundaries import stability_boundary

    if args.method not in ("hb", "auto", "shooting"):
        raise ParameterError(f"--method {args.method!r}: boundaries are traced by hb (or auto, the same) or shooting")
    if args.param == ("f" if duffing else "omega"):
        raise ParameterError(f"--param {args.param!r}: the frequency of this study is {'omega' if duffing else 'f'}")
    p1 = "f" if args.param in ("f", "omega") else args.param
    fixed = (_number(args.w, "w", positive=True) / (2 * math.pi)) if duffing else _number(args.f, "f", positive=True)
    b = stability_boundary(model, args.kind, args.vary, _number(args.vmin, "vmin"), _number(args.vmax, "vmax"),
                           p1=p1, range1=_range1(args, duffing), f=fixed,
                           harmonics=harmonics_count(args.harmonics, "--harmonics"),
                           seeds=_number(args.seeds, "seeds", positive=True, integer=True), study=study,
                           key1="omega" if duffing and p1 == "f" else "", scale1=2 * math.pi if duffing and p1 == "f"
                           else 1.0, method="shooting" if args.method == "shooting" else "hb")
    d = b.to_dict()
    d["parameters"] = params_dict
    emit(args, d, summary(b), b.table(), plot=b)
    return exit_code(b.status)


def summary(b) -> str:
    """The paragraph printed for a boundary (``emit`` leads it with the status)."""
    lines = [f"{b.message} ({b.seconds:.2f} s)"]
    for i, c in enumerate(b.curves):
        p1 = c.p1 * b.scale1
        lines.append(f"curve {i} ({c.kind}, {len(c)} points, {c.status.value}): {b.key1} {p1.min():.5g}..{p1.max():.5g}"
                     f" {b.units[0]}, {b.param2} {c.p2.min():.5g}..{c.p2.max():.5g} {b.units[1]}" + _period2(c))
    for p in b.codim2:
        lines.append(f"{p.kind} on curve {p.curve}: {p.message}")
    lines += [f"note: {n}" for n in b.notes]
    return "\n".join(lines)


def _period2(c) -> str:
    """A period-2 curve's stable share and largest amplitude at half the forcing frequency."""
    if c.kind != "period2" or not len(c):
        return ""
    n = sum(bool(s) for s in c.extra["stable"])
    amp = max(float(max(a)) for a in c.extra["amplitude_half"])
    return f"; stable at {n} of {len(c)} points, amplitude at f/2 up to {amp:.4g} m ({c.message})"


def register_boundary(sub, study: str, func, *, duffing: bool = False, extra=None) -> argparse.ArgumentParser:
    """Add ``boundary`` to a study's sub-commands (``extra(p)`` adds the study's own options)."""
    p = sub.add_parser("boundary", help="stability boundaries in two parameters by continuation: folds, period "
                       "doubling, Neimark-Sacker, the equilibrium's boundary, with cusps and turning points")
    if extra is not None:
        extra(p)
    add_boundary_options(p, duffing=duffing)
    p.set_defaults(func=func)
    return p


__all__ = ["add_boundary_options", "run_boundary", "summary", "register_boundary"]
