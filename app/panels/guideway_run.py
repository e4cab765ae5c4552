"""Study B as the dashboard asks for it: one request, the library's analysed run, its exports.

The computation is :func:`maglev.studies.guideway.analyse_and_simulate`
(closed-loop poles first; the nonlinear run only when the loop is stable);
an unstable loop is run only on request (``allow_unstable``, until the gap
closes; never a success). The exports are the run's own forms: ``sim.table().csv()`` (the columns of
``maglev guideway sim --csv``) and ``GuidewayRun.to_dict()`` (its one JSON
form). This module only carries the panel's request and the time it took.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from maglev.models.guideway import GuidewayParams
from maglev.results import dumps
from maglev.status import Status
from maglev.studies import guideway as study

SCENARIO_LABELS = {
    "liftoff": "lift-off from rest",
    "step": "reference step of the gap",
    "disturbance": "disturbance force (gust) on the magnet",
}


@dataclass
class GuidewayRequest:
    params: GuidewayParams
    K: np.ndarray
    initial_gap: float  #: [m] (lift-off only)
    t_end: float  #: [s]
    current: str  #: one of ``study.CURRENT_SOURCES``
    scenario: str = "liftoff"  #: one of ``study.SCENARIOS``
    allow_unstable: bool = False  #: run an unstable loop anyway (until the gap closes; never a success)

    def sim_kwargs(self) -> dict:
        """The keyword arguments of :func:`maglev.studies.guideway.simulate` for this request."""
        kw: dict = {"scenario": self.scenario, "t_end": self.t_end, "current": self.current}
        if self.scenario == "liftoff":
            kw["initial_gap"] = self.initial_gap
        return kw


@dataclass
class GuidewayResult:
    """The panel's request and the library's run (``run.sim`` is ``None`` for an unstable loop)."""

    request: GuidewayRequest
    run: study.GuidewayRun
    seconds: float = 0.0

    @property
    def loop(self) -> study.ClosedLoopAnalysis:
        return self.run.loop

    @property
    def sim(self) -> study.GuidewaySim | None:
        return self.run.sim

    @property
    def open_poles(self) -> np.ndarray:
        return self.run.open_poles

    @property
    def status(self) -> Status:
        return self.run.status


def run_request(req: GuidewayRequest) -> GuidewayResult:
    """The library's analysed run for one request."""
    run = study.analyse_and_simulate(req.params, req.K, allow_unstable=req.allow_unstable, **req.sim_kwargs())
    return GuidewayResult(req, run)


#: an unstable run's ending in words (the status decides; the library's message gives the details)
UNSTABLE_ENDINGS = {
    Status.GAP_CLOSED: "the gap closed: the magnet struck the rail",
    Status.DIVERGED: "the magnet fell away from the rail (levitation lost)",
    Status.UNSTABLE: "the gap stayed open to the end of the run, but the loop is unstable",
    Status.FAILED: "the integration failed",
}


def unstable_text(res: GuidewayResult) -> str:
    """An unstable run made on request, in words: how it ended and when (never a success)."""
    sim = res.sim
    ending = UNSTABLE_ENDINGS.get(sim.status, f"status {sim.status.value}")
    return (f"<b>Unstable gain run anyway:</b> {ending} at t = {float(sim.t[-1]):.3g} s "
            f"(status <code>{sim.status.value}</code>). This is not a working design.")


def export_file(res: GuidewayResult, kind: str) -> tuple[str, bytes]:
    """``(file name, bytes)`` of the run's CSV table or JSON form."""
    stem = f"guideway_{res.request.scenario}"
    if kind == "CSV":
        return (f"{stem}.csv", res.sim.table().csv().encode())
    return (f"{stem}.json", dumps(res.run.to_dict()).encode())
