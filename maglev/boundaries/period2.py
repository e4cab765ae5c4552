"""Branch switching at a period doubling: the period-2 orbit traced as its own curve.

At a period doubling of the forced orbit (period ``T = 2 pi / omega``) a Floquet multiplier passes through
-1 and an orbit of period ``2 T`` is born. It is found by harmonic balance on the *subharmonic basis*: the
Fourier series of ``omega / 2`` with ``2 H`` harmonics, the forcing on its second harmonic
(:class:`Subharmonic`). In that basis the period-1 orbit has only even harmonics, and the Jacobian splits
into an even and an odd block (the nonlinearity's derivative along a ``T``-periodic orbit couples harmonics
``k`` and ``l`` only when ``k - l`` is even). The period doubling is where the odd block is singular: a
pitchfork of the subharmonic system, whose new branch carries odd harmonics, the orbit's content at
``omega / 2``.

Branch switching (:func:`period2_branch`): the period-1 orbit at the located period doubling is written on
the subharmonic basis; the odd block's null vector ``v`` (its smallest singular vector) is the direction of
the new branch. Newton on ``R = 0`` with the bordering equation ``v . (a - a_pd) = eps`` (unknowns ``a`` and
the frequency) lands on the period-2 branch, which the period-1 branch never reaches for ``eps != 0``. From
there the branch is continued in P1 both ways (pseudo-arclength, through its folds) until it leaves the P1
range or rejoins the period-1 orbit (the projection on ``v`` changes sign). Every point carries its
Floquet multipliers over ``2 T`` (the subharmonic orbit's own monodromy), so its stability.
"""

from __future__ import annotations

import math

import numpy as np

from ..continuation import Scaling, Settings, continue_curve, solve_at
from ..errors import MaglevError
from ..periodic.hb import HarmonicBalance
from ..status import Status
from .results import BoundaryCurve

EPS_START = (0.05, 0.02, 0.1)  # scaled distances along v tried for the first period-2 point
REJOINED = 1e-3  # |v . odd part| (scaled) below this, after it fell: the branch is back at the period-1 orbit


class Subharmonic(HarmonicBalance):
    """Harmonic balance of ``model`` on the basis of ``omega / 2`` with ``2 H`` harmonics (the forcing moved to
    the basis' second harmonic): orbits of period ``2 T``. Its methods take the *basis* frequency ``omega /
    2``; its ``solution`` gives the multipliers of the ``2 T`` monodromy."""

    name = "hb-subharmonic"

    def __init__(self, model, harmonics: int = 5):
        super().__init__(model, 2 * int(harmonics))
        res = self.res
        m, H2 = res.m, res.H
        F = np.zeros_like(res.F)
        F[2::m] = res.F[1::m]  # cos(omega t) is the basis' cos(2 tau)
        F[H2 + 2::m] = res.F[H2 + 1::m]
        res.F[:] = F  # (in place: the compiled residual holds this array)
        k = np.concatenate([[0], np.arange(1, H2 + 1), np.arange(1, H2 + 1)])
        self.odd = np.flatnonzero(np.tile(k % 2 == 1, res.n))  # the coefficients at odd multiples of omega / 2

    def embed(self, a1: np.ndarray) -> np.ndarray:
        """A period-1 orbit's coefficients (``H`` harmonics of ``omega``) on the subharmonic basis."""
        r, H = self.res, self.H // 2
        A1 = np.asarray(a1, float).reshape(r.n, 2 * H + 1)
        A = np.zeros((r.n, r.m))
        A[:, 0] = A1[:, 0]
        A[:, 2:2 * H + 1:2] = A1[:, 1:H + 1]
        A[:, r.H + 2:r.H + 2 * H + 1:2] = A1[:, H + 1:]
        return A.reshape(-1)

    def amplitudes(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per DOF the amplitude [m] at ``omega / 2`` (the period-2 content) and at ``omega``."""
        A = a.reshape(self.res.n, self.res.m)
        H2 = self.res.H
        return np.hypot(A[:, 1], A[:, H2 + 1]), np.hypot(A[:, 2], A[:, H2 + 2])


class Period2Problem:
    """The period-2 orbit's residual in ``lam1 = ln(omega / OMEGA_REF)`` (P1 the frequency) or ``lam1 = value /
    scale`` (P1 a parameter at the fixed forcing frequency ``omega``), at fixed P2."""

    def __init__(self, tp, lam2: float):
        self.tp, self.lam2 = tp, lam2
        self._methods: dict = {}
        ref = self.method(0.0 if tp.frequency else tp.lam1(float(getattr(tp.model.params, tp.p1))))
        self.N = ref.size
        sc = ref.scaling()
        self.su = np.broadcast_to(np.asarray(sc.unknowns, float), (self.N,)).copy()
        self.sr = np.broadcast_to(np.asarray(sc.residual, float), (self.N,)).copy()

    def method(self, lam1: float) -> Subharmonic:
        key = None if self.tp.frequency else lam1
        m = self._methods.get(key)
        if m is None:
            if len(self._methods) > 4:
                self._methods.clear()
            changes = {self.tp.p2: self.tp.value2(self.lam2)}
            if not self.tp.frequency:
                changes[self.tp.p1] = self.tp.value1(lam1)
            m = self._methods[key] = Subharmonic(self.tp.model.replace(**changes), self.tp.H)
        return m

    def scaling(self) -> Scaling:
        return Scaling(self.su, self.sr)

    def fun(self, a: np.ndarray, lam1: float):
        """``R`` [N], ``dR/da``, ``dR/dlam1`` of the subharmonic balance at the forcing frequency of ``lam1``."""
        tp = self.tp
        try:
            w = tp.omega(lam1)
            R, J, Jw = self.method(lam1).evaluate(a, w / 2)
            if tp.frequency:
                return R, J, Jw * (w / 2)
            d1 = 1e-7 * max(1.0, abs(lam1))
            return R, J, (self.method(lam1 + d1).evaluate(a, w / 2, jacobian=False) - R) / d1
        except MaglevError:
            n = self.N
            return np.full(n, np.nan), np.full((n, n), np.nan), np.full(n, np.nan)

    def odd_direction(self, a: np.ndarray, lam1: float) -> tuple[np.ndarray, float]:
        """The odd block's smallest right singular vector (scaled, on the odd coefficients) and its singular
        value relative to the largest (zero at the period doubling of the subharmonic balance)."""
        _, J, _ = self.fun(a, lam1)
        Js = J * self.su[None, :] / self.sr[:, None]
        odd = self.method(lam1).odd
        s = np.linalg.svd(Js[np.ix_(odd, odd)])
        v = np.zeros(self.N)
        v[odd] = s[2][-1]
        return v, float(s[1][-1] / s[1][0])


def _first_point(prob: Period2Problem, a_pd: np.ndarray, lam1: float, v: np.ndarray, st: Settings):
    """Newton on ``R = 0`` with ``v . (a - a_pd) / su = eps``: the first point of the period-2 branch."""
    N = prob.N

    def bordered(y, eps):
        R, J, Jl = prob.fun(y[:N], float(y[N]))
        F = np.concatenate([R, [float(v @ ((y[:N] - a_pd) / prob.su)) - eps]])
        D = np.zeros((N + 1, N + 1))
        D[:N, :N], D[:N, N], D[N, :N] = J, Jl, v / prob.su
        return F, D, np.concatenate([np.zeros(N), [-1.0]])

    sc = Scaling(np.concatenate([prob.su, [1.0]]), np.concatenate([prob.sr, [1.0]]))
    for eps in EPS_START:
        y0 = np.concatenate([a_pd + eps * v * prob.su, [lam1]])
        r = solve_at(bordered, y0, eps, scaling=sc, settings=st)
        odd = float(v @ ((r.y[:N] - a_pd) / prob.su)) if r.converged else 0.0
        if r.converged and odd > 0.5 * eps:
            return r.y[:N], float(r.y[N])
    return None


def period2_branch(tp, a1: np.ndarray, lam1: float, lam2: float, range1: tuple, *, max_points: int = 200,
                   words1=None) -> BoundaryCurve | None:
    """The period-2 orbit born at the period doubling ``(a1, lam1)`` (the period-1 orbit's coefficients with
    ``tp.H`` harmonics) at ``P2 = tp.value2(lam2)``, traced in P1 over ``range1``: a :class:`BoundaryCurve` of
    kind ``period2`` (P2 constant) with per point the amplitudes at ``omega / 2`` and ``omega``, the
    multipliers' largest modulus and ``stable``; ``None`` if no period-2 orbit is found next to the point."""
    prob = Period2Problem(tp, lam2)
    m = prob.method(lam1)
    st = Settings(step=0.02, min_step=1e-7, max_step=0.2, max_points=max_points, rtol=1e-9, xtol=1e-11)
    r = solve_at(lambda a, _lam: prob.fun(a, lam1)[:2] + (np.zeros(prob.N),), m.embed(a1), 0.0,
                 scaling=prob.scaling(), settings=st)
    if not r.converged:
        return None
    a_pd = r.y
    v, _ = prob.odd_direction(a_pd, lam1)
    first = _first_point(prob, a_pd, lam1, v, st)
    if first is None:
        return None
    a0, l0 = first
    lo, hi = (tp.lam1(x) for x in range1)
    runs = [continue_curve(prob.fun, a0, l0, end, settings=st, scaling=prob.scaling(),
                           check=_check(prob, v, a_pd, (lo, hi))) for end in (lo, hi)]
    pts = [(p.y, p.lam) for p in reversed(runs[0].points)] + [(p.y, p.lam) for p in runs[1].points[1:]]
    pts = [(a, lam) for a, lam in pts if float(v @ ((a - a_pd) / prob.su)) > 0]  # (not past the rejoining)
    msgs = [x.message for x in runs]
    bad = [x for x in runs if x.status is not Status.COMPLETE]
    status = bad[0].status if bad else Status.COMPLETE
    return _to_curve(prob, pts, status, "; ".join(msgs), lam2)


def _check(prob: Period2Problem, v: np.ndarray, a_pd: np.ndarray, span: tuple):
    lo, hi = span
    tol = 1e-9 * (hi - lo)
    seen = [0.0]

    def check(a, lam1):
        if not lo - tol <= lam1 <= hi + tol:
            return Status.COMPLETE, f"left the range at {prob.tp.p1} = {prob.tp.value1(lam1):.6g}"
        odd = float(v @ ((a - a_pd) / prob.su))
        seen[0] = max(seen[0], odd)
        if odd < REJOINED and seen[0] > 10 * REJOINED:
            return Status.COMPLETE, (f"rejoined the period-1 orbit at the period doubling, {prob.tp.p1} = "
                                     f"{prob.tp.value1(lam1):.7g}")
        return None

    return check


def _to_curve(prob: Period2Problem, pts: list, status: Status, message: str, lam2: float) -> BoundaryCurve:
    tp = prob.tp
    p1, half, full, mu_max, stable, ok = [], [], [], [], [], []
    for a, lam1 in pts:
        m = prob.method(lam1)
        sol = m.solution(a, tp.omega(lam1) / 2, stability=True)
        h, f = m.amplitudes(a)
        p1.append(tp.value1(lam1))
        half.append(h)
        full.append(f)
        mu = np.asarray(sol.multipliers)
        mu_max.append(float(np.max(np.abs(mu))) if mu.size else math.nan)
        stable.append(None if sol.stable is None else bool(sol.stable))
        ok.append(bool(sol.validity.ok))
    extra = {"amplitude_half": half, "amplitude1": full, "multiplier_max": mu_max, "stable": stable,
             "validity_ok": ok}
    p2 = np.full(len(p1), tp.value2(lam2))
    return BoundaryCurve("period2", np.array(p1), p2, extra, status, message, tp.value2(lam2),
                         orbits=[a for a, _ in pts])


__all__ = ["Subharmonic", "Period2Problem", "period2_branch"]
