"""Study C's controller for :mod:`maglev.loop`: PD or state feedback on the coupled linear model.

The plant is the suspension on the beam with the magnet's open-loop force ``dF = Ki i - Kz s`` on the gap
``s = z_e - z_g``; the loop is broken at the current ``i`` and closed by the controller's current rows
(:func:`maglev.models.coupled.current_rows`: ``kp s + kd s'`` or ``-K x``).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ... import loop as la
from ...errors import ParameterError
from ...models.coupled import UNCERTAIN, CoupledParams, current_rows, force_model, gap_row, linear_matrices

GAIN_UNITS = {"f1": "A/m", "f2": "A s/m", "f3": "A/m", "f4": "A s/m"}
LOCUS_RANGES = {"kp": (0.0, 10000.0, "A/m"), "kd": (0.0, 200.0, "A s/m")}


def loop_of(params: CoupledParams) -> la.Loop:
    """The loop at the magnet's current under the parameters' controller (``pd`` or ``state_feedback``)."""
    open_p = params.with_gains(np.zeros(4))
    M, C, K = linear_matrices(open_p)
    Ki = force_model(open_p, "linear").mu[1]
    cq, cv = current_rows(params)
    return la.mechanical_loop(M, C, K, gap_row(params), Ki, cq, cv, input_name="i (current deviation)")


def margins(params: CoupledParams) -> la.LoopAnalysis:
    return la.analyse(loop_of(params))


def locus_over(params: CoupledParams) -> tuple:
    return ("gain", "kp", "kd") if params.controller == "pd" else ("gain", "f1", "f2", "f3", "f4")


def locus(params: CoupledParams, over: str = "gain", *, points: int = 200) -> la.RootLocus:
    allowed = locus_over(params)
    if over not in allowed:
        raise ParameterError(f"with the {params.controller} controller the root locus runs over one of "
                             f"{', '.join(allowed)}, not {over!r}")
    if over == "gain":
        return la.gain_locus(loop_of(params), points)
    n = la.locus.check_points(points)
    v = float(getattr(params, over))
    if over in LOCUS_RANGES:
        lo, hi, unit = LOCUS_RANGES[over]
        values = np.linspace(lo, max(hi, 1.5 * v), n)
    else:
        unit = GAIN_UNITS[over]
        width = max(abs(v), 1.0)
        values = np.linspace(v - 2.0 * width, v + 2.0 * width, n)
    return la.parameter_locus(loop_of, params, over, values, unit)


def robustness(params: CoupledParams, intervals: dict | None = None, *, samples: int = 200, seed: int = 0,
               runner=None) -> la.Robustness:
    box = la.make_box(params, intervals or {}, UNCERTAIN if params.flexible else UNCERTAIN[:4])
    return la.robustness(partial(loop_of), params, box, samples=samples, seed=seed, runner=runner)


__all__ = ["UNCERTAIN", "loop_of", "margins", "locus", "locus_over", "robustness"]
