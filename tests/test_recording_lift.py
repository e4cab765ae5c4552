"""Recordings of real Study A results, read back with rerun's reader and checked independently.

The checks do not reuse the recording code's path: the Fourier coefficients
are recovered from the recorded samples with numpy's FFT, the current and the
force are rebuilt from the recorded gap with the SPEC's formulas (PD law and
the mu1..mu8 expansion), and the recorded amplitude-frequency curve must peak
near the car body's mode ``sqrt(k_s/m_c) / 2 pi``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev import recording as rec
from maglev.cli import main
from maglev.models.lift import LiftParams
from maglev.studies import lift


@pytest.fixture(scope="module")
def point():
    params = LiftParams()
    sol = lift.periodic_solution(params, 2.0)
    assert sol.converged, sol.message
    return params, sol


def test_recorded_series_carry_the_harmonic_balance_coefficients(point):
    params, sol = point
    ents = rec.read_recording(rec.lift_recording(sol, params, periods=2))
    n = rec.SAMPLES_PER_PERIOD
    for k, d in enumerate(sol.dofs):
        y = ents[f"/series/displacement/periodic/{d}"].scalars()
        assert y.size == 2 * n + 1
        c = np.fft.rfft(y[:n]) / n  # one period, uniformly sampled from t = 0
        H = sol.harmonics
        assert c[0].real == pytest.approx(sol.a0[k], abs=1e-9 * max(1.0, abs(sol.amplitude[k]).max() * 1e3))
        np.testing.assert_allclose(2 * c[1:H + 1].real, sol.cos[k], atol=1e-9)
        np.testing.assert_allclose(-2 * c[1:H + 1].imag, sol.sin[k], atol=1e-9)


def test_recorded_current_and_force_follow_the_pd_law_and_the_expansion(point):
    params, sol = point
    ents = rec.read_recording(rec.lift_recording(sol, params))
    e = ents["/series/displacement/periodic/s"]
    t, s = e.times["t"], e.scalars()
    v = sol.velocity(t)[2]
    d = params.derived()
    # total current I0 + kp s + kd s' (SPEC, Study A)
    np.testing.assert_allclose(ents["/series/current/periodic"].scalars(), d.I0 + params.kp * s + params.kd * v,
                               rtol=1e-9)
    # taylor3 force F0 + mu1 s + mu2 s' + ... + mu8 s'^2 s
    G = params.mu0 * params.pole_area * params.turns**2 / 4
    k1, k2, k3 = 2 * G * d.I0 / params.delta0**2, G / params.delta0**2, 2 * G / params.delta0**3
    r, kp, kd = d.I0 / params.delta0, params.kp, params.kd
    mu = (k1 * (kp - r), k1 * kd, k2 * (kp**2 - 4 * r * kp + 3 * r**2), k2 * (2 * kp * kd - 4 * r * kd),
          k2 * kd**2, k3 * (-kp**2 + 3 * r * kp - 2 * r**2), k3 * (3 * r * kd - 2 * kp * kd), -k3 * kd**2)
    dF = (mu[0] * s + mu[1] * v + mu[2] * s**2 + mu[3] * s * v + mu[4] * v**2 + mu[5] * s**3
          + mu[6] * s**2 * v + mu[7] * v**2 * s)
    F0 = G * d.I0**2 / params.delta0**2
    np.testing.assert_allclose(ents["/series/force/periodic"].scalars(), F0 + dF, rtol=1e-9)
    notes = str(ents["/info/notes"].static["TextDocument:text"][0])
    assert "f = 2 Hz" in notes and "peak |s|/δ0" in notes


def test_recorded_curve_peaks_at_the_car_body_mode():
    params = LiftParams(A0=5000.0)
    curve = lift.frequency_response(params, 0.3, 4.0, h_check=False, agreement=False)
    sol = curve.points[len(curve.points) // 2]
    ents = rec.read_recording(rec.lift_recording(sol, params, curve=curve))
    e = ents["/curve/amplitude1/z_c"]
    n = len(curve.points)
    assert e.rows == n
    np.testing.assert_array_equal(e.times["point"], np.arange(n))
    np.testing.assert_allclose(e.scalars(), curve.amplitude1[:, 0])
    np.testing.assert_allclose(ents["/curve/parameter"].scalars(), curve.values)
    f_peak = ents["/curve/parameter"].scalars()[np.argmax(e.scalars())]
    f_mode = math.sqrt(params.k_s / params.m_c) / (2 * math.pi)  # 1.03 Hz
    assert f_peak == pytest.approx(f_mode, rel=0.15)
    assert np.all(np.abs(e.times["f_mHz"] - curve.values * 1000) <= 0.5)
    text = str(ents["/info/parameters"].static["TextDocument:text"][0])
    assert "| `m_c` | 4875 | kg | paper |" in text and "| `I0` |" in text


def test_cli_lift_record_matches_the_study(tmp_path, capsys):
    out = tmp_path / "lift.rrd"
    argv = ["lift", "record", "--f", "2", "--set", "kd=70", "--fmax", "3", "--show-periods", "2", "--out", str(out)]
    assert main(argv) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    params = LiftParams(kd=70.0)
    sol = lift.periodic_solution(params, 2.0)
    curve = lift.frequency_response(params, 0.2, 3.0, h_check=False, agreement=False)
    ents = rec.read_recording(out)
    s = ents["/series/displacement/periodic/s"]
    assert s.rows == 2 * rec.SAMPLES_PER_PERIOD + 1
    np.testing.assert_allclose(s.scalars(), sol.displacement(s.times["t"])[2], atol=1e-12)
    np.testing.assert_allclose(ents["/curve/parameter"].scalars(), curve.values, rtol=1e-9)
    assert not any("simulation" in k for k in ents)


def test_cli_lift_record_with_time_integration_and_no_curve(tmp_path, capsys):
    out = tmp_path / "lift.rrd"
    argv = ["lift", "record", "--f", "2", "--set", "kd=70", "--no-curve", "--sim", "--periods", "10",
            "--from-hb", "--out", str(out), "--json", "-"]
    assert main(argv) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["simulation"]["samples"] == rec.read_recording(out)["/series/displacement/simulation/s"].rows
    ents = rec.read_recording(out)
    assert not any(k.startswith("/curve") for k in ents)
    # started on the orbit: the integrated s agrees with the periodic one on the overlay window
    per, sim = ents["/series/displacement/periodic/s"], ents["/series/displacement/simulation/s"]
    t0, t1 = per.times["t"][0], per.times["t"][-1]
    assert t1 == pytest.approx(10 / 2.0, abs=1e-8)
    win = (sim.times["t"] >= t0) & (sim.times["t"] <= t1)
    interp = np.interp(sim.times["t"][win], per.times["t"], per.scalars())
    amp = np.ptp(per.scalars())
    assert np.max(np.abs(sim.scalars()[win] - interp)) < 0.02 * amp


@pytest.mark.parametrize("extra, message", [
    (["--f", "-1"], "--f must be > 0"),
    (["--f", "2", "--show-periods", "0"], "periods"),
    (["--f", "2", "--out", "lift.txt"], "must end in .rrd"),
])
def test_cli_lift_record_bad_input(tmp_path, capsys, extra, message):
    argv = ["lift", "record", "--no-curve"] + extra
    if "--out" not in extra:
        argv += ["--out", str(tmp_path / "x.rrd")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("maglev: error:") and message in err and "\n" not in err


def test_registering_record_leaves_the_lift_commands_intact():
    """``record`` copies the options of periodic/frc/timesim without taking them away from those commands."""
    from maglev.cli import build_parser

    parser = build_parser()
    for argv in (["lift", "periodic", "--f", "2", "--set", "kd=70", "--harmonics", "3", "--force", "exact"],
                 ["lift", "frc", "--fmin", "0.5", "--fmax", "3", "--no-stability", "--json", "-"],
                 ["lift", "timesim", "--f", "2", "--periods", "5", "--from-hb", "--harmonics", "3"],
                 ["lift", "record", "--f", "2", "--fmax", "3", "--periods", "5", "--sim", "--harmonics", "3"]):
        args = parser.parse_args(argv)
        assert args.command == argv[1]
    args = parser.parse_args(["lift", "record", "--f", "2"])
    got = (args.fmin, args.fmax, args.periods, args.show_periods, args.out)
    assert got == ("0.2", "30", "50", 3, "maglev-lift.rrd")


def _documented_entities(section: str) -> set[str]:
    """Entity paths of one table in docs/recordings.md, with ``{a,b}`` expanded."""
    import itertools
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "recordings.md").read_text(encoding="utf-8")
    body = text.split(section, 1)[1].split("\n## ", 1)[0]
    out = set()
    for line in body.splitlines():
        m = re.match(r"\| `(/[^`]*)` \|", line)
        if not m:
            continue
        parts = re.split(r"\{([^}]*)\}", m.group(1))
        choices = [[p] if i % 2 == 0 else p.split(",") for i, p in enumerate(parts)]
        out |= {"".join(c) for c in itertools.product(*choices)}
    return out


def test_docs_list_exactly_the_entities_of_full_recordings():
    from maglev.models.guideway import GuidewayParams
    from maglev.studies import guideway

    lp = LiftParams(kd=70.0)
    sol = lift.periodic_solution(lp, 2.0)
    curve = lift.frequency_response(lp, 0.2, 3.0, h_check=False, agreement=False)
    sim = lift.time_simulation(lp, 2.0, periods=4)
    lift_ents = set(rec.read_recording(rec.lift_recording(sol, lp, curve=curve, sim=sim))) - {"/__properties"}
    assert lift_ents == _documented_entities("## Study A")
    gp = GuidewayParams()
    run = guideway.simulate(gp, "K1", current="coil", t_end=0.6)
    gw_ents = set(rec.read_recording(rec.guideway_recording(run, gp))) - {"/__properties"}
    assert gw_ents == _documented_entities("## Study B")
