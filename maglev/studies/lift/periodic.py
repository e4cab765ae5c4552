"""Periodic responses of the lift model: one orbit, frequency curves and parameter sweeps, by harmonic
balance and shooting (:mod:`maglev.periodic`, ``method = "hb" | "shooting" | "auto"``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ... import periodic
from ...models.lift import LiftParams, require_stable_equilibrium
from ...parameters import positive_number
from ...periodic.results import Curve, PeriodicSolution
from .problem import LiftModel

Callback = Callable[[PeriodicSolution, float], Any]


def periodic_solution(params: LiftParams, f: float, *, force: str = "taylor3", harmonics: int = 5,
                      initial: PeriodicSolution | None = None, stability: bool = True, method: str = "hb",
                      h_check: bool = periodic.orbit.H_CHECK) -> PeriodicSolution:
    """The periodic response at lift frequency ``f`` [Hz] (harmonic balance by default; ``shooting``, or
    ``auto``: shooting where the orbit switches or where ``H + 2`` harmonics move it); ``h_check`` (on by
    default, as in Study C) compares with ``H + 2`` harmonics."""
    f = positive_number(f, "f", "Hz")
    periodic.curves.check_method(method)
    require_stable_equilibrium(params)
    return periodic.periodic_solution(LiftModel(params, force), f, method=method, harmonics=harmonics,
                                      initial=initial, stability=stability, h_check=h_check)


def frequency_response(params: LiftParams, fmin: float = 0.2, fmax: float = 30.0, *, force: str = "taylor3",
                       harmonics: int = 5, stability: bool = True, callback: Callback | None = None,
                       max_points: int | None = None, h_check: bool = True, method: str = "auto",
                       agreement: bool = True, draft: Callable[[Curve], Any] | None = None) -> Curve:
    """Amplitude-frequency curve from ``fmin`` to ``fmax`` [Hz] (see :func:`maglev.periodic.frequency_response`,
    ``draft`` included)."""
    return periodic.frequency_response(LiftModel(params, force), fmin, fmax, method=method, harmonics=harmonics,
                                       stability=stability, callback=callback, max_points=max_points,
                                       h_check=h_check, agreement=agreement, draft=draft)


def parameter_sweep(params: LiftParams, name: str, start: float, stop: float, *, f: float,
                    force: str = "taylor3", harmonics: int = 5, stability: bool = True,
                    callback: Callback | None = None, max_points: int | None = None, h_check: bool = True,
                    method: str = "auto", agreement: bool = True) -> Curve:
    """Periodic solutions at fixed ``f`` while ``name`` (``C_L kp kd A0``) goes from ``start`` to ``stop``."""
    return periodic.parameter_sweep(LiftModel(params, force), name, start, stop, f=f, method=method,
                                    harmonics=harmonics, stability=stability, callback=callback,
                                    max_points=max_points, h_check=h_check, agreement=agreement)
