"""Curves of periodic orbits for any study's model: against the frequency (:func:`frequency_response`) and
against one parameter at a fixed frequency (:func:`parameter_sweep`).

Both trace the range from both ends with the generic driver :func:`maglev.periodic.two_sided.two_sided`
(each branch by :func:`maglev.periodic.branch.trace_branch`) and then judge the curve: a complete curve
with an orbit outside the model's validity is ``INVALID``; one whose harmonic-balance orbits move with
more harmonics is ``H_NOT_CONVERGED`` (with ``auto`` the curve is then traced again by shooting); one
whose methods disagree where both apply is ``METHODS_DISAGREE``. ``method`` is ``hb``, ``shooting`` or
``auto`` (the default: harmonic balance while it converges, shooting where the orbit switches).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import numpy as np

from ..errors import ParameterError
from ..kernels.switch import compiled
from ..parameters import frequency_range, harmonics_count, number, positive_number
from ..status import Status, is_good
from .branch import Tracer, trace_branch
from .checks import chart_difference, h_convergence, method_agreement
from .families import FrequencyFamily, MethodSpec, SweepFamily
from .methods import check_method
from .model import OrbitModel
from .results import Curve
from .two_sided import two_sided

FREQUENCY_STEPS = {"step": 0.05, "min_step": 1e-7, "max_step": 0.4}


def frequency_response(model: OrbitModel, fmin: float = 0.2, fmax: float = 30.0, *, method: str = "auto",
                       harmonics: int = 5, segments: int = 1, stability: bool = True,
                       callback: Callable | None = None, max_points: int | None = None, h_check: bool = True,
                       agreement: bool = True, draft: Callable[[Curve], bool | None] | None = None) -> Curve:
    """Amplitude-frequency curve of ``model`` from ``fmin`` to ``fmax`` [Hz] by pseudo-arclength continuation.

    If the run from ``fmin`` cannot reach ``fmax`` (it folds back, leaves the physical gap, the step
    collapses...), a second run goes from ``fmax`` downwards and stops at its own first fold, at the
    frequency the first run reached, or for the same reasons; the curve then has two branches, ``status``
    is ``GAP`` (or ``LEFT_GAP``) and ``message`` says where the gap is and why. No point lies outside
    ``[fmin, fmax]``. A branch winding through many folds on invalid, unstable orbits stops with
    ``SPURIOUS``. ``h_check`` re-solves the harmonic-balance peak and folds with ``H + 2``; ``agreement``
    solves them by the other method too.

    ``draft(curve)``, if given, is handed the traced curve (points, folds, stability) before those checks run:
    a progressive caller draws it at once. The draft is a copy whose ``success`` is ``False`` (it is not yet
    judged); the curve returned is judged exactly as without ``draft``. ``draft`` returning ``False`` skips the
    checks and the curve returned is ``CANCELLED`` (the caller has moved on).
    """
    t0 = time.perf_counter()
    fmin, fmax = frequency_range(fmin, fmax, "Hz")
    check_method(method)
    model.require_stable()
    fam = FrequencyFamily(model, MethodSpec(harmonics=harmonics_count(harmonics), segments=segments))

    def run(policy: str) -> Curve:
        return _curve(fam, policy, fmin, fmax, FREQUENCY_STEPS, stability=stability, callback=callback,
                      max_points=max_points, h_check=h_check, agreement=agreement, draft=draft)

    return _with_fallback(run, method, t0)


def _sweep_arguments(model: OrbitModel, name: str, start, stop, f) -> tuple[float, float, float]:
    if name not in model.sweep_scales:
        raise ParameterError(f"cannot sweep {name!r}: choose one of {', '.join(model.sweep_scales)}")
    f = positive_number(f, "f", "Hz")
    start, stop = number(start, "start"), number(stop, "stop")
    for val in (start, stop):
        model.replace(**{name: val}).require_stable()
    if start == stop:
        raise ParameterError("start and stop of a sweep must differ")
    return start, stop, f


def parameter_sweep(model: OrbitModel, name: str, start: float, stop: float, *, f: float, method: str = "auto",
                    harmonics: int = 5, segments: int = 1, stability: bool = True, callback: Callable | None = None,
                    max_points: int | None = None, h_check: bool = True, agreement: bool = True) -> Curve:
    """Periodic orbits at fixed ``f`` [Hz] while parameter ``name`` goes from ``start`` to ``stop``.

    Like :func:`frequency_response`, a run that cannot reach ``stop`` is followed by a second run from
    ``stop`` back towards ``start``.
    """
    t0 = time.perf_counter()
    check_method(method)
    start, stop, f = _sweep_arguments(model, name, start, stop, f)
    spec = MethodSpec(harmonics=harmonics_count(harmonics), segments=segments)
    fam = SweepFamily(model.replace(**{name: start}), spec, name, 2 * math.pi * f, (start, stop))
    span = abs(stop - start) / fam.scale
    steps = {"step": min(0.05, span / 20), "min_step": 1e-7 * max(span, 1e-3), "max_step": max(span / 15, 1e-3)}

    def run(policy: str) -> Curve:
        return _curve(fam, policy, start, stop, steps, stability=stability, callback=callback,
                      max_points=max_points, h_check=h_check, agreement=agreement)

    return _with_fallback(run, method, t0)


def _with_fallback(run: Callable[[str], Curve], method: str, t0: float) -> Curve:
    """``run(method)``; with ``auto``, a curve whose harmonic balance is not converged in ``H`` is traced again
    by shooting (and that one is kept unless it is worse)."""
    curve = run(method)
    if method == "auto" and curve.status is Status.H_NOT_CONVERGED:
        shot = run("shooting")
        keep = is_good(shot.status) or (shot.status is not Status.CANCELLED
                                        and len(shot.points) >= len(curve.points) // 2)
        if keep:
            hc = curve.h_convergence
            shot.message += (f" (traced by shooting: harmonic balance with {curve.harmonics} harmonics moved by "
                             f"{100 * hc.max_difference:.3g} % with more)")
            shot.method = "auto"
            curve = shot
    curve.seconds = time.perf_counter() - t0
    return curve


def _first_warning(fmt: Callable[[float], str]):
    """Where a run's orbits first stop being physical (current reversal, leaving the gap), as a phrase."""

    def why(points: list, values: np.ndarray) -> str:
        for p, v in zip(points, values, strict=True):
            if p.force != "bounded" and p.validity.peak_gap_ratio >= 1.0:
                return f"the orbit leaves the gap from {fmt(v)} on"
            if p.validity.current_reverses:
                return f"the coil current I0 + i reverses from {fmt(v)} on"
        return ""

    return why


MEET_TOLERANCE = 1e-4  # relative: two runs that end this close in the parameter and the chart met


def _same_orbit(fam, a, b) -> bool:
    """The two runs' last orbits are one (the same parameter and chart quantities to :data:`MEET_TOLERANCE`)."""
    va, vb = fam.value_of(a), fam.value_of(b)
    if abs(va - vb) > MEET_TOLERANCE * max(abs(va), abs(vb), 1e-300):
        return False
    return chart_difference(a, b) <= 10 * MEET_TOLERANCE


def _curve(fam, policy: str, start: float, stop: float, steps: dict, *, stability: bool, callback,
           max_points: int | None, h_check: bool, agreement: bool, draft=None) -> Curve:
    tr = Tracer(fam, policy, stability=stability, max_points=int(max_points or 3000), settings=dict(steps),
                callback=callback)
    r = two_sided(lambda b, v0, v1, reach: trace_branch(tr, b, v0, v1, reach), fam.value_of, start, stop, fam.fmt,
                  fam.end_names, why=_first_warning(fam.fmt), meet=lambda a, b: _same_orbit(fam, a, b))
    status = r.status
    if status is not Status.CANCELLED and any(run.status is Status.SPURIOUS for run in r.runs):
        status = Status.SPURIOUS
    model = fam.model
    curve = Curve(parameter=fam.parameter, unit=fam.unit, points=r.points, folds=r.folds, complete=r.complete,
                  success=False, message=r.message, seconds=0.0, force=model.force, harmonics=fam.spec.harmonics,
                  branch=r.branch, gap=r.gap, status=status, branch_status=tuple(run.status for run in r.runs),
                  dofs=model.dofs, method=policy)
    if status is not Status.CANCELLED and curve.points and not _draft_wanted(curve, draft):
        curve.status = Status.CANCELLED
        curve.message += "; cancelled before the checks"
    if curve.status is not Status.CANCELLED and curve.points:
        judge(curve, h_check=h_check, agreement=agreement)
    curve.success = is_good(curve.status)
    return curve


DRAFT_NOTE = "; not yet judged (the validity, H and method checks follow)"


def _draft_wanted(curve: Curve, draft) -> bool:
    """Hand ``draft`` an unjudged copy of ``curve``; whether the caller still wants the checks."""
    if draft is None:
        return True
    return draft(dataclasses.replace(curve, message=curve.message + DRAFT_NOTE, success=False)) is not False


def judge(curve: Curve, *, h_check: bool = True, agreement: bool = True, picked=()) -> Curve:
    """Set a complete curve's status from its points' validity, the check in ``H`` and the methods' agreement."""
    bad = [p for p in curve.points if not p.validity.ok]
    if curve.status is Status.COMPLETE and bad:
        curve.status = Status.INVALID
        curve.message += f"; {len(bad)} of {len(curve.points)} orbits are outside the model's validity"
    if h_check:
        hc = curve.h_convergence = h_convergence(curve, picked=picked)
        if hc is not None and not hc.converged and curve.status is Status.COMPLETE:
            curve.status = Status.H_NOT_CONVERGED
            change = (f"amplitude or offset changes by {100 * hc.max_difference:.3g} %"
                      if math.isfinite(hc.max_difference) else "orbit could not be solved at all (no convergence)")
            curve.message += (f"; not converged in H: with {hc.harmonics} harmonics the gap's {change} "
                              f"(tolerance {100 * hc.tolerance:g} %)")
    if agreement and not compiled():  # shooting in Python would take seconds per orbit: checked once compiled
        curve.message += "; harmonic balance not yet compared with shooting (the compiled kernels are being built)"
    elif agreement:
        ma = curve.method_agreement = method_agreement(curve, picked=picked)
        if ma is not None and not ma.agrees and curve.status is Status.COMPLETE:
            curve.status = Status.METHODS_DISAGREE
            change = (f"{100 * ma.max_difference:.3g} %" if math.isfinite(ma.max_difference)
                      else "(the other method found no orbit)")
            curve.message += (f"; harmonic balance and shooting disagree by {change} where both apply "
                              f"(tolerance {100 * ma.tolerance:g} %)")
    curve.success = is_good(curve.status)
    return curve
