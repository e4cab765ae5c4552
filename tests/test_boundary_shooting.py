"""Fold boundaries by shooting (``method = "shooting"``): the extended system on the shooting residual, whose
Jacobian is the monodromy minus the identity (with the saltation matrices of any switching surface crossed),
against the folds that the one-parameter curve by shooting (``frc --method shooting``) finds at the same P2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev.boundaries import stability_boundary
from maglev.errors import ParameterError
from maglev.models.duffing import DuffingParams
from maglev.periodic import frequency_response
from maglev.studies.duffing import DuffingModel

TWO_PI = 2 * math.pi


@pytest.mark.slow
def test_duffing_fold_curve_by_shooting_is_the_folds_of_frc_by_shooting():
    """The true orbit's folds (no truncation in harmonics): at 3 values of F between the seeds, each point of the
    shooting fold curve is a fold of the shooting frequency curve at that F, to 1e-6 in omega."""
    b = stability_boundary(DuffingModel(DuffingParams()), "fold", "F", 0.05, 0.3, range1=(0.5 / TWO_PI, 3.0 / TWO_PI),
                           harmonics=5, seeds=2, study="duffing", key1="omega", scale1=TWO_PI, method="shooting")
    assert b.status.value == "complete" and len(b.curves) == 2  # the jump up and the jump down
    checked = 0
    for c in b.curves:
        for i in np.linspace(2, len(c) - 3, 3).astype(int)[:2]:
            F, f = float(c.p2[i]), float(c.p1[i])
            assert 0.05 < F < 0.3
            curve = frequency_response(DuffingModel(DuffingParams(F=F)), 0.5 / TWO_PI, 3.0 / TWO_PI,
                                       method="shooting", stability=False, h_check=False, agreement=False)
            folds = [fd.value for fd in curve.folds]
            assert folds and min(abs(v - f) for v in folds) * TWO_PI < 1e-6, (F, f, folds)
            checked += 1
    assert checked >= 3


def test_shooting_boundaries_are_folds_only():
    with pytest.raises(ParameterError, match="fold curves only"):
        stability_boundary(DuffingModel(DuffingParams()), "pd", "F", 0.05, 0.3, method="shooting")
