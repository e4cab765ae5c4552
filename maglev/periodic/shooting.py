"""Shooting as a method of the periodic-orbit layer: a periodic orbit is a zero of ``P(y) - y``, ``P`` the
period map of the model's own time integration with the same force law (:mod:`.flow`).

Unknowns: the state at the start of each of ``segments`` equal parts of the period (multiple shooting for
``segments > 1``), written ``u = (q, q'/omega)`` so that positions and velocities share one length scale
[m]. The period starts at the *section* ``tau0`` (a phase of the forcing): on an orbit that strikes the
rail the state rings for a few milliseconds after each impact, and a state taken there moves thousands of
times faster with the frequency than the orbit itself does, so the section is put in the longest stretch of
the period without a switch (:func:`quiet_phase`) and moved when the switches drift towards it.

The residual is the mismatch of each segment's end with the next start (the last with the first) [m]; its
Jacobian has the segments' variational matrices (with the saltation matrices of every switching surface
crossed) on the diagonal and ``-I`` beside it, and ``dR/domega`` comes from the sensitivity equations. The
Floquet multipliers are the eigenvalues of the monodromy, the ordered product of the segments' variational
matrices. The orbit's offset and first harmonic are integrated as quadratures
along the orbit (to the integrator's accuracy); the higher harmonics come from dense samples (FFT).
"""

from __future__ import annotations

import math

import numpy as np

from ..continuation import Scaling, Settings
from ..hb.basis import evaluate_series, evaluate_series_derivative, fourier_coefficients
from ..hb.stability import multipliers_of
from .flow import Flow
from .model import OrbitModel
from .results import PeriodicSolution
from .validity import assess

RTOL = 1e-9  # the integrator's relative tolerance (the offset and first harmonic to ~1e-9 of their size)
SETTINGS = {"rtol": 1e-7, "xtol": 1e-8}  # Newton: scaled residual and step (the integration's noise is ~1e-8)
SERIES_SAMPLES = {True: 256, False: 2048}  # dense samples per period for the Fourier series (smooth, switching)
WARM_UP_PERIODS = 60  # at most, when Newton from a guess fails: integrate towards the (stable) orbit first


class Shooting:
    """Shooting over ``segments`` parts of the period on ``model``."""

    name = "shooting"
    integrates = True  # (see maglev.periodic.methods.Method)

    def __init__(self, model: OrbitModel, segments: int = 1, rtol: float = RTOL, tau0: float = 0.0,
                 reported_harmonics: int | None = None):
        if int(segments) != segments or not 1 <= segments <= 64:
            raise ValueError("segments must be a whole number in 1..64")
        self.model = model
        self.segments = int(segments)
        self.flow = Flow(model.system, model.dof_scale, rtol)
        self.n = model.n
        self.tau0 = float(tau0)  # the section: the phase tau = omega t where the period starts
        self.last_events = 0  # switching-surface crossings over the period of the last evaluation
        self.last_event_taus = np.zeros(0)  # their phases
        self._last = None  # (u, omega, mu, samples, quadratures, end state, switch phases) of the last evaluation
        self.last_jacobian = None  # (dR/du, omega) of the last evaluation that computed it
        self.H = 0  # harmonics of the series a solution carries (set by :meth:`solution`)
        self.reported_harmonics = reported_harmonics  # how many of them its JSON and CSV write (None: all)

    @staticmethod
    def compiled_corrector(lam_kind: int, omega_ref: float):
        """None: shooting's continuation runs the Python corrector (its residual is an integration)."""
        return None

    @property
    def size(self) -> int:
        return 2 * self.n * self.segments

    def scaling(self, dof_scale: np.ndarray | None = None, residual: float | None = None) -> Scaling:
        """Positions and ``q'/omega`` of every DOF scaled by its ``dof_scale`` [m] (residual alike)."""
        ds = self.model.dof_scale if dof_scale is None else dof_scale
        s = np.tile(np.concatenate([ds, ds]), self.segments)
        return Scaling(s, s)

    @staticmethod
    def settings(**kw) -> Settings:
        return Settings(**{**SETTINGS, **kw})

    def taus(self) -> np.ndarray:
        return self.tau0 + 2 * math.pi * np.arange(self.segments + 1) / self.segments

    def section_margin(self) -> float:
        """How close [fraction of the period] the last evaluation's switches came to the section."""
        if not self.last_event_taus.size:
            return 0.5
        d = np.mod(self.last_event_taus - self.tau0, 2 * math.pi)
        return float(np.min(np.minimum(d, 2 * math.pi - d)) / (2 * math.pi))

    # --- the residual --------------------------------------------------------------------------------
    def evaluate(self, u: np.ndarray, omega: float, mu: float = 1.0, jacobian: bool = True):
        """``R`` [m] (and ``dR/du``, ``dR/domega``) with the forcing scaled by ``mu``; NaN if a run fails."""
        n2, m = 2 * self.n, self.segments
        U = u.reshape(m, n2)
        R = np.empty(m * n2)
        J = np.zeros((m * n2, m * n2)) if jacobian else None
        Jw = np.empty(m * n2) if jacobian else None
        taus = self.taus()
        grid = self._grid()
        runs = []
        for k in range(m):
            y0 = self._state(U[k], omega)
            inside = grid[(grid >= taus[k]) & (grid < taus[k + 1])]
            r = self.flow.run(y0, omega, taus[k], taus[k + 1], mu=mu, variational=jacobian, grid=inside,
                              quadrature=True)
            runs.append(r)
            rows = slice(k * n2, (k + 1) * n2)
            if not r.ok:
                R[:] = np.nan
                self._last = None
                return (R, np.full_like(J, np.nan), np.full_like(Jw, np.nan)) if jacobian else R
            R[rows] = self._unknown(r.y, omega) - U[(k + 1) % m]
            if jacobian:
                self._jacobian_rows(J, Jw, k, r, U[k], omega)
        self._remember(u, omega, mu, runs)
        if jacobian:
            self.last_jacobian = (J, omega)
        return (R, J, Jw) if jacobian else R

    def largest_multiplier(self) -> float:
        """``max |mu|`` of the Floquet multipliers at the last evaluation with a Jacobian (inf if none)."""
        if self.last_jacobian is None:
            return math.inf
        J, omega = self.last_jacobian
        if not np.all(np.isfinite(J)):
            return math.inf
        return float(np.max(np.abs(np.linalg.eigvals(self._monodromy(J, omega)))))

    def _grid(self) -> np.ndarray:
        N = SERIES_SAMPLES[self.model.smooth]
        return self.tau0 + 2 * math.pi * np.arange(N) / N

    def _remember(self, u: np.ndarray, omega: float, mu: float, runs: list) -> None:
        """Keep what the last evaluation saw of the orbit (its samples and quadratures serve :meth:`solution`)."""
        self.last_events = sum(r.events for r in runs)
        self.last_event_taus = np.concatenate([r.event_taus for r in runs])
        samples = np.concatenate([r.samples for r in runs if r.samples is not None])
        self._last = (u.copy(), omega, mu, samples, sum(r.quad for r in runs), runs[-1].y, self.last_event_taus)

    def _jacobian_rows(self, J, Jw, k: int, r, uk: np.ndarray, omega: float) -> None:
        n, n2, m = self.n, 2 * self.n, self.segments
        rows = slice(k * n2, (k + 1) * n2)
        Phi = r.Phi.copy()
        Phi[:, n:] *= omega  # D: u -> y, d/du = Phi D
        Phi[n:, :] /= omega  # D^-1: y -> u
        J[rows, k * n2:(k + 1) * n2] += Phi
        nxt = ((k + 1) % m) * n2
        J[rows, nxt:nxt + n2] -= np.eye(n2)
        dy = r.Phi[:, n:] @ uk[n:] + r.z  # d y_end / domega at fixed u (through y0 = D u and the flow)
        Jw[rows] = np.concatenate([dy[:n], dy[n:] / omega - r.y[n:] / omega**2])

    def forcing_derivative(self, u: np.ndarray, omega: float, mu: float) -> np.ndarray:
        """``dR/dmu`` by a central difference (the homotopy in the forcing amplitude only)."""
        h = 1e-6
        Rp = self.evaluate(u, omega, mu + h, jacobian=False)
        Rm = self.evaluate(u, omega, mu - h, jacobian=False)
        return (Rp - Rm) / (2 * h)

    @staticmethod
    def _state(uk: np.ndarray, omega: float) -> np.ndarray:
        n = uk.size // 2
        return np.concatenate([uk[:n], omega * uk[n:]])

    @staticmethod
    def _unknown(y: np.ndarray, omega: float) -> np.ndarray:
        n = y.size // 2
        return np.concatenate([y[:n], y[n:] / omega])

    # --- unknowns from and to orbits -----------------------------------------------------------------
    def guess(self, omega: float) -> np.ndarray:
        """The linear part's steady response at the segments' starts."""
        sysm = self.model.system
        Z = sysm.K + 1j * omega * sysm.C - omega * omega * sysm.M
        X = np.linalg.solve(Z, sysm.f_cos - 1j * sysm.f_sin)  # q(t) = Re(X exp(i w t))
        e = np.exp(1j * self.taus()[:-1])[:, None]
        return np.concatenate([np.real(X * e), np.real(1j * X * e)], axis=1).reshape(-1)

    def unknowns(self, sol: PeriodicSolution) -> np.ndarray:
        """The unknowns of any orbit ``sol`` (either method) at its frequency: from the series of a
        harmonic-balance orbit, by integrating a shooting orbit from its state at ``t = 0``."""
        w = sol.omega
        if sol.state0 is None:
            t = self.taus()[:-1] / w
            q = evaluate_series(sol.a0, sol.cos, sol.sin, w, t)
            v = evaluate_series_derivative(sol.cos, sol.sin, w, t) / w
            return np.concatenate([q.T, v.T], axis=1).reshape(-1)
        y = np.asarray(sol.state0, dtype=float)
        out, tau = [], 0.0
        for t_k in self.taus()[:-1]:
            if t_k > tau:
                r = self.flow.run(y, w, tau, t_k, variational=False)
                y, tau = (r.y, t_k) if r.ok else (y, tau)
            out.append(self._unknown(y, w))
        return np.concatenate(out)

    def warm_up(self, u: np.ndarray, omega: float, periods: int = WARM_UP_PERIODS) -> np.ndarray | None:
        """Integrate from ``u``'s first state towards an attracting orbit (until it repeats to 1e-6 of the
        scale, at most ``periods`` periods); the unknowns there, or None if the run failed."""
        y = self._state(u[:2 * self.n], omega)
        ds = np.concatenate([self.model.dof_scale, omega * self.model.dof_scale])
        t0 = self.tau0
        for _ in range(periods):
            r = self.flow.run(y, omega, t0, t0 + 2 * math.pi, variational=False)
            if not r.ok:
                return None
            done = np.max(np.abs(r.y - y) / ds) < 1e-6
            y = r.y
            if done:
                break
        taus = self.taus()
        out = [self._unknown(y, omega)]
        for k in range(1, self.segments):
            r = self.flow.run(y, omega, taus[k - 1], taus[k], variational=False)
            if not r.ok:
                return None
            y = r.y
            out.append(self._unknown(y, omega))
        return np.concatenate(out)

    def peak_gap(self, u: np.ndarray, omega: float) -> float | None:
        """Not known without an integration (the flow itself stops where the gap closes)."""
        return None

    def current_reverses(self, u: np.ndarray, omega: float) -> bool:
        return False

    def switches(self, u: np.ndarray, omega: float) -> bool:
        """Whether the orbit through ``u`` at ``omega`` crosses a switching surface: the event count of the last
        evaluation when that was of ``(u, omega)`` at the full forcing, else of an evaluation made here."""
        if not self._evaluated_at(u, omega):
            self.evaluate(np.asarray(u, dtype=float), omega, jacobian=False)
        return self.last_events > 0

    def _evaluated_at(self, u: np.ndarray, omega: float) -> bool:
        seen = self._last
        return seen is not None and seen[1] == omega and seen[2] == 1.0 and np.array_equal(seen[0], u)

    # --- the result -----------------------------------------------------------------------------------
    def solution(self, u: np.ndarray, omega: float, *, stability: bool = True, converged: bool = True,
                 message: str = "", jacobian: np.ndarray | None = None) -> PeriodicSolution:
        """The periodic orbit through ``u`` at ``omega``: series, validity, residual [m] and stability
        (from ``jacobian``, the physical ``dR/du`` at ``u``, when given)."""
        model, n = self.model, self.n
        N = SERIES_SAMPLES[model.smooth]
        y_s = self._state(u[:2 * n], omega)  # at the section tau0
        t0 = self.tau0
        seen = self._last
        want_phi = stability and converged and jacobian is None
        if want_phi or not self._evaluated_at(u, omega):
            r = self.flow.run(y_s, omega, t0, t0 + 2 * math.pi, variational=want_phi, grid=self._grid(),
                              quadrature=True)
            if not r.ok:
                converged, message = False, f"the period's integration failed: {r.message}"
            seen = (u, omega, 1.0, r.samples, r.quad, r.y, r.event_taus)
        samples, quad, y_end, phases = seen[3:]
        q, v = samples[:, :n].T, samples[:, n:].T
        a0, cos, sin = _rotate(*fourier_coefficients(q, N // 2 - 1), t0)
        qd = quad / math.pi  # int q dtau / pi, int q cos dtau / pi, int q sin dtau / pi
        a0, cos[:, 0], sin[:, 0] = 0.5 * qd[0], qd[1], qd[2]
        self.H = cos.shape[1]
        exps, mult, stable = np.zeros(0, complex), np.zeros(0, complex), None
        if stability and converged:
            Phi = r.Phi if jacobian is None else self._monodromy(jacobian, omega)
            fr = multipliers_of(Phi, 2 * math.pi / omega)
            exps, mult, stable = fr.exponents, fr.multipliers, fr.stable
        residual = float(np.max(np.abs(y_end[:n] - y_s[:n]))) if converged else math.inf
        y0 = y_s if t0 == 0.0 else self.flow.run(y_s, omega, t0, 2 * math.pi, variational=False).y  # at t = 0
        return PeriodicSolution(
            f=omega / (2 * math.pi), omega=omega, harmonics=self.H, force=model.force, a0=a0, cos=cos, sin=sin,
            stable=stable, multipliers=mult, validity=assess(model, q, v), residual=residual,
            converged=converged, message=message or ("converged" if converged else "not converged"),
            params=model.params, exponents=exps, dofs=model.dofs, method=self.name, state0=y0, model=model,
            switch_phases=np.mod(phases, 2 * math.pi), reported_harmonics=self.reported_harmonics)

    def anchor(self, sol: PeriodicSolution | None = None) -> float:
        """Put the section in the longest stretch of ``sol``'s period without a switch (``tau0 = 0`` for an
        orbit that does not switch, or when no orbit is given); returns the new ``tau0``."""
        self.tau0 = quiet_phase(switch_phases(self.model, sol)) if sol is not None else 0.0
        return self.tau0

    def jacobian_from_monodromy(self, monodromy: np.ndarray, omega: float) -> np.ndarray | None:
        """``dR/du`` [m/m] from a monodromy matrix of the state ``(q, q')`` that starts at ``t = 0`` (e.g. a
        harmonic-balance orbit's, for the chord method); ``None`` where it does not apply (multiple
        shooting, or a section away from ``t = 0``)."""
        if self.segments != 1 or self.tau0 != 0.0:
            return None
        n = self.n
        J = np.array(monodromy, dtype=float)  # D^-1 M D with y = D u, D = diag(I, omega I)
        J[:, n:] *= omega
        J[n:, :] /= omega
        return J - np.eye(2 * n)

    def _monodromy(self, jacobian: np.ndarray, omega: float) -> np.ndarray:
        """The monodromy matrix in the state ``(q, q')`` from the segments' blocks of ``jacobian``."""
        n, n2 = self.n, 2 * self.n
        M = np.eye(n2)
        for k in range(self.segments):
            B = jacobian[k * n2:(k + 1) * n2, k * n2:(k + 1) * n2].copy()
            if self.segments == 1:
                B += np.eye(n2)
            B[n:, :] *= omega  # back to the state: D B D^-1
            B[:, n:] /= omega
            M = B @ M
        return M


def _rotate(a0: np.ndarray, cos: np.ndarray, sin: np.ndarray, t0: float):
    """Coefficients of a series in ``theta = tau - t0`` rewritten in ``tau``."""
    if t0 == 0.0:
        return a0, cos, sin
    k = np.arange(1, cos.shape[-1] + 1) * t0
    c, s = np.cos(k), np.sin(k)
    return a0, cos * c - sin * s, cos * s + sin * c


def quiet_phase(phases: np.ndarray) -> float:
    """The middle of the longest stretch of the period ``[0, 2 pi)`` between the ``phases`` (0 if none)."""
    p = np.sort(np.mod(np.asarray(phases, dtype=float), 2 * math.pi))
    if p.size == 0:
        return 0.0
    gaps = np.diff(np.concatenate([p, [p[0] + 2 * math.pi]]))
    k = int(np.argmax(gaps))
    return float(np.mod(p[k] + 0.5 * gaps[k], 2 * math.pi))


def switch_phases(model: OrbitModel, sol: PeriodicSolution, n: int = 1024) -> np.ndarray:
    """The phases ``tau`` where the orbit ``sol`` crosses one of its force's switching surfaces (from
    ``n`` samples of its series)."""
    from .flow import state_surfaces

    if sol.switch_phases is not None:
        return sol.switch_phases
    SA, h0, _ = state_surfaces(model.law)  # every law's surfaces in the state (q, q')
    if not h0.size:
        return np.zeros(0)
    tau = 2 * math.pi * np.arange(n) / n
    t = tau / sol.omega
    h = SA @ np.concatenate([sol.displacement(t), sol.velocity(t)]) + h0[:, None]
    change = np.any(np.sign(h) != np.sign(np.roll(h, -1, axis=1)), axis=0)
    return tau[change]
