"""The description of a forced mechanical system, as models provide it and methods solve it.

``M q'' + C q' + K q + B g(W q, W q') = f_cos cos(wt) + f_sin sin(wt)``

The nonlinearity reads ``m`` inputs ``u = W q`` (and their rates
``u' = W q'``) and returns ``r`` forces that enter the equations through the
direction matrix ``B`` (``n x r``). The default, ``W = e_j^T`` and
``B = e_j``, is one scalar force ``g(q_j, q_j')`` on DOF ``j = nl_dof`` (the
magnet gap of the lift model, the Duffing oscillator). A force on a
*difference* of DOFs (the air gap ``s = z_e - z_g`` between a magnet and an
elastic beam) is ``W = B^T = e_e - e_g``; a force that depends on a current
``i = -K x`` from full-state feedback reads the DOFs the gain uses.

A model (lift suspension, Duffing oscillator, the coupled vehicle-guideway
model) builds a :class:`ForcedSystem`; the methods (harmonic balance in
:mod:`maglev.hb`, time integration in :mod:`maglev.timeint`, Floquet
stability) take it as input. Nothing here imports a method.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..kernels.magnet import KIND_BOUNDED, KIND_CUBIC, KIND_LINEAR, KIND_TAYLOR3, law_samples
from ..kernels.switch import pick

# g(x, v) -> (g, dg/dx, dg/dv). Scalar form (inputs/directions None): each an array like x (dg/dv may be
# None: no velocity dependence). Vector form: x, v of shape (m, N) -> forces (r, N) and the partial
# derivatives (r, m, N) (dg/dv may be None).
NonlinearForce = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class GapLaw:
    """A nonlinearity written as one force law on a gap: the model's description for every method.

    The force ``b g(s, sd, i)`` acts along ``b`` (``n``), with the gap change ``s = b.q``, its rate
    ``sd = b.q'`` and the current deviation ``i = cq.q + cv.q'`` (the controller: PD has
    ``cq = kp b``, ``cv = kd b``; full-state feedback any rows). ``kind`` and ``prm`` name the compiled
    law (:mod:`maglev.kernels.magnet`), the one definition harmonic balance, time integration and
    shooting evaluate.
    """

    kind: int
    prm: np.ndarray
    b: np.ndarray
    cq: np.ndarray
    cv: np.ndarray

    @property
    def degree(self) -> int | None:
        return {KIND_LINEAR: 1, KIND_TAYLOR3: 3, KIND_CUBIC: 3}.get(self.kind)

    @property
    def smooth(self) -> bool:
        return self.kind != KIND_BOUNDED

    def pd_gains(self) -> tuple[float, float] | None:
        """``(kp, kd)`` if the current follows the gap (``cq = kp b``, ``cv = kd b``), else None."""
        k = float(self.b @ self.b)
        if k == 0.0:
            return None
        kp, kd = float(self.cq @ self.b) / k, float(self.cv @ self.b) / k
        if np.allclose(self.cq, kp * self.b, rtol=0, atol=0) and np.allclose(self.cv, kd * self.b, rtol=0, atol=0):
            return kp, kd
        return None

    def dof(self) -> int | None:
        """The one DOF ``j`` if ``b``, ``cq`` and ``cv`` all lie along ``e_j`` (the scalar fast path), else None."""
        nz = np.flatnonzero(self.b)
        if nz.size != 1 or self.b[nz[0]] != 1.0:
            return None
        j = int(nz[0])
        for row in (self.cq, self.cv):
            if np.any(np.delete(row, j) != 0.0):
                return None
        return j

    def evaluate(self, s: np.ndarray, sd: np.ndarray, i: np.ndarray):
        """``(g, g_s, g_sd, g_i)`` on 1-D sample arrays."""
        f64 = np.float64
        return pick(law_samples)(self.kind, self.prm, np.ascontiguousarray(s, f64), np.ascontiguousarray(sd, f64),
                           np.ascontiguousarray(i, f64))

    def scalar_force(self) -> NonlinearForce:
        """``g(x, x')`` on the law's one DOF (see :meth:`dof`): the chain rule through ``i = kp x + kd x'``."""
        j = self.dof()
        kp, kd = float(self.cq[j]), float(self.cv[j])

        def g(x, v):
            x = np.asarray(x, dtype=float)
            shape = x.shape
            x = x.reshape(-1)
            v = np.broadcast_to(np.asarray(v, dtype=float), shape).reshape(-1)
            G, gs, gsd, gi = self.evaluate(x, v, kp * x + kd * v)
            return (G.reshape(shape), (gs + kp * gi).reshape(shape), (gsd + kd * gi).reshape(shape))

        return g

    def vector_force(self) -> tuple[NonlinearForce, np.ndarray]:
        """``(g, W)`` in the vector form, one force along ``b``: one input ``u = b.q`` when the current follows
        the gap (PD), else the inputs ``u = W q`` with ``W = [b; cq; cv]`` (``i = u_2 + u_3'``)."""
        pd = self.pd_gains()
        if pd is not None:
            kp, kd = pd

            def g1(x, v):
                G, gs, gsd, gi = self.evaluate(x[0], v[0], kp * x[0] + kd * v[0])
                return G[None], (gs + kp * gi)[None, None], (gsd + kd * gi)[None, None]

            return g1, self.b[None, :]
        W = np.stack([self.b, self.cq, self.cv])

        def g(x, v):
            N = x.shape[1]
            G, gs, gsd, gi = self.evaluate(x[0], v[0], x[1] + v[2])
            z = np.zeros(N)
            return G[None], np.stack([gs, gi, z])[None], np.stack([gsd, z, gi])[None]

        return g, W


@dataclass(frozen=True)
class GapLaws:
    """Several gap force laws in one system (a car with several magnets, each on its own gap and current):
    ``sum_l b_l g_l(s_l, sd_l, i_l)``. ``b``, ``cq``, ``cv`` are the laws' rows stacked ``(L, n)``, so that
    ``b @ q`` gives every law's gap change; ``kinds`` ``(L,)`` and ``prms`` ``(L, N_PRM)`` the compiled laws.
    The methods take it where they take a :class:`GapLaw` (harmonic balance's compiled residual, shooting)."""

    laws: tuple[GapLaw, ...]

    def __post_init__(self) -> None:
        if not self.laws:
            raise ValueError("GapLaws needs at least one law")
        n = {law.b.size for law in self.laws}
        if len(n) != 1:
            raise ValueError("every law of a GapLaws must act on the same DOFs")

    def __len__(self) -> int:
        return len(self.laws)

    @property
    def kinds(self) -> np.ndarray:
        return np.array([law.kind for law in self.laws], dtype=np.int64)

    @property
    def prms(self) -> np.ndarray:
        return np.ascontiguousarray(np.stack([law.prm for law in self.laws]), dtype=float)

    @property
    def b(self) -> np.ndarray:
        return np.stack([law.b for law in self.laws])

    @property
    def cq(self) -> np.ndarray:
        return np.stack([law.cq for law in self.laws])

    @property
    def cv(self) -> np.ndarray:
        return np.stack([law.cv for law in self.laws])

    @property
    def degree(self) -> int | None:
        degrees = [law.degree for law in self.laws]
        return None if any(d is None for d in degrees) else max(degrees)

    @property
    def smooth(self) -> bool:
        return all(law.smooth for law in self.laws)

    @property
    def linear(self) -> bool:
        return all(law.kind == KIND_LINEAR for law in self.laws)

    def vector_force(self) -> tuple[NonlinearForce, np.ndarray, np.ndarray]:
        """``(g, W, B)`` in the vector form: inputs ``W = [b_l; cq_l; cv_l]`` of every law (``3L x n``), one force
        per law along ``B = [b_1 .. b_L]`` (``n x L``); the current ``i_l = u_{3l+1} + u_{3l+2}'``."""
        laws = self.laws
        L = len(laws)
        W = np.concatenate([np.stack([law.b, law.cq, law.cv]) for law in laws])

        def g(x, v):
            N = x.shape[1]
            G, Fx, Fv = np.zeros((L, N)), np.zeros((L, 3 * L, N)), np.zeros((L, 3 * L, N))
            for k, law in enumerate(laws):
                r = 3 * k
                G[k], gs, gsd, gi = law.evaluate(x[r], v[r], x[r + 1] + v[r + 2])
                Fx[k, r], Fx[k, r + 1] = gs, gi
                Fv[k, r], Fv[k, r + 2] = gsd, gi
            return G, Fx, Fv

        return g, W, self.b.T.copy()


@dataclass
class ForcedSystem:
    """``M q'' + C q' + K q + B g(W q, W q') = f_cos cos(wt) + f_sin sin(wt)``.

    ``degree`` is the polynomial degree of ``g`` (sets the alias-free sample
    count) or ``None`` for a non-polynomial force (a generous count is used).
    ``g = None`` means the system is linear. ``inputs`` (``W``, ``m x n``) and
    ``directions`` (``B``, ``n x r``) left ``None`` mean the scalar force on
    ``nl_dof``, called with 1-D sample arrays; set either and ``g`` is called
    in the vector form (see :data:`NonlinearForce`).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    f_cos: np.ndarray
    f_sin: np.ndarray
    nl_dof: int = 0
    g: NonlinearForce | None = None
    degree: int | None = None
    dof_names: tuple[str, ...] = field(default_factory=tuple)
    inputs: np.ndarray | None = None
    directions: np.ndarray | None = None
    law: GapLaw | None = None  #: the force as a compiled law (sets ``g``, ``degree``, ``inputs``, ``directions``)
    laws: GapLaws | None = None  #: several compiled laws (each on its own gap), instead of ``law``

    def __post_init__(self) -> None:
        if self.law is not None:
            self._adopt_law(self.law)
        elif self.laws is not None:
            self._adopt_laws(self.laws)
        if self.inputs is None and self.directions is None:
            return
        n = self.n
        e = np.zeros((1, n))
        e[0, self.nl_dof] = 1.0
        W = e if self.inputs is None else np.atleast_2d(np.asarray(self.inputs, dtype=float))
        B = e.T if self.directions is None else np.asarray(self.directions, dtype=float).reshape(n, -1)
        if W.shape[1] != n:
            raise ValueError(f"inputs must have {n} columns (one per DOF), not {W.shape[1]}")
        self.inputs, self.directions = W, B

    def _adopt_law(self, law: GapLaw) -> None:
        self.degree = law.degree
        if law.kind == KIND_LINEAR:
            self.g = None
            if law.dof() is not None:
                self.nl_dof = law.dof()
            else:
                self.inputs, self.directions = law.b[None, :], law.b[:, None]
            return
        j = law.dof()
        if j is not None:  # the scalar fast path: Study A's magnet, a rigid guideway under PD, Duffing
            self.nl_dof, self.g = j, law.scalar_force()
            return
        self.g, W = law.vector_force()
        self.inputs, self.directions = W, law.b[:, None]

    def _adopt_laws(self, laws: GapLaws) -> None:
        self.degree = laws.degree
        g, self.inputs, self.directions = laws.vector_force()
        self.g = None if laws.linear else g

    @property
    def n(self) -> int:
        return self.M.shape[0]

    @property
    def scalar(self) -> bool:
        """True for the one scalar force on ``nl_dof`` (``inputs``/``directions`` not set)."""
        return self.inputs is None

    def input_matrix(self) -> np.ndarray:
        """``W`` (``m x n``): ``e_j^T`` for the scalar force."""
        if self.inputs is not None:
            return self.inputs
        e = np.zeros((1, self.n))
        e[0, self.nl_dof] = 1.0
        return e

    def direction_matrix(self) -> np.ndarray:
        """``B`` (``n x r``): ``e_j`` for the scalar force."""
        if self.directions is not None:
            return self.directions
        return self.input_matrix().T.copy()

    def force_jacobians(self, x: np.ndarray, v: np.ndarray):
        """``(F (r, N), dF/dx (r, m, N), dF/dv (r, m, N) or None)`` in the vector form, for either form."""
        if self.scalar:
            g, gx, gv = self.g(x[0], v[0])
            return g[None], gx[None, None], None if gv is None else gv[None, None]
        return self.g(x, v)

    def first_order(self) -> np.ndarray:
        """The linear part as a first-order state matrix ``[[0, I], [-M^-1 K, -M^-1 C]]`` (state ``(q, q')``)."""
        return companion_matrix(self.M, self.C, self.K)


def companion_matrix(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """``[[0, I], [-M^-1 K, -M^-1 C]]``: the one place the companion state matrix is built."""
    n = M.shape[0]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(M, K)
    A[n:, n:] = -np.linalg.solve(M, C)
    return A
