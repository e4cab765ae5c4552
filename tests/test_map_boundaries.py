"""A design map that asks for its boundaries (``maglev map run ... --boundaries``/``--boundaries-only``): the
curves are traced by continuation in the map's plane, kept in its store and drawn by ``map show --plot``;
checked against the eigenvalues of the loop and against the map's own cells."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev.cli import main
from maglev.models.lift import LiftParams, state_matrix


@pytest.mark.slow
def test_boundaries_only_traces_the_equilibrium_boundary_in_the_maps_plane(tmp_path, capsys):
    store, png = tmp_path / "m.zarr", tmp_path / "m.png"
    code = main(["map", "lift", "--grid", "kp=300,900", "--grid", "kd=10:70:3", "--fmin", "0.5", "--fmax", "2",
                 "--boundaries-only", "--out", str(store), "--quiet"])
    out = capsys.readouterr().out
    assert code == 0 and out.startswith("[complete] ") and "kept with the map" in out
    from maglev.maps import open_map
    from maglev.maps.boundaries import stored_boundaries

    b = stored_boundaries(open_map(store))
    assert b["param"] == "kp" and b["vary"] == "kd"
    (eq,) = [c for c in b["curves"] if c["kind"] == "equilibrium"]
    assert len(eq["points"]) > 5
    for p in eq["points"]:  # on the imaginary axis, not a cell size away from it
        ev = np.linalg.eigvals(state_matrix(LiftParams(kp=p["kp"], kd=p["kd"])))
        assert abs(float(np.max(ev.real))) < 1e-9
    assert main(["map", "show", str(store), "--plot", str(png)]) == 0
    assert png.stat().st_size > 1000 and "boundaries kept" in capsys.readouterr().err


def test_boundaries_need_two_axes_and_an_orbit_study(tmp_path, capsys):
    code = main(["map", "lift", "--grid", "kp=300:900:3", "--boundaries-only", "--out", str(tmp_path / "a")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "two axes" in err
    code = main(["map", "guideway", "--grid", "f1=1:2:2", "--grid", "f2=1:2:2", "--boundaries-only", "--out",
                 str(tmp_path / "b")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "has no stability boundaries" in err


@pytest.mark.slow
def test_map_fold_boundary_passes_between_its_own_cells(tmp_path, capsys):
    """The map over (kp, A0) with its grid and its boundaries: in every kp column, the boundary's A0 (where the
    folds are born, by continuation) lies between the column's last cell without folds and its first with."""
    store = tmp_path / "m.zarr"
    code = main(["map", "lift", "--grid", "kp=4000,6000", "--grid", "A0=20000:23000:7", "--set", "kd=40", "--fmin",
                 "0.5", "--fmax", "2", "--method", "hb", "--metrics", "folds", "--boundaries", "--out", str(store),
                 "--workers", "1", "--quiet"])
    capsys.readouterr()
    assert code == 0
    from maglev.maps import open_map
    from maglev.maps.boundaries import stored_boundaries

    ds = open_map(store)
    b = stored_boundaries(ds)
    (fold,) = [c for c in b["curves"] if c["kind"] == "fold"]
    A0s = ds["A0"].values
    for p in fold["points"]:
        row = ds["folds"].sel(kp=p["kp"]).values
        first = int(np.argmax(row > 0))
        assert first > 0 and A0s[first - 1] < p["A0"] < A0s[first]
    json.dumps(b)  # (it is the JSON kept in the store)
