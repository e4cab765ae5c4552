"""Study B's loop for :mod:`maglev.loop`: ``u' = -K x`` broken at the plant input.

``current="ideal"``: the reduced model (input the current deviation, the paper's design model);
``"coil"``: the 5-state model with the inner current loop (input the current command, ``K`` extended by 0 on
the current). The output is the gap ``H x``. Margins, root locus (the gain factor, the LQR weight ``rho``
scaling ``R``, one gain entry), the step specifications and the robustness over uncertain parameters.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ... import control as ctl
from ... import loop as la
from ...errors import ParameterError
from ...models.guideway import PRESETS, UNCERTAIN, GuidewayParams, matrices4
from .design import (
    DISTURBANCE_SHARE,
    GAIN_NAMES,
    GAIN_RANGES,
    GAIN_UNITS,
    PAPER_LQR_WEIGHTS,
    check_current,
    coil_loop_matrices,
    precompensation,
    resolve_gain,
)

LOCUS_OVER = ("gain", "rho", *GAIN_NAMES)

#: Default step specification: (limit, why). The paper's gap reaches its 10 mm target in about 0.2 s, so a rise
#: within 0.2 s and settling within 0.5 s; overshoot within 20 % keeps a 1 mm step 8 mm clear of the rail; the
#: precompensation promises zero steady-state error (1 % allowed for rounding); a 10 % weight gust should move
#: the 10 mm gap by at most 2 mm (20 %, the range where C i^2/z^2 stays within ~40 % of its tangent), settle in
#: 1 s and leave at most 1 mm (full-state feedback has no integral action).
DEFAULT_SPEC = la.Spec({
    "reference.rise_time": (0.2, "the paper's gap reaches its target in about 0.2 s"),
    "reference.settling_time": (0.5, "settled well before the paper's 0.5 s ripple window starts"),
    "reference.overshoot": (20.0, "a 1 mm step then stays 8 mm clear of the rail"),
    "reference.steady_state_error": (1.0, "the precompensation promises none; 1 % for rounding"),
    "disturbance.peak": (2e-3, "20 % of the nominal gap for a 10 % weight gust"),
    "disturbance.settling_time": (1.0, "the gust is absorbed within a second"),
    "disturbance.steady_state_error": (1e-3, "no integral action: a held gust leaves an offset; 10 % of the gap"),
})


def loop_of(params: GuidewayParams, K="K", current: str = "ideal") -> la.Loop:
    """The loop ``L = K (sI - A)^-1 B`` at the plant input of ``params`` (ideal current or coil)."""
    check_current(current)
    Kv = resolve_gain(K)
    A4, B4, H = matrices4(params)
    if current == "ideal":
        return la.Loop(A4, B4, Kv, H[0], input_name="u' (current deviation)")
    A, B = coil_loop_matrices(params)
    return la.Loop(A, B, np.r_[Kv, 0.0], np.r_[H[0], 0.0], input_name="current command")


def margins(params: GuidewayParams, K="K", current: str = "ideal") -> la.LoopAnalysis:
    return la.analyse(loop_of(params, K, current))


def lqr_weights(K, Q=None, R=None) -> tuple:
    """``(Q, R)`` of an LQR design: the given ones, or the paper's weights for a preset name."""
    if Q is not None and R is not None:
        return Q, R
    if isinstance(K, str) and K.strip() in PAPER_LQR_WEIGHTS:
        q, r = PAPER_LQR_WEIGHTS[K.strip()]
        return np.asarray(q, dtype=float), r
    raise ParameterError("the LQR root locus needs the design's weights: give Q and R, or a preset K, K1, K2, K3")


def locus(params: GuidewayParams, K="K", over: str = "gain", *, current: str = "ideal", points: int = 200,
          Q=None, R=None) -> la.RootLocus:
    """Root locus over the gain factor, the LQR weight ``rho`` (``R`` scaled 1e-3..1e3) or a gain entry."""
    check_current(current)
    if over not in LOCUS_OVER:
        raise ParameterError(f"the root locus runs over one of {', '.join(LOCUS_OVER)}, not {over!r}")
    base = loop_of(params, K, current)
    if over == "gain":
        return la.gain_locus(base, points)
    n = la.locus.check_points(points)
    if over == "rho":
        A4, B4, _ = matrices4(params)
        Qw, Rw = lqr_weights(K, Q, R)
        family = ctl.lqr_family(A4, B4, Qw, Rw)
        values = np.logspace(-3.0, 3.0, n)
        design = family(1.0).ravel()
        pad = base.n - design.size

        def closed(rho: float) -> np.ndarray:
            return base.A - base.B @ np.r_[family(rho).ravel(), np.zeros(pad)][None, :]

        lq = la.root_locus(closed, values, design_value=1.0, parameter="rho (R scaled)", unit="-")
        lq.message += f"; the design K = {np.array2string(design, precision=5)} at rho = 1"
        return lq
    j = GAIN_NAMES.index(over)
    lo, hi, _ = GAIN_RANGES[over]
    Kv = resolve_gain(K)
    lo, hi = min(lo, Kv[j]), max(hi, Kv[j])

    def closed_entry(v: float) -> np.ndarray:
        Kj = base.K.copy()
        Kj[j] = v
        return base.A - base.B @ Kj[None, :]

    return la.root_locus(closed_entry, np.linspace(lo, hi, n), design_value=float(Kv[j]), parameter=over,
                         unit=GAIN_UNITS[over])


def step_info(params: GuidewayParams, K="K", spec: la.Spec = DEFAULT_SPEC, *, current: str = "ideal",
              disturbance: float | None = None, t_final: float = 5.0) -> la.StepReport:
    """The step specifications: the gap reference step with the precompensation ``(M + K N)`` and a force step
    on the magnet (default 10 % of the weight, upward)."""
    lp = loop_of(params, K, current)
    N, M = precompensation(params)
    pre = M + float(resolve_gain(K) @ N)
    d = DISTURBANCE_SHARE * params.derived().F0 if disturbance is None else float(disturbance)
    if not np.isfinite(d) or d == 0.0:
        raise ParameterError(f"the disturbance step must be a finite non-zero force in N, not {d!r}")
    bd = np.zeros(lp.n)
    bd[3] = 1.0 / params.m_e
    return la.step_report(lp, spec, reference_input=lp.B[:, 0] * pre, disturbance_input=bd, disturbance=d,
                          t_final=t_final)


def robustness(params: GuidewayParams, K="K", intervals: dict | None = None, *, current: str = "ideal",
               samples: int = 200, seed: int = 0, runner=None) -> la.Robustness:
    """The fixed gain over a box of :data:`UNCERTAIN` parameters: corners and a Monte Carlo inside."""
    check_current(current)
    box = la.make_box(params, intervals or {}, UNCERTAIN)
    Kv = resolve_gain(K)
    return la.robustness(partial(loop_of, K=Kv, current=current), params, box, samples=samples, seed=seed,
                         runner=runner)


__all__ = ["UNCERTAIN", "LOCUS_OVER", "DEFAULT_SPEC", "loop_of", "margins", "locus", "step_info", "robustness",
           "lqr_weights", "PRESETS"]
