"""``maglev ride ...``: ride quality over a rough guideway from the command line (the terminal help is
:data:`HELP`).

Subcommands: ``run --v KMH`` (the indices at one speed), ``speeds --from --to --n``
(the same at every speed of a range), ``psd`` (the spectrum over its band and
one seeded sample) and ``limit`` (the lowest speed at which the weighted
acceleration leaves ISO 2631-1's "not uncomfortable" band, by the spectral
method on the rigid guideway). The irregularity: ``--spectrum
german-low|german-high|FILE`` (a CSV table with a header: wavelength [m] or
Omega [rad/m], then S [m^2/(rad/m)]) or ``--profile FILE`` (a measured profile:
x [m], z [m]), ``--level`` (factor on the amplitude), ``--lambda-min``,
``--lambda-max`` [m]. The vehicle: Study C's parameters (``--set NAME=VALUE``,
``--params FILE``, ``--gain f1,f2,f3,f4``; ``--set guideway=rigid|flexible``),
``--force``. The method: ``--method auto|spectral|montecarlo`` (auto: spectral
on a rigid guideway, Monte Carlo on the flexible one), ``--seeds N`` samples
of ``--length M`` metres. JSON keys: ``acc_rms`` and ``acc_wk_rms`` [m/s^2],
``sperling_wz``, ``gap_rms`` [m], ``irregularity_rms`` [m], ``method``,
``status``, ``success``, ``message`` and more (see docs/ride.md). Exit code 0
for a plain success, 1 for a result outside the model's range, 2 for bad
input, 3 for a failed computation.
"""

from __future__ import annotations

import argparse

from ..models.magnet_force import FORCE_MODELS
from .common import add_output_options, add_parameter_options, add_plot_option, emit, exit_code
from .common import number as _number
from .coupled import coupled_params

#: ``maglev ride --help``: plain text for a terminal
HELP = """\
Ride quality over a rough guideway: random irregularity (the German vertical
track spectra, a PSD table or a measured profile), car-body acceleration (ISO
2631-1 Wk-weighted RMS, Sperling's Wz), gap and current margins.

  maglev ride run --v 300 --spectrum german-low      the indices at one speed
  maglev ride speeds --from 50 --to 600 --n 50       the same at every speed
  maglev ride psd --spectrum german-high             the spectrum and one sample
  maglev ride limit                                  the lowest speed leaving the comfort band

The irregularity: --spectrum german-low|german-high|FILE (CSV: wavelength [m]
or Omega [rad/m], S), or --profile FILE (CSV: x [m], z [m]); --level,
--lambda-min, --lambda-max [m]. The vehicle: Study C's parameters (--set
NAME=VALUE, --params FILE, --gain f1,f2,f3,f4, --set guideway=rigid|flexible)
and --force. The method: --method auto|spectral|montecarlo, --seeds N,
--length M. JSON keys: acc_rms, acc_wk_rms [m/s^2], sperling_wz, gap_rms [m],
irregularity_rms [m], method, status, success, message.
Exit code: 0 success, 1 computed but doubtful (see its status), 2 bad input,
3 the computation failed."""


def _irregularity(args):
    from ..models.irregularity import irregularity

    return irregularity(args.spectrum, level=_number(args.level, "level"),
                        lambda_min=_number(args.lambda_min, "lambda-min", positive=True),
                        lambda_max=_number(args.lambda_max, "lambda-max", positive=True), profile=args.profile)


def _lift_f(args) -> float | None:
    return None if args.lift_f is None else _number(args.lift_f, "lift-f", positive=True)


def _with_params(d: dict, p) -> dict:
    out = dict(d)
    out["parameters"] = p.as_dict()
    return out


def _result_lines(r) -> list[str]:
    i = r.indices
    ci = r.interval.get("acc_wk_rms") if r.interval else None
    band = f" (95 % interval {ci[0]:.3g}..{ci[1]:.3g})" if ci and ci[0] == ci[0] else ""
    return [f"{r.message} ({r.seconds:.2f} s)",
            f"car-body acceleration {i.acc_rms:.4g} m/s^2 RMS, Wk-weighted {i.acc_wk_rms:.4g} m/s^2{band}: "
            f"{r.comfort} (ISO 2631-1); Sperling Wz {i.sperling_wz:.3g}",
            f"gap change {i.gap_rms * 1e3:.4g} mm RMS, closures to the skid clearance {i.skid_per_km:.3g} per km; "
            f"coil current {i.current_rms:.3g} A RMS, at zero {i.current_zero_share:.3g}, saturated "
            f"{i.current_saturated_share:.3g} of the time; irregularity {r.irregularity_rms * 1e3:.4g} mm RMS "
            "in the band"]


def _cmd_run(args) -> int:
    from ..studies.ride import ride

    p = coupled_params(args)
    r = ride(p, _irregularity(args), _number(args.v, "v", positive=True), method=args.method, seeds=args.seeds,
             length=args.length, force=args.force, lift_f=_lift_f(args), seed0=_number(args.seed, "seed",
                                                                                      integer=True))
    emit(args, _with_params(r.to_dict(), p), "\n".join(_result_lines(r)), r.table(), plot=r)
    if args.series_path and r.series is not None:
        r.series.table().write(args.series_path)
    return exit_code(r.status)


def _cmd_speeds(args) -> int:
    from ..studies.ride import speed_curve

    p = coupled_params(args)
    c = speed_curve(p, _irregularity(args), args.start, args.stop, args.n, method=args.method, seeds=args.seeds,
                    length=args.length, force=args.force, lift_f=_lift_f(args))
    lines = [f"{c.message} ({c.seconds:.2f} s)", "v [km/h]  a_w [m/s^2]  Wz     s [mm]   status"]
    lines += [f"{pt.v_kmh:8.4g}  {pt.indices.acc_wk_rms:10.4g}  {pt.indices.sperling_wz:5.3g}  "
              f"{pt.indices.gap_rms * 1e3:7.4g}  {pt.status.value}" for pt in c.points]
    lines += [f"  {pt.v_kmh:.4g} km/h [{pt.status.value}]: {pt.message}" for pt in c.points if not pt.success]
    emit(args, _with_params(c.to_dict(), p), "\n".join(lines), c.table(), plot=c)
    return exit_code(c.status)


def _cmd_psd(args) -> int:
    from ..studies.ride import irregularity_report

    rep = irregularity_report(_irregularity(args), length=_number(args.length, "length", positive=True),
                              seed=_number(args.seed, "seed", integer=True))
    emit(args, rep.to_dict(), rep.message, rep.table())
    return exit_code(rep.status)


def _cmd_limit(args) -> int:
    from ..status import Status
    from ..studies.ride import NOT_UNCOMFORTABLE, comfort_limit

    p = coupled_params(args)
    limit = _number(args.limit, "limit", positive=True) if args.limit else NOT_UNCOMFORTABLE
    v = comfort_limit(p, _irregularity(args), limit=limit, v_to=_number(args.stop, "to", positive=True),
                      force=args.force)
    words = (f"the Wk-weighted RMS acceleration reaches {limit:g} m/s^2 at {v:.4g} km/h" if v is not None else
             f"the Wk-weighted RMS acceleration stays below {limit:g} m/s^2 up to {float(args.stop):g} km/h")
    emit(args, {"limit": limit, "v_kmh": v, "method": "spectral", "guideway": "rigid", "status": "complete",
                "success": True, "message": words, "parameters": p.as_dict()},
         f"{words} (spectral method, rigid guideway, {args.spectrum if not args.profile else args.profile})")
    return exit_code(Status.COMPLETE)


def add_irregularity_options(p: argparse.ArgumentParser, default: str = "german-low") -> None:
    """``--spectrum``, ``--profile``, ``--level``, ``--lambda-min``, ``--lambda-max``: the rail's irregularity
    (read back by :func:`irregularity_from_args`)."""
    p.add_argument("--spectrum", default=default, metavar="NAME|FILE",
                   help="german-low, german-high or a PSD table (CSV: wavelength [m] or Omega [rad/m], S)")
    p.add_argument("--profile", default=None, metavar="FILE", help="a measured profile (CSV: x [m], z [m]) instead")
    p.add_argument("--level", default="1", metavar="L", help="factor on the profile's amplitude (default 1)")
    p.add_argument("--lambda-min", dest="lambda_min", default="1", metavar="M", help="shortest wavelength [m] (1)")
    p.add_argument("--lambda-max", dest="lambda_max", default="100", metavar="M", help="longest wavelength [m] (100)")


irregularity_from_args = _irregularity


def _add(sub, name: str, help_: str, func, *, vehicle: bool = True, method: bool = True) -> argparse.ArgumentParser:
    p = sub.add_parser(name, help=help_)
    add_irregularity_options(p)
    if vehicle:
        add_parameter_options(p)
        p.add_argument("--gain", metavar="f1,f2,f3,f4", help="state-feedback gain (sets controller=state_feedback)")
        p.add_argument("--force", default="taylor3", choices=FORCE_MODELS, help="magnet force model")
    if method:
        p.add_argument("--method", default="auto", choices=("auto", "spectral", "montecarlo"),
                       help="auto: spectral on a rigid guideway, Monte Carlo on the flexible one")
        p.add_argument("--seeds", default="8", metavar="N", help="Monte Carlo samples (default 8)")
        p.add_argument("--length", default="2000", metavar="M", help="metres travelled per sample (default 2000)")
        p.add_argument("--lift-f", dest="lift_f", default=None, metavar="HZ",
                       help="apply the periodic lift A0 sin(2 pi f t) at this frequency (default: none)")
    add_output_options(p)
    p.set_defaults(func=func)
    return p


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``maglev ride`` and its commands."""
    r = sub.add_parser("ride", help="ride quality over a rough guideway: comfort indices and margins against speed",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    rs = r.add_subparsers(dest="command", metavar="COMMAND", required=True)
    p = _add(rs, "run", "ride indices at one speed", _cmd_run)
    p.add_argument("--v", default="300", metavar="KMH", help="speed [km/h] (default 300)")
    p.add_argument("--seed", default="0", metavar="S", help="seed of the first sample (default 0)")
    p.add_argument("--series", dest="series_path", metavar="PATH", help="write the first sample's time histories "
                   "as CSV (Monte Carlo)")
    p = _add(rs, "speeds", "ride indices against speed", _cmd_speeds)
    p.add_argument("--from", dest="start", default="50", metavar="KMH", help="lowest speed [km/h] (default 50)")
    p.add_argument("--to", dest="stop", default="600", metavar="KMH", help="highest speed [km/h] (default 600)")
    p.add_argument("--n", default="50", metavar="N", help="number of speeds (default 50)")
    for name in ("run", "speeds"):  # a run and a speed curve draw their figure
        add_plot_option(rs.choices[name])
    p = _add(rs, "psd", "the spectrum over its band and one seeded sample", _cmd_psd, vehicle=False, method=False)
    p.add_argument("--length", default="1000", metavar="M", help="length of the sample [m] (default 1000)")
    p.add_argument("--seed", default="0", metavar="S", help="seed of the sample (default 0)")
    p = _add(rs, "limit", "the lowest speed that leaves the 'not uncomfortable' band (spectral, rigid)", _cmd_limit,
             method=False)
    p.add_argument("--limit", default=None, metavar="A", help="Wk-weighted RMS limit [m/s^2] (default 0.315)")
    p.add_argument("--to", dest="stop", default="1000", metavar="KMH", help="highest speed searched (default 1000)")
