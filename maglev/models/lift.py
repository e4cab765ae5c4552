"""Study A model: two-stage EMS suspension under aerodynamic lift.

After "Nonlinear dynamics of maglev vehicle under aerodynamic lift" (J. Mech. Eng., 2021).

Degrees of freedom ``q = (z_c, z_f, s)`` (car body, magnet frame, magnet;
positive downward; ``s > 0`` opens the gap)::

    m_c z_c'' + k_s (z_c - z_f) + c_s (z_c' - z_f') = A0 sin(2 pi f t)
    m_f z_f'' + k_s (z_f - z_c) + c_s (z_f' - z_c') + k_f (z_f - s) + c_f (z_f' - s') = 0
    m_e s''  + k_f (s - z_f) + c_f (s' - z_f') + dF(s, s') = 0

Table 1 of the paper is used as printed; its Table 2 is missing, so the
magnet mass, pole area, turns and gap are assumed (each with its reason).
The coil was chosen so that every gain of the paper (kp 700..7000 A/m, kd
10..70 A s/m) gives a stable equilibrium over the whole C_L range
[-1.6, 1.6]: I0/delta0 is 653 A/m at the heaviest load (C_L = -1.6),
519 A/m at C_L = 0 and 335 A/m at C_L = +1.6.

Lift sign: ``lift_convention = "physical"`` (default) lets upward lift
(C_L > 0) reduce the force the magnet must supply, ``F0 = W - F_L0``; the
paper prints ``W + F_L0`` (a sign misprint: its own text calls C_L > 0 upward lift), available as
``lift_convention = "paper"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, UnstableEquilibriumError
from ..parameters import MAX_SPEED_KMH, ParameterSet, param
from .magnet_force import FORCE_MODELS, Limits, MagnetForce, check_force_model
from .system import ForcedSystem

DOFS = ("z_c", "z_f", "s")
#: The parameters a robustness box may hold (physically uncertain): the magnet, car-body and frame masses, the
#: nominal gap, the primary and secondary suspension.
UNCERTAIN = ("m_e", "m_c", "m_f", "delta0", "k_f", "c_f", "k_s", "c_s")
LIFT_CONVENTIONS = ("physical", "paper")


@dataclass(frozen=True)
class LiftParams(ParameterSet):
    """Parameters of the 1/8-car two-stage suspension model (SI units)."""

    m_c: float = param(4875.0, "kg", "paper", "Table 1 (1/8 of the car body)", minimum=0.0, exclusive_minimum=True)
    m_f: float = param(1430.0, "kg", "paper", "Table 1 (magnet frame / bogie)", minimum=0.0, exclusive_minimum=True)
    m_e: float = param(600.0, "kg", "assumed",
                       "Table 2 missing; 600 kg is the high-speed magnet mass of the companion paper "
                       "(Vehicle-guideway coupling vibration suppression based on precompensation and full-state "
                       "feedback control)",
                       minimum=0.0, exclusive_minimum=True)
    k_s: float = param(2.05e5, "N/m", "paper", "Table 1 (secondary stiffness)", minimum=0.0, exclusive_minimum=True)
    c_s: float = param(1.0e4, "N s/m", "paper", "Table 1 (secondary damping)", minimum=0.0)
    k_f: float = param(8.0e7, "N/m", "paper", "Table 1 (primary stiffness)", minimum=0.0, exclusive_minimum=True)
    c_f: float = param(2.0e4, "N s/m", "paper", "Table 1 (primary damping)", minimum=0.0)
    delta0: float = param(0.010, "m", "assumed", "Table 2 missing; 10 mm is the usual EMS nominal gap",
                          minimum=0.0, exclusive_minimum=True)
    pole_area: float = param(0.05, "m^2", "assumed",
                             "Table 2 missing; with 4000 turns gives I0/delta0 = 653 A/m at the heaviest load "
                             "(C_L = -1.6), below kp = 700, so all paper gains are stable (B about 1.3 T)",
                             minimum=0.0, exclusive_minimum=True)
    turns: float = param(4000.0, "-", "assumed",
                         "Table 2 missing; chosen with pole_area (A N^2 = 8e5 m^2) for I0/delta0 = 519 A/m at C_L = 0",
                         minimum=0.0, exclusive_minimum=True)
    mu0: float = param(4e-7 * math.pi, "H/m", "physical constant", "vacuum permeability",
                       minimum=0.0, exclusive_minimum=True)
    g: float = param(9.81, "m/s^2", "physical constant", "gravity", minimum=0.0)
    kp: float = param(2000.0, "A/m", "paper", "one of the gains of Figs. 5-7 (700, 1000, 2000, 5000, 7000)",
                      minimum=0.0)
    kd: float = param(40.0, "A s/m", "paper", "mid-range of the paper's kd = 10..70", minimum=0.0)
    C_L: float = param(0.0, "-", "paper", "lift coefficient, studied in [-1.6, 1.6] (Figs. 5-14)",
                       minimum=-5.0, maximum=5.0)
    rho: float = param(1.2, "kg/m^3", "paper", "air density, eq. 1", minimum=0.0)
    A_v: float = param(11.86, "m^2", "paper", "reference area of the car, section 3.1", minimum=0.0)
    v: float = param(600.0 / 3.6, "m/s", "paper", "600 km/h, section 3.1", minimum=0.0,
                     maximum=MAX_SPEED_KMH / 3.6)
    lift_share: float = param(0.125, "-", "paper", "1/8 of the car's lift, section 3.1",
                              minimum=0.0, exclusive_minimum=True, maximum=1.0)
    A0: float = param(5000.0, "N", "assumed", "lift fluctuation amplitude; the paper's 25 kN (section 3.1) drives "
                      "the cubic force model outside its validity near 1 Hz", minimum=0.0)
    i_max: float = param(26.0, "A", "assumed",
                         "amplifier current limit of the bounded force model: 5 I0 at C_L = 0 (4 I0 at "
                         "C_L = -1.6); with 3 I0 the paper's 25 kN forcing at kp 1000, kd 10 pulls the magnet "
                         "off the rail near 1 Hz, with 5 I0 it has a periodic orbit (iron saturation not modelled)",
                         minimum=0.0, exclusive_minimum=True)
    skid_gap: float = param(0.002, "m", "assumed",
                            "bounded force model: gap at which the magnet's skids meet the rail (the pole "
                            "faces never touch it), 20 % of the nominal gap",
                            minimum=0.0, exclusive_minimum=True)
    gap_max: float = param(0.030, "m", "assumed",
                           "bounded force model: gap at which the vehicle sets down on its skids (levitation "
                           "lost), 3 times the nominal gap",
                           minimum=0.0, exclusive_minimum=True)
    k_contact: float = param(1.0e8, "N/m", "assumed",
                             "bounded force model: stiffness of rail contact and set-down, of the order of the "
                             "primary suspension k_f = 8e7 N/m (a steel skid on a pad); the 600 kg magnet then "
                             "rings at about 65 Hz in contact",
                             minimum=0.0, exclusive_minimum=True)
    c_contact: float = param(1.0e5, "N s/m", "assumed",
                             "bounded force model: contact damping, about 20 % of critical for the magnet on "
                             "k_contact (acts only while the contact closes)",
                             minimum=0.0)
    stroke_max: float = param(0.10, "m", "assumed",
                              "travel of the secondary suspension (car body against frame) before its bump stops; "
                              "not in the paper; a generous bound for an air-spring secondary suspension, used only "
                              "to flag orbits beyond it (validity.stroke_exceeded), never to limit the motion",
                              minimum=0.0, exclusive_minimum=True)
    lift_convention: str = param("physical", "-", "convention",
                                 "physical: upward lift (C_L > 0) reduces the magnet force, F0 = W - F_L0; "
                                 "paper: the printed F0 = W + F_L0 "
                                 "(a sign misprint: the paper calls C_L > 0 upward lift)",
                                 choices=LIFT_CONVENTIONS)

    def __post_init__(self) -> None:
        super().__post_init__()
        d = self.derived()
        if not self.skid_gap < self.delta0 < self.gap_max:
            raise ParameterError(
                f"need skid_gap < delta0 < gap_max, not {self.skid_gap:g} m, {self.delta0:g} m, {self.gap_max:g} m")
        if d.F0 <= 0:
            raise ParameterError(
                f"the steady lift ({-d.F_L0 if self.lift_convention == 'paper' else d.F_L0:.4g} N) "
                f"exceeds the weight ({d.weight:.4g} N): the magnet has nothing to carry"
            )
        if self.i_max <= d.I0:
            raise ParameterError(f"i_max = {self.i_max:g} A must exceed the equilibrium current "
                                 f"I0 = {d.I0:.4g} A (the magnet could not carry the load)")

    def derived(self) -> LiftDerived:
        return LiftDerived.of(self)


@dataclass(frozen=True)
class LiftDerived:
    """Values derived from :class:`LiftParams` (SI)."""

    weight: float  # (m_c + m_f + m_e) g [N]
    F_L0: float  # steady lift, positive upward [N]
    F0: float  # magnet force at equilibrium [N]
    G: float  # mu0 A N^2 / 4 [N m^2/A^2]
    I0: float  # equilibrium current [A]
    k1: float
    k2: float
    k3: float
    mu: tuple  # (mu1..mu8)
    kp_min: float  # I0/delta0: kp must exceed it [A/m]

    @staticmethod
    def of(p: LiftParams, F0: float | None = None) -> LiftDerived:
        """The derived values; ``F0`` [N] overrides the magnet's static force (a magnet of a whole car whose
        share of the load differs from the 1/8-car's)."""
        weight = (p.m_c + p.m_f + p.m_e) * p.g
        F_L0 = 0.5 * p.C_L * p.rho * p.A_v * p.v**2 * p.lift_share
        if F0 is None:
            F0 = weight - F_L0 if p.lift_convention == "physical" else weight + F_L0
        G = p.mu0 * p.pole_area * p.turns**2 / 4.0
        d0 = p.delta0
        I0 = (2 * d0 / p.turns) * math.sqrt(max(F0, 0.0) / (p.mu0 * p.pole_area))
        k1 = 2 * G * I0 / d0**2
        k2 = G / d0**2
        k3 = 2 * G / d0**3
        r = I0 / d0
        kp, kd = p.kp, p.kd
        mu = (
            k1 * (kp - r),
            k1 * kd,
            k2 * (kp * kp - 4 * r * kp + 3 * r * r),
            k2 * (2 * kp * kd - 4 * r * kd),
            k2 * kd * kd,
            k3 * (-kp * kp + 3 * r * kp - 2 * r * r),
            k3 * (3 * r * kd - 2 * kp * kd),
            -k3 * kd * kd,
        )
        return LiftDerived(weight, F_L0, F0, G, I0, k1, k2, k3, mu, r)

    def to_dict(self) -> dict:
        return {
            "weight": self.weight, "F_L0": self.F_L0, "F0": self.F0, "I0": self.I0,
            "k1": self.k1, "k2": self.k2, "k3": self.k3, "mu": list(self.mu), "kp_min": self.kp_min,
        }


def magnet_force(params: LiftParams, force: str = "taylor3", F0: float | None = None) -> MagnetForce:
    """The magnet's force model; ``F0`` [N] overrides its static force (see :meth:`LiftDerived.of`)."""
    d = params.derived() if F0 is None else LiftDerived.of(params, F0)
    limits = Limits(params.i_max, params.skid_gap, params.gap_max, params.k_contact, params.c_contact)
    return MagnetForce(check_force_model(force), d.G, d.I0, params.delta0, params.kp, params.kd, d.mu, limits)


def linear_matrices(params: LiftParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M, C, K`` of the linearised closed loop (magnet force as ``mu1 s + mu2 s'``)."""
    p = params
    mu = p.derived().mu
    M = np.diag([p.m_c, p.m_f, p.m_e])
    C = np.array([[p.c_s, -p.c_s, 0.0], [-p.c_s, p.c_s + p.c_f, -p.c_f], [0.0, -p.c_f, p.c_f + mu[1]]])
    K = np.array([[p.k_s, -p.k_s, 0.0], [-p.k_s, p.k_s + p.k_f, -p.k_f], [0.0, -p.k_f, p.k_f + mu[0]]])
    return M, C, K


def state_matrix(params: LiftParams) -> np.ndarray:
    M, C, K = linear_matrices(params)
    Minv = np.diag(1.0 / np.diag(M))
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:, :3] = -Minv @ K
    A[3:, 3:] = -Minv @ C
    return A


def lift_system(params: LiftParams, force: str = "taylor3") -> tuple[ForcedSystem, MagnetForce]:
    """The forced system for harmonic balance / time integration, and its force model."""
    mf = magnet_force(params, force)
    M, C, K = linear_matrices(params)
    sysm = ForcedSystem(
        M=M, C=C, K=K,
        f_cos=np.zeros(3), f_sin=np.array([params.A0, 0.0, 0.0]),
        nl_dof=2, dof_names=DOFS, law=mf.law(np.array([0.0, 0.0, 1.0])),
    )
    return sysm, mf


def equilibrium_eigenvalues(params: LiftParams) -> np.ndarray:
    return np.linalg.eigvals(state_matrix(params))


def require_stable_equilibrium(params: LiftParams) -> None:
    """Raise :class:`UnstableEquilibriumError` unless every eigenvalue has a negative real part."""
    ev = equilibrium_eigenvalues(params)
    mx = float(np.max(ev.real))
    if mx >= 0:
        d = params.derived()
        why = (f"kp = {params.kp:g} A/m must exceed I0/delta0 = {d.kp_min:.4g} A/m"
               if params.kp <= d.kp_min else f"kd = {params.kd:g} A s/m gives too little damping")
        raise UnstableEquilibriumError(
            f"the equilibrium is unstable (largest eigenvalue real part {mx:.3g} 1/s): {why}"
        )


__all__ = [
    "DOFS", "UNCERTAIN", "FORCE_MODELS", "LIFT_CONVENTIONS", "LiftParams", "LiftDerived", "magnet_force",
    "linear_matrices", "state_matrix", "lift_system", "equilibrium_eigenvalues", "require_stable_equilibrium",
]
