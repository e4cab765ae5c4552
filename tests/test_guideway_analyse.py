"""analyse_and_simulate never raises for an unstable loop: it returns a run with status UNSTABLE."""

import numpy as np

from maglev.errors import UnstableEquilibriumError
from maglev.models.guideway import GuidewayParams
from maglev.status import Status
from maglev.studies import guideway
from maglev.studies.guideway import simulation


def test_a_refusal_inside_simulate_becomes_an_unstable_run(monkeypatch):
    def refuse(*_args, **_kwargs):
        raise UnstableEquilibriumError("refused by simulate's own check")

    monkeypatch.setattr(simulation, "simulate", refuse)
    run = guideway.analyse_and_simulate(GuidewayParams(), guideway.PRESETS["K3"], t_end=0.5)
    assert run.status is Status.UNSTABLE and not run.success and run.sim is None
    assert run.loop.stable  # the loop analysis itself was stable: the refusal came from the run


def test_an_unstable_gain_is_refused_without_a_run():
    K = np.array(guideway.PRESETS["K3"], dtype=float)
    K[2] = 0.0  # f3 above about -2582 A/m: the loop is unstable (docs/reproduction-guideway.md)
    run = guideway.analyse_and_simulate(GuidewayParams(), K, t_end=0.5)
    assert not run.loop.stable and run.status is Status.UNSTABLE and run.sim is None and not run.success
