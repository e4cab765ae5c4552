"""The Python route (:mod:`maglev.kernels.switch`): what a process computes while numba's cache is built
elsewhere. Its curves are pinned to the compiled kernels' curves, and it compiles nothing."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from maglev.kernels import magnet, numpy_law, switch
from maglev.models.coupled import CoupledParams
from maglev.models.lift import LiftParams
from maglev.studies import coupled, lift

KINDS = (magnet.KIND_LINEAR, magnet.KIND_TAYLOR3, magnet.KIND_EXACT, magnet.KIND_BOUNDED, magnet.KIND_CUBIC)


def _prm():
    return magnet.parameter_vector(G=2.1e-3, I0=25.0, delta0=0.01, i_max=50.0, skid_gap=0.002, gap_max=0.018,
                                   k_contact=1e7, c_contact=1e4, c3=3e9)


def _samples(closed: bool):
    rng = np.random.default_rng(3)
    s = rng.uniform(-0.009, 0.009, 200)
    if closed:
        s[7] = -0.0105  # past the rail: the exact law is NaN there
    return s, rng.normal(0.0, 0.05, 200), rng.uniform(-30.0, 30.0, 200)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("closed", [False, True])
def test_array_forms_of_the_law_equal_the_compiled_law(kind, closed):
    prm, (s, sd, i) = _prm(), _samples(closed)
    fast = magnet.law_samples(kind, prm, s, sd, i)
    for route in (numpy_law.law_samples, switch.python_twin(magnet.law_samples)):
        for a, b in zip(fast, route(kind, prm, s, sd, i), strict=True):
            np.testing.assert_allclose(b, a, rtol=1e-13, atol=1e-12 * np.nanmax(np.abs(a), initial=1.0))
            assert np.array_equal(np.isnan(a), np.isnan(b))


@pytest.mark.parametrize("closed", [False, True])
def test_array_forms_of_the_validity_loops_equal_the_compiled_loops(closed):
    prm, (s, _, i) = _prm(), _samples(closed)
    num, den = magnet.taylor_error_terms(prm, s, i)
    num2, den2 = numpy_law.taylor_error_terms(prm, s, i)
    np.testing.assert_allclose([num2, den2], [num, den], rtol=1e-13)
    assert numpy_law.phase_counts(prm, s, i) == magnet.phase_counts(prm, s, i)
    assert sum(magnet.phase_counts(prm, s, i)) > 0  # the samples reach the clipped and contact phases


def test_route_switches_and_restores():
    assert switch.compiled()
    with switch.route(False):
        assert not switch.compiled()
        assert switch.pick(magnet.law_samples) is numpy_law.law_samples
        assert switch.pick(magnet.law_value) is switch.python_twin(magnet.law_value)
        assert not hasattr(switch.pick(magnet.law_value), "py_func")  # a plain function, all the way down
    assert switch.compiled() and switch.pick(magnet.law_samples) is magnet.law_samples


def _pin(fast, slow):
    """The Python route's curve is the compiled one: the same points, stability, folds and status."""
    assert slow.status is fast.status and len(slow.points) == len(fast.points) > 10
    f = np.array([p.f for p in fast.points])
    np.testing.assert_allclose([p.f for p in slow.points], f, rtol=1e-8)
    amp = np.array([p.amplitude for p in fast.points])
    np.testing.assert_allclose(np.array([p.amplitude for p in slow.points]), amp, rtol=1e-7,
                               atol=1e-9 * np.abs(amp).max())
    assert [p.stable for p in slow.points] == [p.stable for p in fast.points]
    mf = np.array([np.max(np.abs(p.multipliers)) for p in fast.points])
    ms = np.array([np.max(np.abs(p.multipliers)) for p in slow.points])
    np.testing.assert_allclose(ms, mf, rtol=1e-7)
    assert [fd.kind for fd in slow.folds] == [fd.kind for fd in fast.folds]
    np.testing.assert_allclose([fd.value for fd in slow.folds], [fd.value for fd in fast.folds], rtol=1e-7)


@pytest.mark.parametrize("params", [LiftParams(), LiftParams(kp=5000.0, kd=40.0, A0=25000.0)],
                         ids=["default", "folds"])
def test_python_route_curve_equals_the_compiled_curve_study_a(params):
    fast = lift.frequency_response(params, 0.2, 30.0, agreement=False)
    with switch.route(False):
        slow = lift.frequency_response(params, 0.2, 30.0, agreement=False)
    _pin(fast, slow)
    if params.A0 == 25000.0:
        assert fast.folds and not all(p.stable for p in fast.points)  # the hysteresis: folds, unstable orbits


def test_python_route_curve_equals_the_compiled_curve_study_c():
    fast = coupled.frequency_response(CoupledParams(), 0.2, 30.0, agreement=False)
    with switch.route(False):
        slow = coupled.frequency_response(CoupledParams(), 0.2, 30.0, agreement=False)
    _pin(fast, slow)


def test_python_route_defers_the_method_check_and_says_so():
    with switch.route(False):
        c = lift.frequency_response(LiftParams(), 0.2, 30.0)
    assert c.method_agreement is None and "not yet compared with shooting" in c.message
    assert lift.frequency_response(LiftParams(), 0.2, 30.0).method_agreement is not None


PROBE = """
import importlib, json
from maglev.kernels import switch
switch.use_compiled(False)
from maglev.studies import lift
from maglev.models.lift import LiftParams
c = lift.frequency_response(LiftParams(), 0.2, 30.0)
done = [f"{n}.{k}" for n in ("magnet", "aft", "corrector", "floquet", "shooting")
        for k, v in vars(importlib.import_module("maglev.kernels." + n)).items()
        if getattr(v, "signatures", None)]
print(json.dumps({"points": len(c.points), "status": c.status.value, "compiled": done,
                  "filled": switch.cache_filled()}))
"""


@pytest.mark.slow
def test_python_route_compiles_nothing_on_an_empty_cache(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["compiled"] == [] and r["points"] > 10 and r["status"] == "complete"
    assert r["filled"] is False  # an empty cache is seen as such, without compiling


def test_cache_filled_after_the_kernels_were_built():
    from maglev import kernels

    kernels.warm_up()
    assert switch.cache_filled()
