"""Study B as the dashboard runs it today: analyse the loop, then simulate it if stable; its exports.

TO MOVE to the library: ``analyse_and_simulate`` becomes
``maglev.studies.guideway.analyse_and_simulate(params, K, **sim_kwargs)``,
``sim_csv`` becomes ``sim.table().csv()`` (the same columns as ``maglev
guideway sim --csv``) and ``sim_json`` the run's own JSON form. The panel
calls only these three functions, so the switch is a change here and nowhere
else.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maglev.errors import UnstableEquilibriumError
from maglev.models.guideway import GuidewayParams
from maglev.results import csv_text
from maglev.studies import guideway as study

SCENARIO = "liftoff"


@dataclass
class GuidewayRequest:
    params: GuidewayParams
    K: np.ndarray
    initial_gap: float  #: [m]
    t_end: float  #: [s]
    current: str  #: one of ``study.CURRENT_SOURCES``


@dataclass
class GuidewayResult:
    request: GuidewayRequest
    loop: study.ClosedLoopAnalysis
    sim: study.GuidewaySim | None  #: None when the loop is unstable
    open_poles: np.ndarray
    seconds: float = 0.0


def analyse_and_simulate(req: GuidewayRequest) -> GuidewayResult:
    """Closed-loop poles first; the lift-off run only when the loop is stable."""
    loop = study.closed_loop(req.params, req.K, current=req.current)
    ol = study.open_loop(req.params)
    open_poles = np.asarray(ol.poles4 if req.current == "ideal" else ol.poles)
    if not loop.stable:
        return GuidewayResult(req, loop, None, open_poles)
    try:
        sim = study.simulate(req.params, req.K, scenario=SCENARIO, initial_gap=req.initial_gap, t_end=req.t_end, current=req.current)
    except UnstableEquilibriumError:  # e.g. stable on the ideal current source, unstable with the coil
        return GuidewayResult(req, loop, None, open_poles)
    return GuidewayResult(req, loop, sim, open_poles)


def sim_csv(sim: study.GuidewaySim) -> str:
    """The simulated series as CSV with units in the header."""
    return csv_text(
        ["t [s]", "gap [m]", "z_e [m]", "z_g [m]", "current [A]", "force [N]"],
        [sim.t, sim.gap, sim.z_e, sim.z_g, sim.current, sim.force],
    )


def sim_json(res: GuidewayResult) -> dict:
    """The run, its request, poles and indices as a JSON-ready dict."""
    sim, req = res.sim, res.request
    return {
        "study": "B (elastic guideway)",
        "parameters": req.params.as_dict(),
        "K": req.K,
        "scenario": {"name": SCENARIO, "initial_gap_m": req.initial_gap, "t_end_s": req.t_end, "current": req.current},
        "units": {"t": "s", "gap": "m", "z_e": "m", "z_g": "m", "current": "A", "force": "N", "alpha": "m·s", "beta": "m·s", "gamma": "m·s"},
        "poles": np.asarray(res.loop.poles),
        "zeros": np.asarray(res.loop.zeros),
        "indices": sim.indices,
        "ripple": sim.ripple,
        "settling_time": sim.settling_time,
        "series": {"t": sim.t, "gap": sim.gap, "z_e": sim.z_e, "z_g": sim.z_g, "current": sim.current, "force": sim.force},
    }
