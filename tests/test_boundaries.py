"""Stability boundaries (maglev.boundaries) against independent truth: the Duffing oscillator's single-harmonic
closed form, the folds the one-parameter curves find, the eigenvalues of the linearised loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.boundaries import stability_boundary
from maglev.errors import ParameterError
from maglev.models.duffing import DuffingParams
from maglev.models.lift import LiftParams, state_matrix
from maglev.periodic import frequency_response
from maglev.studies.duffing import DuffingModel
from maglev.studies.lift import LiftModel

TWO_PI = 2 * math.pi


def _amplitude_equation(p: DuffingParams, z: float, w: float):
    """The single-harmonic amplitude equation G(z = A^2, w) and dG/dz (see maglev.models.duffing)."""
    d = p.k - p.m * w * w
    a, b, c = 9 / 16 * p.k3**2, 1.5 * p.k3 * d, d * d + (p.c * w) ** 2
    G = a * z**3 + b * z**2 + c * z - p.F**2
    Gz = 3 * a * z**2 + 2 * b * z + c
    return G, Gz, (abs(a * z**3) + abs(b * z**2) + abs(c * z), abs(3 * a * z**2) + abs(2 * b * z) + abs(c))


@pytest.fixture(scope="module")
def duffing_fold():
    model = DuffingModel(DuffingParams())
    return stability_boundary(model, "fold", "F", 0.005, 0.3, range1=(0.5 / TWO_PI, 3.0 / TWO_PI), harmonics=1,
                              study="duffing", key1="omega", scale1=TWO_PI)


def test_duffing_fold_curve_is_the_closed_form_fold(duffing_fold):
    b = duffing_fold
    assert b.status.value == "complete" and len(b.curves) == 1
    c = b.curves[0]
    assert len(c) >= 15
    for f, F, amp in zip(c.p1, c.p2, c.extra["amplitude1"], strict=True):
        p = DuffingParams(F=float(F))
        G, Gz, (sG, sGz) = _amplitude_equation(p, float(amp[0]) ** 2, TWO_PI * float(f))
        assert abs(G) / sG < 1e-6  # an orbit of the amplitude equation
        assert abs(Gz) / sGz < 1e-6  # at its fold: a double root in A^2


def test_duffing_cusp_is_the_closed_form_cusp(duffing_fold):
    p = DuffingParams()
    # G = G_z = G_zz = 0: c^2 w^2 = d^2 / 3 with d = k - m w^2 < 0 (hardening)
    w = (math.sqrt(3) * p.c + math.sqrt(3 * p.c**2 + 4 * p.m * p.k)) / (2 * p.m)
    d = p.k - p.m * w * w
    a, bq, cq = 9 / 16 * p.k3**2, 1.5 * p.k3 * d, d * d + (p.c * w) ** 2
    z = -bq / (3 * a)
    F = math.sqrt(a * z**3 + bq * z**2 + cq * z)
    cusps = [q for q in duffing_fold.codim2 if q.kind == "cusp"]
    assert len(cusps) == 1
    assert abs(cusps[0].p1 * TWO_PI - w) / w < 1e-4
    assert abs(cusps[0].p2 - F) / F < 1e-4
    # the turning point of the curve in F is that cusp (no other special point)
    assert {q.kind for q in duffing_fold.codim2} <= {"cusp", "leaves_validity", "enters_validity"}


@pytest.fixture(scope="module")
def lift_fold():
    """The researcher's question: kp 5000, kd 40 (taylor3), folds between A0 = 20 and 22 kN."""
    model = LiftModel(LiftParams(kp=5000.0, kd=40.0))
    return stability_boundary(model, "fold", "A0", 15e3, 30e3, range1=(0.5, 2.0), harmonics=5, study="lift")


def test_lift_fold_curve_points_are_the_folds_of_frc(lift_fold):
    c = lift_fold.curves[0]
    assert lift_fold.status.value == "complete" and len(lift_fold.curves) == 1
    pick = [i for i in np.linspace(2, len(c) - 3, 5).astype(int)]
    for i in pick:
        A0, f = float(c.p2[i]), float(c.p1[i])
        curve = frequency_response(LiftModel(LiftParams(kp=5000.0, kd=40.0, A0=A0)), 0.5, 2.0, method="hb",
                                   harmonics=5, stability=False, h_check=False, agreement=False)
        folds = [fd.value for fd in curve.folds]
        assert folds, A0
        assert min(abs(v - f) for v in folds) < 1e-6


def test_lift_folds_appear_where_two_branches_join_not_at_a_cusp(lift_fold):
    b = lift_fold
    joins = [q for q in b.codim2 if q.kind == "branches_join"]
    assert len(joins) == 1 and not [q for q in b.codim2 if q.kind == "cusp"]
    q = joins[0]
    assert 20e3 < q.p2 < 22e3 and 0.96 < q.p1 < 1.05
    assert q.p2 == pytest.approx(float(b.curves[0].p2.min()), rel=1e-3)  # the lowest A0 of the fold curve
    below, above = q.details["either_side"]
    assert below["folds"] == [] and below["branches"] == 1  # one branch, no fold
    assert len(above["folds"]) == 2 and above["branches"] == 2  # each half turns back at its own fold


def test_equilibrium_boundary_has_an_eigenvalue_on_the_imaginary_axis():
    b = stability_boundary(LiftModel(LiftParams()), "equilibrium", "kd", 5.0, 120.0, p1="kp", study="lift")
    assert b.status.value == "complete" and len(b.curves) == 1
    c = b.curves[0]
    assert c.p2.min() == pytest.approx(5.0) and c.p2.max() == pytest.approx(120.0)
    kp_min = LiftParams().derived().kp_min  # mu1 = k1 (kp - I0/delta0) = 0: a real eigenvalue through zero
    for kp, kd, crossing in zip(c.p1, c.p2, c.extra["crossing"], strict=True):
        ev = np.linalg.eigvals(state_matrix(LiftParams(kp=float(kp), kd=float(kd))))
        assert abs(float(np.max(ev.real))) < 1e-9
        assert crossing == "real"
        assert abs(kp - kp_min) / kp_min < 1e-9


@pytest.mark.parametrize("kwargs, words", [
    ({"kind": "fold", "p2": "A0", "vmin": 2e4, "vmax": 1e4}, "below"),
    ({"kind": "fold", "p2": "kp", "vmin": 1, "vmax": 2, "p1": "kp"}, "different"),
    ({"kind": "fold", "p2": "mass", "vmin": 1, "vmax": 2}, "not a parameter"),
    ({"kind": "saddle", "p2": "A0", "vmin": 1, "vmax": 2}, "unknown kind"),
    ({"kind": "equilibrium", "p2": "A0", "vmin": 1, "vmax": 2, "p1": "kp"}, "equilibrium"),
])
def test_bad_requests_are_refused_before_any_computation(kwargs, words):
    model = LiftModel(LiftParams())
    kw = dict(kwargs)
    kind, p2, vmin, vmax = kw.pop("kind"), kw.pop("p2"), kw.pop("vmin"), kw.pop("vmax")
    with pytest.raises(ParameterError, match=words):
        stability_boundary(model, kind, p2, vmin, vmax, range1=kw.pop("range1", (0.5, 2.0)), **kw)


def test_duffing_has_no_neimark_sacker_boundary():
    with pytest.raises(ParameterError, match="no Neimark-Sacker"):
        stability_boundary(DuffingModel(DuffingParams()), "ns", "F", 0.01, 0.3, range1=(0.1, 0.5), study="duffing")


def test_a_range_without_a_fold_is_an_answer():
    b = stability_boundary(LiftModel(LiftParams()), "fold", "A0", 1000.0, 3000.0, range1=(0.5, 2.0), seeds=2)
    assert b.status.value == "complete" and b.curves == []
    assert b.message.startswith("no fold")


@pytest.mark.slow
def test_period_doubling_point_is_where_the_frc_multiplier_crosses_minus_one():
    """Study A at kp 5000, kd 40: next to the right fold (on orbits whose current reverses) a multiplier leaves
    the unit circle through -1. A point of the period-doubling curve (continued in A0) is where the frequency
    curve at its A0 (a separate continuation in f) has that multiplier at -1."""
    from maglev.boundaries.orbits import OrbitRequest, make_system, seed_curve, starts
    from maglev.boundaries.systems import TwoParameters
    from maglev.periodic.hb import HarmonicBalance

    model = LiftModel(LiftParams(kp=5000.0, kd=40.0))
    b = stability_boundary(model, "pd", "A0", 24e3, 25e3, range1=(0.5, 2.0), harmonics=5, seeds=2, study="lift")
    assert b.curves and b.curves[0].kind == "pd"
    c = b.curves[0]
    i = len(c) // 2
    f, A0 = float(c.p1[i]), float(c.p2[i])
    assert 24e3 < A0 < 25e3  # not one of the values the curve was started from
    req = OrbitRequest(model, "pd", "f", (0.5, 2.0), "A0", (24e3, 25e3))
    tp = TwoParameters(model, "f", "A0", 5)
    curve, _ = seed_curve(req, A0)  # the frequency curve at this A0, with its Floquet multipliers
    found = [tp.value1(float(y[-1])) for y in starts(req, tp, make_system(tp, "pd"), curve, A0)]
    assert min(abs(x - f) for x in found) < 1e-6
    y = starts(req, tp, make_system(tp, "pd"), curve, A0)[int(np.argmin([abs(x - f) for x in found]))]
    here = HarmonicBalance(LiftModel(LiftParams(kp=5000.0, kd=40.0, A0=A0)), 5)
    sol = here.solution(y[:-1], TWO_PI * tp.value1(float(y[-1])))  # the layer's own Floquet multipliers
    assert float(np.min(np.abs(sol.multipliers + 1.0))) < 1e-3


@pytest.mark.slow
def test_fold_boundary_passes_between_map_cells_that_differ_in_fold_count():
    """A design map of Study A's fold count over (kp, A0) (each cell a frequency curve 0.5-2 Hz), and at each kp
    the fold curve in (f, A0): its lowest A0 (where the folds are born) lies between the map's last cell without
    folds and its first with them. (Cells are 500 N apart: within a few newtons of the junction, 21250 N at kp
    5000, a frequency curve can step across the narrow neck between the two branches and report their folds.)"""
    from maglev.maps.spec import make_spec, serial_map

    kps = (4000.0, 5000.0, 6000.0)
    A0s = np.linspace(20e3, 23e3, 7)
    spec = make_spec("lift", [f"kp={','.join(str(k) for k in kps)}", "A0=20000:23000:7"], params={"kd": 40.0},
                     settings={"fmin": 0.5, "fmax": 2.0, "method": "hb"}, metrics=["folds"])
    folds = serial_map(spec)["folds"]
    for row, kp in zip(folds, kps, strict=True):
        b = stability_boundary(LiftModel(LiftParams(kp=kp, kd=40.0)), "fold", "A0", 15e3, 30e3, range1=(0.5, 2.0))
        lowest = min(float(c.p2.min()) for c in b.curves)
        first = int(np.argmax(row > 0))
        assert row[first] > 0 and first > 0 and not np.any(row[:first] > 0) and np.all(row[first:] > 0)
        assert A0s[first - 1] < lowest < A0s[first]  # the boundary passes between the two cells


def test_equilibrium_boundary_with_a_complex_crossing():
    """Study C under state feedback, in (f1, f2): the loop loses stability through a complex pair near the beam
    mode (a Hopf boundary); each point's pair is on the imaginary axis at its omega."""
    from maglev.models.coupled import CoupledParams
    from maglev.models.coupled import state_matrix as coupled_matrix
    from maglev.studies.coupled import CoupledModel

    base = CoupledParams(controller="state_feedback")
    b = stability_boundary(CoupledModel(base), "equilibrium", "f2", 700.0, 1200.0, p1="f1", study="coupled")
    assert b.curves and all(c.kind == "equilibrium" for c in b.curves)
    c = b.curves[0]
    assert set(c.extra["crossing"]) == {"complex"}
    for f1, f2, w in zip(c.p1, c.p2, c.extra["omega"], strict=True):
        ev = np.linalg.eigvals(coupled_matrix(base.replace(f1=float(f1), f2=float(f2))))
        assert abs(float(np.max(ev.real))) < 1e-9
        assert float(np.min(np.abs(ev - 1j * w))) < 1e-6 * w  # the pair is at +-i omega
        assert 5.0 < w < 12.0  # near the beam's 8.37 rad/s


@pytest.mark.slow
def test_boundary_over_a_design_map(tmp_path):
    """The equilibrium's boundary in (kp, kd) drawn over a (kp, kd) map: in the map's cell coordinates it runs
    between the unstable cells (kp 400) and the stable ones (kp 600); a boundary of another plane is refused."""
    import xarray as xr

    from maglev.figures import save
    from maglev.figures.boundary import map_with_boundary

    kp, kd = np.array([200.0, 400.0, 600.0, 800.0]), np.array([10.0, 40.0, 70.0])
    status = np.where(kp[:, None] < 519.0, "unstable", "complete").repeat(3, axis=1)
    ds = xr.Dataset({"folds": (("kp", "kd"), np.zeros((4, 3)), {"units": "-"}),
                     "status": (("kp", "kd"), status)}, coords={"kp": kp, "kd": kd})
    b = stability_boundary(LiftModel(LiftParams()), "equilibrium", "kd", 10.0, 70.0, p1="kp").to_dict()
    fig = map_with_boundary(ds, b)
    line = fig.charts[0].lines[0]
    assert np.all((line.x > 1.0) & (line.x < 2.0))  # between the cells kp = 400 and kp = 600
    assert line.y.min() == pytest.approx(0.0) and line.y.max() == pytest.approx(2.0)  # kd 10 .. 70
    assert save(fig, tmp_path / "m.png").stat().st_size > 1000
    with pytest.raises(ParameterError, match="plane"):
        map_with_boundary(ds, {**b, "param": "f", "vary": "A0"})


def test_fold_curve_with_a_parameter_as_p1_is_the_closed_form_fold():
    """P1 a parameter at a fixed frequency: the Duffing oscillator's folds in (F, c) at omega = 1.5 rad/s (the
    jumps of a slow sweep in the forcing), against the single-harmonic amplitude equation."""
    b = stability_boundary(DuffingModel(DuffingParams()), "fold", "c", 0.02, 0.1, p1="F", range1=(0.01, 1.0),
                           f=1.5 / TWO_PI, harmonics=1, study="duffing")
    assert b.status.value == "complete" and len(b.curves) == 2  # the jump up and the jump down
    for c in b.curves:
        assert c.p2.min() == pytest.approx(0.02) and c.p2.max() == pytest.approx(0.1)
        for F, damping, amp in zip(c.p1, c.p2, c.extra["amplitude1"], strict=True):
            p = DuffingParams(F=float(F), c=float(damping))
            G, Gz, (sG, sGz) = _amplitude_equation(p, float(amp[0]) ** 2, 1.5)
            assert abs(G) / sG < 1e-6 and abs(Gz) / sGz < 1e-6
