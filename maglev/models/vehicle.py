"""The whole car: a car body that bounces and pitches on several levitation modules, each carrying magnets.

Degrees of freedom, positive downward, from the statically loaded equilibrium (``x`` along the car,
positive forward from the body's centre of mass; the body's point at ``x`` moves ``z_b + x theta``)::

    m_b z_b''  + sum_i  [k_2 a_i + c_2 a_i']          = F(t)           a_i = z_b + x_i theta - z_f,i
    J theta''  + sum_i x_i [k_2 a_i + c_2 a_i']        = Q(t)
    m_2 z_f,i'' - k_2 a_i - c_2 a_i' + sum_j [k_f p_ij + c_f p_ij'] = 0    p_ij = z_f,i + u_ij th_i - z_e,ij
    J_2 th_i''  + sum_j u_ij [k_f p_ij + c_f p_ij'] = 0                   (two or more magnets: the frame pitches)
    m_e z_e,ij'' - k_f p_ij - c_f p_ij' + dF_ij = 0
    m_g z_g''  + c_g z_g' + k_g z_g - sum_ij phi_ij dF_ij = 0            (flexible guideway only)

``dF_ij`` is Study A's magnet force change (any of its force models) on the magnet's own gap change
``s_ij = z_e,ij - phi_ij z_g`` and its own current deviation (PD or Study C's state feedback, read at the
magnet; ``u_ij`` is its offset from the module's centre, where the secondary suspension acts). Every
magnet is a copy of Study A's levitation point: the body, frame and secondary suspension of a module
with ``M`` magnets are ``M`` of Study A's 1/8-car shares (``m_2 = M m_f``, ``k_2 = M k_s``,
``c_2 = M c_s``; the body ``m_b = N M m_c``), so the default car (4 modules of 2 magnets) is Study A's
car whole. The body's pitch inertia is ``J = m_b r^2`` with the radius of gyration ``r``, a frame's
``J_2 = m_2 r_2^2``.

The flexible guideway is Study C's: the first bending mode of the span the car stands on, centred on it
(``z_g`` is the midspan deflection, modal mass ``m_g = 1/phi_a^2``); a magnet at ``x`` sees
``phi = cos(pi x / span)`` of it. With one module of one magnet this is Study C's model exactly, and on
the rigid guideway Study A's.

Static loads: the gaps are held at ``delta0``, so the body's weight less the steady lift (split between
the front and rear halves, acting at ``x = +-L/4``) goes to the modules as to a rigid beam on equal
springs, and each module's share (with its frame's weight) to its magnets equally. Each magnet's
equilibrium current follows its own load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import ParameterError, UnstableEquilibriumError
from ..parameters import param
from .coupled import CoupledParams
from .lift import magnet_force as _lift_magnet_force
from .magnet_force import MagnetForce, MagnetSet, check_force_model
from .system import ForcedSystem, GapLaws, companion_matrix

KINDS = ("bounce", "pitch", "module", "magnet", "guideway")


@dataclass(frozen=True)
class VehicleParams(CoupledParams):
    """Study C's levitation point (every :class:`CoupledParams` field, per magnet) arranged as a whole car."""

    modules: float = param(4.0, "-", "assumed",
                           "levitation modules along the car body; 4 modules of 2 magnets carry 8 of Study A's "
                           "1/8-car shares, so the default car is Study A's car whole", minimum=0.0, maximum=40.0)
    magnets_per_module: float = param(2.0, "-", "assumed", "magnets per module (each with its own gap loop)",
                                      minimum=1.0, maximum=20.0)
    body_length: float = param(24.8, "m", "assumed",
                               "car body length: a high-speed EMS middle section is about 25 m long",
                               minimum=0.0, exclusive_minimum=True)
    module_spacing: float = param(6.0, "m", "assumed",
                                  "between neighbouring module centres: 4 modules then span 18 m of the 24.8 m body, "
                                  "evenly placed under it", minimum=0.0)
    magnet_spacing: float = param(1.6, "m", "assumed", "between neighbouring magnet centres within a module",
                                  minimum=0.0)
    magnet_length: float = param(1.4, "m", "assumed", "length of one magnet along the rail (magnets closer than "
                                 "this overlap)", minimum=0.0, exclusive_minimum=True)
    body_gyration: float = param(7.16, "m", "assumed",
                                 "pitch radius of gyration of the car body: L/sqrt(12), a body with its mass spread "
                                 "evenly over its length (J = m L^2 / 12)", minimum=0.0, exclusive_minimum=True)
    module_gyration: float = param(0.92, "m", "assumed",
                                   "pitch radius of gyration of a module's frame (two or more magnets): a uniform "
                                   "frame 3.2 m long (two magnets 1.6 m apart), L/sqrt(12); a frame that could not "
                                   "pitch would carry its magnets' share of a bending span statically indeterminate",
                                   minimum=0.0, exclusive_minimum=True)
    lift_front: float = param(0.5, "-", "assumed",
                              "share of the aerodynamic lift on the front half of the body (0.5: no pitch moment); "
                              "the halves' lift acts at x = +-L/4", minimum=0.0, maximum=1.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("modules", "magnets_per_module"):
            v = getattr(self, name)
            if v != int(v):
                raise ParameterError(f"{name} must be a whole number, not {v:g}")
        if self.modules < 1:
            raise ParameterError("the car needs at least one levitation module (modules = 0)")
        if self.body_gyration > 0.5 * self.body_length:
            raise ParameterError(
                f"body_gyration = {self.body_gyration:g} m exceeds half the body length ({0.5 * self.body_length:g} m):"
                " no mass distribution within the body has that pitch inertia")
        lay = Layout.of(self)
        lay.check(self)
        for k, F0 in enumerate(static_loads(self, lay)):
            if F0 <= 0:
                raise ParameterError(f"magnet {lay.label(k)} carries no load ({F0:.4g} N): the lift exceeds its share")
            d = self.derived_at(F0)
            if self.i_max <= d.I0:
                raise ParameterError(f"i_max = {self.i_max:g} A must exceed magnet {lay.label(k)}'s equilibrium "
                                     f"current I0 = {d.I0:.4g} A")

    def derived_at(self, F0: float):
        from .lift import LiftDerived

        return LiftDerived.of(self, F0)

    @property
    def n_modules(self) -> int:
        return int(self.modules)

    @property
    def n_per_module(self) -> int:
        return int(self.magnets_per_module)

    @property
    def body_mass(self) -> float:
        return self.n_modules * self.n_per_module * self.m_c

    @property
    def body_inertia(self) -> float:
        return self.body_mass * self.body_gyration**2

    @cached_property
    def layout(self) -> Layout:
        return Layout.of(self)


@dataclass(frozen=True)
class Layout:
    """Where the modules and magnets sit along the car (``x`` forward from the body's centre) [m]."""

    x_modules: np.ndarray  # (N,), front first
    x_magnets: np.ndarray  # (N, M), front first
    pitch: bool  # the body pitches (two or more modules carry it)
    flexible: bool

    @staticmethod
    def of(p: VehicleParams) -> Layout:
        N, M = int(p.modules), int(p.magnets_per_module)
        xm = ((N - 1) / 2 - np.arange(N)) * p.module_spacing
        off = ((M - 1) / 2 - np.arange(M)) * p.magnet_spacing
        return Layout(xm, xm[:, None] + off[None, :], N >= 2, p.flexible)

    @property
    def n_magnets(self) -> int:
        return self.x_magnets.size

    def label(self, k: int) -> str:
        M = self.x_magnets.shape[1]
        return f"{k // M + 1}.{k % M + 1}"

    def check(self, p: VehicleParams) -> None:
        """One :class:`ParameterError` for a module outside the body, overlapping magnets, a magnet off the span."""
        half = 0.5 * p.body_length
        ends = np.abs(self.x_magnets) + 0.5 * p.magnet_length
        if np.any(ends > half + 1e-12):
            k = int(np.argmax(ends))
            raise ParameterError(f"module {k // self.x_magnets.shape[1] + 1} reaches {float(ends.flat[k]):.4g} m from "
                                 f"the body's centre, outside the car body (half length {half:g} m)")
        x = np.sort(self.x_magnets.ravel())
        if x.size > 1 and np.min(np.diff(x)) < p.magnet_length - 1e-12:
            raise ParameterError(f"magnets overlap: centres {float(np.min(np.diff(x))):.4g} m apart, closer than "
                                 f"magnet_length = {p.magnet_length:g} m (widen magnet_spacing or module_spacing)")
        if p.flexible and np.any(np.abs(self.x_magnets) >= 0.5 * p.span):
            raise ParameterError(f"on the flexible guideway every magnet must stand on the one span (span = "
                                 f"{p.span:g} m), not {float(np.max(np.abs(self.x_magnets))):.4g} m from its middle")

    def phi(self, p: VehicleParams) -> np.ndarray:
        """Each magnet's share of the midspan deflection, ``cos(pi x / span)`` (flat, front first)."""
        return np.cos(math.pi * self.x_magnets.ravel() / p.span)


def static_loads(p: VehicleParams, lay: Layout | None = None) -> np.ndarray:
    """Each magnet's static force [N] (flat, front first; see the module doc)."""
    lay = lay or Layout.of(p)
    N, M = lay.x_magnets.shape
    d = p.derived()
    down_lift = d.F0 - d.weight  # the aerodynamic load per levitation point, positive downward [N]
    P = N * M * (p.m_c * p.g + down_lift)
    Q = N * M * down_lift * (2 * p.lift_front - 1) * p.body_length / 4
    x = lay.x_modules
    if lay.pitch:
        A = np.array([[N, x.sum()], [x.sum(), float(x @ x)]])
        zb, th = np.linalg.solve(A, [P, Q])
        spring = zb + x * th
    else:
        spring = np.array([P])
    per = (spring + M * p.m_f * p.g) / M + p.m_e * p.g
    return np.repeat(per, M)


class DofMap:
    """Index of every DOF: ``z_b``, ``theta`` (two or more modules), ``z_f,i``, ``z_e,ij``, ``z_g`` (flexible)."""

    def __init__(self, lay: Layout):
        N, M = lay.x_magnets.shape
        self.N, self.M = N, M
        self.theta = 1 if lay.pitch else None
        self.f0 = 2 if lay.pitch else 1
        self.p0 = self.f0 + N if M >= 2 else None  # the frames' pitch
        self.e0 = self.f0 + N * (2 if M >= 2 else 1)
        self.g = self.e0 + N * M if lay.flexible else None
        self.n = self.e0 + N * M + (1 if lay.flexible else 0)

    def frame(self, i: int) -> int:
        return self.f0 + i

    def frame_pitch(self, i: int) -> int | None:
        return None if self.p0 is None else self.p0 + i

    def magnet(self, k: int) -> int:
        return self.e0 + k

    def names(self) -> tuple[str, ...]:
        out = ["z_b"] + (["theta"] if self.theta is not None else [])
        out += [f"z_f{i + 1}" for i in range(self.N)]
        out += [f"theta_f{i + 1}" for i in range(self.N)] if self.p0 is not None else []
        out += [f"z_e{k // self.M + 1}.{k % self.M + 1}" for k in range(self.N * self.M)]
        return tuple(out + (["z_g"] if self.g is not None else []))

    def kind(self, j: int) -> tuple[str, int]:
        """``(kind, number)`` of DOF ``j`` (see :data:`KINDS`)."""
        if j == 0:
            return "bounce", 0
        if j == self.theta:
            return "pitch", 0
        if j < self.e0:
            return "module", (j - self.f0) % self.N + 1
        if self.g is not None and j == self.g:
            return "guideway", 0
        return "magnet", j - self.e0 + 1

    def body_row(self, x: float, lay: Layout) -> np.ndarray:
        """``r`` with the body's displacement at ``x`` equal to ``r . q``."""
        r = np.zeros(self.n)
        r[0] = 1.0
        if self.theta is not None:
            r[self.theta] = x
        return r


def _spring(X: np.ndarray, row: np.ndarray, k: float) -> None:
    X += k * np.outer(row, row)


def passive_matrices(p: VehicleParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M, C, K`` of the body, modules, magnets and beam without the magnet forces."""
    lay = p.layout
    dm = DofMap(lay)
    n, N, Mg = dm.n, dm.N, dm.M
    Mm, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    Mm[0, 0] = p.body_mass
    if dm.theta is not None:
        Mm[dm.theta, dm.theta] = p.body_inertia
    for i in range(N):
        f = dm.frame(i)
        Mm[f, f] = Mg * p.m_f
        fp = dm.frame_pitch(i)
        if fp is not None:
            Mm[fp, fp] = Mg * p.m_f * p.module_gyration**2
        a = dm.body_row(float(lay.x_modules[i]), lay)
        a[f] -= 1.0
        _spring(K, a, Mg * p.k_s)
        _spring(C, a, Mg * p.c_s)
        for j in range(Mg):
            e = dm.magnet(i * Mg + j)
            Mm[e, e] = p.m_e
            r = np.zeros(n)
            r[f], r[e] = 1.0, -1.0
            if fp is not None:
                r[fp] = float(lay.x_magnets[i, j] - lay.x_modules[i])
            _spring(K, r, p.k_f)
            _spring(C, r, p.c_f)
    if dm.g is not None:
        bd = p.beam()
        Mm[dm.g, dm.g], C[dm.g, dm.g], K[dm.g, dm.g] = bd.m_b, bd.c_b, bd.k_b
    return Mm, C, K


def gap_rows(p: VehicleParams) -> np.ndarray:
    """``(n_magnets, n)``: row ``b_k`` with magnet ``k``'s gap change ``s_k = b_k . q`` (the direction of its
    force change in the equations)."""
    dm = DofMap(p.layout)
    B = np.zeros((p.layout.n_magnets, dm.n))
    phi = p.layout.phi(p) if dm.g is not None else None
    for k in range(B.shape[0]):
        B[k, dm.magnet(k)] = 1.0
        if phi is not None:
            B[k, dm.g] = -phi[k]
    return B


def current_rows(p: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """``(Cq, Cv)``, each ``(n_magnets, n)``: magnet ``k``'s current deviation ``i_k = Cq_k . q + Cv_k . q'``."""
    B = gap_rows(p)
    if p.controller == "pd":
        return p.kp * B, p.kd * B
    dm = DofMap(p.layout)
    Cq, Cv = np.zeros_like(B), np.zeros_like(B)
    for k in range(B.shape[0]):
        e = dm.magnet(k)
        Cq[k, e], Cv[k, e] = -p.f3, -p.f4
        if dm.g is not None:
            Cq[k, dm.g], Cv[k, dm.g] = -p.f1 * -B[k, dm.g], -p.f2 * -B[k, dm.g]
    return Cq, Cv


def magnet_forces(p: VehicleParams, force: str = "taylor3") -> list[MagnetForce]:
    """Each magnet's force model at its own static load (of ``(s, s')`` under PD, of ``(s, i)`` under state
    feedback, as in Study C)."""
    check_force_model(force)
    q = p if p.controller == "pd" else p.replace(kp=0.0, kd=1.0, controller="pd")
    return [_lift_magnet_force(q, force, F0) for F0 in static_loads(p)]


def linear_matrices(p: VehicleParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M, C, K`` of the linearised closed loop (every magnet's force ``mu1 s + mu2 r``)."""
    M, C, K = passive_matrices(p)
    B = gap_rows(p)
    Cq, Cv = current_rows(p)
    for k, mf in enumerate(magnet_forces(p, "linear")):
        b, mu = B[k], mf.mu
        if p.controller == "pd":
            K = K + mu[0] * np.outer(b, b)
            C = C + mu[1] * np.outer(b, b)
        else:
            K = K + np.outer(b, mu[0] * b + mu[1] * Cq[k])
            C = C + mu[1] * np.outer(b, Cv[k])
    return M, C, K


def vehicle_system(p: VehicleParams, force: str = "taylor3") -> tuple[ForcedSystem, MagnetSet]:
    """The forced system of the whole car for harmonic balance, shooting and time integration, with its magnets.

    The linear part is the linearised closed loop (:func:`linear_matrices`); every magnet adds the remainder of
    its own force model beyond that, at its own static load, on its own gap and current (one
    :class:`~maglev.models.system.GapLaw` each, together :class:`~maglev.models.system.GapLaws`). The forcing is
    the periodic lift ``A0 sin(omega t)`` per levitation point with its pitch moment (:func:`lift_loads`). One
    module with one magnet on a rigid guideway is Study A's system (Study C's on the flexible one).
    """
    mags = magnet_forces(p, force)
    M, C, K = linear_matrices(p)
    B = gap_rows(p)
    Cq, Cv = current_rows(p)
    laws = GapLaws(tuple(mf.law(B[k], Cq[k], Cv[k]) for k, mf in enumerate(mags)))
    n = M.shape[0]
    sysm = ForcedSystem(M=M, C=C, K=K, f_cos=np.zeros(n), f_sin=lift_loads(p), dof_names=DofMap(p.layout).names(),
                        laws=laws)
    return sysm, MagnetSet(tuple(mags))


def state_matrix(p: VehicleParams) -> np.ndarray:
    return companion_matrix(*linear_matrices(p))


def require_stable_equilibrium(p: VehicleParams) -> None:
    """Raise :class:`UnstableEquilibriumError` unless the linearised car is asymptotically stable."""
    mx = float(np.max(np.linalg.eigvals(state_matrix(p)).real))
    if mx >= 0:
        raise UnstableEquilibriumError(f"the car's closed loop is unstable (largest eigenvalue real part "
                                       f"{mx:.3g} 1/s)")


def lift_loads(p: VehicleParams) -> np.ndarray:
    """The generalised force of the periodic lift ``A0 sin(2 pi f t)`` per levitation point: ``N M A0`` on the
    body, split front/rear as the steady lift (``lift_front``, at ``x = +-L/4``) [N, N m]."""
    dm = DofMap(p.layout)
    f = np.zeros(dm.n)
    total = p.layout.n_magnets * p.A0
    f[0] = total
    if dm.theta is not None:
        f[dm.theta] = total * (2 * p.lift_front - 1) * p.body_length / 4
    return f


__all__ = ["KINDS", "VehicleParams", "Layout", "DofMap", "static_loads", "passive_matrices", "gap_rows",
           "current_rows", "magnet_forces", "linear_matrices", "vehicle_system", "state_matrix",
           "require_stable_equilibrium",
           "lift_loads"]
