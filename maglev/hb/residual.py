"""Harmonic-balance residual of a forced second-order system, with analytic Jacobian.

The system is ``M q'' + C q' + K q + B g(W q, W q') = f_c cos(wt) + f_s sin(wt)``
(:class:`~maglev.models.system.ForcedSystem`): linear matrices plus a
nonlinear force ``g`` of ``m`` inputs ``u = W q`` entering through the
directions ``B``. The common case is one scalar force on DOF ``j``
(``W = B^T = e_j``: the lift model's magnet gap, the Duffing oscillator),
which has its own fast path; the vector form serves a force on a difference
of DOFs or one that depends on a state-feedback current. Unknowns are the
Fourier coefficients of every DOF, stacked DOF by DOF (``n·(2H+1)``), and
``omega``.

The linear part is exact in coefficient space::

    L(w) = kron(K, I) + w kron(C, D) + w^2 kron(M, D^2)

and ``g`` is evaluated by AFT (sample, evaluate, project), which also gives
the Jacobian ``P diag(g_x) E + w P diag(g_v) E D`` and the derivative with
respect to ``omega`` ``P (g_v · x_tau)``; in the vector form the blocks are
combined by the chain rule, ``sum_{r,p} (B_r W_p^T) ⊗ (P diag(dF_r/du_p) E + ...)``.
The residual is in force units.

A system whose force is a compiled gap law (``system.law``: every model of the
studies; or several, ``system.laws``: the whole car's magnets, :func:`maglev.kernels.aft.laws_residual`)
is evaluated by one compiled call (:func:`maglev.kernels.aft.gap_residual`,
the same arithmetic as the numpy path here, which serves a force given as a
Python function).
"""

from __future__ import annotations

import numpy as np

from ..kernels.aft import gap_residual, laws_residual
from ..kernels.switch import compiled
from ..models.system import ForcedSystem, NonlinearForce  # noqa: F401  (the model description the residual solves)
from .basis import HarmonicBasis, alias_free_samples, generous_samples


class HBResidual:
    """Residual ``R(a, w)`` of :class:`ForcedSystem` with ``H`` harmonics and its Jacobians."""

    def __init__(self, system: ForcedSystem, harmonics: int, n_samples: int | None = None):
        self.system = system
        H = int(harmonics)
        if H < 1:
            raise ValueError("harmonics must be >= 1")
        if n_samples is None:
            if system.g is None:
                n_samples = 2 * H + 1
            elif system.degree is not None:
                n_samples = alias_free_samples(H, system.degree)
            else:
                n_samples = generous_samples(H)
        self.basis = HarmonicBasis(H, n_samples)
        self.H = H
        n = system.n
        self.n = n
        m = self.basis.size
        self.m = m
        D = self.basis.D
        eye = np.eye(m)
        self.LK = np.kron(system.K, eye)
        self.LC = np.kron(system.C, D)
        self.LM = np.kron(system.M, D @ D)
        F = np.zeros(n * m)
        F[1::m] = system.f_cos  # cos(1 tau) coefficient of each DOF
        F[H + 1 :: m] = system.f_sin
        self.F = F
        j = system.nl_dof
        self.sl = slice(j * m, (j + 1) * m)
        self.scalar = system.scalar
        self._W = system.input_matrix()
        self._B = system.direction_matrix()
        # stacked copies for evaluate(): L(w) = [1, w, w^2] . [LK, LC, LM] in one product, and
        # [LC a; LM a] in one; AFT samples [x; x_tau] = [E; ED] c and the nonlinear Jacobian block
        # [P diag(g_x), P diag(w g_v)] [E; ED] in one product each
        N = n * m
        self._L3 = np.stack([self.LK, self.LC, self.LM]).reshape(3, N * N)
        self._LCM = np.concatenate([self.LC, self.LM])
        b = self.basis
        self._EE = np.concatenate([b.E, b.ED])
        self._PP = np.concatenate([b.P, b.P], axis=1)
        law = system.law
        #: the compiled law's operands ``(kind, prm, b, cq, cv)``, C-contiguous (one compiled signature), or None
        self.law_operands = None if law is None else (int(law.kind), *(np.ascontiguousarray(x, dtype=float) for x in
                                                                        (law.prm, law.b, law.cq, law.cv)))
        self._kernel_ops = None if law is None else (
            self._L3.reshape(3, N, N), self.F, n, np.ascontiguousarray(b.E), np.ascontiguousarray(b.ED),
            np.ascontiguousarray(b.P), *self.law_operands)
        laws = system.laws
        #: several compiled laws (a car's magnets): the operands of :func:`maglev.kernels.aft.laws_residual`
        self._laws_ops = None if laws is None else (
            self._L3.reshape(3, N, N), self.F, n, np.ascontiguousarray(b.E), np.ascontiguousarray(b.ED),
            np.ascontiguousarray(b.P), laws.kinds, laws.prms, *(np.ascontiguousarray(x, dtype=float) for x in
                                                                (laws.b, laws.cq, laws.cv)))

    @property
    def size(self) -> int:
        return self.n * self.m

    def corrector(self, lam_map: int, ref: float, su, sr):
        """The continuation's compiled corrector for this residual (:mod:`maglev.kernels.corrector`), in the
        scaled unknowns ``y / su`` and residual ``R / sr``, the frequency ``omega`` from the continuation
        parameter by ``lam_map`` (``LOG``: ``ref exp(lam)``; ``LINEAR``: ``ref lam``); ``None`` for a force
        that is not a compiled gap law. Returns ``correct(u_pred, t, settings) -> (u, it, rn, J, Jl, tangent) |
        None`` with the contract of the Python corrector (``tangent``: the new unit tangent, or None)."""
        if self._kernel_ops is None or not compiled():  # the Python corrector of the continuation
            return None
        from ..kernels.corrector import gap_corrector

        N = self.size
        su = np.ascontiguousarray(np.broadcast_to(np.asarray(su, dtype=float), (N,)))
        inv = np.ascontiguousarray(1.0 / np.broadcast_to(np.asarray(sr, dtype=float), (N,)))
        ops = self._kernel_ops

        def correct(u_pred: np.ndarray, t: np.ndarray, s):
            ok, u, it, rn, J, Jl, tn = gap_corrector(np.ascontiguousarray(u_pred, dtype=float),
                                                 np.ascontiguousarray(t, dtype=float), su, inv, lam_map,
                                                 float(ref), float(s.rtol), float(s.xtol), int(s.max_iter), *ops)
            return (u, it, rn, J, Jl, tn if tn.size else None) if ok else None

        return correct

    def nonlinear_samples(self, a: np.ndarray, omega: float):
        """Samples ``x, x_tau, g, g_x, g_v`` of the nonlinear DOF (``None`` if linear; scalar form only)."""
        if self.system.g is None:
            return None
        if not self.scalar:
            raise ValueError("nonlinear_samples is for the scalar force; use nonlinear_blocks")
        c = a[self.sl]
        b = self.basis
        x = b.E @ c
        xt = b.ED @ c
        g, gx, gv = self.system.g(x, omega * xt)
        return x, xt, g, gx, gv

    def input_samples(self, a: np.ndarray):
        """Samples ``(x, x_tau)`` of the inputs ``u = W q`` over one period, each ``(m, N)`` (vector form)."""
        U = self._W @ a.reshape(self.n, self.m)
        b = self.basis
        return U @ b.E.T, U @ b.ED.T

    def nonlinear_blocks(self, a: np.ndarray, omega: float):
        """``(Kx, Cv)``: Galerkin matrices of ``dF/du`` and ``dF/du'`` mapped by ``B, W`` (``None`` if linear).

        ``Kx = sum B_r W_p^T ⊗ P diag(dF_r/du_p) E`` (and ``Cv`` with
        ``dF/du'``; ``None`` if the force does not depend on rates): the
        linearised force on a perturbation ``dq(tau)`` is ``Kx dq + Cv dq'``.
        """
        if self.system.g is None:
            return None
        x, xt = self.input_samples(a)
        _, Fx, Fv = self.system.force_jacobians(x, omega * xt)
        Kx = self._galerkin(Fx, None)
        Cv = None if Fv is None else self._galerkin(Fv, None)
        return Kx, Cv

    def _galerkin(self, Fx: np.ndarray, Fv: np.ndarray | None, omega: float = 0.0) -> np.ndarray:
        """``sum_{r,p} (B_r W_p^T) ⊗ (P diag(Fx_rp) E + w P diag(Fv_rp) E D)`` as an ``(n m, n m)`` matrix."""
        b = self.basis
        B, W = self._B, self._W
        n, m = self.n, self.m
        J = np.zeros((n, m, n, m))
        for r in range(B.shape[1]):
            for p in range(W.shape[0]):
                if Fv is None:
                    G = (b.P * Fx[r, p]) @ b.E
                else:  # [P diag(Fx), P diag(w Fv)] [E; ED] in one product, as the scalar path
                    G = (self._PP * np.concatenate([Fx[r, p], omega * Fv[r, p]])) @ self._EE
                BW = np.outer(B[:, r], W[p])
                for i, j in zip(*np.nonzero(BW), strict=True):  # the coupling matrix is sparse (a gap: 4 entries)
                    J[i, :, j, :] += BW[i, j] * G
        return J.reshape(n * m, n * m)

    def _evaluate_vector(self, a: np.ndarray, omega: float, R: np.ndarray, J: np.ndarray | None,
                         Jw: np.ndarray | None) -> None:
        """Add the vector-form nonlinear force (and its Jacobians) to ``R`` (``J``, ``Jw``) in place."""
        b = self.basis
        x, xt = self.input_samples(a)
        F, Fx, Fv = self.system.force_jacobians(x, omega * xt)
        R += (self._B @ (F @ b.P.T)).reshape(-1)
        if J is None:
            return
        J += self._galerkin(Fx, Fv, omega)
        if Fv is not None:
            Jw += (self._B @ (np.einsum("rpt,pt->rt", Fv, xt) @ b.P.T)).reshape(-1)

    def evaluate(self, a: np.ndarray, omega: float, jacobian: bool = True):
        """``R`` (and ``dR/da``, ``dR/dw`` if ``jacobian``) at coefficients ``a`` and ``omega``."""
        if self._kernel_ops is not None and compiled():
            R, J, Jw = gap_residual(np.ascontiguousarray(a, dtype=float), float(omega), *self._kernel_ops,
                                    bool(jacobian))
            return (R, J, Jw) if jacobian else R
        if self._laws_ops is not None and compiled():
            R, J, Jw = laws_residual(np.ascontiguousarray(a, dtype=float), float(omega), *self._laws_ops,
                                     bool(jacobian))
            return (R, J, Jw) if jacobian else R
        N = a.size
        L = (np.array((1.0, omega, omega * omega)) @ self._L3).reshape(N, N)
        R = L @ a
        R -= self.F
        if not self.scalar:
            if not jacobian:
                if self.system.g is not None:
                    self._evaluate_vector(a, omega, R, None, None)
                return R
            Y = self._LCM @ a
            Jw = Y[:N] + (2.0 * omega) * Y[N:]
            if self.system.g is not None:
                self._evaluate_vector(a, omega, R, L, Jw)
            return R, L, Jw
        if not jacobian:
            nl = self.nonlinear_samples(a, omega)
            if nl is not None:
                R[self.sl] += self.basis.P @ nl[2]
            return R
        J = L
        Y = self._LCM @ a
        Jw = Y[:N] + (2.0 * omega) * Y[N:]
        if self.system.g is not None:
            b = self.basis
            sl = self.sl
            Ns = b.N
            xx = self._EE @ a[sl]
            x, xt = xx[:Ns], xx[Ns:]
            g, gx, gv = self.system.g(x, omega * xt)
            R[sl] += b.P @ g
            # P diag(g_x) E (+ w P diag(g_v) E D): the sample weights go on P's columns (m x N)
            if gv is None:  # force independent of the velocity (e.g. Duffing)
                J[sl, sl] += (b.P * gx) @ b.E
            else:
                J[sl, sl] += (self._PP * np.concatenate([gx, omega * gv])) @ self._EE
                Jw[sl] += b.P @ (gv * xt)
        return R, J, Jw

    def linear_solution(self, omega: float) -> np.ndarray:
        """Coefficients of the linear system's steady state (``g`` ignored)."""
        L = self.LK + omega * self.LC + omega * omega * self.LM
        return np.linalg.solve(L, self.F)

    def unpack(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(a0 (n,), cos (n, H), sin (n, H))`` of a stacked coefficient vector."""
        A = a.reshape(self.n, self.m)
        return self.basis.split(A)

    def pack(self, a0, cos, sin) -> np.ndarray:
        A = np.concatenate([np.asarray(a0, float)[:, None], np.asarray(cos, float), np.asarray(sin, float)], axis=1)
        return A.reshape(-1)
