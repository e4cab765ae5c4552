"""The writers take typed results and a Stream: a missing field fails loudly, and a prefix nests a run.

A renamed result field must raise, never be recorded as ``'?'``; every
writer logs below the entity path prefix it is handed, so one recording can
hold several runs (``/runs/{n}/...``) with the same entities as a one-result
file.
"""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest

from maglev import geometry
from maglev import recording as rec
from maglev.models.guideway import GuidewayDerived, GuidewayParams
from maglev.models.lift import LiftDerived, LiftParams
from maglev.recording.params import DERIVED_UNITS, MU_UNITS
from maglev.studies import guideway, lift


@pytest.fixture(scope="module")
def gw():
    params = GuidewayParams()
    return params, guideway.simulate(params, "K1", t_end=0.3)


@pytest.fixture(scope="module")
def lifted():
    params = LiftParams(kd=70.0)
    return params, lift.periodic_solution(params, 2.0, harmonics=3)


def _without(obj, name: str):
    """A stand-in for ``obj`` whose field ``name`` was renamed: every other attribute and method is kept."""
    fields = {k: getattr(obj, k) for k in dir(obj) if not k.startswith("__") and k != name}
    return types.SimpleNamespace(**fields)


@pytest.mark.parametrize("field", ["settling_time", "indices", "events", "scenario", "reference", "voltage"])
def test_a_guideway_run_missing_a_field_raises_instead_of_recording_a_placeholder(gw, field):
    params, sim = gw
    rec.guideway_recording(_without(sim, "no_such_field"), params)  # the stand-in itself records
    with pytest.raises(AttributeError, match=field):
        rec.guideway_recording(_without(sim, field), params)


@pytest.mark.parametrize("field", ["validity", "harmonics", "converged", "force", "dofs"])
def test_a_periodic_solution_missing_a_field_raises(lifted, field):
    params, sol = lifted
    with pytest.raises(AttributeError, match=field):
        rec.lift_recording(_without(sol, field), params)


def test_a_curve_or_simulation_missing_a_field_raises(lifted):
    params, sol = lifted
    curve = lift.frequency_response(params, 1.5, 2.5, harmonics=3, stability=False, h_check=False,
                                   agreement=False)
    with pytest.raises(AttributeError, match="folds"):
        rec.lift_recording(sol, params, curve=_without(curve, "folds"))
    sim = lift.time_simulation(params, 2.0, periods=3, harmonics=3)
    with pytest.raises(AttributeError, match="gap_closed"):
        rec.lift_recording(sol, params, sim=_without(sim, "gap_closed"))


def test_writers_log_below_a_prefix_the_same_entities_as_a_file(gw, lifted):
    (gp, run), (lp, sol) = gw, lifted
    session = rec.MemoryRecording("maglev-test", "two runs")
    ex_lift = rec.write_lift(session.stream.at("runs/0"), sol, lp, exaggeration=20.0)
    ex_gw = rec.write_guideway(session.stream.at("runs").at("1"), run, gp)
    assert ex_lift == 20.0 and ex_gw == geometry.auto_exaggeration([run.z_g, run.z_e - gp.z0])
    both = rec.read_recording(session.bytes())
    single = {"0": rec.read_recording(rec.lift_recording(sol, lp, exaggeration=20.0)),
              "1": rec.read_recording(rec.guideway_recording(run, gp))}
    for n, ents in single.items():
        paths = set(ents) - {"/__properties"}
        assert {p for p in both if p.startswith(f"/runs/{n}/")} == {f"/runs/{n}{p}" for p in paths}
        for p in ("/series/displacement/z_e", "/series/displacement/periodic/s"):
            if p in ents:
                np.testing.assert_array_equal(both[f"/runs/{n}{p}"].scalars(), ents[p].scalars())
                np.testing.assert_array_equal(both[f"/runs/{n}{p}"].times["t"], ents[p].times["t"])
    assert not any(p.startswith(("/series", "/world", "/info")) for p in both)


def test_stream_paths_join_prefixes():
    s = rec.Stream(rec=None, prefix="")
    assert s.path("/series/gap") == "series/gap"
    assert s.at("runs/3").path("world") == "runs/3/world"
    assert s.at("/runs/").at("3/").path("/info/notes") == "runs/3/info/notes"


def test_every_derived_value_has_a_unit():
    for cls in (LiftDerived, GuidewayDerived):
        for f in dataclasses.fields(cls):
            assert f.name in DERIVED_UNITS, f"{cls.__name__}.{f.name} has no unit in recording.params"
    assert len(MU_UNITS) == len(LiftParams().derived().mu)


def test_auto_exaggeration_is_the_policys_scale_reduced_only_without_room():
    d = geometry.DRAWN_DISPLACEMENT
    assert geometry.auto_exaggeration([np.array([0.0, -0.004, np.nan])]) == 20.0  # 8 cm drawn, NaN ignored
    assert geometry.auto_exaggeration([np.array([0.003]), np.array([-0.041])]) == 5.0  # x20 = 0.82 m: 5 fits
    assert geometry.auto_exaggeration([np.array([0.5])]) == geometry.EXAGGERATION_MIN  # larger than d: true scale
    assert geometry.auto_exaggeration([np.array([1e-9])]) == geometry.SCALE  # never enlarged beyond the scale
    assert geometry.auto_exaggeration([np.zeros(3), np.array([np.inf])]) == geometry.SCALE
    for peak in np.geomspace(1e-5, 1.0, 37):
        ex = geometry.auto_exaggeration([np.array([peak])])
        assert ex in geometry.ROUND_EXAGGERATIONS and ex <= geometry.SCALE
        assert ex * peak <= d or ex == geometry.EXAGGERATION_MIN


def _origins(node):
    if hasattr(node, "origin"):
        yield str(node.origin)
        return
    for child in getattr(node, "contents", None) or []:
        yield from _origins(child)


@pytest.mark.parametrize("root", ["", "runs/2"])
def test_every_view_of_the_layouts_shows_logged_entities(gw, lifted, root):
    from maglev.recording.guideway import guideway_blueprint
    from maglev.recording.lift import lift_blueprint

    (gp, run), (lp, sol) = gw, lifted
    curve = lift.frequency_response(lp, 1.5, 2.5, harmonics=3, stability=False, h_check=False,
                                   agreement=False)
    for write, bp in (
        (lambda s: rec.write_lift(s, sol, lp, curve=curve), lift_blueprint("f_mHz", root=root)),
        (lambda s: rec.write_guideway(s, run, gp), guideway_blueprint(root=root)),
    ):
        out = rec.MemoryRecording("maglev-test", "layout")
        write(out.stream.at(root))
        paths = set(rec.read_recording(out.bytes()))
        origins = list(_origins(bp.root_container))
        assert len(origins) >= 7
        for origin in origins:
            assert origin.startswith(f"/{root}/" if root else "/")
            assert any(p == origin or p.startswith(origin + "/") for p in paths), origin
