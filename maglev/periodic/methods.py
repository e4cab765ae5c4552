"""The method protocol of the periodic-orbit layer: what harmonic balance (:class:`~.hb.HarmonicBalance`)
and shooting (:class:`~.shooting.Shooting`) both offer, and the one place a method's name becomes a method.

A name (``"hb"``, ``"shooting"``, or the policy ``"auto"`` that hands over between them) is accepted at the
API and CLI boundary and checked once by :func:`check_method`; inside the layer a method is an object, and
what differs between the two is asked of it (:attr:`Method.integrates`, :meth:`Method.compiled_corrector`),
not read from its name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from ..errors import ParameterError
from .hb import HarmonicBalance
from .shooting import Shooting

#: the methods by the name their results carry
METHODS_BY_NAME = {HarmonicBalance.name: HarmonicBalance, Shooting.name: Shooting}
AUTO = "auto"  # harmonic balance, shooting where the orbit switches or more harmonics move it
METHOD_NAMES = (*METHODS_BY_NAME, AUTO)


class Method(Protocol):
    """One way to find a periodic orbit: unknowns ``u`` in its own units, a residual with Jacobians."""

    name: str  # the label its solutions carry ("hb", "shooting")
    integrates: bool  # its residual integrates the flow: it can warm up towards an orbit, and it stops where
    #                   the gap closes (so it needs no gap check of its own)

    @property
    def size(self) -> int: ...

    def scaling(self, dof_scale: np.ndarray | None = None, residual: float | None = None): ...

    def evaluate(self, u: np.ndarray, omega: float, mu: float = 1.0, jacobian: bool = True): ...

    def forcing_derivative(self, u: np.ndarray, omega: float, mu: float) -> np.ndarray: ...

    def guess(self, omega: float) -> np.ndarray: ...

    def unknowns(self, sol) -> np.ndarray: ...

    def peak_gap(self, u: np.ndarray, omega: float) -> float | None: ...

    def current_reverses(self, u: np.ndarray, omega: float) -> bool: ...

    def switches(self, u: np.ndarray, omega: float) -> bool: ...

    def solution(self, u: np.ndarray, omega: float, *, stability: bool = True, converged: bool = True,
                 message: str = ""): ...

    def compiled_corrector(self, lam_kind: int, omega_ref: float) -> Callable | None:
        """A factory ``(su, sr) -> corrector`` of the continuation's corrector compiled for this method's
        residual in the continuation parameter ``lam_kind``, or ``None`` when it has none."""


def check_method(method: str) -> str:
    """``method`` when it names a method or the ``auto`` policy; one clear error otherwise."""
    if method not in METHOD_NAMES:
        raise ParameterError(f"unknown method {method!r} (choose one of {', '.join(METHOD_NAMES)})")
    return method


def method_class(name: str) -> type:
    """The class of the method ``name`` (``hb`` or ``shooting``)."""
    if name not in METHODS_BY_NAME:
        raise ParameterError(f"unknown method {name!r} (choose one of {', '.join(METHODS_BY_NAME)})")
    return METHODS_BY_NAME[name]


__all__ = ["AUTO", "METHOD_NAMES", "METHODS_BY_NAME", "Method", "check_method", "method_class"]
