"""Study B model: one EMS levitation point under an elastic guideway beam.

After "Vehicle-guideway coupling vibration suppression based on
precompensation and full-state feedback control", eq. (11)-(22).

Coordinates are positive **downward**. ``z_g`` is the beam displacement at the
magnet position ``a`` (0 = unloaded beam), ``z_e`` the magnet position measured
from the unloaded rail, and the air gap is ``z = z_e - z_g``. In the loaded
equilibrium the beam sags by ``g0 = phi(a)^2 F0 / omega1^2``, the magnet sits at
``z0 + g0`` and the coil carries ``i0``.

This module holds the parameters (with provenance), the derived operating
point, the paper's linear matrices and the nonlinear physics, each written
once:

- :func:`command_current`: the full-state feedback ``i0 + u'`` with
  ``u' = -K x + pre r``, limited to ``[0, i_max]``;
- :func:`magnet_force`: ``F = C i^2 / z^2``;
- :func:`coil_voltage`: the inner proportional current loop's voltage;
- :func:`closed_loop_rhs`: the closed-loop right-hand side on plain floats
  (one run under ``solve_ivp``), ideal current source or coil;
- :func:`rhs_batch`: the ideal-current right-hand side and its Jacobian over a
  batch of gains (numpy arrays, for the vectorised sweeps).

Controller design and simulations live in :mod:`maglev.control` and
:mod:`maglev.studies.guideway`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..parameters import ParameterSet, param

SRC = "guideway paper (Liang et al. 2023)"

#: The paper's pole lambda_5 = -R z0 / (2 C), printed as -11.3708 (its eq. 17).
PAPER_LAMBDA5 = -11.3708

#: C derived from the paper's own pole: C = R z0 / (2 * 11.3708) = 1.3191684e-3 H*m.
#: The paper prints C = 0.0013 (rounded); the specification quotes 1.3192e-3 (this value to
#: 5 significant digits). The full value reproduces lambda_5 to the printed digits.
C_FROM_POLE = 3.0 * 0.010 / (2.0 * -PAPER_LAMBDA5)

#: Relative tolerance of the consistency check of directly given Kz, Ki.
KZ_KI_RTOL = 1e-3

COIL_MODELS = ("paper", "complete")


@dataclass(frozen=True)
class GuidewayParams(ParameterSet):
    """Parameters of the single-point vehicle-guideway model (SI units)."""

    eta: float = param(0.02, "-", "paper", f"{SRC}, Sec. 2: damping ratio of the first beam mode",
                       minimum=0.0)
    omega1: float = param(8.3748, "rad/s", "paper", f"{SRC}, Sec. 2: first bending frequency of the beam",
                          minimum=0.0, exclusive_minimum=True)
    phi_a: float = param(0.0031, "kg^-1/2", "paper",
                         f"{SRC}, Sec. 2: mode shape phi(a) = sqrt(2/m_g) sin(pi a / l) at the magnet",
                         minimum=0.0, exclusive_minimum=True)
    C: float = param(C_FROM_POLE, "H*m", "derived",
                     "C = mu0 N^2 A / 4 from the paper's own pole lambda_5 = -R z0/(2C) = -11.3708 "
                     "(the printed C = 0.0013 is rounded; with this C, Ki and Kz agree)",
                     minimum=0.0, exclusive_minimum=True)
    R: float = param(3.0, "ohm", "paper", f"{SRC}, Sec. 2: coil resistance",
                     minimum=0.0, exclusive_minimum=True)
    z0: float = param(0.010, "m", "paper", f"{SRC}, Sec. 2: nominal air gap (reference)",
                      minimum=0.0, exclusive_minimum=True)
    m_e: float = param(600.0, "kg", "paper", f"{SRC}, Sec. 2: electromagnet mass",
                       minimum=0.0, exclusive_minimum=True)
    m_b: float = param(1100.0, "kg", "derived",
                       "bogie mass from the paper's Kz: F0 = Kz z0 / 2 = 8583.75 N = (m_e + m_b/4) g",
                       minimum=0.0)
    g: float = param(9.81, "m/s^2", "physical constant", "standard gravity",
                     minimum=0.0, exclusive_minimum=True)
    span: float = param(25.0, "m", "assumed",
                        "simply supported span of a high-speed guideway beam (typical 25 m); "
                        "only sets the modal mass and the picture",
                        minimum=0.0, exclusive_minimum=True)
    a: float = param(12.5, "m", "assumed", "magnet at mid-span (distance from the left pier)",
                     minimum=0.0, exclusive_minimum=True)
    Kz: float = param(0.0, "N/m", "derived",
                      "0 = derive 2 C i0^2 / z0^3; a given value (the paper prints 1 716 750) "
                      "must agree with C, i0, z0 to 0.1%", minimum=0.0)
    Ki: float = param(0.0, "N/A", "derived",
                      "0 = derive 2 C i0 / z0^2; a given value (the paper prints 673.0053) "
                      "must agree with C, i0, z0 to 0.1%", minimum=0.0)
    omega_c: float = param(300.0, "rad/s", "assumed",
                           "bandwidth of the inner current loop (current='coil' only); the paper "
                           "designs on the ideal current source, 300 rad/s is ~5x the fastest "
                           "closed-loop pole of K", minimum=0.0, exclusive_minimum=True)
    coil_model: str = param("paper", "-", "convention",
                            "'paper': u = R i + (2C/z) di/dt as printed (eq. 9); 'complete' adds "
                            "the motional term -(2 C i / z^2) dz/dt", choices=COIL_MODELS)

    def __post_init__(self) -> None:
        self.validate()
        if not self.a < self.span:
            raise ParameterError(
                f"a = {self.a:g} m must lie inside the span (0 < a < span = {self.span:g} m)"
            )
        d = self.derived()
        for name, given, own in (("Kz", self.Kz, d.Kz), ("Ki", self.Ki, d.Ki)):
            if given and abs(given - own) > KZ_KI_RTOL * own:
                raise ParameterError(
                    f"{name} = {given:.7g} is inconsistent with C, i0, z0 (they give {own:.7g}); "
                    f"set {name}=0 to derive it or change C, z0, m_e, m_b"
                )

    def derived(self) -> GuidewayDerived:
        """The operating point and the values that follow from the parameters."""
        F0 = (self.m_e + self.m_b / 4.0) * self.g
        i0 = self.z0 * math.sqrt(F0 / self.C)
        Ki = 2.0 * self.C * i0 / self.z0**2
        Kz = 2.0 * self.C * i0**2 / self.z0**3
        L0 = 2.0 * self.C / self.z0
        s = math.sin(math.pi * self.a / self.span)
        m_g = 2.0 * s * s / self.phi_a**2
        g0 = self.phi_a**2 * F0 / self.omega1**2
        return GuidewayDerived(i0=i0, F0=F0, Kz=Kz, Ki=Ki, L0=L0, static_deflection=g0, m_g=m_g,
                               lambda5=-self.R * self.z0 / (2.0 * self.C), u0=self.R * i0)


@dataclass(frozen=True)
class GuidewayDerived:
    """Derived values (SI): operating point and linearisation coefficients."""

    i0: float  #: equilibrium current [A], from C i0^2 / z0^2 = (m_e + m_b/4) g
    F0: float  #: equilibrium magnet force [N]
    Kz: float  #: force/gap stiffness 2 C i0^2 / z0^3 [N/m]
    Ki: float  #: force/current gain 2 C i0 / z0^2 [N/A]
    L0: float  #: coil inductance at the nominal gap 2 C / z0 [H]
    static_deflection: float  #: g0 = phi^2 F0 / omega1^2 [m], the loaded beam's sag
    m_g: float  #: modal mass of the beam from phi(a) = sqrt(2/m_g) sin(pi a/l) [kg]
    lambda5: float  #: coil pole -R z0 / (2C) [1/s]
    u0: float  #: equilibrium coil voltage R i0 [V]


#: The paper's gain vectors K = [f1 f2 f3 f4] (eq. 26 and Sec. 4.2), for u' = -K x.
PRESETS: dict[str, np.ndarray] = {
    "K": 1e3 * np.array([4.9810, 0.0923, -5.1017, -0.0951]),
    "K1": 1e3 * np.array([4.8356, 0.0800, -5.2908, -0.0974]),
    "K2": 1e3 * np.array([4.1449, 0.0365, -6.6137, -0.1131]),
    "K3": 1e3 * np.array([3.1939, 0.0057, -12.871, -0.1816]),
}

STATES4 = ("z_g", "z_g_dot", "z_e", "z_e_dot")

#: The parameters a robustness box may hold (physically uncertain): magnet mass, carried (bogie) mass, nominal
#: gap, the beam's frequency (its stiffness) and damping ratio, the coil constant C (the inductance 2 C / z0).
UNCERTAIN = ("m_e", "m_b", "z0", "omega1", "eta", "C")


def matrices5(params: GuidewayParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A_m, B_m, C_m`` of the paper's eq. (13)-(16): voltage in, gap out.

    States are deviations from the loaded equilibrium ``(z_g, z_g', z_e, z_e', i)``.
    The (5,5) entry is ``-R z0 / (2C)`` (the paper prints it without its minus sign).
    """
    p = params
    d = p.derived()
    f2 = p.phi_a**2
    A = np.array([
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [f2 * d.Kz - p.omega1**2, -2.0 * p.eta * p.omega1, -f2 * d.Kz, 0.0, f2 * d.Ki],
        [0.0, 0.0, 0.0, 1.0, 0.0],
        [-d.Kz / p.m_e, 0.0, d.Kz / p.m_e, 0.0, -d.Ki / p.m_e],
        [0.0, 0.0, 0.0, 0.0, -p.R * p.z0 / (2.0 * p.C)],
    ])
    B = np.array([[0.0], [0.0], [0.0], [0.0], [p.z0 / (2.0 * p.C)]])
    Cm = np.array([[-1.0, 0.0, 1.0, 0.0, 0.0]])
    return A, B, Cm


def matrices4(params: GuidewayParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A, B, H`` of the reduced model (eq. 22, 29): current deviation in, gap out.

    States ``(z_g, z_g', z_e, z_e')`` (the paper's text misprints them as
    ``(z_e, z_e', z_e, z_e')``); ``A`` is the top-left block of ``A_m``.
    """
    A5, _, _ = matrices5(params)
    d = params.derived()
    B = np.array([[0.0], [params.phi_a**2 * d.Ki], [0.0], [-d.Ki / params.m_e]])
    H = np.array([[-1.0, 0.0, 1.0, 0.0]])
    return A5[:4, :4].copy(), B, H


@dataclass(frozen=True)
class Plant:
    """Plain numbers the nonlinear right-hand sides need (precomputed once)."""

    two_eta_w: float
    w2: float
    phi2: float
    C: float
    R: float
    m_e: float
    weight: float  # (m_e + m_b/4) g [N]
    g0: float
    z0: float
    i0: float
    omega_c: float
    L0: float
    complete_coil: bool

    @classmethod
    def of(cls, p: GuidewayParams) -> Plant:
        d = p.derived()
        return cls(two_eta_w=2.0 * p.eta * p.omega1, w2=p.omega1**2, phi2=p.phi_a**2, C=p.C, R=p.R,
                   m_e=p.m_e, weight=d.F0, g0=d.static_deflection, z0=p.z0, i0=d.i0,
                   omega_c=p.omega_c, L0=d.L0, complete_coil=p.coil_model == "complete")


def magnet_force(C: float, current, gap):
    """``F = C i^2 / z^2`` [N] (works on floats and arrays)."""
    return C * current * current / (gap * gap)


def command_current(plant: Plant, K, pre: float, x, r=0.0, i_max: float = math.inf):
    """Coil current commanded by the full-state feedback [A].

    ``i = i0 - (f1 (z_g - g0) + f2 z_g' + f3 (z_e - z0 - g0) + f4 z_e') + pre r``
    limited to ``[0, i_max]``, with ``x = (z_g, z_g', z_e, z_e')`` absolute
    states and ``r`` the gap reference step [m]. Works on floats (``K`` four
    numbers, ``x`` four floats) and on a batch (``K`` (4, n), ``x`` (4, n)).
    """
    ic = plant.i0 - (K[0] * (x[0] - plant.g0) + K[1] * x[1] + K[2] * (x[2] - plant.z0 - plant.g0)
                     + K[3] * x[3]) + pre * r
    if isinstance(ic, float):
        return 0.0 if ic < 0.0 else (i_max if ic > i_max else ic)
    return np.clip(ic, 0.0, i_max)


def coil_voltage(plant: Plant, ic, i, u_max: float = math.inf):
    """Voltage of the inner current loop ``u = R ic + (omega_c L0 - R)(ic - i)``, limited to ``±u_max`` [V].

    The loop gain makes the linearised current follow ``ic`` with bandwidth
    ``omega_c``. Works on floats and arrays.
    """
    u = plant.R * ic + (plant.omega_c * plant.L0 - plant.R) * (ic - i)
    if isinstance(u, float):
        return u_max if u > u_max else (-u_max if u < -u_max else u)
    return np.clip(u, -u_max, u_max)


def _coil_rate(plant: Plant, i: float, u: float, gap: float, gap_rate: float, i_max: float) -> float:
    """``di/dt`` of the coil ``u = R i + (2C/z) di/dt [- (2 C i / z^2) dz/dt]``, held at the current limits."""
    di = (u - plant.R * i) * gap / (2.0 * plant.C)
    if plant.complete_coil:
        di += i * gap_rate / gap
    if (i <= 0.0 and di < 0.0) or (i >= i_max and di > 0.0):
        di = 0.0
    return di


def closed_loop_rhs(plant: Plant, K, pre: float, *, coil: bool = False, i_max: float = math.inf,
                    u_max: float = math.inf, reference: Callable[[float], float] | None = None,
                    disturbance: Callable[[float], float] | None = None):
    """The nonlinear closed loop ``y' = f(t, y)`` on plain floats (fast under ``solve_ivp``).

    States ``y = (z_g, z_g', z_e, z_e')`` (absolute, SI), plus the coil
    current ``i`` when ``coil``. ``reference(t)`` is the gap reference step [m]
    and ``disturbance(t)`` a force on the magnet [N, positive down]; both 0 if
    None. Beam: ``z_g'' = -2 eta omega1 z_g' - omega1^2 z_g + phi^2 F``;
    magnet: ``m_e z_e'' = (m_e + m_b/4) g - F + d``.
    """
    Kf = tuple(float(k) for k in K)
    ref = reference or (lambda t: 0.0)
    dist = disturbance or (lambda t: 0.0)
    C, phi2, tw, w2, me, wt = plant.C, plant.phi2, plant.two_eta_w, plant.w2, plant.m_e, plant.weight

    def rhs(t, y):
        zg, vg, ze, ve = y[0], y[1], y[2], y[3]
        ic = command_current(plant, Kf, pre, (zg, vg, ze, ve), ref(t), i_max)
        gap = ze - zg
        if coil:
            i = y[4]
            di = _coil_rate(plant, i, coil_voltage(plant, ic, i, u_max), gap, ve - vg, i_max)
        else:
            i = ic
        F = magnet_force(C, i, gap)
        out = [vg, -tw * vg - w2 * zg + phi2 * F, ve, (wt - F + dist(t)) / me]
        if coil:
            out.append(di)
        return out

    return rhs


def rhs_batch(plant: Plant, Y: np.ndarray, KT: np.ndarray, pre, r: float = 0.0, d: float = 0.0,
              i_max: float = math.inf, want_jac: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """Ideal-current closed loop on a batch: ``Y`` (4, n) states, ``KT`` (4, n) gains, ``pre`` (n,).

    Returns ``f`` (4, n) and, with ``want_jac``, the Jacobian ``J`` (n, 4, 4)
    (the current is frozen where it sits on a limit).
    """
    zg, vg, ze, ve = Y
    gap = ze - zg
    i = command_current(plant, KT, pre, Y, r, i_max)
    F = magnet_force(plant.C, i, gap)
    f = np.empty_like(Y)
    f[0] = vg
    f[1] = -plant.two_eta_w * vg - plant.w2 * zg + plant.phi2 * F
    f[2] = ve
    f[3] = (plant.weight - F + d) / plant.m_e
    if not want_jac:
        return f, None
    inv = 1.0 / gap
    Fi = np.where((i > 0.0) & (i < i_max), 2.0 * plant.C * i * inv * inv, 0.0)
    Fg = -2.0 * F * inv
    # dF/dx_j = Fi * (-K_j) + Fg * dgap/dx_j, dgap/d(zg, vg, ze, ve) = (-1, 0, 1, 0)
    dF = -Fi[None, :] * KT
    dF[0] -= Fg
    dF[2] += Fg
    J = np.zeros((Y.shape[1], 4, 4))
    J[:, 0, 1] = 1.0
    J[:, 1, :] = plant.phi2 * dF.T
    J[:, 1, 0] -= plant.w2
    J[:, 1, 1] -= plant.two_eta_w
    J[:, 2, 3] = 1.0
    J[:, 3, :] = -dF.T / plant.m_e
    return f, J
