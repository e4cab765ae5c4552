"""The last bad inputs of the command line: one line ``maglev: error: ...``, exit code 2, before anything runs.

Ports the dashboard cannot listen on, speeds beyond the models' range, parameters whose arithmetic would
overflow, output files that cannot be written, and arguments a subcommand does not know (refused with that
subcommand's usage). Where a hang is possible the command runs in a fresh interpreter with a timeout.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from maglev.cli import main
from maglev.errors import ParameterError
from maglev.parameters import MAX_MAGNITUDE, MAX_SPEED_KMH, ParameterSet, speed_kmh

HEAVY = ("viser", "app")  # the dashboard and its server: the rerun viewer starts inside app.main.serve

_PROBE = """
import json, sys
from maglev.cli import main
code = main({argv!r})
print(json.dumps({{"code": code, "loaded": sorted(m for m in sys.modules if m.split(".")[0] in {heavy!r})}}))
"""


def one_line_error(capsys, *argv) -> str:
    """Run ``maglev ARGV``; assert exit code 2 with one ``maglev: error:`` line and nothing on stdout."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("maglev: error: "), err
    assert "Traceback" not in err and "Warning" not in err and out == ""
    return lines[0]


# --------------------------------------------------------------------------- the dashboard's ports


@pytest.mark.parametrize("argv,needle", [
    (["dashboard", "--port", "99999"], "--port 99999 must be a port number 0..65535"),
    (["dashboard", "--port", "-5"], "--port -5 must be a port number 0..65535"),
    (["dashboard", "--rerun-web-port", "70000"], "--rerun-web-port 70000"),
    (["dashboard", "--rerun-grpc-port", "-1", "--no-rerun"], "--rerun-grpc-port -1"),
])
def test_a_port_out_of_range_is_one_line_before_anything_starts(argv, needle):
    # a fresh interpreter with a timeout: the bad port used to hang for ever after the rerun viewer started
    code = _PROBE.format(argv=argv, heavy=HEAVY)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["code"] == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("maglev: error: ") and needle in lines[0], done.stderr
    assert report["loaded"] == [], "neither the GUI nor its servers may start for a bad port"


def test_a_recordings_viewer_port_is_checked_before_the_run(capsys, tmp_path, monkeypatch):
    from maglev.studies import lift

    def no_computation(*_a, **_k):
        raise AssertionError("the ports must be checked before any computation")

    monkeypatch.setattr(lift, "periodic_solution", no_computation)
    line = one_line_error(capsys, "lift", "record", "--f", "2", "--out", str(tmp_path / "r.rrd"), "--serve",
                          "--web-port", "70000")
    assert "--web-port 70000 must be a port number 0..65535" in line


# --------------------------------------------------------------------------- speeds


def test_the_speed_bound_and_its_reason():
    assert speed_kmh(MAX_SPEED_KMH) == MAX_SPEED_KMH and speed_kmh("603") == 603.0
    with pytest.raises(ParameterError, match="outside the model's range.*speed of sound"):
        speed_kmh(MAX_SPEED_KMH * (1 + 1e-9))
    with pytest.raises(ParameterError, match="positive"):
        speed_kmh(0)


@pytest.mark.parametrize("argv", [
    ["coupled", "travel", "--v", "1e9"],
    ["coupled", "speeds", "--from", "100", "--to", "5000", "--n", "3"],
    ["coupled", "record", "--v", "2000"],
    ["ride", "run", "--v", "1e9"],
    ["ride", "speeds", "--from", "100", "--to", "2000", "--n", "3"],
    ["ride", "limit", "--to", "3000"],
])
def test_a_speed_beyond_the_models_range_is_refused(capsys, tmp_path, argv):
    if argv[1] == "record":
        argv = [*argv, "--out", str(tmp_path / "r.rrd")]
    line = one_line_error(capsys, *argv)
    assert f"at most {MAX_SPEED_KMH:g} km/h" in line and "speed of sound" in line


@pytest.mark.parametrize("study", ["coupled-travel", "ride"])
def test_a_map_speed_axis_beyond_the_range_is_refused_before_a_cell(capsys, tmp_path, study):
    store = tmp_path / "m.zarr"
    line = one_line_error(capsys, "map", study, "--grid", "v_kmh=100,5000", "--out", str(store), "--quiet")
    assert "grid axis v_kmh" in line and "outside the model's range" in line
    assert not store.exists()


def test_the_speed_parameter_is_bounded_too(capsys):
    line = one_line_error(capsys, "coupled", "modes", "--set", "v=1e6")
    assert "v = 1e+06 m/s is out of range" in line


# --------------------------------------------------------------------------- overflowing parameters


@pytest.mark.parametrize("argv", [
    ["lift", "modes", "--set", "kp=1e308"],
    ["lift", "frc", "--set", "A0=1e300"],
    ["coupled", "modes", "--set", "kp=1e308"],
    ["guideway", "poles", "--set", "m_e=1e308"],
    ["duffing", "frc", "--set", "k3=1e200"],
    ["ride", "run", "--set", "kp=1e308"],
    ["lift", "modes", "--set", "m_c=1e-320"],
])
def test_a_parameter_that_would_overflow_is_one_line(capsys, argv):
    line = one_line_error(capsys, *argv)
    assert "is out of range: its magnitude must be" in line


def _parameter_sets():
    import maglev.models.coupled  # noqa: F401 - every model registers its set as a subclass
    import maglev.models.duffing  # noqa: F401
    import maglev.models.guideway  # noqa: F401
    import maglev.models.irregularity  # noqa: F401
    import maglev.models.lift  # noqa: F401

    def walk(cls):
        for sub in cls.__subclasses__():
            yield sub
            yield from walk(sub)

    return sorted({c for c in walk(ParameterSet) if dataclasses.is_dataclass(c)}, key=lambda c: c.__name__)


def test_every_parameter_of_every_study_is_checked_for_overflow():
    sets = _parameter_sets()
    assert {"LiftParams", "CoupledParams", "GuidewayParams", "DuffingParams"} <= {c.__name__ for c in sets}
    for cls in sets:
        default = cls()
        for name, inf in cls.info().items():
            if inf.choices is not None:
                continue
            for v in (1e308, -1e308, 1e-300):
                with pytest.raises(ParameterError):
                    default.replace(**{name: v})


def test_at_the_magnitude_bound_the_arithmetic_stays_finite():
    # the bound is overflow-safe: the largest accepted gain still gives finite eigenvalues (an independent
    # check: the linearised loop's matrix and its eigenvalues, not the CLI's text)
    from maglev.models.lift import LiftParams
    from maglev.studies.lift import linear_modes

    m = linear_modes(LiftParams().replace(kp=MAX_MAGNITUDE))
    assert np.all(np.isfinite(m.frequencies_hz)) and np.all(np.isfinite(m.damping_ratios))


# --------------------------------------------------------------------------- output files


@pytest.mark.parametrize("argv", [
    ["lift", "frc", "--fmin", "1", "--fmax", "2", "--plot", "{missing}/c.png"],
    ["lift", "periodic", "--f", "2", "--json", "{missing}/p.json"],
    ["lift", "modes", "--csv", "{missing}/m.csv"],
    ["coupled", "speeds", "--n", "2", "--plot", "{missing}/s.svg"],
    ["guideway", "sim", "--csv", "{missing}/g.csv"],
    ["duffing", "frc", "--json", "{missing}/d.json"],
    ["ride", "run", "--series", "{missing}/s.csv"],
    ["lift", "modes", "--csv", "{folder}"],
    ["map", "show", "{folder}/m.zarr", "--csv", "{missing}/m.csv"],
])
def test_an_unwritable_output_is_refused_before_computing(capsys, tmp_path, monkeypatch, argv):
    import maglev.cli.lift

    def no_computation(*_a, **_k):
        raise AssertionError("the output path must be checked before any computation")

    from maglev.studies import coupled, duffing, lift

    for module, name in ((lift, "frequency_response"), (lift, "periodic_solution"), (lift, "linear_modes"),
                         (coupled, "speed_sweep"), (duffing, "frequency_response")):
        monkeypatch.setattr(module, name, no_computation)
    assert maglev.cli.lift  # the CLI looks the study functions up when a command runs
    argv = [a.format(missing=tmp_path / "no-such-folder", folder=tmp_path) for a in argv]
    line = one_line_error(capsys, *argv)
    assert "does not exist" in line or "is a folder" in line
    assert "Errno" not in line


# --------------------------------------------------------------------------- wording and usage


def test_map_show_of_a_file_that_is_not_a_store_gives_advice_show_can_follow(capsys, tmp_path):
    f = tmp_path / "notes.txt"
    f.write_text("not a map\n")
    line = one_line_error(capsys, "map", "show", str(f))
    assert "is not a maglev map store" in line and "--out" not in line.split(";")[-1].split("(")[0]


def test_a_dimensionless_parameter_has_no_unit_word(capsys):
    line = one_line_error(capsys, "coupled", "travel", "--set", "n_spans=0")
    assert "n_spans = 0 is non-physical: it must be >= 1" in line and " - " not in line


@pytest.mark.parametrize("argv,usage", [
    (["ride", "speeds", "--no-such-option"], "usage: maglev ride speeds"),
    (["lift", "frc", "--no-such-option", "x"], "usage: maglev lift frc"),
    (["dashboard", "--no-such-option"], "usage: maglev dashboard"),
    (["map", "show", "s.zarr", "--no-such-option"], "usage: maglev map show"),
])
def test_an_unknown_argument_is_refused_with_the_subcommands_usage(capsys, argv, usage):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(usage) and "error: unrecognized arguments: --no-such-option" in err
