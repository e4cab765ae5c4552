"""Options, summaries and output of the loop-analysis commands (``margins``, ``locus``, ``robust``,
``step-info``), shared by ``maglev lift``, ``maglev guideway`` and ``maglev coupled``.

Each study's module adds the commands with :func:`add_margins`, :func:`add_locus`, :func:`add_robust` and
calls its own adapter (:mod:`maglev.studies.lift.loop`, ...); the output goes through :func:`finish`. The loop
analysis (python-control, scipy) and Dask are imported inside the commands.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import ParameterError
from .common import add_output_options, add_parameter_options, add_plot_option, emit, exit_code, number

LOOP_OUTPUT = "JSON keys gain_margin {upper, lower} (factors; null: unbounded / down to 0), phase_margin_deg, " \
              "crossover_hz, delay_margin_s, disk_margin, sensitivity_peak, complementary_peak, status"


def _outputs(p: argparse.ArgumentParser) -> None:
    add_parameter_options(p)
    add_output_options(p, csv=True)
    add_plot_option(p)


def add_margins(sub, func, help_: str = "stability margins of the loop broken at the plant input"):
    p = sub.add_parser("margins", help=help_, description=f"{help_[0].upper()}{help_[1:]}. {LOOP_OUTPUT}; "
                       "--csv writes the Bode, Nyquist and Gang-of-Four data.")
    _outputs(p)
    p.set_defaults(func=func)
    return p


def add_locus(sub, func, choices: tuple, default: str) -> argparse.ArgumentParser:
    p = sub.add_parser("locus", help="root locus over one scalar, poles tracked as branches, the design marked")
    p.add_argument("--over", default=default, metavar="|".join(choices),
                   help=f"the scalar: {', '.join(choices)} (default {default}; gain = the loop gain factor k)")
    p.add_argument("--points", default="200", metavar="N", help="points of the locus (default 200)")
    _outputs(p)
    p.set_defaults(func=func)
    return p


def add_robust(sub, func, uncertain: tuple) -> argparse.ArgumentParser:
    p = sub.add_parser("robust", help="the controller under parameter uncertainty: box corners and a Monte Carlo",
                       description="The fixed controller on the plant over a box of parameter intervals: the worst "
                       "case over its corners and a Monte Carlo inside it (on a local Dask cluster unless --serial).")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=LOW:HIGH", required=True,
                   help=f"an uncertain parameter (repeatable): {', '.join(uncertain)}")
    p.add_argument("--samples", default="200", metavar="N", help="Monte Carlo samples inside the box (default 200)")
    p.add_argument("--seed", default="0", metavar="S", help="random seed (default 0)")
    p.add_argument("--serial", action="store_true", help="compute in this process instead of on Dask")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing Dask scheduler")
    p.add_argument("--workers", default=None, metavar="N", help="worker processes of the local cluster")
    _outputs(p)
    p.set_defaults(func=func)
    return p


def box_of(args) -> dict:
    """``{name: (low, high)}`` from the ``--vary NAME=LOW:HIGH`` options (one clear error otherwise)."""
    out = {}
    for text in args.vary:
        name, eq, rng = str(text).partition("=")
        low, colon, high = rng.partition(":")
        if not (eq and colon and name.strip()):
            raise ParameterError(f"--vary needs NAME=LOW:HIGH, not {text!r}")
        out[name.strip()] = (number(low, f"vary {name.strip()} low"), number(high, f"vary {name.strip()} high"))
    return out


def samples_of(args) -> tuple[int, int]:
    return (int(number(args.samples, "samples", integer=True)), int(number(args.seed, "seed", integer=True)))


def points_of(args) -> int:
    return int(number(args.points, "points", integer=True))


def runner_of(args):
    """``None`` (serial) with ``--serial``, otherwise the Dask runner of :mod:`maglev.maps.samples`."""
    if args.serial:
        return None
    from ..maps.samples import dask_runner

    workers = None if args.workers is None else int(number(args.workers, "workers", positive=True, integer=True))
    return dask_runner(scheduler=args.scheduler, workers=workers)


def spec_changes(items: list[str]) -> dict:
    """``--spec NAME=LIMIT`` (or ``NAME=off`` to drop a row) as ``{name: limit or None}``."""
    out = {}
    for text in items:
        name, eq, value = str(text).partition("=")
        if not eq:
            raise ParameterError(f"--spec needs NAME=LIMIT or NAME=off, not {text!r}")
        v = value.strip().lower()
        out[name.strip()] = None if v in ("off", "none", "") else number(value, f"spec {name.strip()}")
    return out


def margins_text(a) -> str:
    from ..loop import summary

    lines = [f"[{a.status.value}] loop broken at the {a.where}: {summary(a)}"]
    if a.stable:
        lo, hi = a.disk_gain_range
        top = "inf" if hi is None else f"{hi:.4g}"
        lines.append(f"open-loop poles in the right half plane: {a.unstable_open_loop_poles}; the disk margin "
                     f"guarantees gain {lo:.4g}..{top} and phase +-{a.disk_phase_deg:.3g} deg together")
    return "\n".join(lines)


def locus_text(lq) -> str:
    poles = ", ".join(_c(z) for z in lq.design_poles)
    return f"[{lq.status.value}] {lq.message}\ndesign {lq.parameter} = {lq.design_value:.6g}: poles {poles}"


def robust_text(r) -> str:
    lines = [f"[{r.status.value}] {r.message}"]
    for name, w in r.worst.items():
        if w["value"] is None:
            lines.append(f"  worst {name}: unbounded everywhere" if name == "gain_margin_upper" else
                         f"  worst {name}: none")
        else:
            at = ", ".join(f"{k} = {v:.5g}" for k, v in w["at"].items())
            lines.append(f"  worst {name}: {w['value']:.4g} {w['unit']} at {at} ({w['from']})")
    return "\n".join(lines)


def step_text(rep) -> str:
    lines = [f"[{rep.status.value}] {rep.message}"]
    for r in rep.rows:
        v = "n/a" if r.value is None else ("not settled" if r.value == float("inf") else f"{r.value:.4g}")
        lines.append(f"  {'pass' if r.passed else 'FAIL'}  {r.name:<32} {v:>10} <= {r.limit:<8g} {r.unit:<2}"
                     f"  ({r.reason})")
    return "\n".join(lines)


def _c(z: complex) -> str:
    return f"{z.real:.4g}" if abs(z.imag) < 1e-9 else f"{z.real:.4g}{'+' if z.imag >= 0 else '-'}{abs(z.imag):.4g}i"


def locus_command(args, locus) -> int:
    """``locus(over, points=N) -> RootLocus`` for the study's parameters: run and write it."""
    lq = locus(args.over, points=points_of(args))
    return finish(args, lq, locus_text(lq))


def robust_command(args, robustness) -> int:
    """``robustness(box, samples=, seed=, runner=)`` for the study's loop: every bound checked before the cluster
    starts (a run without samples), then the corners and the Monte Carlo."""
    box = box_of(args)
    n, seed = samples_of(args)
    robustness(box, samples=0)
    r = robustness(box, samples=n, seed=seed, runner=runner_of(args))
    return finish(args, r, robust_text(r))


def finish(args, result, text: str, extra: dict | None = None) -> int:
    """Write JSON/CSV/plot as asked, print ``text`` and return the exit code of the result's status."""
    d = result.to_dict()
    if extra:
        d.update(extra)
    emit(args, d, text, result.table(), plot=result)
    code = exit_code(result.status)
    if code and getattr(args, "json_path", None) == "-":
        print(f"maglev: {result.status.value}: {result.message}", file=sys.stderr)
    return code
