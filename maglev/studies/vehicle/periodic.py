"""The whole car's nonlinear periodic response to the aerodynamic lift, by the periodic-orbit layer.

The lift ``A0 sin(2 pi f t)`` per levitation point acts on the car body with its pitch moment (the front/rear
split ``lift_front``; :func:`maglev.models.vehicle.lift_loads`). Every magnet keeps its own force model at its
own static load, on its own gap and current (:func:`maglev.models.vehicle.vehicle_system`: one
:class:`~maglev.models.system.GapLaws`), so harmonic balance and shooting solve the same car the modes and the
ride linearise, nothing copied: :class:`VehicleModel` is the car's :class:`~maglev.periodic.OrbitModel` and
the layer does the rest (the amplitude homotopy, continuation with fold detection, the H check, the methods'
agreement, Floquet stability, the validity indicators of every magnet).

A curve reports one gap: that of the magnet whose gap moves most under a steady lift (on a symmetric car the
front one). The validity indicators (peak gap against ``delta0``, current, rail contact, the current at zero
or saturated) are the worst magnet's; :func:`magnet_margins` lists them per magnet.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property

import numpy as np

from ... import periodic
from ...models.magnet_force import check_force_model
from ...models.vehicle import DofMap, VehicleParams, lift_loads, require_stable_equilibrium, state_matrix
from ...models.vehicle import vehicle_system as _vehicle_system
from ...parameters import positive_number
from ...periodic import OrbitModel
from ...periodic.model import linear_response
from ...periodic.results import Curve, PeriodicSolution
from .linear import POSITIONS

SWEEP_SCALES = {"A0": 1.0e4, "kp": 1000.0, "kd": 10.0, "C_L": 1.0, "lift_front": 0.1}
SWEEP_UNITS = {"A0": "N", "kp": "A/m", "kd": "A s/m", "C_L": "-", "lift_front": "-"}


class VehicleModel(OrbitModel):
    """The whole car (:mod:`maglev.models.vehicle`) as an orbit model: several magnets, each with its law."""

    sweep_scales = SWEEP_SCALES
    sweep_units = SWEEP_UNITS
    boundary_kinds = ()  # the stability boundaries of the car are not offered (one levitation point has them)

    def __init__(self, params: VehicleParams, force: str = "taylor3"):
        super().__init__(params, check_force_model(force))
        self.dofs = DofMap(params.layout).names()

    def __setstate__(self, state: dict) -> None:
        super().__setstate__(state)
        self.dofs = DofMap(self.params.layout).names()

    def build(self):
        return _vehicle_system(self.params, self.force)

    def require_stable(self) -> None:
        require_stable_equilibrium(self.params)

    def equilibrium_eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(state_matrix(self.params))

    def equilibrium_stable(self) -> bool:
        return bool(np.max(self.equilibrium_eigenvalues().real) < 0)

    @property
    def law(self):
        return self.system.laws

    @cached_property
    def F_ref(self) -> float:
        """The force scale [N]: the lift on the whole body (``N M`` levitation points), at least 1 % of their
        static magnet force."""
        p = self.params
        return p.layout.n_magnets * max(float(p.A0), 0.01 * float(p.derived().F0))

    @cached_property
    def dof_scale(self) -> np.ndarray:
        """Per DOF [m]: the largest static deflection under ``F_ref`` as a bounce force, as a pitch moment
        ``F_ref L / 4`` and as one magnet's share of it pitching each frame (``F_ref / (N M)`` times the magnet
        spacing; a symmetric lift pitches no frame linearly, but the magnets' unequal nonlinear forces do): the
        lift acts on two DOFs of the body, so one forced DOF would leave the others' scale at nothing. Raised
        to the linear response at :attr:`scale_frequencies`."""
        sysm, p = self.system, self.params
        dm = DofMap(p.layout)
        scale = np.full(self.n, 1e-12)
        cases = [(0, 1.0), (dm.theta, 0.25 * p.body_length)]
        cases += [(dm.frame_pitch(i), p.magnet_spacing / p.layout.n_magnets) for i in range(dm.N)]
        for j, size in cases:
            if j is None:
                continue
            load = np.zeros(self.n)
            load[j] = self.F_ref * size
            scale = np.maximum(scale, np.abs(np.linalg.solve(sysm.K, load)))
        for w in self.scale_frequencies:
            scale = np.maximum(scale, np.abs(linear_response(sysm, w, self.F_ref)))
        return scale

    @cached_property
    def reported_magnet(self) -> int:
        """The magnet whose gap a curve reports: the largest gap change under a steady lift (front first)."""
        sysm = self.system
        static = np.linalg.solve(sysm.K, lift_loads(self.params))
        return int(np.argmax(np.round(np.abs(self.law.b @ static) / max(np.abs(self.law.b @ static).max(), 1e-300),
                                      12)))

    @property
    def gap_row(self) -> np.ndarray:
        return self.law.b[self.reported_magnet]

    @cached_property
    def stroke_row(self) -> np.ndarray:
        """Every module's secondary-suspension stroke (body at the module less its frame), one row each."""
        p, dm = self.params, DofMap(self.params.layout)
        rows = []
        for i, x in enumerate(p.layout.x_modules):
            r = dm.body_row(float(x), p.layout)
            r[dm.frame(i)] -= 1.0
            rows.append(r)
        return np.array(rows)

    @property
    def scale_frequencies(self) -> tuple[float, ...]:
        return (float(self.params.omega1),) if self.params.flexible else ()


def _model(params: VehicleParams, force: str) -> VehicleModel:
    require_stable_equilibrium(params)
    return VehicleModel(params, force)


def periodic_solution(params: VehicleParams, f: float, *, force: str = "taylor3", harmonics: int = 5,
                      stability: bool = True, h_check: bool = True, initial: PeriodicSolution | None = None,
                      method: str = "hb") -> PeriodicSolution:
    """The car's periodic response to the lift at ``f`` [Hz] (``h_check``: compared with ``H + 2`` harmonics)."""
    f = positive_number(f, "f", "Hz")
    periodic.curves.check_method(method)
    model = _model(params, force)
    return periodic.periodic_solution(model, f, method=method, harmonics=harmonics, initial=initial,
                                      stability=stability, h_check=h_check)


def frequency_response(params: VehicleParams, fmin: float = 0.2, fmax: float = 30.0, *, force: str = "taylor3",
                       harmonics: int = 5, stability: bool = True, h_check: bool = True,
                       callback: Callable | None = None, max_points: int | None = None, method: str = "auto",
                       agreement: bool = True) -> Curve:
    """The car's amplitude-frequency curve from ``fmin`` to ``fmax`` [Hz] (see
    :func:`maglev.periodic.frequency_response`)."""
    return periodic.frequency_response(_model(params, force), fmin, fmax, method=method, harmonics=harmonics,
                                       stability=stability, callback=callback, max_points=max_points,
                                       h_check=h_check, agreement=agreement)


def body_amplitudes(sol: PeriodicSolution) -> dict[str, float]:
    """First-harmonic amplitude [m] of the body's displacement at its front, centre and rear (:data:`POSITIONS`)."""
    p = sol.model.params
    lay, dm = p.layout, DofMap(p.layout)
    half = 0.5 * p.body_length
    out = {}
    for name, x in zip(POSITIONS, (half, 0.0, -half), strict=True):
        r = dm.body_row(x, lay)
        out[name] = float(math.hypot(r @ sol.cos[:, 0], r @ sol.sin[:, 0]))
    return out


def solution_dict(sol: PeriodicSolution) -> dict:
    """The orbit's JSON (:meth:`PeriodicSolution.to_dict`) with the body at its front, centre and rear
    (``body``, first-harmonic amplitude [m]), the reported magnet and every magnet's margins (``magnets``)."""
    d = dict(sol.to_dict())
    d["body"] = {k: [v] for k, v in body_amplitudes(sol).items()}
    d["reported_magnet"] = sol.model.params.layout.label(sol.model.reported_magnet)
    d["magnets"] = magnet_margins(sol)
    return d


def magnet_margins(sol: PeriodicSolution) -> list[dict]:
    """Per magnet of the car's orbit ``sol``: its peak gap change against ``delta0``, its current's range and
    the shares of the period it is clipped or in contact (``bounded``), sampled on one period."""
    model = sol.model
    law, mags = model.law, model.magnet
    n = 1024
    t = 2 * math.pi * np.arange(n) / n / sol.omega
    q, v = sol.displacement(t), sol.velocity(t)
    s, sd, i = law.b @ q, law.b @ v, law.cq @ q + law.cv @ v
    cur = mags.current_at(i)
    lay = model.params.layout
    out = []
    for k, sh in enumerate(mags.shares_each(s, sd, i)):
        out.append({"magnet": lay.label(k), "x": float(lay.x_magnets.flat[k]),
                    "peak_gap_change": float(np.abs(s[k]).max()), "gap_margin": float(1 - np.abs(s[k]).max()
                                                                                   / model.delta0),
                    "current_min": float(cur[k].min()), "current_max": float(cur[k].max()),
                    "I0": float(mags.magnets[k].I0), **{key: float(x) for key, x in sh.items()}})
    return out


__all__ = ["VehicleModel", "periodic_solution", "frequency_response", "magnet_margins", "body_amplitudes",
           "solution_dict"]
