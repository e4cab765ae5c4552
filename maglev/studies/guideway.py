"""Study B: elastic guideway, full-state feedback with precompensation.

Composes :mod:`maglev.models.guideway` (parameters, matrices, nonlinear
plant) with :mod:`maglev.control` (python-control design tools):

- :func:`open_loop` -- poles, zeros, ranks of the paper's 5th-order model;
- :func:`closed_loop`, :func:`lqr_design`, :func:`place_design`,
  :func:`cancel_zeros`, :func:`precompensation` -- design on the reduced
  (current-driven) model, ``u' = -K x + (M + K N) r``;
- :func:`simulate` -- the nonlinear closed loop (ideal current source or coil
  voltage with an inner current loop), scenarios ``liftoff``, ``step``,
  ``disturbance``; indices alpha, beta, gamma, ripple, settling time;
- :func:`gain_sweep` -- one gain varied, all stable gains integrated together
  as one batched state array by a fixed-step L-stable Rosenbrock scheme
  (validated against ``solve_ivp`` in the tests), unstable gains marked from
  the closed-loop eigenvalues and never integrated.

Conventions (see ``docs/reproduction-guideway.md``): coordinates positive
downward, ``z_g`` beam at the magnet (0 = unloaded), ``z_e`` magnet from the
unloaded rail, gap ``z = z_e - z_g``. The controller's states are deviations
from the loaded equilibrium ``(g0, 0, z0 + g0, 0)`` with ``g0`` the static
deflection; the coil current is ``i = i0 + u'`` limited to ``[0, i_max]``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from .. import control as ctl
from ..errors import DesignError, ParameterError, UnstableEquilibriumError
from ..models.guideway import (
    PRESETS,
    GuidewayParams,
    Plant,
    matrices4,
    matrices5,
)

__all__ = [
    "GuidewayParams", "PRESETS", "SCENARIOS", "CURRENT_SOURCES", "DEFAULT_INITIAL_GAP",
    "OpenLoopAnalysis", "ClosedLoopAnalysis", "GainDesign", "GuidewaySim", "GainSweep",
    "open_loop", "closed_loop", "lqr_design", "place_design", "cancel_zeros", "precompensation",
    "resolve_gain", "simulate", "gain_sweep", "linear_response", "SWEEP_RANGES", "PAPER_LQR_WEIGHTS",
    "integrate_batch", "gain_index",
]

SCENARIOS = ("liftoff", "step", "disturbance")
CURRENT_SOURCES = ("ideal", "coil")

#: Lift-off starts from this gap [m] (magnet at rest on its skids, beam unloaded):
#: assumed -- the paper does not print its initial state. The time to reach the 10 mm
#: target (~0.1 s with K) hardly depends on it: it is set by the closed-loop poles.
DEFAULT_INITIAL_GAP = 0.016

#: The paper's sweep ranges (Figs. 13-16), f1..f4.
SWEEP_RANGES = ((-900.0, 10000.0), (-2000.0, 1200.0), (-9000.0, 900.0), (-10000.0, -20.0))

GAIN_NAMES = ("f1", "f2", "f3", "f4")

#: LQR weights (diagonal Q, R) that reproduce the paper's gains to its printed digits
#: (within 1-2 units of the last digit). Found by this tool, not printed in the paper:
#: K is the near-minimum-energy gain (any small Q; Q = I here), K1..K3 weight the magnet
#: displacement 1e6 / 1e7 / 1e8 and its velocity 1e2 / 1e3 / 1e4 (K2, K3 also the beam velocity).
PAPER_LQR_WEIGHTS: dict[str, tuple[tuple[float, float, float, float], float]] = {
    "K": ((1.0, 1.0, 1.0, 1.0), 1.0),
    "K1": ((0.0, 0.0, 1e6, 1e2), 1.0),
    "K2": ((0.0, 1e3, 1e7, 1e3), 1.0),
    "K3": ((0.0, 1e4, 1e8, 1e4), 1.0),
}


# ----------------------------------------------------------------------------- results


@dataclass
class OpenLoopAnalysis:
    """Open-loop analysis of the 5th-order model (and the reduced 4th-order one)."""

    poles: np.ndarray  #: open-loop poles of the 5th-order model [1/s]
    zeros: np.ndarray  #: transmission zeros voltage -> gap [1/s]
    controllability_rank: int
    observability_rank: int
    ss5: Any  #: python-control StateSpace, voltage deviation [V] -> gap deviation [m]
    ss4: Any  #: python-control StateSpace, current deviation [A] -> gap deviation [m]
    poles4: np.ndarray = field(default_factory=lambda: np.zeros(0))
    zeros4: np.ndarray = field(default_factory=lambda: np.zeros(0))
    success: bool = True
    message: str = ""

    def to_dict(self) -> dict:
        return {
            "open_loop_poles": self.poles, "zeros": self.zeros,
            "controllability_rank": self.controllability_rank,
            "observability_rank": self.observability_rank,
            "reduced_poles": self.poles4, "reduced_zeros": self.zeros4,
            "success": self.success, "message": self.message,
        }


@dataclass
class ClosedLoopAnalysis:
    """Linear closed loop ``u' = -K x`` on the reduced model (or the 5th-order one with the coil)."""

    K: np.ndarray
    poles: np.ndarray
    zeros: np.ndarray
    stable: bool
    stability_margin: float  #: -max Re(poles) [1/s]
    current: str = "ideal"
    message: str = ""

    def to_dict(self) -> dict:
        return {"K": self.K, "closed_loop_poles": self.poles, "zeros": self.zeros,
                "stable": self.stable, "stability_margin": self.stability_margin,
                "current": self.current, "message": self.message}


@dataclass
class GainDesign:
    """A designed gain vector ``K = [f1 f2 f3 f4]`` with its closed-loop poles."""

    K: np.ndarray
    poles: np.ndarray
    method: str
    message: str = ""
    stable: bool = True
    stability_margin: float = 0.0

    def to_dict(self) -> dict:
        return {"K": self.K, "closed_loop_poles": self.poles, "method": self.method,
                "stable": self.stable, "stability_margin": self.stability_margin,
                "message": self.message}


@dataclass
class GuidewaySim:
    """A nonlinear closed-loop run. Arrays on the output grid ``t`` [s], SI units."""

    t: np.ndarray
    gap: np.ndarray  #: z = z_e - z_g [m]
    z_e: np.ndarray  #: magnet position from the unloaded rail [m]
    z_g: np.ndarray  #: beam displacement at the magnet [m]
    current: np.ndarray  #: coil current [A]
    force: np.ndarray  #: magnet force C i^2 / z^2 [N]
    indices: dict  #: alpha, beta, gamma [m*s]
    ripple: dict  #: magnet, gap, beam [m]: max deviation after ripple_start (None if the run ended before)
    settling_time: float | None  #: last exit of the gap from the band [s]; None if not settled
    reach_time: float | None  #: first entry of the gap into the band [s]
    stable: bool  #: linear loop stable and the run ended without an event
    events: list  #: [{"kind", "t", "message"}]
    message: str
    success: bool
    scenario: str = "liftoff"
    current_source: str = "ideal"
    K: np.ndarray = field(default_factory=lambda: np.zeros(4))
    closed_loop_poles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reference: float = 0.0  #: final gap reference z0 + r [m]
    z_e_ref: float = 0.0  #: magnet reference position z_ref + g0 [m]
    g0: float = 0.0  #: static beam deflection phi^2 F0 / omega1^2 [m]
    ripple_start: float = 0.5
    settle_band: float = 0.0
    voltage: np.ndarray | None = None  #: coil voltage [V] (current="coil" only)
    z_e_dot: np.ndarray | None = None
    z_g_dot: np.ndarray | None = None
    coil_model: str = "paper"
    seconds: float = 0.0

    def to_dict(self) -> dict:
        d = {
            "t": self.t, "gap": self.gap, "z_e": self.z_e, "z_g": self.z_g,
            "current": self.current, "force": self.force,
            "indices": self.indices, "ripple": self.ripple,
            "settling_time": self.settling_time, "reach_time": self.reach_time,
            "stable": self.stable, "events": self.events, "message": self.message,
            "success": self.success, "scenario": self.scenario,
            "current_source": self.current_source, "coil_model": self.coil_model,
            "K": self.K, "closed_loop_poles": self.closed_loop_poles,
            "reference": self.reference, "z_e_ref": self.z_e_ref, "g0": self.g0,
            "ripple_start": self.ripple_start, "settle_band": self.settle_band,
        }
        if self.voltage is not None:
            d["voltage"] = self.voltage
        return d


@dataclass
class GainSweep:
    """One gain swept, the others held. Index arrays are masked where the run is invalid.

    ``alpha``, ``beta``, ``gamma`` are ``numpy.ma.MaskedArray`` (mask = not
    ``valid``); the data under the mask is 0, never NaN. ``stable`` is the
    linear closed-loop test; ``levitated`` says the nonlinear run ended
    without an event (gap closed, levitation lost).
    """

    index: int  #: 0-based index of the swept gain (0 = f1)
    name: str
    values: np.ndarray
    alpha: np.ma.MaskedArray
    beta: np.ma.MaskedArray
    gamma: np.ma.MaskedArray
    stable: np.ndarray
    levitated: np.ndarray
    stability_margin: np.ndarray
    K: np.ndarray  #: the held gain vector
    seconds: float
    message: str = ""
    success: bool = True
    scenario: str = "liftoff"
    t_end: float = 3.0
    dt: float = 0.0

    @property
    def valid(self) -> np.ndarray:
        return self.stable & self.levitated

    def to_dict(self) -> dict:
        return {
            "index": self.index + 1, "name": self.name, "values": self.values,
            "alpha": self.alpha, "beta": self.beta, "gamma": self.gamma,
            "stable": self.stable, "levitated": self.levitated,
            "stability_margin": self.stability_margin, "K": self.K,
            "seconds": self.seconds, "message": self.message, "success": self.success,
            "scenario": self.scenario, "t_end": self.t_end, "dt": self.dt,
        }


# ----------------------------------------------------------------------------- linear analysis


def open_loop(params: GuidewayParams) -> OpenLoopAnalysis:
    """Poles, zeros and ranks of the paper's 5th-order model (eq. 13-20)."""
    A5, B5, C5 = matrices5(params)
    A4, B4, H = matrices4(params)
    ss5 = ctl.state_space(A5, B5, C5)
    ss4 = ctl.state_space(A4, B4, H)
    poles = np.linalg.eigvals(A5)
    poles = poles[np.lexsort((poles.imag, -poles.real))]
    rc, ro = ctl.ranks(A5, B5, C5)
    p4 = np.linalg.eigvals(A4)
    return OpenLoopAnalysis(
        poles=poles, zeros=ctl.zeros(ss5), controllability_rank=rc, observability_rank=ro,
        ss5=ss5, ss4=ss4, poles4=p4[np.lexsort((p4.imag, -p4.real))], zeros4=ctl.zeros(ss4),
        message="unstable open loop" if np.max(poles.real) > 0 else "stable open loop",
    )


def resolve_gain(K) -> np.ndarray:
    """A gain vector from a preset name (``"K"``, ``"K1"`` ...) or four numbers."""
    if isinstance(K, str):
        key = K.strip()
        if key in PRESETS:
            return PRESETS[key].copy()
        try:
            parts = [float(v) for v in key.replace(";", ",").split(",")]
        except ValueError:
            raise ParameterError(
                f"gain {K!r} is neither a preset ({', '.join(PRESETS)}) nor four numbers f1,f2,f3,f4"
            ) from None
        K = parts
    try:
        arr = np.asarray(K, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"gain must be four numbers f1,f2,f3,f4, not {K!r}") from None
    if arr.size != 4:
        raise ParameterError(f"gain must have 4 entries f1,f2,f3,f4, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError("gain entries must be finite")
    return arr


def _coil_loop_matrices(params: GuidewayParams) -> tuple[np.ndarray, np.ndarray]:
    """5-state model with the inner current loop: input current command, states (x, i)."""
    A5, _, _ = matrices5(params)
    d = params.derived()
    A = A5.copy()
    A[4, :] = 0.0
    A[4, 4] = -params.omega_c
    if params.coil_model == "complete":
        # L i' = ... + (2 C i / z^2) z'  ->  i' gains (i0 / z0) (z_e' - z_g')
        A[4, 1] = -d.i0 / params.z0
        A[4, 3] = d.i0 / params.z0
    B = np.zeros((5, 1))
    B[4, 0] = params.omega_c
    return A, B


def closed_loop(params: GuidewayParams, K, *, current: str = "ideal", zeros: bool = True) -> ClosedLoopAnalysis:
    """Closed-loop poles and margin of ``u' = -K x``.

    ``current="ideal"``: the reduced model (the paper's design model);
    ``"coil"``: the 5th-order model with the inner current loop of bandwidth
    ``omega_c`` (the feedback then commands the current).
    """
    Kv = resolve_gain(K)
    _check_current(current)
    A4, B4, H = matrices4(params)
    if current == "ideal":
        poles = ctl.closed_loop_poles(A4, B4, Kv)
        Acl, Bcl, Ccl = A4 - B4 @ Kv[None, :], B4, H
    else:
        A, B = _coil_loop_matrices(params)
        K5 = np.concatenate([Kv, [0.0]])
        poles = ctl.closed_loop_poles(A, B, K5)
        Acl, Bcl, Ccl = A - B @ K5[None, :], B, np.concatenate([H, [[0.0]]], axis=1)
    z = ctl.zeros(ctl.state_space(Acl, Bcl, Ccl)) if zeros else np.zeros(0, complex)
    margin = ctl.stability_margin(poles)
    stable = margin > 0.0
    msg = (f"stable, margin {margin:.4g} 1/s" if stable
           else f"unstable: a closed-loop pole has real part {-margin:.4g} 1/s")
    return ClosedLoopAnalysis(K=Kv, poles=poles, zeros=z, stable=bool(stable),
                              stability_margin=margin, current=current, message=msg)


def _design(params: GuidewayParams, K: np.ndarray, method: str, message: str = "") -> GainDesign:
    cl = closed_loop(params, K)
    msg = message or cl.message
    return GainDesign(K=np.asarray(K, float).ravel(), poles=cl.poles, method=method, message=msg,
                      stable=cl.stable, stability_margin=cl.stability_margin)


def lqr_design(params: GuidewayParams, Q, R) -> GainDesign:
    """LQR on the reduced model: ``Q`` scalar, 4 diagonal entries or 4x4; ``R`` a positive scalar."""
    A4, B4, _ = matrices4(params)
    Rw = np.asarray(R, dtype=float) if not isinstance(R, str) else R
    K, _ = ctl.lqr_gain(A4, B4, Q, Rw)
    return _design(params, K.ravel(), "lqr")


def place_design(params: GuidewayParams, poles) -> GainDesign:
    """Pole placement on the reduced model (4 poles, conjugate pairs)."""
    A4, B4, _ = matrices4(params)
    K = ctl.place_gain(A4, B4, poles)
    d = _design(params, K.ravel(), "place")
    if not d.stable:
        raise DesignError(f"the requested poles are not all in the left half plane ({d.message})")
    return d


def cancel_zeros(params: GuidewayParams, K) -> GainDesign:
    """The paper's variant: move the two closed-loop poles nearest the zeros onto the zeros.

    The other closed-loop poles of ``K`` are kept; the gap output then no
    longer sees the lightly damped beam mode (pole-zero cancellation).
    """
    Kv = resolve_gain(K)
    cl = closed_loop(params, Kv)
    if not cl.stable:
        raise UnstableEquilibriumError(f"cannot cancel zeros from an unstable K: {cl.message}")
    ol = open_loop(params)
    z = ol.zeros4
    if z.size == 2 and abs(z[0].imag) > 0:  # make the pair exactly conjugate
        z = np.array([complex(z[0].real, -abs(z[0].imag)), complex(z[0].real, abs(z[0].imag))])
    if z.size != 2:
        raise DesignError(f"expected the two beam zeros, found {z.size} zeros")
    poles = list(cl.poles)
    new = []
    for zk in z:
        j = int(np.argmin([abs(p - zk) for p in poles]))
        poles.pop(j)
        new.append(zk)
    target = np.array(poles + new, dtype=complex)
    K2 = ctl.place_gain(*matrices4(params)[:2], target)
    d = _design(params, K2.ravel(), "cancel_zeros")
    d.message = (f"poles nearest the zeros moved onto {z[0].real:.4f}±{abs(z[0].imag):.4f}i; "
                 f"{d.message}")
    return d


def precompensation(params: GuidewayParams) -> tuple[np.ndarray, float]:
    """``N`` (4,) and ``M`` of ``[N; M] = [[A, B], [H, 0]]^-1 [0; 1]`` on the reduced model."""
    A4, B4, H = matrices4(params)
    N, M = ctl.precompensation(A4, B4, H)
    return N.ravel(), float(M.ravel()[0])


def _check_current(current: str) -> None:
    if current not in CURRENT_SOURCES:
        raise ParameterError(f"current must be one of {', '.join(CURRENT_SOURCES)}, not {current!r}")


# ----------------------------------------------------------------------------- nonlinear simulation


@dataclass(frozen=True)
class _Setup:
    plant: Plant
    K: np.ndarray
    pre: float  # M + K N
    y0: np.ndarray
    r_final: float
    r_time: float
    r_value: float
    d_value: float
    d_start: float
    d_end: float
    i_max: float
    u_max: float
    coil: bool


def _scenario_setup(params, Kv, scenario, initial_gap, current, i_max, u_max,
                    reference_step, step_time, disturbance, disturbance_start,
                    disturbance_duration) -> _Setup:
    if scenario not in SCENARIOS:
        raise ParameterError(f"scenario must be one of {', '.join(SCENARIOS)}, not {scenario!r}")
    _check_current(current)
    pl = Plant.of(params)
    N, M = precompensation(params)
    pre = M + float(Kv @ N)
    r_value = 0.0
    d_value = 0.0
    d_start = d_end = math.inf
    if scenario == "liftoff":
        gap0 = DEFAULT_INITIAL_GAP if initial_gap is None else float(initial_gap)
        _positive("initial_gap", gap0)
        y = [0.0, 0.0, gap0, 0.0]  # beam unloaded at rest, magnet at rest on its skids
    else:
        gap0 = params.z0 if initial_gap is None else float(initial_gap)
        _positive("initial_gap", gap0)
        y = [pl.g0, 0.0, pl.g0 + gap0, 0.0]  # loaded equilibrium (gap0 = z0 by default)
        if scenario == "step":
            r_value = float(reference_step)
            if not math.isfinite(r_value) or params.z0 + r_value <= 0.0:
                raise ParameterError(
                    f"reference_step = {r_value:g} m would ask for a gap z0 + r <= 0; it must be > {-params.z0:g} m"
                )
        else:
            d_value = float(disturbance if disturbance is not None else -0.1 * pl.weight)
            if not math.isfinite(d_value):
                raise ParameterError("disturbance must be a finite force in N")
            d_start = float(disturbance_start)
            dur = math.inf if disturbance_duration is None else float(disturbance_duration)
            if not dur > 0.0:
                raise ParameterError(f"disturbance_duration must be > 0 s, not {dur:g}")
            d_end = d_start + dur
    if i_max is not None:
        _positive("i_max", float(i_max))
    if u_max is not None:
        _positive("u_max", float(u_max))
    coil = current == "coil"
    if coil:
        if pl.omega_c * pl.L0 <= pl.R:
            raise ParameterError(
                f"omega_c = {pl.omega_c:g} rad/s is too slow for the coil: the current loop needs "
                f"omega_c > R/L0 = {pl.R / pl.L0:.4g} rad/s"
            )
        i_start = _ideal_current(pl, Kv, pre, y, r_value if scenario == "step" and step_time <= 0 else 0.0,
                                 math.inf if i_max is None else float(i_max))
        y = y + [i_start]
    return _Setup(plant=pl, K=Kv, pre=pre, y0=np.array(y, float), r_final=r_value,
                  r_time=float(step_time), r_value=r_value, d_value=d_value, d_start=d_start,
                  d_end=d_end, i_max=math.inf if i_max is None else float(i_max),
                  u_max=math.inf if u_max is None else float(u_max), coil=coil)


def _positive(name: str, v: float) -> None:
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name} = {v:g} must be a positive finite number (an air gap <= 0 is closed)")


def _ideal_current(pl: Plant, K, pre, y, r, i_max) -> float:
    f1, f2, f3, f4 = (float(k) for k in K)
    ic = pl.i0 - (f1 * (y[0] - pl.g0) + f2 * y[1] + f3 * (y[2] - pl.z0 - pl.g0) + f4 * y[3]) + pre * r
    return min(max(ic, 0.0), i_max)


def _make_rhs(s: _Setup):
    """Right-hand side on plain floats (fast for one run under solve_ivp)."""
    pl = s.plant
    f1, f2, f3, f4 = (float(k) for k in s.K)
    i0, g0, ze0 = pl.i0, pl.g0, pl.z0 + pl.g0
    pre, C, phi2, tw, w2 = s.pre, pl.C, pl.phi2, pl.two_eta_w, pl.w2
    me, wt = pl.m_e, pl.weight
    imax, umax = s.i_max, s.u_max
    r_time, r_value = s.r_time, s.r_value
    d_start, d_end, d_value = s.d_start, s.d_end, s.d_value
    coil = s.coil
    R2C = 2.0 * pl.C
    kc = pl.omega_c * pl.L0 - pl.R
    R = pl.R
    complete = pl.complete_coil

    def command(t, zg, vg, ze, ve):
        r = r_value if t >= r_time else 0.0
        ic = i0 - (f1 * (zg - g0) + f2 * vg + f3 * (ze - ze0) + f4 * ve) + pre * r
        return 0.0 if ic < 0.0 else (imax if ic > imax else ic)

    def rhs(t, y):
        zg, vg, ze, ve = y[0], y[1], y[2], y[3]
        ic = command(t, zg, vg, ze, ve)
        gap = ze - zg
        if coil:
            i = y[4]
            u = R * ic + kc * (ic - i)
            if u > umax:
                u = umax
            elif u < -umax:
                u = -umax
            di = (u - R * i) * gap / R2C
            if complete:
                di += i * (ve - vg) / gap
            if (i <= 0.0 and di < 0.0) or (i >= imax and di > 0.0):
                di = 0.0
        else:
            i = ic
        F = C * i * i / (gap * gap)
        d = d_value if d_start <= t < d_end else 0.0
        out = [vg, -tw * vg - w2 * zg + phi2 * F, ve, (wt - F + d) / me]
        if coil:
            out.append(di)
        return out

    return rhs, command


def _voltage(s: _Setup, ic: np.ndarray, i: np.ndarray) -> np.ndarray:
    pl = s.plant
    u = pl.R * ic + (pl.omega_c * pl.L0 - pl.R) * (ic - i)
    return np.clip(u, -s.u_max, s.u_max)


def simulate(
    params: GuidewayParams,
    K,
    *,
    scenario: str = "liftoff",
    initial_gap: float | None = None,
    t_end: float = 3.0,
    current: str = "ideal",
    i_max: float | None = None,
    u_max: float | None = None,
    reference_step: float = 1e-3,
    step_time: float = 0.0,
    disturbance: float | None = None,
    disturbance_start: float = 0.5,
    disturbance_duration: float | None = None,
    ripple_start: float | None = None,
    settle_band: float | None = None,
    gap_min: float = 1e-3,
    gap_max: float | None = None,
    dt_out: float = 1e-3,
    rtol: float = 1e-6,
    atol: float = 1e-10,
    method: str | None = None,
) -> GuidewaySim:
    """Nonlinear closed loop: beam mode, magnet, ``F = C i^2/z^2``, ``u' = -K x + (M + K N) r``.

    Scenarios: ``"liftoff"`` (beam unloaded at rest, magnet at rest at
    ``initial_gap``, default 16 mm, reference z0), ``"step"`` (from the loaded
    equilibrium, gap reference ``z0 + reference_step`` from ``step_time``),
    ``"disturbance"`` (from the loaded equilibrium, a force ``disturbance`` [N,
    positive down; default an upward gust of 10 % of the weight] on the magnet
    from ``disturbance_start`` for ``disturbance_duration`` s, held if None).

    ``current="ideal"``: the coil current is the command ``i0 + u'`` limited to
    ``[0, i_max]`` (the paper's design model). ``"coil"``: the command drives
    the coil voltage through an inner proportional current loop of bandwidth
    ``params.omega_c``, voltage limited to ``±u_max``; the coil equation follows
    ``params.coil_model``.

    Indices (paper eq. 34-36) over ``[0, t_end]``: ``alpha = ∫|z - z_ref|``,
    ``beta = ∫|z_e - (z_ref + g0)|``, ``gamma = ∫|z_g - g0|`` with ``g0`` the
    static deflection. ``ripple`` is the largest deviation of the magnet, the
    gap and the beam from those references after ``ripple_start`` (default
    ``min(0.5 s, t_end/2)``). ``reach_time`` / ``settling_time``: first / last
    entry of the gap into ``±settle_band`` (default 2 % of z0) around the
    reference (None if it never stays inside). Output every ``dt_out`` s.

    Raises :class:`UnstableEquilibriumError` before integrating when the
    linearised closed loop is unstable. The gap falling below ``gap_min`` or
    rising above ``gap_max`` (default ``5 z0``: levitation lost) stops the run
    and is reported in ``events`` (``success=False``), never as NaN.
    """
    t0 = time.perf_counter()
    Kv = resolve_gain(K)
    for name, v in (("t_end", t_end), ("dt_out", dt_out), ("gap_min", gap_min)):
        _positive(name, float(v))
    if ripple_start is None:
        ripple_start = min(0.5, 0.5 * float(t_end))
    if not (0.0 <= ripple_start < t_end):
        raise ParameterError(f"ripple_start = {ripple_start:g} s must lie in [0, t_end = {t_end:g} s)")
    if dt_out > t_end:
        raise ParameterError(f"dt_out = {dt_out:g} s is longer than t_end = {t_end:g} s")
    if t_end / dt_out > 2e6:
        raise ParameterError(f"t_end / dt_out = {t_end / dt_out:.3g} output samples is too many (max 2e6)")
    gmax = 5.0 * params.z0 if gap_max is None else float(gap_max)
    if not gmax > gap_min:
        raise ParameterError(f"gap_max = {gmax:g} m must exceed gap_min = {gap_min:g} m")
    cl = closed_loop(params, Kv, current=current, zeros=False)
    if not cl.stable:
        raise UnstableEquilibriumError(
            f"K = [{', '.join(f'{k:g}' for k in Kv)}] does not stabilise the equilibrium "
            f"({cl.message}); not integrated"
        )
    s = _scenario_setup(params, Kv, scenario, initial_gap, current, i_max, u_max, reference_step,
                        step_time, disturbance, disturbance_start, disturbance_duration)
    gap_start = s.y0[2] - s.y0[0]
    if not (gap_min < gap_start < gmax):
        raise ParameterError(
            f"initial gap {gap_start * 1e3:g} mm must lie between gap_min = {gap_min * 1e3:g} mm "
            f"and gap_max = {gmax * 1e3:g} mm"
        )
    rhs, command = _make_rhs(s)

    def ev_closed(t, y):
        return (y[2] - y[0]) - gap_min

    def ev_lost(t, y):
        return gmax - (y[2] - y[0])

    ev_closed.terminal = ev_lost.terminal = True
    ev_closed.direction = ev_lost.direction = -1
    n_out = int(round(t_end / dt_out))
    t_eval = np.linspace(0.0, t_end, n_out + 1)
    fastest = float(np.max(np.abs(cl.poles)))
    if method is None:
        method = "RK45" if fastest * 0.02 < 50.0 else "LSODA"
    # a discontinuity in time (reference step, disturbance) is integrated piecewise
    breaks = sorted({b for b in (s.r_time if scenario == "step" else None,
                                 s.d_start if scenario == "disturbance" else None,
                                 s.d_end if scenario == "disturbance" else None)
                     if b is not None and 0.0 < b < t_end})
    edges = [0.0] + breaks + [t_end]
    ts, ys = [], []
    y = s.y0
    events: list[dict] = []
    last = -1.0
    for a, b in zip(edges[:-1], edges[1:]):
        grid = t_eval[(t_eval > last) & (t_eval <= b)]
        te_piece = np.union1d(grid, [b])
        sol = solve_ivp(rhs, (a, b), y, method=method, t_eval=te_piece, events=(ev_closed, ev_lost),
                        rtol=rtol, atol=atol, max_step=min(0.05, t_end / 20))
        keep = np.isin(sol.t, grid)
        ts.append(sol.t[keep])
        ys.append(sol.y[:, keep])
        if sol.status < 0:
            te = float(sol.t[-1]) if sol.t.size else a
            events.append({"kind": "solver_failed", "t": te, "message": f"integration failed: {sol.message}"})
            break
        if sol.status == 1:
            for k, kind, text in ((0, "gap_closed", f"the gap closed (fell below {gap_min * 1e3:g} mm)"),
                                  (1, "levitation_lost", f"levitation lost (gap above {gmax * 1e3:g} mm)")):
                if sol.t_events[k].size:
                    te = float(sol.t_events[k][0])
                    events.append({"kind": kind, "t": te, "message": f"{text} at t = {te:.4f} s"})
                    ts.append(np.array([te]))
                    ys.append(sol.y_events[k][0][:, None])
            break
        y = sol.y[:, -1]
        last = b
    t = np.concatenate(ts)
    Y = np.concatenate(ys, axis=1)
    zg, vg, ze, ve = Y[0], Y[1], Y[2], Y[3]
    gap = ze - zg
    pl = s.plant
    r_cmd = np.where(t >= s.r_time, s.r_value, 0.0)
    ic = np.clip(pl.i0 - (s.K[0] * (zg - pl.g0) + s.K[1] * vg + s.K[2] * (ze - pl.z0 - pl.g0)
                          + s.K[3] * ve) + s.pre * r_cmd, 0.0, s.i_max)
    i = Y[4] if s.coil else ic
    force = params.C * i * i / (gap * gap)
    voltage = _voltage(s, ic, i) if s.coil else None

    pl = s.plant
    r_t = np.where(t >= s.r_time, s.r_value, 0.0) if scenario == "step" else np.zeros_like(t)
    z_ref_t = params.z0 + r_t
    ze_ref_t = z_ref_t + pl.g0
    indices = {
        "alpha": float(np.trapezoid(np.abs(gap - z_ref_t), t)),
        "beta": float(np.trapezoid(np.abs(ze - ze_ref_t), t)),
        "gamma": float(np.trapezoid(np.abs(zg - pl.g0), t)),
    }
    win = t >= ripple_start
    ripple = {  # None when the run ended (event) before the ripple window
        "magnet": float(np.max(np.abs(ze[win] - ze_ref_t[win]))) if win.any() else None,
        "gap": float(np.max(np.abs(gap[win] - z_ref_t[win]))) if win.any() else None,
        "beam": float(np.max(np.abs(zg[win] - pl.g0))) if win.any() else None,
    }
    band = 0.02 * params.z0 if settle_band is None else float(settle_band)
    _positive("settle_band", band)
    err = np.abs(gap - z_ref_t)
    t_from = s.r_time if scenario == "step" else (s.d_start if scenario == "disturbance" else 0.0)
    after = t >= max(t_from, 0.0)
    inside = err <= band
    reach = None
    settle = None
    idx = np.nonzero(after & inside)[0]
    if idx.size:
        reach = float(t[idx[0]])
    outside = np.nonzero(after & ~inside)[0]
    if not events:
        if outside.size == 0:
            settle = float(max(t_from, 0.0))
        elif outside[-1] < t.size - 1:
            settle = float(t[outside[-1] + 1])
    ok = not events
    if ok:
        msg = (f"{scenario} ({current} current): alpha {indices['alpha']:.4g} m*s, "
               f"magnet ripple {ripple['magnet'] * 1e3:.3g} mm, gap ripple {ripple['gap'] * 1e3:.3g} mm")
        if settle is None:
            msg += f"; the gap did not settle within ±{band * 1e3:g} mm"
    else:
        msg = "; ".join(e["message"] for e in events)
    return GuidewaySim(
        t=t, gap=gap, z_e=ze, z_g=zg, current=np.asarray(i, float), force=force,
        indices=indices, ripple=ripple, settling_time=settle, reach_time=reach,
        stable=ok, events=events, message=msg, success=ok, scenario=scenario,
        current_source=current, K=Kv, closed_loop_poles=cl.poles,
        reference=float(params.z0 + s.r_value), z_e_ref=float(params.z0 + s.r_value + pl.g0),
        g0=pl.g0, ripple_start=float(ripple_start), settle_band=band, voltage=voltage,
        z_e_dot=ve, z_g_dot=vg, coil_model=params.coil_model, seconds=time.perf_counter() - t0,
    )


def linear_response(params: GuidewayParams, K, t, *, x0=None, r: float = 0.0) -> np.ndarray:
    """Linear closed loop ``x' = (A - B K) x + B (M + K N) r`` (deviations) on the grid ``t``.

    Returns the deviation states (4, len(t)) from ``ct.forced_response``; the
    independent reference for the nonlinear runs in the tests.
    """
    import control as ct

    Kv = resolve_gain(K)
    A4, B4, H = matrices4(params)
    N, M = precompensation(params)
    Acl = A4 - B4 @ Kv[None, :]
    sys = ct.ss(Acl, B4 * (M + float(Kv @ N)), np.eye(4), np.zeros((4, 1)))
    t = np.asarray(t, float)
    x0 = np.zeros(4) if x0 is None else np.asarray(x0, float)
    res = ct.forced_response(sys, T=t, U=np.full(t.size, r), X0=x0)
    return np.asarray(res.states)


# ----------------------------------------------------------------------------- batched sweep


def _batched_rhs_jac(Y, Ks, pre, pl: Plant, r, d, i_max, want_jac=True):
    """Ideal-current plant on a batch: ``Y`` (4, n), ``Ks`` (4, n). Returns f (4, n), J (n, 4, 4)."""
    zg, vg, ze, ve = Y
    gap = ze - zg
    ic = pl.i0 - (Ks[0] * (zg - pl.g0) + Ks[1] * vg + Ks[2] * (ze - pl.z0 - pl.g0) + Ks[3] * ve) + pre * r
    free = (ic > 0.0) & (ic < i_max)
    i = np.clip(ic, 0.0, i_max)
    inv = 1.0 / gap
    F = pl.C * i * i * inv * inv
    f = np.empty_like(Y)
    f[0] = vg
    f[1] = -pl.two_eta_w * vg - pl.w2 * zg + pl.phi2 * F
    f[2] = ve
    f[3] = (pl.weight - F + d) / pl.m_e
    if not want_jac:
        return f, None
    Fi = np.where(free, 2.0 * pl.C * i * inv * inv, 0.0)
    Fg = -2.0 * F * inv
    # dF/dx_j = Fi * (-K_j) + Fg * dgap/dx_j, dgap/d(zg, vg, ze, ve) = (-1, 0, 1, 0)
    dF = -Fi[None, :] * Ks
    dF[0] -= Fg
    dF[2] += Fg
    n = Y.shape[1]
    J = np.zeros((n, 4, 4))
    J[:, 0, 1] = 1.0
    J[:, 1, :] = pl.phi2 * dF.T
    J[:, 1, 0] -= pl.w2
    J[:, 1, 1] -= pl.two_eta_w
    J[:, 2, 3] = 1.0
    J[:, 3, :] = -dF.T / pl.m_e
    return f, J


_ROS2_GAMMA = 1.0 + 1.0 / math.sqrt(2.0)


def integrate_batch(params: GuidewayParams, Ks, y0, t_end, dt, *, r: float = 0.0, d: float = 0.0,
                    i_max: float = math.inf, gap_min: float = 1e-3, gap_max: float | None = None,
                    record: bool = False):
    """Integrate many gains at once with the 2-stage L-stable Rosenbrock method ROS2.

    ``Ks`` (n, 4) gains, ``y0`` (4,) or (4, n) absolute initial states, fixed step
    ``dt``. Returns a dict with the running indices ``alpha, beta, gamma`` (n,),
    ``ok`` (n,) (no event), and with ``record=True`` the states ``Y`` (steps+1, 4, n)
    and ``t``. Order 2; accuracy against ``solve_ivp`` is checked in the tests.
    """
    pl = Plant.of(params)
    Ks = np.atleast_2d(np.asarray(Ks, float))
    n = Ks.shape[0]
    KT = Ks.T.copy()
    N, M = precompensation(params)
    pre = M + Ks @ N
    steps = int(math.ceil(t_end / dt - 1e-9))
    h = t_end / steps
    gmax = 5.0 * params.z0 if gap_max is None else gap_max
    Y = np.array(np.broadcast_to(np.asarray(y0, float).reshape(4, -1), (4, n)))
    ok = np.ones(n, bool)
    zref, zeref, g0 = params.z0 + r, params.z0 + r + pl.g0, pl.g0

    def integrand(Y):
        return (np.abs(Y[2] - Y[0] - zref), np.abs(Y[2] - zeref), np.abs(Y[0] - g0))

    acc = [np.zeros(n), np.zeros(n), np.zeros(n)]
    prev = integrand(Y)
    eye = np.eye(4)[None]
    gh = _ROS2_GAMMA * h
    rec = [Y.copy()] if record else None
    for _ in range(steps):
        f1, J = _batched_rhs_jac(Y, KT, pre, pl, r, d, i_max)
        W = eye - gh * J
        k1 = np.linalg.solve(W, f1.T[:, :, None])[:, :, 0].T
        f2, _ = _batched_rhs_jac(Y + h * k1, KT, pre, pl, r, d, i_max, want_jac=False)
        k2 = np.linalg.solve(W, (f2 - 2.0 * k1).T[:, :, None])[:, :, 0].T
        Yn = Y + h * (1.5 * k1 + 0.5 * k2)
        gap = Yn[2] - Yn[0]
        bad = ~(np.isfinite(Yn).all(axis=0) & (gap > gap_min) & (gap < gmax))
        if bad.any():
            ok &= ~bad
            Yn[:, bad] = Y[:, bad]
        Y = Yn
        cur = integrand(Y)
        for a, p_, c_ in zip(acc, prev, cur):
            a += 0.5 * h * (p_ + c_)
        prev = cur
        if record:
            rec.append(Y.copy())
    out = {"alpha": acc[0], "beta": acc[1], "gamma": acc[2], "ok": ok, "dt": h, "Y": Y}
    if record:
        out["t"] = np.linspace(0.0, t_end, steps + 1)
        out["states"] = np.array(rec)
    return out


def gain_index(index) -> int:
    """0-based gain index from ``0..3`` or ``"f1".."f4"``."""
    if isinstance(index, str):
        key = index.strip().lower()
        if key in GAIN_NAMES:
            return GAIN_NAMES.index(key)
        raise ParameterError(f"gain index must be 0..3 or f1..f4, not {index!r}")
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= int(index) <= 3:
        raise ParameterError(f"gain index must be 0..3 (0 = f1) or f1..f4, not {index!r}")
    return int(index)


def gain_sweep(
    params: GuidewayParams,
    K,
    index,
    start: float,
    stop: float,
    n: int,
    *,
    scenario: str = "liftoff",
    initial_gap: float | None = None,
    t_end: float = 3.0,
    dt: float = 2e-3,
    gap_min: float = 1e-3,
    i_max: float | None = None,
) -> GainSweep:
    """Indices alpha, beta, gamma as one gain ``K[index]`` runs over ``linspace(start, stop, n)``.

    ``index`` is 0-based (0 = f1) or a name ``"f1".."f4"``. Unstable gains
    (closed-loop eigenvalues of the reduced model) are marked and not
    integrated; the stable ones are integrated together (ideal current, the
    paper's design model) with a fixed-step Rosenbrock scheme of step ``dt``.
    Scenarios ``liftoff`` and ``step`` (reference step of 1 mm).
    """
    t0 = time.perf_counter()
    Kv = resolve_gain(K)
    j = gain_index(index)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"n must be a positive integer, not {n!r}")
    if n > 20000:
        raise ParameterError(f"n = {n} gains is too many (max 20000)")
    for name, v in (("start", start), ("stop", stop)):
        if not math.isfinite(float(v)):
            raise ParameterError(f"{name} must be finite")
    _positive("t_end", float(t_end))
    _positive("dt", float(dt))
    if dt > t_end:
        raise ParameterError(f"dt = {dt:g} s is longer than t_end = {t_end:g} s")
    if t_end / dt > 1e6:
        raise ParameterError(f"t_end / dt = {t_end / dt:.3g} steps is too many (max 1e6)")
    if scenario not in ("liftoff", "step"):
        raise ParameterError(f"gain_sweep supports scenario liftoff or step, not {scenario!r}")
    values = np.linspace(float(start), float(stop), int(n))
    Ks = np.tile(Kv, (values.size, 1))
    Ks[:, j] = values
    A4, B4, _ = matrices4(params)
    eig = ctl.closed_loop_poles_batch(A4, B4, Ks)
    margin = -np.max(eig.real, axis=1)
    stable = margin > 0.0
    pl = Plant.of(params)
    if scenario == "liftoff":
        gap0 = DEFAULT_INITIAL_GAP if initial_gap is None else float(initial_gap)
        _positive("initial_gap", gap0)
        y0 = np.array([0.0, 0.0, gap0, 0.0])
        r = 0.0
    else:
        y0 = np.array([pl.g0, 0.0, pl.g0 + params.z0, 0.0])
        r = 1e-3
    if not gap_min < y0[2] - y0[0]:
        raise ParameterError(f"initial gap must exceed gap_min = {gap_min * 1e3:g} mm")
    alpha = np.zeros(values.size)
    beta = np.zeros(values.size)
    gamma = np.zeros(values.size)
    lev = np.zeros(values.size, bool)
    if stable.any():
        out = integrate_batch(params, Ks[stable], y0, t_end, dt, r=r,
                              i_max=math.inf if i_max is None else float(i_max), gap_min=gap_min)
        alpha[stable], beta[stable], gamma[stable] = out["alpha"], out["beta"], out["gamma"]
        lev[stable] = out["ok"]
        step = out["dt"]
    else:
        step = float(dt)
    valid = stable & lev
    for a in (alpha, beta, gamma):
        a[~valid] = 0.0
    mk = lambda a: np.ma.MaskedArray(a, mask=~valid)  # noqa: E731
    nu = int((~stable).sum())
    nl = int((stable & ~lev).sum())
    msg = f"{int(valid.sum())} of {values.size} gains valid"
    if nu:
        msg += f"; {nu} unstable (not integrated)"
    if nl:
        msg += f"; {nl} lost levitation or closed the gap"
    return GainSweep(index=j, name=GAIN_NAMES[j], values=values, alpha=mk(alpha), beta=mk(beta),
                     gamma=mk(gamma), stable=stable, levitated=lev, stability_margin=margin, K=Kv,
                     seconds=time.perf_counter() - t0, message=msg, success=bool(valid.any()),
                     scenario=scenario, t_end=float(t_end), dt=float(step))
