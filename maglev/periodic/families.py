"""What a curve continues: the frequency (:class:`FrequencyFamily`), one model parameter at a fixed
frequency (:class:`SweepFamily`) or the forcing amplitude from zero (:class:`ForcingFamily`, the
homotopy that starts a point Newton cannot reach).

A family turns a method (harmonic balance or shooting, see :class:`MethodSpec`) into the function the
continuation follows, ``fun(u, lam) -> (R, dR/du, dR/dlam)``, with one scaling for the whole curve, and
says what a value is (``f`` in Hz, or the parameter in its unit), how to name it and which values are
outside the curve's range. It knows nothing of a study beyond the :class:`~.model.OrbitModel` protocol.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import MaglevError
from ..kernels.corrector import LOG
from ..status import Status
from .methods import method_class
from .model import OrbitModel, linear_response
from .shooting import RTOL, quiet_phase, switch_phases

OMEGA_REF = 2.0 * math.pi  # rad/s: the frequency scale of the continuation (1 Hz)
CACHE = 8  # methods kept per sweep (the corrector asks for lam and lam + dl, a few steps at a time)


@dataclass(frozen=True)
class MethodSpec:
    """How to build each method for a model: harmonics of harmonic balance, segments of shooting."""

    harmonics: int = 5
    segments: int = 1
    rtol: float = RTOL  # shooting's integrator

    def make(self, name: str, model: OrbitModel):
        cls = method_class(name)
        if cls.integrates:
            return cls(model, self.segments, self.rtol, reported_harmonics=self.harmonics)
        return cls(model, self.harmonics)


def _nan(n: int):
    return np.full(n, np.nan), np.full((n, n), np.nan), np.full(n, np.nan)


class FrequencyFamily:
    """Orbits of one model against the forcing frequency; ``lam = ln(omega / OMEGA_REF)``."""

    parameter, unit = "f", "Hz"
    turn_back_on_reversal = False  # (a frequency curve does not stop where its branch turns onto such orbits)
    corners = True  # with a switching force: damped Newton and jumps across the corners of the branch

    def __init__(self, model: OrbitModel, spec: MethodSpec):
        self.model, self.spec = model, spec
        self.section = 0.0  # shooting's section tau0 (see :func:`anchor`)
        self._methods: dict[str, object] = {}

    def method(self, name: str, lam: float | None = None):
        m = self._methods.get(name)
        if m is None:
            m = self._methods[name] = self.spec.make(name, self.model)
        if m.integrates:  # shooting's section
            m.tau0 = self.section
        return m

    def anchor(self, sol) -> None:
        """Put shooting's section in the quietest stretch of ``sol``'s period (see :mod:`.shooting`)."""
        self.section = quiet_phase(switch_phases(self.model, sol))

    def lam(self, f: float) -> float:
        return math.log(2 * math.pi * f / OMEGA_REF)

    def value(self, lam: float) -> float:
        return OMEGA_REF * math.exp(lam) / (2 * math.pi)

    def omega(self, lam: float) -> float:
        return OMEGA_REF * math.exp(lam)

    def model_at(self, lam: float) -> OrbitModel:
        return self.model

    @staticmethod
    def value_of(sol) -> float:
        return sol.f

    def scaling(self, name: str):
        return self.method(name).scaling()

    def fun(self, name: str):
        method = self.method(name)

        def fun(u: np.ndarray, lam: float):
            if not -30.0 < lam < 30.0:  # a corrector that ran away: no frequency there
                return _nan(u.size)
            w = OMEGA_REF * math.exp(lam)
            R, J, Jw = method.evaluate(u, w)
            return R, J, Jw * w

        corrector = method.compiled_corrector(LOG, OMEGA_REF)  # the same corrector compiled, if it has one
        if corrector is not None:
            fun.scaled_corrector = corrector
        return fun

    def verdict(self, lam: float, branch: int, lam_from: float):
        """Whether a value is outside the curve: no point outside ``[fmin, fmax]``."""
        if branch == 0 and lam < lam_from - 1e-9:
            return Status.TURNED_BACK, f"the branch turned back to fmin = {self.value(lam_from):g} Hz " \
                                       "(it folded back near resonance)"
        if branch == 1 and lam > lam_from + 1e-9:
            return Status.TURNED_BACK, f"the branch turned back to fmax = {self.value(lam_from):g} Hz"
        return None

    # --- words ---------------------------------------------------------------------------------------
    def label(self, end: int, f: float) -> str:
        return f"{('fmin', 'fmax')[end]} = {f:g} Hz"

    def at(self, f: float) -> str:
        return f"f = {f:.5g} Hz"

    def fold_at(self, f: float) -> str:
        return f"{f:.4g} Hz"

    def fmt(self, f: float) -> str:
        return f"{f:.4g} Hz"

    end_names = ("fmin", "fmax")
    fold_prefix = True  # branch 0 says where it folded before why it stopped


class SweepFamily:
    """Orbits at a fixed frequency against one parameter ``name``; ``lam = value / scale``.

    The unknowns are scaled by the response's size over the sweep, not by the static deflection: near a
    resonance the orbit is many times the static deflection, and with static scales the arclength is
    almost all coefficient change (an A0 sweep at 1 Hz took ~1000 points). Per DOF, the largest linear
    response at the sweep's ends (at least the static deflection) is used.
    """

    unit = ""
    turn_back_on_reversal = True
    corners = False

    def __init__(self, model: OrbitModel, spec: MethodSpec, name: str, omega: float, ends: tuple[float, float]):
        self.model, self.spec, self.parameter, self.omega_fixed = model, spec, name, omega
        self.scale = model.sweep_scales[name]
        self.unit = model.sweep_units[name]
        self.lo, self.hi = min(ends), max(ends)
        ref = model.replace(**{name: ends[0]})
        ds = ref.dof_scale.copy()
        for v in ends:
            ds = np.maximum(ds, linear_response(model.replace(**{name: v}).system, omega))
        self.ref, self.dof_scale = ref, ds
        self.section = 0.0
        self._methods: dict[tuple[str, float], object] = {}

    def anchor(self, sol) -> None:
        self.section = quiet_phase(switch_phases(self.ref, sol))

    def lam(self, v: float) -> float:
        return v / self.scale

    def value(self, lam: float) -> float:
        return lam * self.scale

    def omega(self, lam: float) -> float:
        return self.omega_fixed

    def model_at(self, lam: float) -> OrbitModel:
        return self.model.replace(**{self.parameter: lam * self.scale})

    def value_of(self, sol) -> float:
        return float(getattr(sol.params, self.parameter))

    def method(self, name: str, lam: float):
        key = (name, lam)
        m = self._methods.get(key)
        if m is None:
            if len(self._methods) > CACHE:
                self._methods.clear()
            m = self._methods[key] = self.spec.make(name, self.model.replace(**{self.parameter: lam * self.scale}))
        if m.integrates:  # shooting's section
            m.tau0 = self.section
        return m

    def scaling(self, name: str):
        return self.spec.make(name, self.ref).scaling(self.dof_scale, self.ref.F_ref)

    def fun(self, name: str):
        w = self.omega_fixed

        def fun(u: np.ndarray, lam: float):
            try:
                R, J, _ = self.method(name, lam).evaluate(u, w)
                dl = 1e-6 * max(1.0, abs(lam))
                R2 = self.method(name, lam + dl).evaluate(u, w, jacobian=False)
            except MaglevError:  # a parameter value without an equilibrium: no residual there
                return _nan(u.size)
            return R, J, (R2 - R) / dl

        return fun

    def verdict(self, lam: float, branch: int, lam_from: float):
        """Outside ``[from, to]``, a value the model refuses, or an unstable equilibrium."""
        name, val = self.parameter, lam * self.scale
        tol = 1e-9 * (self.hi - self.lo)
        if not (self.lo - tol <= val <= self.hi + tol):
            return Status.TURNED_BACK, f"the branch turned back and left the sweep range at {name} = {val:.4g} " \
                                       "(it folded)"
        try:
            m = self.model.replace(**{name: val})
        except MaglevError as exc:
            return f"stopped at {name} = {val:.4g}: {exc}"
        if not m.equilibrium_stable():
            return f"stopped at {name} = {val:.4g}: the equilibrium becomes unstable"
        return None

    # --- words ---------------------------------------------------------------------------------------
    def label(self, end: int, v: float) -> str:
        return f"{self.parameter} = {v:g}"

    def at(self, v: float) -> str:
        return f"{self.parameter} = {v:.5g}"

    def fold_at(self, v: float) -> str:
        return f"{self.parameter} = {v:.4g}"

    def fmt(self, v: float) -> str:
        return f"{self.parameter} = {v:.4g}"

    end_names = ("start", "stop")
    fold_prefix = False


class ForcingFamily:
    """The forcing amplitude scaled by ``mu`` from 0 (the equilibrium) to 1, at one model and frequency."""

    def __init__(self, method, omega: float):
        self.method_, self.omega_fixed = method, omega

    def fun(self):
        m, w = self.method_, self.omega_fixed

        def fun(u: np.ndarray, mu: float):
            R, J, _ = m.evaluate(u, w, mu)
            return R, J, m.forcing_derivative(u, w, mu)

        return fun
