"""Stability margins of a :class:`~maglev.loop.system.Loop` and its frequency responses.

:func:`analyse` returns a :class:`LoopAnalysis`: gain margins both ways, phase margin and crossover, delay
margin, the symmetric disk margin, the peaks ``Ms`` of ``S = 1/(1+L)`` and ``Mt`` of ``T = L/(1+L)``, and the
Bode, Nyquist and Gang-of-Four data (:class:`FrequencyResponse`).

The open loops of the studies are unstable (the magnet alone falls), so a classical gain margin read off a
Bode plot means nothing by itself. Every gain ``k`` at which the closed loop ``A - k B K`` can change stability
puts a pole on the imaginary axis, where ``1 + k L(j w) = 0``: at a phase crossover (``L`` real and negative)
or at ``w = 0``. Those candidates are found on a log grid and by ``control.stability_margins`` (``returnall``),
refined by Brent's method on the state-space response, confirmed by the closed loop's eigenvalues at ``k K``,
and the stable interval of ``k`` around 1 is read from the eigenvalues between them: its ends are the
``lower`` and ``upper`` gain margins (``None`` for 0 and unbounded).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..results import Column, Table
from ..status import Status
from .system import Loop

TWO_PI = 2.0 * math.pi


@dataclass
class Crossing:
    """A gain factor at which a closed-loop pole sits on the imaginary axis at ``j omega``."""

    factor: float  #: k, the loop gain multiplied by k
    omega: float  #: [rad/s]
    residual: float  #: distance of the nearest eigenvalue of A - k B K from j omega, over max(1, omega)


@dataclass
class FrequencyResponse:
    """Bode, Nyquist and Gang-of-Four data of a loop on a grid of angular frequencies."""

    omega: np.ndarray  #: [rad/s]
    L: np.ndarray  #: return ratio K (jwI - A)^-1 B [-]
    S: np.ndarray  #: sensitivity 1/(1+L)
    T: np.ndarray  #: complementary sensitivity L/(1+L)
    PS: np.ndarray  #: input disturbance to output, P S [m/A]
    CS: np.ndarray  #: output noise to input, C S with the equivalent controller C = L/P [A/m]

    @property
    def f_hz(self) -> np.ndarray:
        return self.omega / TWO_PI

    def table(self) -> Table:
        L = self.L
        phase = np.degrees(np.unwrap(np.angle(L)))
        with np.errstate(divide="ignore"):
            cols = [("f", "Hz", self.f_hz), ("omega", "rad/s", self.omega),
                    ("L_mag_db", "dB", 20 * np.log10(np.abs(L))), ("L_phase_deg", "deg", phase),
                    ("L_re", "-", L.real), ("L_im", "-", L.imag),
                    ("S_mag", "-", np.abs(self.S)), ("T_mag", "-", np.abs(self.T)),
                    ("PS_mag", "m/A", np.abs(self.PS)), ("CS_mag", "A/m", np.abs(self.CS))]
        return Table([Column(n, u, np.asarray(v, dtype=float)) for n, u, v in cols])


@dataclass
class LoopAnalysis:
    """Margins of a loop broken at the plant input (SI; ratios are plain factors, not dB)."""

    gain_margin: dict  #: {"upper": factor > 1 or None (unbounded), "lower": factor < 1 or None (down to 0)}
    gain_margin_hz: dict  #: {"upper": Hz, "lower": Hz}: where the closed-loop pole crosses the axis
    phase_margin_deg: float | None  #: at the gain crossover with the smallest |margin|; None without crossover
    crossover_hz: float | None
    delay_margin_s: float | None  #: the smallest input delay that destabilises; None: no crossover (unbounded)
    disk_margin: float | None  #: symmetric disk margin alpha = 1 / max|S - 1/2|
    disk_gain_range: tuple  #: (low, high) factors the disk margin guarantees
    disk_phase_deg: float | None  #: +- phase the disk margin guarantees
    sensitivity_peak: float  #: Ms = max|S|
    sensitivity_peak_hz: float
    complementary_peak: float  #: Mt = max|T|
    complementary_peak_hz: float
    open_loop_poles: np.ndarray
    closed_loop_poles: np.ndarray
    unstable_open_loop_poles: int
    crossings: list[Crossing]
    response: FrequencyResponse
    stable: bool
    status: Status
    message: str
    where: str = "plant input"
    phase_margins_deg: list = field(default_factory=list)  #: every gain crossover's margin
    crossovers_hz: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.status == Status.COMPLETE

    def to_dict(self) -> dict:
        return {
            "status": self.status.value, "success": self.success, "message": self.message,
            "gain_margin": dict(self.gain_margin), "gain_margin_hz": dict(self.gain_margin_hz),
            "phase_margin_deg": self.phase_margin_deg, "crossover_hz": self.crossover_hz,
            "delay_margin_s": self.delay_margin_s, "disk_margin": self.disk_margin,
            "disk_gain_range": list(self.disk_gain_range), "disk_phase_deg": self.disk_phase_deg,
            "sensitivity_peak": self.sensitivity_peak, "sensitivity_peak_hz": self.sensitivity_peak_hz,
            "complementary_peak": self.complementary_peak, "complementary_peak_hz": self.complementary_peak_hz,
            "phase_margins_deg": self.phase_margins_deg, "crossovers_hz": self.crossovers_hz,
            "open_loop_poles": self.open_loop_poles, "closed_loop_poles": self.closed_loop_poles,
            "unstable_open_loop_poles": self.unstable_open_loop_poles, "stable": self.stable,
            "crossings": [{"factor": c.factor, "hz": c.omega / TWO_PI, "residual": c.residual}
                          for c in self.crossings],
            "where": self.where, "units": {"delay_margin_s": "s", "crossover_hz": "Hz", "gain_margin": "-"},
        }

    def table(self) -> Table:
        return self.response.table()


def frequency_response(loop: Loop, omega=None) -> FrequencyResponse:
    """Bode, Nyquist and Gang-of-Four data (``control.gangof4_response`` for a proper controller)."""
    w = loop.grid() if omega is None else np.asarray(omega, dtype=float)
    L = loop.return_ratio(w)
    P = loop.plant_output(w)
    S = 1.0 / (1.0 + L)
    T = L * S
    with np.errstate(divide="ignore", invalid="ignore"):
        CS = np.where(np.abs(P) > 0, T / P, np.nan)
    return FrequencyResponse(w, L, S, T, P * S, CS)


def _log_roots(fun, w: np.ndarray, values: np.ndarray) -> list[float]:
    """Frequencies where ``fun`` changes sign between grid points, refined by Brent's method in log w."""
    from scipy.optimize import brentq

    out = []
    idx = np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)
    for i in idx:
        a, b = math.log(w[i]), math.log(w[i + 1])
        out.append(math.exp(brentq(lambda u: fun(math.exp(u)), a, b, xtol=1e-13, rtol=1e-13)))
    return out


def _refine_near(fun, w0: float, found: list[float]) -> float | None:
    """A root of ``fun`` within 2 % of ``w0`` that ``found`` does not hold yet."""
    if not (math.isfinite(w0) and w0 > 0) or any(abs(w0 - f) <= 1e-3 * f for f in found):
        return None
    from scipy.optimize import brentq

    a, b = math.log(w0 / 1.02), math.log(w0 * 1.02)
    fa, fb = fun(math.exp(a)), fun(math.exp(b))
    if not fa * fb < 0:
        return None
    w = math.exp(brentq(lambda u: fun(math.exp(u)), a, b, xtol=1e-13, rtol=1e-13))
    return None if any(abs(w - f) <= 1e-6 * f for f in found) else w


def _python_control_crossovers(loop: Loop) -> tuple[np.ndarray, np.ndarray]:
    """``wpc`` and ``wgc`` of ``control.stability_margins(L, returnall=True)`` (a second search)."""
    import control

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            sys = control.ss(loop.A, loop.B, loop.K[None, :], [[0.0]])
            _, _, _, wpc, wgc, _ = control.stability_margins(sys, returnall=True)
        except Exception:  # its polynomial search may fail on a stiff loop; the grid search still stands
            return np.zeros(0), np.zeros(0)
    return np.atleast_1d(np.asarray(wpc, dtype=float)), np.atleast_1d(np.asarray(wgc, dtype=float))


def _crossovers(loop: Loop, w: np.ndarray, L: np.ndarray) -> tuple[list[float], list[float]]:
    """Phase crossovers (Im L = 0) and gain crossovers (|L| = 1), each sorted."""
    def im(x):
        return loop.return_ratio(x)[0].imag

    def lg(x):
        return math.log(abs(loop.return_ratio(x)[0]))

    pc = _log_roots(im, w, L.imag)
    with np.errstate(divide="ignore"):
        gc = _log_roots(lg, w, np.log(np.abs(L)))
    wpc, wgc = _python_control_crossovers(loop)
    for cands, fun, found in ((wpc, im, pc), (wgc, lg, gc)):
        for w0 in cands:
            extra = _refine_near(fun, float(w0), found)
            if extra is not None:
                found.append(extra)
    return sorted(pc), sorted(gc)


def _candidates(loop: Loop, pc: list[float]) -> list[Crossing]:
    """Gain factors k > 0 that put a closed-loop pole on the imaginary axis, with their eigenvalue check."""
    out = []
    pairs = [(w, loop.return_ratio(w)[0].real) for w in pc]
    if abs(np.linalg.det(loop.A)) > 1e-300 and np.linalg.cond(loop.A) < 1e14:
        pairs.append((0.0, float(loop.K @ np.linalg.solve(-loop.A, loop.B[:, 0]))))
    for w, re in pairs:
        if re < 0.0:
            k = -1.0 / re
            ev = np.linalg.eigvals(loop.closed(k))
            out.append(Crossing(float(k), float(w), float(np.min(np.abs(ev - 1j * w)) / max(1.0, w))))
    out.sort(key=lambda c: c.factor)
    return out


def gain_margins(loop: Loop, crossings: list[Crossing]) -> tuple[Crossing | None, Crossing | None]:
    """The crossings that bound the stable interval of ``k`` around 1: ``(lower, upper)``, None for 0 / unbounded.

    Stability is constant between neighbouring candidates; it is read from the eigenvalues of ``A - k B K`` at
    a point inside each interval (the geometric mean of its ends).
    """
    ks = [c.factor for c in crossings]
    edges = [0.0, *ks, math.inf]

    def inside(a: float, b: float) -> float:
        if a == 0.0:
            return b / 2.0
        return 2.0 * a if math.isinf(b) else math.sqrt(a * b)

    stable = [loop.stable(inside(a, b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    here = int(np.searchsorted(ks, 1.0))  # interval index that holds k = 1
    lo = here
    while lo > 0 and stable[lo - 1]:
        lo -= 1
    hi = here
    while hi < len(stable) - 1 and stable[hi + 1]:
        hi += 1
    lower = crossings[lo - 1] if lo > 0 else None
    upper = crossings[hi] if hi < len(crossings) else None
    return lower, upper


def _peak(fun, w: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """The largest value of ``fun`` over the grid, refined between the neighbours of the grid's peak."""
    from scipy.optimize import minimize_scalar

    i = int(np.nanargmax(values))
    a, b = math.log(w[max(i - 1, 0)]), math.log(w[min(i + 1, w.size - 1)])
    if b <= a:
        return float(values[i]), float(w[i])
    res = minimize_scalar(lambda u: -fun(math.exp(u)), bounds=(a, b), method="bounded",
                          options={"xatol": 1e-10})
    if -res.fun >= values[i]:
        return float(-res.fun), float(math.exp(res.x))
    return float(values[i]), float(w[i])


def _phase_margins(loop: Loop, gc: list[float]) -> list[float]:
    out = []
    for w in gc:
        pm = 180.0 + math.degrees(np.angle(loop.return_ratio(w)[0]))
        out.append(((pm + 180.0) % 360.0) - 180.0)
    return out


def _delay_margin(gc: list[float], pms: list[float]) -> float | None:
    taus = [math.radians(pm % 360.0) / w for w, pm in zip(gc, pms, strict=True) if w > 0]
    return min(taus) if taus else None


def _disk(alpha: float) -> tuple[tuple, float | None]:
    if alpha >= 2.0:
        return (0.0, None), 180.0
    return ((2.0 - alpha) / (2.0 + alpha), (2.0 + alpha) / (2.0 - alpha)), math.degrees(2.0 * math.atan(alpha / 2))


def analyse(loop: Loop, omega=None) -> LoopAnalysis:
    """Every margin of ``loop`` and its frequency responses (``omega`` [rad/s]: the grid, default 600 points)."""
    resp = frequency_response(loop, omega)
    w, L = resp.omega, resp.L
    ol, cl = loop.open_loop_poles(), loop.poles()
    n_rhp = int(np.sum(ol.real > 0))
    stable = bool(np.max(cl.real) < 0)
    pc, gc = _crossovers(loop, w, L)
    crossings = _candidates(loop, pc)
    ms, ms_w = _peak(lambda x: abs(1.0 / (1.0 + loop.return_ratio(x)[0])), w, np.abs(resp.S))
    mt, mt_w = _peak(lambda x: abs(1.0 - 1.0 / (1.0 + loop.return_ratio(x)[0])), w, np.abs(resp.T))
    dm_peak, _ = _peak(lambda x: abs(1.0 / (1.0 + loop.return_ratio(x)[0]) - 0.5), w, np.abs(resp.S - 0.5))
    pms = _phase_margins(loop, gc)
    base = dict(sensitivity_peak=ms, sensitivity_peak_hz=ms_w / TWO_PI, complementary_peak=mt,
                complementary_peak_hz=mt_w / TWO_PI, open_loop_poles=ol, closed_loop_poles=cl,
                unstable_open_loop_poles=n_rhp, crossings=crossings, response=resp, where=loop.where,
                phase_margins_deg=pms, crossovers_hz=[x / TWO_PI for x in gc])
    if not stable:
        return LoopAnalysis({"upper": None, "lower": None}, {"upper": None, "lower": None}, None, None, None, None,
                            (None, None), None, stable=False, status=Status.UNSTABLE,
                            message=f"the closed loop is unstable (largest real part {np.max(cl.real):.4g} 1/s): "
                                    "no margins", **base)
    lower, upper = gain_margins(loop, crossings)
    j = int(np.argmin(np.abs(pms))) if pms else None
    alpha = 1.0 / dm_peak
    rng, dphase = _disk(alpha)
    gm = {"upper": None if upper is None else upper.factor, "lower": None if lower is None else lower.factor}
    gm_hz = {"upper": None if upper is None else upper.omega / TWO_PI,
             "lower": None if lower is None else lower.omega / TWO_PI}
    pm = None if j is None else pms[j]
    res = LoopAnalysis(gm, gm_hz, pm, None if j is None else gc[j] / TWO_PI, _delay_margin(gc, pms), alpha, rng,
                       dphase, stable=True, status=Status.COMPLETE, message="", **base)
    res.message = summary(res)
    return res


def _factor(v) -> str:
    return "unbounded" if v is None else f"{v:.4g}"


def summary(a: LoopAnalysis) -> str:
    """One line of the margins (the CLI's summary and the dashboard's caption)."""
    if not a.stable:
        return a.message
    lo = "down to 0" if a.gain_margin["lower"] is None else f"down to {a.gain_margin['lower']:.4g}"
    pm = "no gain crossover" if a.phase_margin_deg is None else (
        f"phase margin {a.phase_margin_deg:.2f} deg at {a.crossover_hz:.4g} Hz")
    dm = "unbounded" if a.delay_margin_s is None else f"{a.delay_margin_s * 1e3:.4g} ms"
    return (f"gain margin {_factor(a.gain_margin['upper'])} up, {lo}; {pm}; delay margin {dm}; "
            f"disk margin {a.disk_margin:.4g}; Ms {a.sensitivity_peak:.4g}, Mt {a.complementary_peak:.4g}")
