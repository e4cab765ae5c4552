"""The curve as 2D geometry: strips by stability, x = log10 f, folds, labelled axes, visible in a 2D view."""

from __future__ import annotations

import types

import numpy as np
import pytest

from maglev import recording as rec
from maglev.models.lift import LiftParams
from maglev.recording.curve2d import log_ticks, nice_ticks, stretches
from maglev.studies import lift


def _curve(values, stable, amp, folds=()):
    return types.SimpleNamespace(parameter="f", unit="Hz", values=np.asarray(values, float),
                                 amplitude1=np.asarray(amp, float), stable=np.asarray(stable, dtype=object),
                                 folds=list(folds))


def test_stretches_split_one_branch_by_stability_and_meet():
    st = np.array([True, True, False, False, True, None], dtype=object)
    idx = np.arange(6)
    assert [r.tolist() for r in stretches(st, idx, True)] == [[0, 1, 2], [4, 5]]
    assert [r.tolist() for r in stretches(st, idx, False)] == [[2, 3, 4]]
    assert [r.tolist() for r in stretches(st, idx, None)] == [[5, 5]]


def _strips(ents, path):
    return [np.asarray(s, float).reshape(-1, 2) for s in ents[path].static.get("LineStrips2D:strips", [])]


def test_a_folded_curve_is_drawn_against_log10_f_with_stable_and_unstable_strips():
    f = np.array([0.5, 1.0, 1.5, 1.4, 1.3, 1.6, 2.0])
    amp = np.column_stack([np.linspace(1, 7, 7), np.linspace(2, 8, 7), np.linspace(3, 9, 7)]) * 1e-3
    fold = types.SimpleNamespace(index=3, value=1.52, kind="fold", direction="max")
    curve = _curve(f, [True, True, True, False, False, True, True], amp, [fold])
    out = rec.MemoryRecording("maglev-test", "curve2d")
    rec.curve2d.log_curve_2d(out.stream, curve)
    ents = rec.read_recording(out.bytes())
    stable = _strips(ents, "/curve2d/s/stable")
    unstable = _strips(ents, "/curve2d/s/unstable")
    assert len(stable) == 2 and len(unstable) == 1
    np.testing.assert_allclose(stable[0][:, 0], np.log10(f[:4]))  # points 0..2 plus the join to 3
    np.testing.assert_allclose(unstable[0][:, 0], np.log10(f[3:6]))  # points 3, 4 and the join to 5
    # y: the amplitude in mm, one scale for both DOFs, pointing up (negative y in a 2D view)
    ratio = stable[0][:, 1] / (amp[:4, 2] * 1e3)
    np.testing.assert_allclose(ratio, ratio[0])
    assert ratio[0] < 0
    zf = _strips(ents, "/curve2d/z_f/stable")[0]
    np.testing.assert_allclose(zf[:, 1] / (amp[:4, 1] * 1e3), ratio[0])
    folds = ents["/curve2d/folds"].static
    np.testing.assert_allclose(np.asarray(folds["Points2D:positions"], float).reshape(-1, 2)[:, 0], np.log10(1.4))
    labels = [str(x) for x in ents["/curve2d/axes/titles"].static["Points2D:labels"]]
    assert labels == ["log10(f / Hz)", "first-harmonic amplitude [mm]"]
    xt = [str(x) for x in ents["/curve2d/axes/x_ticks"].static["Points2D:labels"]]
    assert "1 Hz" in xt and "2 Hz" in xt
    assert "/curve2d/z_c/stable" not in ents  # the car body stays in the columns only


def test_ticks():
    np.testing.assert_allclose(nice_ticks(0.0, 9.0), [0, 2.5, 5, 7.5, 10])  # covers the top value
    np.testing.assert_allclose(10 ** log_ticks(np.log10(0.2), 1.0), [0.2, 0.5, 1, 2, 5, 10])
    np.testing.assert_allclose(10 ** log_ticks(-2.0, 1.5), [0.01, 0.1, 1, 10])


@pytest.mark.parametrize("force", ["taylor3"])
def test_a_real_curve_is_drawn_and_the_layout_shows_it_first(force):
    lp = LiftParams(kd=70.0)
    curve = lift.frequency_response(lp, 0.5, 3.0, harmonics=3, force=force)
    sol = curve.points[0]
    ents = rec.read_recording(rec.lift_recording(sol, lp, curve=curve))
    drawn = np.concatenate([s for g in ("stable", "unstable", "unknown") for s in _strips(ents, f"/curve2d/s/{g}")])
    # every point of the curve is on a strip
    x = np.log10(curve.values)
    assert all(np.isclose(drawn[:, 0], v).any() for v in x)
    from maglev.recording.lift import lift_blueprint

    first = lift_blueprint("f_mHz").root_container.contents[1].contents[1].contents[0]
    assert str(first.origin) == "/curve2d"
