"""Study B, linear design: open and closed loop, LQR, pole placement, precompensation.

Works on the reduced (current-driven) model of :mod:`maglev.models.guideway`
with the tools of :mod:`maglev.control`: ``u' = -K x + (M + K N) r``. Also
holds the study's constants (scenarios, current sources, gain names, units and
ranges) shared by the CLI and the dashboard.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ... import control as ctl
from ...errors import DesignError, ParameterError, UnstableEquilibriumError
from ...models.guideway import PRESETS, STATES4, GuidewayParams, matrices4, matrices5
from ...status import Status

SCENARIOS = ("liftoff", "step", "disturbance")
CURRENT_SOURCES = ("ideal", "coil")

#: Lift-off starts from this gap [m] (magnet at rest on its skids, beam unloaded):
#: assumed -- the paper does not print its initial state. The time to reach the 10 mm
#: target (~0.1 s with K) hardly depends on it: it is set by the closed-loop poles.
DEFAULT_INITIAL_GAP = 0.016

#: The default disturbance is this share of the carried weight, on the magnet (negative: upward, a lift gust).
DISTURBANCE_SHARE = -0.1

#: The paper's sweep ranges (Figs. 13-16), f1..f4.
SWEEP_RANGES = ((-900.0, 10000.0), (-2000.0, 1200.0), (-9000.0, 900.0), (-10000.0, -20.0))

GAIN_NAMES = ("f1", "f2", "f3", "f4")

#: Units of the gains: u' [A] = -K x with x = (z_g [m], z_g' [m/s], z_e [m], z_e' [m/s]).
GAIN_UNITS = {"f1": "A/m", "f2": "A*s/m", "f3": "A/m", "f4": "A*s/m"}

#: Unit of each quantity a sweep varies (the gains) or returns (the indices).
SWEEP_UNITS = {**GAIN_UNITS, "alpha": "m*s", "beta": "m*s", "gamma": "m*s", "stability_margin": "1/s"}

#: The state each gain multiplies.
GAIN_STATES = dict(zip(GAIN_NAMES, STATES4, strict=True))

#: Gain ranges for sliders and sweeps (min, max, step): the paper's sweep ranges
#: (Figs. 13-16), f3 widened to -13000 so that K3 (f3 = -12871) lies inside.
GAIN_RANGES = {
    "f1": (-900.0, 10000.0, 1.0),
    "f2": (-2000.0, 1200.0, 0.1),
    "f3": (-13000.0, 900.0, 1.0),
    "f4": (-10000.0, -20.0, 0.1),
}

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
    status: Status = Status.COMPLETE  #: the analysis itself (an unstable open loop is its expected result)

    def to_dict(self) -> dict:
        return {
            "status": self.status.value,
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
    status: Status | None = None  #: COMPLETE if stable, else UNSTABLE (derived when None)
    success: bool | None = None  #: ``stable`` (derived when None)

    def __post_init__(self) -> None:
        self.status = _loop_status(self.stable, self.status)
        self.success = self.status == Status.COMPLETE

    def to_dict(self) -> dict:
        return {"status": self.status.value, "success": self.success,
                "K": self.K, "closed_loop_poles": self.poles, "zeros": self.zeros,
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
    status: Status | None = None  #: COMPLETE if the closed loop is stable, else UNSTABLE
    success: bool | None = None

    def __post_init__(self) -> None:
        self.status = _loop_status(self.stable, self.status)
        self.success = self.status == Status.COMPLETE

    def to_dict(self) -> dict:
        return {"status": self.status.value, "success": self.success, "K": self.K,
                "closed_loop_poles": self.poles, "method": self.method,
                "stable": self.stable, "stability_margin": self.stability_margin,
                "message": self.message}


def _loop_status(stable: bool, given: Status | None) -> Status:
    if given is not None:
        return Status(given)
    return Status.COMPLETE if stable else Status.UNSTABLE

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


def coil_loop_matrices(params: GuidewayParams) -> tuple[np.ndarray, np.ndarray]:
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
    check_current(current)
    A4, B4, H = matrices4(params)
    if current == "ideal":
        poles = ctl.closed_loop_poles(A4, B4, Kv)
        Acl, Bcl, Ccl = A4 - B4 @ Kv[None, :], B4, H
    else:
        A, B = coil_loop_matrices(params)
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


def check_current(current: str) -> None:
    if current not in CURRENT_SOURCES:
        raise ParameterError(f"current must be one of {', '.join(CURRENT_SOURCES)}, not {current!r}")


def positive(name: str, v: float) -> None:
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name} = {v:g} must be a positive finite number (an air gap <= 0 is closed)")



def linear_response(params: GuidewayParams, K, t, *, x0=None, r: float = 0.0) -> np.ndarray:
    """Linear closed loop ``x' = (A - B K) x + B (M + K N) r`` (deviations) on the grid ``t``.

    Returns the deviation states (4, len(t)) from ``ct.forced_response``; the
    independent reference for the nonlinear runs in the tests.
    """
    Kv = resolve_gain(K)
    A4, B4, H = matrices4(params)
    N, M = precompensation(params)
    Acl = A4 - B4 @ Kv[None, :]
    t = np.asarray(t, float)
    x0 = np.zeros(4) if x0 is None else np.asarray(x0, float)
    return ctl.step_states(Acl, B4 * (M + float(Kv @ N)), t, r, x0)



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

