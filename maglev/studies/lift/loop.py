"""Study A's PD magnet loop for :mod:`maglev.loop`, linearised about its equilibrium.

The plant is the two-stage suspension with the magnet's open-loop force ``dF = k1 i - k1 (I0/delta0) s`` (a
negative stiffness); the loop is broken at the current ``i`` and closed by ``i = kp s + kd s'``
(``K = -(kp e_s + kd e_s')`` on the states ``(z_c, z_f, s, z_c', z_f', s')``). Root loci over kp, kd or the gain
factor; robustness over the suspension's masses and the nominal gap.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ... import loop as la
from ...errors import ParameterError
from ...models.lift import UNCERTAIN, LiftParams, linear_matrices

LOCUS_OVER = ("gain", "kp", "kd")
#: Root-locus ranges [A/m], [A s/m]: the paper's kp 700..7000 and kd 10..70, widened to show where stability
#: starts (kp > I0/delta0, kd > 0).
LOCUS_RANGES = {"kp": (0.0, 10000.0, "A/m"), "kd": (0.0, 200.0, "A s/m")}
_S = np.array([0.0, 0.0, 1.0])


def loop_of(params: LiftParams) -> la.Loop:
    """The PD loop ``L = K (sI - A)^-1 B`` at the magnet's current."""
    M, C, K = linear_matrices(params.replace(kp=0.0, kd=0.0))
    d = params.derived()
    return la.mechanical_loop(M, C, K, _S, d.k1, params.kp * _S, params.kd * _S, input_name="i (current deviation)")


def margins(params: LiftParams) -> la.LoopAnalysis:
    return la.analyse(loop_of(params))


def locus(params: LiftParams, over: str = "kp", *, points: int = 200) -> la.RootLocus:
    if over not in LOCUS_OVER:
        raise ParameterError(f"the root locus runs over one of {', '.join(LOCUS_OVER)}, not {over!r}")
    if over == "gain":
        return la.gain_locus(loop_of(params), points)
    lo, hi, unit = LOCUS_RANGES[over]
    v = getattr(params, over)
    values = np.linspace(lo, max(hi, 1.5 * v), la.locus.check_points(points))
    return la.parameter_locus(loop_of, params, over, values, unit)


def robustness(params: LiftParams, intervals: dict | None = None, *, samples: int = 200, seed: int = 0,
               runner=None) -> la.Robustness:
    box = la.make_box(params, intervals or {}, UNCERTAIN)
    return la.robustness(partial(loop_of), params, box, samples=samples, seed=seed, runner=runner)


__all__ = ["UNCERTAIN", "LOCUS_OVER", "LOCUS_RANGES", "loop_of", "margins", "locus", "robustness"]
