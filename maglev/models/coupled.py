"""Study C model: Study A's two-stage suspension on Study B's elastic guideway beam.

Degrees of freedom, positive downward, measured from the statically loaded
equilibrium: car body ``z_c``, frame ``z_f``, magnet ``z_e`` and the beam at
the levitation point ``z_g``; the gap change is ``s = z_e - z_g``::

    m_c z_c'' + k_s (z_c - z_f) + c_s (z_c' - z_f') = A0 sin(2 pi f t)
    m_f z_f'' + k_s (z_f - z_c) + c_s (z_f' - z_c') + k_f (z_f - z_e) + c_f (z_f' - z_e') = 0
    m_e z_e'' + k_f (z_e - z_f) + c_f (z_e' - z_f') + dF = 0
    m_b z_g'' + c_b z_g' + k_b z_g - dF = 0

``dF`` is Study A's magnet force change (any of its force models) on the
gap change ``s`` and the current deviation ``i``. The beam is Study B's
first bending mode seen at the levitation point: ``m_b = 1/phi(a)^2``,
``k_b = m_b omega1^2``, ``c_b = 2 eta omega1 m_b``.

Two controllers: ``pd`` (Study A's law ``i = kp s + kd s'``) and
``state_feedback`` (``i = -K x``, ``x = (z_g, z_g', z_e, z_e')`` as in
Study B, gains ``f1..f4``). The state-feedback force is Study A's
:class:`~maglev.models.magnet_force.MagnetForce` with ``kp = 0, kd = 1``:
its "rate" argument is then the current deviation itself, so every force
model (linear, taylor3, exact) is reused unchanged.

``guideway = "rigid"`` removes the beam (``z_g = 0``) and is Study A's
model. Joining the two papers' parameter sets (Study A's vehicle and magnet,
Study B's beam) is an assumption of this study: neither paper models the
other's half.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, UnstableEquilibriumError
from ..parameters import param
from .guideway import GuidewayParams
from .lift import LiftParams
from .lift import magnet_force as _lift_magnet_force
from .magnet_force import MagnetForce, check_force_model
from .system import ForcedSystem, companion_matrix

DOFS = ("z_c", "z_f", "z_e", "z_g")
DOFS_RIGID = ("z_c", "z_f", "z_e")
GUIDEWAYS = ("flexible", "rigid")
CONTROLLERS = ("pd", "state_feedback")
#: The parameters a robustness box may hold: Study A's masses and gap, the beam's frequency, damping and mode
#: shape (the last three only on the flexible guideway).
UNCERTAIN = ("m_e", "m_c", "m_f", "delta0", "omega1", "eta", "phi_a")
STUDY_B = "Vehicle-guideway coupling vibration suppression based on precompensation and full-state feedback control"
_B = GuidewayParams()


@dataclass(frozen=True)
class CoupledParams(LiftParams):
    """Study A's vehicle and magnet (every :class:`LiftParams` field) on Study B's beam."""

    omega1: float = param(_B.omega1, "rad/s", "paper", f"first bending frequency of the beam ({STUDY_B}, Sec. 2)",
                          minimum=0.0, exclusive_minimum=True)
    eta: float = param(_B.eta, "-", "paper", f"damping ratio of the beam modes ({STUDY_B}, Sec. 2); "
                       "the higher modes of the travel run are assumed to have the same ratio", minimum=0.0)
    phi_a: float = param(_B.phi_a, "kg^-1/2", "paper",
                         f"first mode shape at the levitation point, mid-span ({STUDY_B}, Sec. 2)",
                         minimum=0.0, exclusive_minimum=True)
    span: float = param(_B.span, "m", "assumed", "simply supported span of a high-speed guideway (typical 25 m), "
                        "as in Study B", minimum=0.0, exclusive_minimum=True)
    n_spans: float = param(10.0, "-", "assumed", "spans of the travel run (enough to reach a steady passage)",
                           minimum=1.0, maximum=200.0)
    n_modes: float = param(3.0, "-", "assumed", "bending modes per span in the travel run (sin(k pi x / L))",
                           minimum=1.0, maximum=20.0)
    guideway: str = param("flexible", "-", "convention", "flexible: Study B's beam mode at the levitation point; "
                          "rigid: no beam (z_g = 0), Study A's model", choices=GUIDEWAYS)
    controller: str = param("pd", "-", "convention", "pd: i = kp s + kd s' (Study A); state_feedback: "
                            "i = -(f1 z_g + f2 z_g' + f3 z_e + f4 z_e') (Study B's structure)", choices=CONTROLLERS)
    f1: float = param(2000.0, "A/m", "assumed", "state-feedback gain on z_g; the default is Study A's kp written as "
                      "state feedback (Study B's printed gains are for a magnet carrying 8.6 kN, not 68 kN)")
    f2: float = param(40.0, "A s/m", "assumed", "state-feedback gain on z_g' (default: Study A's kd)")
    f3: float = param(-2000.0, "A/m", "assumed", "state-feedback gain on z_e (default: -kp)")
    f4: float = param(-40.0, "A s/m", "assumed", "state-feedback gain on z_e' (default: -kd)")

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("n_spans", "n_modes"):
            v = getattr(self, name)
            if v != int(v):
                raise ParameterError(f"{name} must be a whole number, not {v:g}")

    @property
    def flexible(self) -> bool:
        return self.guideway == "flexible"

    @property
    def gains(self) -> np.ndarray:
        """``K = (f1, f2, f3, f4)`` of ``i = -K (z_g, z_g', z_e, z_e')`` [A/m, A s/m]."""
        return np.array([self.f1, self.f2, self.f3, self.f4])

    def with_gains(self, K) -> CoupledParams:
        K = np.asarray(K, dtype=float).ravel()
        if K.size != 4 or not np.all(np.isfinite(K)):
            raise ParameterError("the state-feedback gain needs four finite numbers f1, f2, f3, f4")
        return self.replace(f1=K[0], f2=K[1], f3=K[2], f4=K[3], controller="state_feedback")

    def beam(self) -> BeamDerived:
        return BeamDerived.of(self)


@dataclass(frozen=True)
class BeamDerived:
    """The beam as the levitation point sees it (SI)."""

    m_b: float  # modal mass 1/phi(a)^2 [kg]
    k_b: float  # m_b omega1^2 [N/m]
    c_b: float  # 2 eta omega1 m_b [N s/m]
    f_beam: float  # omega1 / 2 pi [Hz]
    static_sag: float  # F0 / k_b: the beam's sag under the magnet's static force [m]
    mass_per_length: float  # 2 m_b / span (sin modes of a simply supported span) [kg/m]

    @staticmethod
    def of(p: CoupledParams) -> BeamDerived:
        m_b = 1.0 / p.phi_a**2
        k_b = m_b * p.omega1**2
        return BeamDerived(m_b, k_b, 2.0 * p.eta * p.omega1 * m_b, p.omega1 / (2 * math.pi),
                           p.derived().F0 / k_b, 2.0 * m_b / p.span)

    def to_dict(self) -> dict:
        return {"m_b": self.m_b, "k_b": self.k_b, "c_b": self.c_b, "f_beam": self.f_beam,
                "static_sag": self.static_sag, "mass_per_length": self.mass_per_length}


def dofs(p: CoupledParams) -> tuple[str, ...]:
    return DOFS if p.flexible else DOFS_RIGID


def force_model(p: CoupledParams, force: str = "taylor3") -> MagnetForce:
    """The magnet force: of ``(s, s')`` under PD, of ``(s, i)`` under state feedback (``kp = 0, kd = 1``)."""
    check_force_model(force)
    if p.controller == "pd":
        return _lift_magnet_force(p, force)
    return _lift_magnet_force(p.replace(kp=0.0, kd=1.0, controller="pd"), force)


def gap_row(p: CoupledParams) -> np.ndarray:
    """``b`` with ``s = b . q`` (``e_e - e_g``); also the direction of ``dF`` in the equations."""
    b = np.zeros(len(dofs(p)))
    b[2] = 1.0
    if p.flexible:
        b[3] = -1.0
    return b


def current_rows(p: CoupledParams) -> tuple[np.ndarray, np.ndarray]:
    """``(c_q, c_v)`` with the current deviation ``i = c_q . q + c_v . q'`` [A/m, A s/m]."""
    if p.controller == "pd":
        b = gap_row(p)
        return p.kp * b, p.kd * b
    n = len(dofs(p))
    cq, cv = np.zeros(n), np.zeros(n)
    cq[2], cv[2] = -p.f3, -p.f4
    if p.flexible:
        cq[3], cv[3] = -p.f1, -p.f2
    return cq, cv


def passive_matrices(p: CoupledParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M, C, K`` of the suspension and the beam without the magnet force."""
    n = len(dofs(p))
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    M[:3, :3] = np.diag([p.m_c, p.m_f, p.m_e])
    for X, s, f in ((C, p.c_s, p.c_f), (K, p.k_s, p.k_f)):
        X[:3, :3] = [[s, -s, 0.0], [-s, s + f, -f], [0.0, -f, f]]
    if p.flexible:
        bd = p.beam()
        M[3, 3], C[3, 3], K[3, 3] = bd.m_b, bd.c_b, bd.k_b
    return M, C, K


def linear_matrices(p: CoupledParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M, C, K`` of the linearised closed loop: ``dF ~ mu1 s + mu2 s'`` (PD) or ``-Kz s + Ki i`` (feedback)."""
    M, C, K = passive_matrices(p)
    b = gap_row(p)
    mu = force_model(p, "linear").mu
    if p.controller == "pd":
        K = K + mu[0] * np.outer(b, b)
        C = C + mu[1] * np.outer(b, b)
    else:  # mu1 = -Kz (kp = 0), mu2 = Ki (kd = 1, the "rate" is the current)
        cq, cv = current_rows(p)
        K = K + np.outer(b, mu[0] * b + mu[1] * cq)
        C = C + mu[1] * np.outer(b, cv)
    return M, C, K


def coupled_system(p: CoupledParams, force: str = "taylor3") -> tuple[ForcedSystem, MagnetForce]:
    """The forced system for harmonic balance, time integration and shooting, and its magnet force.

    The force is Study A's magnet law on the gap ``s = b . q`` with the controller's current
    ``i = c_q . q + c_v . q'`` (:func:`current_rows`): one :class:`~maglev.models.system.GapLaw`. On a rigid
    guideway under PD it lies on one DOF, which is Study A's system exactly.
    """
    mf = _lift_magnet_force(p, force)
    M, C, K = linear_matrices(p)
    n = M.shape[0]
    f_sin = np.zeros(n)
    f_sin[0] = p.A0
    cq, cv = current_rows(p)
    sysm = ForcedSystem(M=M, C=C, K=K, f_cos=np.zeros(n), f_sin=f_sin, nl_dof=2, dof_names=dofs(p),
                        law=mf.law(gap_row(p), cq, cv))
    return sysm, mf


def state_matrix(p: CoupledParams) -> np.ndarray:
    return companion_matrix(*linear_matrices(p))


def equilibrium_eigenvalues(p: CoupledParams) -> np.ndarray:
    return np.linalg.eigvals(state_matrix(p))


def require_stable_equilibrium(p: CoupledParams) -> None:
    """Raise :class:`UnstableEquilibriumError` unless the linearised closed loop is asymptotically stable."""
    mx = float(np.max(equilibrium_eigenvalues(p).real))
    if mx >= 0:
        what = (f"kp = {p.kp:g} A/m, kd = {p.kd:g} A s/m" if p.controller == "pd"
                else "K = (" + ", ".join(f"{k:g}" for k in p.gains) + ")")
        raise UnstableEquilibriumError(
            f"the coupled closed loop is unstable with {what} (largest eigenvalue real part {mx:.3g} 1/s)")


def design_plant(p: CoupledParams) -> tuple[np.ndarray, np.ndarray]:
    """``A, B`` of Study B's reduced plant ``x = (z_g, z_g', z_e, z_e')``, input ``i``, for this vehicle.

    The magnet and the frame move as one body of mass ``m_e + m_f`` (the
    primary spring, 8e7 N/m, puts their relative mode near 60 Hz); the car
    body on its soft secondary spring is left out, as in Study B. Force
    coefficients ``Kz = 2 G I0^2 / delta0^3``, ``Ki = 2 G I0 / delta0^2``.
    """
    d = p.derived()
    Ki = 2.0 * d.G * d.I0 / p.delta0**2
    Kz = Ki * d.I0 / p.delta0
    m = p.m_e + p.m_f
    bd = p.beam()
    if not p.flexible:
        raise ParameterError("the state-feedback design needs guideway=flexible (x contains the beam)")
    A = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [(Kz - bd.k_b) / bd.m_b, -bd.c_b / bd.m_b, -Kz / bd.m_b, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-Kz / m, 0.0, Kz / m, 0.0],
    ])
    B = np.array([[0.0], [Ki / bd.m_b], [0.0], [-Ki / m]])
    return A, B


def rail_offsets(params, z, dz) -> tuple[np.ndarray, np.ndarray]:
    """How the rail enters the magnet force's arguments ``(s, r)`` of Study C's model (``params``: a
    ``CoupledParams`` at the running speed ``v``): the offsets ``(s_r, r_r)`` for rail displacement ``z`` [m]
    and slope ``dz = dz_r/dx`` [-].

    The gap change is ``s = z_e - z_g - z_r``, so ``s_r = -z_r``; under PD ``r = s'`` and
    ``r_r = -v dz_r/dx``; under state feedback the rail under the magnet, ``z_g + z_r``, takes the place of
    ``z_g`` in ``i = -(f1 z_g + f2 z_g' + f3 z_e + f4 z_e')``, so ``r_r = -(f1 z_r + f2 v dz_r/dx)``.
    """
    z = np.asarray(z, dtype=float)
    rate = params.v * np.asarray(dz, dtype=float)
    if params.controller == "pd":
        return -z, -rate
    return -z, -(params.f1 * z + params.f2 * rate)


__all__ = [
    "DOFS", "DOFS_RIGID", "UNCERTAIN", "GUIDEWAYS", "CONTROLLERS", "CoupledParams", "BeamDerived", "dofs",
    "force_model", "gap_row", "current_rows", "passive_matrices", "linear_matrices", "coupled_system", "state_matrix",
    "equilibrium_eigenvalues", "require_stable_equilibrium", "design_plant", "rail_offsets",
]
