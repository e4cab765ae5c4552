"""The compiled harmonic-balance kernels against their pure-numpy counterparts (same numbers to round-off)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from maglev.hb import stability
from maglev.hb.residual import HBResidual
from maglev.hb.stability import StabilityCache, expm_batched, floquet_stability
from maglev.kernels.floquet import TAYLOR, monodromy_product
from maglev.models.coupled import CoupledParams
from maglev.models.lift import LiftParams
from maglev.periodic.hb import HarmonicBalance
from maglev.studies import coupled, lift
from maglev.studies.coupled.periodic import CoupledModel
from maglev.studies.lift.periodic import LiftModel


def _numpy_monodromy(X: np.ndarray, n: int, taylor=None):
    """The numpy route: batched exponentials (:func:`expm_batched`), then the ordered product."""
    s = X.shape[0] // 2
    E = expm_batched(X.reshape(2 * s, n, n))
    E = E[s:] @ E[:s]
    Phi = np.eye(n)
    for Ek in E:
        Phi = Ek @ Phi
    return Phi, 0.0


def _python_force_twin(sysm):
    """The same system with its force as a Python function (``law`` dropped): the numpy AFT path."""
    return dataclasses.replace(sysm, law=None)


def _exponents(rng: np.random.Generator, steps: int, n: int, scale: float) -> np.ndarray:
    return rng.normal(size=(2 * steps, n * n)) * scale


@pytest.mark.parametrize("n, scale", [(2, 0.3), (6, 3.0), (8, 20.0)])
def test_monodromy_kernel_matches_its_python_original_and_numpy(n, scale):
    X = _exponents(np.random.default_rng(n), 16, n, scale / n)
    Phi, ls = monodromy_product(X, n, TAYLOR)
    slow, ls_slow = monodromy_product.py_func(X, n, TAYLOR)
    ref, _ = _numpy_monodromy(X, n)
    got = Phi * np.exp(ls)
    np.testing.assert_allclose(got, slow * np.exp(ls_slow), rtol=1e-10, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


def test_monodromy_kernel_renormalises_and_rejects_non_finite_input():
    X = np.tile(np.diag([3.0, -1.0]).ravel(), (400, 1))  # exp(3)^400: beyond the float range
    Phi, ls = monodromy_product(X, 2, TAYLOR)
    assert ls > 700 and np.isfinite(Phi).all()
    assert ls + np.log(Phi[0, 0]) == pytest.approx(3.0 * 400, rel=1e-12)
    X[3, 1] = np.nan
    assert np.isnan(monodromy_product(X, 2, TAYLOR)[0]).all()


def _orbits(fold):
    """A stable Study A orbit, the unstable one after the 0.9 Hz fold at 25 kN (``fold``), a Study C orbit."""
    i = fold.folds[0].index
    out = [(LiftModel(LiftParams(), "taylor3"), lift.periodic_solution(LiftParams(), 3.0)),
           (LiftModel(fold.points[i].params, "taylor3"), fold.points[i - 3]),
           (LiftModel(fold.points[i].params, "taylor3"), fold.points[i + 2])]
    p = CoupledParams()
    out.append((CoupledModel(p, "taylor3"), coupled.periodic_solution(p, 2.0)))
    return out


def test_compiled_floquet_multipliers_equal_the_numpy_route(monkeypatch, fold_curve_25kN):
    """New (compiled exponents of the gap law, compiled product) against old (the force as a Python function,
    numpy exponentials): the same multipliers, the same decisions, on both sides of a fold."""
    decisions = []
    for model, q in _orbits(fold_curve_25kN):
        hb = HarmonicBalance(model, q.harmonics)
        a = hb.unknowns(q)
        new = floquet_stability(hb.res, a, q.omega, cache=StabilityCache(hb.res))
        twin = HBResidual(_python_force_twin(hb.res.system), q.harmonics)  # today's numpy route throughout
        with monkeypatch.context() as m:
            m.setattr(stability, "monodromy_product", _numpy_monodromy)
            old = floquet_stability(twin, a, q.omega, cache=StabilityCache(twin))
        big = np.abs(old.multipliers) > 1e-6 * old.max_abs_multiplier  # (the rest is round-off of tiny ones)
        np.testing.assert_allclose(new.multipliers[big], old.multipliers[big], rtol=1e-9)
        assert new.max_abs_multiplier == pytest.approx(old.max_abs_multiplier, rel=1e-10)
        assert new.stable == old.stable == q.stable
        decisions.append(new.stable)
    assert decisions == [True, True, False, True]


@pytest.mark.parametrize("which", ["lift taylor3", "lift exact", "lift bounded", "coupled flexible", "coupled rigid",
                                   "duffing"])
def test_compiled_residual_matches_the_numpy_path(which):
    from maglev.models.duffing import DuffingParams, duffing_system

    if which.startswith("lift"):
        sysm = LiftModel(LiftParams(A0=25000.0), which.split()[1]).system
    elif which.startswith("coupled"):
        sysm = CoupledModel(CoupledParams(guideway=which.split()[1]), "taylor3").system
    else:
        sysm = duffing_system(DuffingParams())
    fast = HBResidual(sysm, 5, 64 if "bounded" in which else None)
    slow = HBResidual(_python_force_twin(sysm), 5, 64 if "bounded" in which else None)
    assert fast.law_operands is not None and slow.law_operands is None
    rng = np.random.default_rng(7)
    omega = 2 * np.pi * 1.3
    a = fast.linear_solution(omega) * 3.0 + 2e-4 * rng.normal(size=fast.size) / np.repeat(np.arange(1, fast.n + 1),
                                                                                           fast.m)
    R, J, Jw = fast.evaluate(a, omega)
    R0, J0, Jw0 = slow.evaluate(a, omega)
    for got, ref in ((R, R0), (J, J0), (Jw, Jw0)):
        np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-11 * np.abs(ref).max())
    np.testing.assert_allclose(fast.evaluate(a, omega, jacobian=False), R0, rtol=1e-10,
                               atol=1e-11 * np.abs(R0).max())


def test_validity_kernels_match_their_python_originals_and_numpy():
    from maglev.kernels.magnet import KIND_EXACT, KIND_TAYLOR3, law_samples, phase_counts, taylor_error_terms
    from maglev.models.magnet_force import MagnetForce

    mf = LiftModel(LiftParams(A0=25000.0), "bounded").magnet
    assert isinstance(mf, MagnetForce)
    prm = mf.prm
    rng = np.random.default_rng(11)
    s = mf.delta0 * (1.5 * np.sin(np.linspace(0, 2 * np.pi, 128, endpoint=False)) + 0.6 + 1e-3 * rng.normal(size=128))
    i = 5 * mf.I0 * np.cos(np.linspace(0, 2 * np.pi, 128, endpoint=False))
    z = np.zeros_like(s)
    ex = law_samples(KIND_EXACT, prm, s, z, i)[0]
    ta = law_samples(KIND_TAYLOR3, prm, s, z, i)[0]
    ref = (np.abs(ta - ex).max(), np.abs(ex + prm[8] * i - prm[9] * s).max())
    for fn in (taylor_error_terms, taylor_error_terms.py_func):
        np.testing.assert_allclose(fn(prm, s, i), ref, rtol=1e-12)
    u, gap, L = mf.I0 + i, mf.delta0 + s, mf.limits
    counts = (np.sum(u <= 0), np.sum(u >= L.i_max), np.sum(gap < L.skid_gap), np.sum(gap > L.gap_max))
    assert min(counts) > 0  # every phase is visited
    assert phase_counts(prm, s, i) == phase_counts.py_func(prm, s, i) == counts
    s[5] = np.nan
    assert all(np.isnan(taylor_error_terms(prm, s, i)))


def _corrector_cases():
    """(scaled fun with the compiled corrector, the same fun without it, predictor, tangent, settings)."""
    from maglev.continuation import Scaling
    from maglev.models.duffing import DuffingParams, duffing_system
    from maglev.periodic.families import FrequencyFamily, MethodSpec
    from maglev.periodic.solve import solve_point

    cases = []
    for label, model, fs in (("A", LiftModel(LiftParams(), "taylor3"), (0.3, 1.0, 8.0)),
                             ("A 25 kN fold", LiftModel(LiftParams(kp=5000.0, kd=40.0, A0=25000.0), "taylor3"),
                              (0.85, 0.9)),
                             ("C", CoupledModel(CoupledParams(A0=5000.0), "taylor3"), (1.0, 5.0))):
        fam = FrequencyFamily(model, MethodSpec(harmonics=5))
        m = fam.method("hb")
        fun = fam.fun("hb")
        for f in fs:
            ps = solve_point(m, 2 * np.pi * f)
            assert ps.converged
            cases.append((f"{label} {f} Hz", m.scaling(), fun, ps.u, fam.lam(f), m.settings()))
    res = HBResidual(duffing_system(DuffingParams()), 5)
    wref = 1.0
    from maglev.kernels.corrector import LINEAR

    def dfun(a, lam):
        R, J, Jw = res.evaluate(a, lam * wref)
        return R, J, Jw * wref

    dfun.scaled_corrector = lambda su, sr: res.corrector(LINEAR, wref, su, sr)
    a = res.linear_solution(0.8)
    cases.append(("Duffing", Scaling(np.full(res.size, 2.0), 0.1), dfun, a, 0.8, None))
    return cases


def test_compiled_corrector_is_the_python_corrector():
    """The continuation's corrector compiled (:mod:`maglev.kernels.corrector`) against its Python original,
    from predictors along and off the tangent of converged orbits: same iterations, same point to
    round-off, same Jacobians and new tangent, and the same refusal where the Python one gives up."""
    from maglev.continuation import Settings
    from maglev.continuation.curve import _corrector, _tangent

    rng = np.random.default_rng(7)
    seen_fail = False
    for label, sc, fun, y, lam, st in _corrector_cases():
        st = st or Settings()
        fast = sc.wrap(fun)
        slow = sc.wrap(lambda u, lam_, fun=fun: fun(u, lam_))  # the same function, no compiled corrector
        assert getattr(fast, "corrector", None) is not None and getattr(slow, "corrector", None) is None
        u0 = np.concatenate([sc.scaled(y), [lam]])
        R, J, Jl = slow(u0[:-1], lam)
        t0 = np.zeros(u0.size)
        t0[-1] = 1.0
        t = _tangent(J, Jl, t0)
        for h in (0.01, 0.05, 0.2, 3.0):
            kick = rng.normal(size=u0.size) * 1e-3 * h
            u_pred = u0 + h * t + kick
            a, b = _corrector(fast, u_pred, t, st), _corrector(slow, u_pred, t, st)
            assert (a is None) == (b is None), (label, h)
            if a is None:
                seen_fail = True
                continue
            assert a[1] == b[1], (label, h)
            np.testing.assert_allclose(a[0], b[0], rtol=1e-12, atol=1e-13, err_msg=label)
            assert a[2] == pytest.approx(b[2], rel=1e-6, abs=1e-3 * st.rtol)  # (a residual at round-off)
            np.testing.assert_allclose(a[3], b[3], rtol=1e-10, atol=1e-12 * np.abs(b[3]).max())
            np.testing.assert_allclose(a[4], b[4], rtol=1e-10, atol=1e-12 * np.abs(b[4]).max())
            np.testing.assert_allclose(a[5], _tangent(b[3], b[4], t), rtol=1e-10, atol=1e-13)  # the new tangent
    assert seen_fail  # (a long step off the branch: both give up)
