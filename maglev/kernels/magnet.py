"""The one definition of the magnet's force laws (and the Duffing spring), compiled.

A law is evaluated on the air-gap change ``s`` (positive opens the gap), its
rate ``sd`` and the coil current deviation ``i`` (``I0 + i`` is the current;
the controller decides ``i``: PD ``i = kp s + kd sd``, or full-state
feedback). It returns the *remainder* of the force change beyond its linear
part ``Ki i - Kz s`` (which the linear matrices carry), and the three partial
derivatives::

    g = dF(s, sd, i) - (Ki i - Kz s),    g_s, g_sd, g_i

with ``F = G (I0 + i)^2 / (delta0 + s)^2``, ``dF = F - F0``,
``Ki = 2 G I0 / delta0^2``, ``Kz = 2 G I0^2 / delta0^3``. The kinds:

- ``LINEAR``: ``g = 0``;
- ``TAYLOR3``: the third-order expansion of ``F`` in ``s`` and ``i`` (with the
  PD law substituted, the paper's ``mu1..mu8`` expansion);
- ``EXACT``: the rational force (NaN once the gap is closed);
- ``BOUNDED``: a physical magnet: current clipped to ``[0, i_max]``, the
  force evaluated at ``max(gap, skid_gap)``, a stiff rail contact below
  ``skid_gap`` and a set-down contact beyond ``gap_max`` (stiffness
  ``k_contact``, damping ``c_contact`` while the contact closes);
- ``CUBIC``: the Duffing spring ``g = c3 s^3`` (no magnet).

Piecewise laws have *switching surfaces*, all linear in ``(s, sd, i)``
(:data:`SURFACES`): 0 ``I0 + i`` (current at zero below), 1 ``I0 + i - i_max``
(saturated above), 2 ``delta0 + s - skid_gap`` (rail contact below),
3 ``delta0 + s - gap_max`` (set down above), 4 ``sd`` (the contact closes or
opens). ``mode[k]`` forces the side (+1 / -1) of surface ``k``; 0 takes it
from the state. Event-located integration passes the mode it is in, so each
mode's field is smooth up to (and a little past) its surfaces.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

KIND_LINEAR, KIND_TAYLOR3, KIND_EXACT, KIND_BOUNDED, KIND_CUBIC = 0, 1, 2, 3, 4
LAW_KINDS = {"linear": KIND_LINEAR, "taylor3": KIND_TAYLOR3, "exact": KIND_EXACT, "bounded": KIND_BOUNDED,
             "cubic": KIND_CUBIC}

# layout of the parameter vector ``prm``
P_G, P_I0, P_D0, P_IMAX, P_SKID, P_GMAX, P_KC, P_CC, P_KI, P_KZ, P_C3 = range(11)
N_PRM = 11
N_SURFACES = 5  # of the bounded law; the smooth laws have none
SURFACES = ("current_zero", "saturated", "rail_contact", "set_down", "contact_rate")


@njit(cache=True, inline="always")
def _side(mode, k, h):
    """The side (+1 / -1) of surface ``k``: forced by ``mode[k]``, or the sign of ``h`` (0 counts as -1)."""
    m = mode[k]
    if m != 0:
        return m
    return 1 if h > 0.0 else -1


@njit(cache=True, inline="always")
def _taylor3(prm, s, i):
    G, I0, d0 = prm[P_G], prm[P_I0], prm[P_D0]
    k2 = G / (d0 * d0)
    a = I0 / d0
    # dF / k2 = 2 I0 i + i^2 - 2 I0^2 s/d0 - 4 I0 s i/d0 - 2 s i^2/d0 + 3 I0^2 s^2/d0^2 + 6 I0 s^2 i/d0^2
    #           - 4 I0^2 s^3/d0^3; the first and third terms are the linear part
    g = k2 * (i * i - 4.0 * a * s * i - 2.0 * s * i * i / d0 + 3.0 * a * a * s * s + 6.0 * a * s * s * i / d0
              - 4.0 * a * a * s * s * s / d0)
    gs = k2 * (-4.0 * a * i - 2.0 * i * i / d0 + 6.0 * a * a * s + 12.0 * a * s * i / d0
               - 12.0 * a * a * s * s / d0)
    gi = k2 * (2.0 * i - 4.0 * a * s - 4.0 * s * i / d0 + 6.0 * a * s * s / d0)
    return g, gs, 0.0, gi


@njit(cache=True, inline="always")
def _exact(prm, s, i):
    if not prm[P_D0] + s > 0.0:
        nan = np.nan
        return nan, nan, nan, nan
    return _exact_open(prm, s, i)


@njit(cache=True, inline="always")
def _exact_open(prm, s, i):
    """:func:`_exact` with the gap open (plain arithmetic: its Python original also takes arrays)."""
    G, I0, d0 = prm[P_G], prm[P_I0], prm[P_D0]
    w = d0 + s
    u = I0 + i
    inv = 1.0 / w
    Gu = G * u * inv * inv
    F = Gu * u
    F0 = G * I0 * I0 / (d0 * d0)
    g = F - F0 - (prm[P_KI] * i - prm[P_KZ] * s)
    return g, -2.0 * F * inv + prm[P_KZ], 0.0, 2.0 * Gu - prm[P_KI]


@njit(cache=True, inline="always")
def _bounded(prm, s, sd, i, mode):
    G, I0, d0 = prm[P_G], prm[P_I0], prm[P_D0]
    i_max, skid, gmax, k, c = prm[P_IMAX], prm[P_SKID], prm[P_GMAX], prm[P_KC], prm[P_CC]
    demand = I0 + i
    gap = d0 + s
    low = _side(mode, 0, demand)  # +1: demand above zero
    high = _side(mode, 1, demand - i_max)  # +1: demand above i_max
    rail = _side(mode, 2, gap - skid) < 0  # the skids touch the rail
    down = _side(mode, 3, gap - gmax) > 0  # set down
    if low < 0:
        u, free = 0.0, False
    elif high > 0:
        u, free = i_max, False
    else:
        u, free = demand, True
    w = skid if rail else gap
    inv = 1.0 / w
    Gu = G * u * inv * inv
    F = Gu * u
    dF = F - G * I0 * I0 / (d0 * d0)
    dFs = 0.0 if rail else -2.0 * F * inv
    dFi = 2.0 * Gu if free else 0.0
    dFsd = 0.0
    if rail or down:
        closing = _side(mode, 4, sd) < 0 if rail else _side(mode, 4, sd) > 0
        if rail:
            dF -= k * (skid - gap)
        else:
            dF += k * (gap - gmax)
        dFs += k
        if closing and c > 0.0:
            dF += c * sd
            dFsd = c
    return (dF - (prm[P_KI] * i - prm[P_KZ] * s), dFs + prm[P_KZ], dFsd, dFi - prm[P_KI])


@njit(cache=True, inline="always")
def law_value(kind, prm, s, sd, i, mode):
    """``(g, g_s, g_sd, g_i)`` of law ``kind`` at one state (see the module doc); ``mode`` forces sides."""
    if kind == KIND_TAYLOR3:
        return _taylor3(prm, s, i)
    if kind == KIND_EXACT:
        return _exact(prm, s, i)
    if kind == KIND_BOUNDED:
        return _bounded(prm, s, sd, i, mode)
    if kind == KIND_CUBIC:
        c3 = prm[P_C3]
        return c3 * s * s * s, 3.0 * c3 * s * s, 0.0, 0.0
    return 0.0, 0.0, 0.0, 0.0


@njit(cache=True)
def law_samples(kind, prm, s, sd, i):
    """:func:`law_value` on arrays of samples (sides from the state): four arrays like ``s``."""
    n = s.size
    g = np.empty(n)
    gs = np.empty(n)
    gsd = np.empty(n)
    gi = np.empty(n)
    mode = np.zeros(N_SURFACES, dtype=np.int64)
    for k in range(n):
        g[k], gs[k], gsd[k], gi[k] = law_value(kind, prm, s[k], sd[k], i[k], mode)
    return g, gs, gsd, gi


@njit(cache=True)
def taylor_error_terms(prm, s, i):
    """``(max |dF_taylor - dF_exact|, max |dF_exact|)`` [N] over samples ``s`` [m], ``i`` [A], each NaN if
    one of its terms is (as numpy's ``max``; the gap must stay open, ``s > -delta0``)."""
    ki, kz = prm[P_KI], prm[P_KZ]
    num, den = 0.0, 0.0
    for k in range(s.size):
        ex = _exact(prm, s[k], i[k])[0]
        d, f = abs(_taylor3(prm, s[k], i[k])[0] - ex), abs(ex + ki * i[k] - kz * s[k])
        num = d if (d > num or math.isnan(d)) and not math.isnan(num) else num
        den = f if (f > den or math.isnan(f)) and not math.isnan(den) else den
    return num, den


@njit(cache=True)
def phase_counts(prm, s, i):
    """Numbers of samples with the current demand ``I0 + i`` at or below zero, at or above ``i_max``, the gap
    ``delta0 + s`` below ``skid_gap`` and above ``gap_max`` (``s`` [m], ``i`` [A])."""
    I0, d0, i_max, skid, gmax = prm[P_I0], prm[P_D0], prm[P_IMAX], prm[P_SKID], prm[P_GMAX]
    zero, sat, rail, down = 0, 0, 0, 0
    for k in range(s.size):
        u, gap = I0 + i[k], d0 + s[k]
        zero += u <= 0.0
        sat += u >= i_max
        rail += gap < skid
        down += gap > gmax
    return zero, sat, rail, down


def parameter_vector(*, G: float = 0.0, I0: float = 0.0, delta0: float = 1.0, i_max: float = np.inf,
                     skid_gap: float = 0.0, gap_max: float = np.inf, k_contact: float = 0.0,
                     c_contact: float = 0.0, c3: float = 0.0) -> np.ndarray:
    """The ``prm`` vector of a law (``Ki``, ``Kz`` follow from ``G``, ``I0`` and ``delta0``)."""
    prm = np.zeros(N_PRM)
    prm[P_G], prm[P_I0], prm[P_D0] = G, I0, delta0
    prm[P_IMAX], prm[P_SKID], prm[P_GMAX], prm[P_KC], prm[P_CC] = i_max, skid_gap, gap_max, k_contact, c_contact
    prm[P_KI] = 2.0 * G * I0 / delta0**2
    prm[P_KZ] = prm[P_KI] * I0 / delta0
    prm[P_C3] = c3
    return prm


def surfaces(kind: int, prm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The switching surfaces of a law as ``h = A (s, sd, i) + h0``: ``(A (k, 3), h0 (k,))``.

    Smooth laws have none. The contact-rate surface is left out without contact damping (the field
    is then continuous across it).
    """
    if kind != KIND_BOUNDED:
        return np.zeros((0, 3)), np.zeros(0)
    I0, d0 = prm[P_I0], prm[P_D0]
    A = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    h0 = np.array([I0, I0 - prm[P_IMAX], d0 - prm[P_SKID], d0 - prm[P_GMAX], 0.0])
    if not prm[P_CC] > 0.0:
        return A[:4], h0[:4]
    return A, h0
