"""The periodic layer's method protocol: both methods offer it, a name is checked once at the boundary, what
differs is asked of the method; and the study wrappers agree on their defaults."""

from __future__ import annotations

import inspect

import pytest

from maglev.errors import ParameterError
from maglev.models.lift import LiftParams
from maglev.periodic import METHOD_NAMES, HarmonicBalance, Method, MethodSpec, Shooting, check_method
from maglev.periodic.orbit import H_CHECK
from maglev.studies import coupled, lift
from maglev.studies.lift.problem import LiftModel

MEMBERS = [name for name in vars(Method) if not name.startswith("_")] + ["name", "integrates", "size"]


@pytest.mark.parametrize("cls", [HarmonicBalance, Shooting])
def test_both_methods_offer_the_whole_protocol(cls):
    missing = [name for name in MEMBERS if not hasattr(cls, name)]
    assert not missing, missing


def test_a_name_is_checked_once_and_becomes_a_method():
    assert METHOD_NAMES == ("hb", "shooting", "auto")
    assert check_method("auto") == "auto"
    with pytest.raises(ParameterError, match="unknown method 'hbx'"):
        check_method("hbx")
    model = LiftModel(LiftParams(), "taylor3")
    hb, sh = MethodSpec(harmonics=3).make("hb", model), MethodSpec(segments=2).make("shooting", model)
    assert isinstance(hb, HarmonicBalance) and hb.H == 3 and not hb.integrates
    assert isinstance(sh, Shooting) and sh.integrates
    assert hb.compiled_corrector(0, 1.0) is not None and sh.compiled_corrector(0, 1.0) is None
    with pytest.raises(ParameterError):
        MethodSpec().make("auto", model)  # a policy, not a method


def test_the_study_wrappers_agree_on_their_defaults():
    a, c = (inspect.signature(m.periodic_solution).parameters for m in (lift, coupled))
    for name in ("h_check", "method", "harmonics", "stability", "force"):
        assert a[name].default == c[name].default, name
    assert a["h_check"].default is H_CHECK is True


def test_study_a_checks_its_orbit_in_h_by_default():
    p = LiftParams()
    default = lift.periodic_solution(p, 1.0)
    checked = lift.periodic_solution(p, 1.0, h_check=True)
    unchecked = lift.periodic_solution(p, 1.0, h_check=False)
    assert default.h_change is not None and unchecked.h_change is None
    assert default.h_change == checked.h_change and default.status is checked.status
    assert 0 < default.h_change < 1e-3  # the default orbit is converged in H, and the check measured it


def test_shooting_judges_the_orbit_it_is_asked_about():
    """``switches(u, omega)`` answers for its arguments, not for whatever was evaluated last (the 25 kN
    bounded-magnet orbit at 0.9 Hz touches the rail; the equilibrium crosses no switching surface)."""
    import numpy as np

    p = LiftParams(kp=5000.0, kd=40.0, A0=25000.0)
    sol = lift.periodic_solution(p, 0.9, method="auto", force="bounded", h_check=False)
    assert sol.converged and sol.validity.switches
    sh = MethodSpec().make("shooting", LiftModel(p, "bounded"))
    u, rest = sh.unknowns(sol), np.zeros(sh.size)
    sh.evaluate(rest, sol.omega, jacobian=False)
    assert sh.switches(u, sol.omega)  # a fresh integration of u, not the equilibrium's count
    assert not sh.switches(rest, sol.omega)
    assert sh.switches(u, sol.omega) is sh.switches(u, sol.omega)
