"""``maglev map``: bad input is one line and a non-zero exit before any work; ``show`` reads a store."""

from __future__ import annotations

import csv
import io
import json
import socket

import pytest

import maglev.maps.engine as engine
from maglev.cli import main
from maglev.maps import SchedulerError, StoreError, make_spec, open_map, run_map

GRID = ["--grid", "kp=1000,2000", "--grid", "kd=10,70"]
CHEAP = ["--set", "A0=5000", "--harmonics", "3", "--fmin", "0.5", "--fmax", "5"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("args", [
    ["map", "lift", "--grid", "kq=1,2"],
    ["map", "lift", "--grid", "kp="],
    ["map", "lift", "--grid", "kp=1,x"],
    ["map", "lift", "--grid", "kp=700:7000:200", "--grid", "kd=10:70:100"],
    ["map", "lift", "--grid", "kp=-1,1000"],
    ["map", "lift", *GRID, "--metrics", "amp9"],
    ["map", "lift", *GRID, "--harmonics", "two"],
    ["map", "lift", *GRID, "--set", "mass=3"],
    ["map", "lift", *GRID, "--workers", "0"],
    ["map", "guideway", "--grid", "f1=1,2", "--gain", "K7"],
    ["map", "guideway", "--grid", "f1=1,2", "--scenario", "takeoff"],
])
def test_bad_input_is_one_line_and_exit_2_before_work(args, tmp_path, capsys):
    out = tmp_path / "m.zarr"
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("maglev: error:") and "\n" not in err
    assert not out.exists()


def test_unreachable_scheduler_is_one_line_before_work(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", 1.0)
    out = tmp_path / "m.zarr"
    addr = f"tcp://127.0.0.1:{_free_port()}"
    assert main(["map", "lift", *GRID, *CHEAP, "--out", str(out), "--scheduler", addr]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("maglev: error:") and "\n" not in err
    assert not out.exists()
    monkeypatch.setenv(engine.SCHEDULER_ENV, addr)  # the same from the environment
    assert main(["map", "lift", *GRID, *CHEAP, "--out", str(out)]) == 2
    assert not out.exists()
    spec = make_spec("lift", ["kp=1000"], metrics=["amp1_s"])
    with pytest.raises(SchedulerError):
        run_map(spec, out, scheduler=addr)
    assert not out.exists()


def test_run_on_the_default_local_cluster_and_show(tmp_path, capsys):
    out = tmp_path / "g.zarr"
    args = ["map", "guideway", "--grid", "f3=-6000,0", "--t-end", "0.5", "--workers", "1", "--out", str(out)]
    assert main([*args, "--json", "-"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["shape"] == {"f3": 2} and s["cells_computed"] == 2 and s["cells_reused"] == 0
    assert s["failed"] == {"unstable": 1} and s["status"] == "complete"
    assert main(["map", "show", str(out)]) == 0
    text = capsys.readouterr().out
    assert "complete 1" in text and "unstable 1" in text and "stability_margin" in text
    assert main(["map", "show", str(out), "--csv"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert rows[0][0] == "f3" and "alpha [m s]" in rows[0] and rows[0][-1] == "status"
    assert [r[-1] for r in rows[1:]] == ["complete", "unstable"]
    ds = open_map(out)
    assert float(rows[1][rows[0].index("alpha [m s]")]) == pytest.approx(float(ds["alpha"][0]), rel=1e-9)


def test_show_json_and_bad_store(tmp_path, capsys):
    store = tmp_path / "l.zarr"
    run_map(make_spec("lift", ["kp=1000"], params={"A0": 5000.0}, settings={"harmonics": 3, "fmax": 5.0},
                      metrics=["amp1_s"]), store, serial=True)
    assert main(["map", "show", str(store), "--json", "-"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["cells_done"] == 1 and s["status_counts"] == {"complete": 1} and s["metrics"]["amp1_s"]["units"] == "m"
    assert main(["map", "show", str(tmp_path / "none.zarr")]) == 2
    assert capsys.readouterr().err.startswith("maglev: error:")
    with pytest.raises(StoreError):
        open_map(tmp_path / "none.zarr")
