"""Every example in ``examples/`` runs, and what it prints agrees with the library and the paper.

The examples run in this process (``runpy``) with ``MAGLEV_EXAMPLE_FAST=1``
so that they stay quick; each test then checks the printed numbers against
an independent source (the paper's values from SPEC.md, a closed form, or a
recording read back).
"""

from __future__ import annotations

import re
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, monkeypatch, capsys, *argv: str) -> str:
    monkeypatch.setenv("MAGLEV_EXAMPLE_FAST", "1")
    monkeypatch.setattr(sys, "argv", [str(EXAMPLES / name), *argv])
    runpy.run_path(str(EXAMPLES / name), run_name="__main__")
    return capsys.readouterr().out


def test_every_example_has_a_docstring_and_a_test():
    files = sorted(p.name for p in EXAMPLES.glob("*.py"))
    assert files, "no examples"
    tested = {m.group(1) for m in re.finditer(r'"(\d\d_\w+\.py)"', Path(__file__).read_text())}
    for name in files:
        text = (EXAMPLES / name).read_text()
        assert text.startswith('"""'), f"{name} has no docstring"
        assert "Shows:" in text, f"{name}'s docstring does not say what it shows"
        assert name in tested, f"{name} is not run by a test"


def _floats(pattern: str, text: str) -> list[float]:
    return [float(x) for x in re.findall(pattern, text)]


def test_04_guideway_liftoff(monkeypatch, capsys):
    out = run_example("04_guideway_liftoff.py", monkeypatch, capsys)
    # SPEC.md: i0 = 25.508 A, F0 = 8583 N, static sag phi^2 F0 / omega1^2 = 1.18 mm
    assert _floats(r"i0 = ([\d.]+) A", out)[0] == pytest.approx(25.508, abs=2e-3)
    assert _floats(r"F0 = ([\d.]+) N", out)[0] == pytest.approx(8583, abs=2)
    assert _floats(r"sag ([\d.]+) mm", out)[0] == pytest.approx(0.0031**2 * 8583 / 8.3748**2 * 1e3, abs=2e-3)
    rows = {m.group(1): [float(v) for v in m.groups()[1:]] for m in re.finditer(
        r"^\s*(K\d?)\s+([\d.]+) s\s+([\d.]+) mm\s+([\d.]+) mm\s+([\d.]+) mm", out, re.M)}
    assert set(rows) == {"K", "K1", "K2", "K3"}
    # the paper: the gap reaches 10 mm in about 0.2 s; K1 -> K3 trades magnet ripple for gap ripple
    assert all(r[0] < 0.3 for r in rows.values())
    assert rows["K1"][1] > rows["K2"][1] > rows["K3"][1]
    assert rows["K1"][2] < rows["K2"][2] < rows["K3"][2]


def test_05_guideway_lqr_design(monkeypatch, capsys):
    out = run_example("05_guideway_lqr_design.py", monkeypatch, capsys)
    poles = [complex(a.replace("i", "j")) for a in
             re.findall(r"[-\d.]+[+-][\d.]+i", out.split("open-loop poles:")[1].split("\n")[0])]
    # the paper's open-loop poles: +-53.64, -0.1666 +- 8.3494i, -11.3708
    want = [53.64, -53.64, -0.1666 + 8.3494j, -0.1666 - 8.3494j, -11.3708]
    for w in want:
        assert min(abs(p - w) for p in poles) < 0.01 * max(1.0, abs(w))
    assert "controllability 5, observability 5" in out
    # cancellation puts two closed-loop poles on the zeros and removes the gap ripple
    zeros = out.split("zeros          :")[1].split("\n")[0].strip()
    assert zeros.split(", ")[0] in out.split("zeros cancelled K")[1]
    ripples = _floats(r"gap ripple ([\d.]+) mm", out)
    assert len(ripples) == 2 and ripples[1] < 0.05 * ripples[0]


def test_02_lift_frequency_response(monkeypatch, capsys):
    from maglev.models.lift import LiftParams

    out = run_example("02_lift_frequency_response.py", monkeypatch, capsys)
    p = LiftParams()
    modes = _floats(r"([\d.]+)", out.split("linear modes [Hz]:")[1].split("\n")[0])
    # first mode: the car body on the secondary suspension, sqrt(k_s/m_c)/2pi (SPEC: 1.03 Hz)
    assert modes[0] == pytest.approx(np.sqrt(p.k_s / p.m_c) / (2 * np.pi), rel=0.03)
    rows = [tuple(float(v) for v in m.groups()) for m in re.finditer(
        r"^\s*(\d+)\s+([\d.]+) mm\s+([\d.]+) Hz\s+([+-][\d.]+) mm", out, re.M)]
    assert [r[0] for r in rows] == [1000, 2000, 5000, 7000]
    for _kp, _amp, f_peak, _a0 in rows:
        assert f_peak == pytest.approx(modes[0], rel=0.2)  # claim 2: the peak sits near the first mode
    amps = [r[1] for r in rows]
    assert amps == sorted(amps, reverse=True)  # claim 4: larger kp, smaller amplitude
    # claim 1 / SPEC: mu3 changes sign at kp = 3 I0/delta0, and with it the sign of the offset
    kp_switch = 3 * p.derived().I0 / p.delta0
    for kp, _, _, a0 in rows:
        if kp < 0.8 * kp_switch:
            assert a0 > 0
        elif kp > 1.25 * kp_switch:
            assert a0 < 0


def test_03_lift_validate_by_time_integration(monkeypatch, capsys):
    out = run_example("03_lift_validate_by_time_integration.py", monkeypatch, capsys)
    assert "converged" in out
    rows = {m.group(1): [float(v) for v in m.groups()[1:]] for m in re.finditer(
        r"^\s*(z_c|z_f|s)\s+([\d.]+) mm\s+([\d.]+) mm\s+([\d.e+-]+)\s+([+-][\d.]+) mm\s+([+-][\d.]+) mm", out, re.M)}
    assert set(rows) == {"z_c", "z_f", "s"}
    for hb, ti, rel, _a0_hb, _a0_ti in rows.values():
        # the integration (solve_ivp from rest) reproduces the harmonic-balance orbit
        assert ti == pytest.approx(hb, rel=1e-3)
        # (the amplitudes are printed to 1e-6 mm: their difference is known to 1e-6 mm)
        assert rel == pytest.approx(abs(ti - hb) / hb, rel=0.05, abs=1.01e-6 / hb)
    # at 2 Hz, above the first mode, the car body moves nearly as a mass on the secondary spring
    # over a stiff support: amplitude ~ A0 / |k_s - m_c w^2| (closed form, within 20 %)
    from maglev.models.lift import LiftParams

    p = LiftParams()
    w = 2 * np.pi * 2.0
    assert rows["z_c"][0] * 1e-3 == pytest.approx(p.A0 / abs(p.k_s - p.m_c * w**2), rel=0.2)


def _duffing_fold_frequencies(m, c, k, k3, F):
    """Where the one-harmonic cubic (9/16 k3^2) z^3 + (3/2 k3 d) z^2 + (d^2 + c^2 w^2) z - F^2 changes root count."""
    def count(w):
        d = k - m * w * w
        z = np.roots([9 / 16 * k3**2, 1.5 * k3 * d, d * d + (c * w) ** 2, -F * F])
        return int(np.sum((np.abs(z.imag) < 1e-9) & (z.real > 0)))

    grid = np.linspace(0.5, 3.0, 2001)
    counts = np.array([count(w) for w in grid])
    folds = []
    for j in np.nonzero(np.diff(counts))[0]:
        lo, hi = grid[j], grid[j + 1]
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if count(mid) == counts[j] else (lo, mid)
        folds.append(0.5 * (lo + hi))
    return folds


def test_01_duffing_jump(monkeypatch, capsys):
    out = run_example("01_duffing_jump.py", monkeypatch, capsys)
    folds = sorted(_floats(r"fold at omega = ([\d.]+) rad/s", out))
    want = _duffing_fold_frequencies(1.0, 0.05, 1.0, 1.0, 0.1)
    assert len(want) == 2
    np.testing.assert_allclose(folds, want, atol=2e-3)
    peak, w_peak = (float(x) for x in re.search(r"peak amplitude ([\d.]+) m at omega = ([\d.]+)", out).groups())
    # lightly damped: at the peak the damping force balances the forcing, c w A = F
    assert peak == pytest.approx(0.1 / (0.05 * w_peak), rel=0.01)
    assert w_peak == pytest.approx(want[1], abs=2e-3)  # the peak is the upper fold
    n_stable, n_unstable = (int(x) for x in re.search(r"(\d+) stable and (\d+) unstable", out).groups())
    assert n_stable > 0 and n_unstable > 0
    assert _floats(r"closed form: ([\d.e+-]+) m", out)[0] < 1e-8


def test_06_record_to_rrd(monkeypatch, capsys, tmp_path):
    from rerun.chunk import RrdReader

    out = run_example("06_record_to_rrd.py", monkeypatch, capsys, str(tmp_path))
    lift_file, gw_file = tmp_path / "maglev-lift.rrd", tmp_path / "maglev-guideway.rrd"
    assert [r.application_id for r in RrdReader(lift_file).recordings()] == ["maglev-lift"]
    assert [r.application_id for r in RrdReader(gw_file).recordings()] == ["maglev-guideway"]
    # the printed row counts are the ones rerun's reader finds
    counts = {}
    for chunk in RrdReader(gw_file).stream().to_chunks():
        rb = chunk.to_record_batch()
        if "t" in rb.schema.names:
            counts[str(chunk.entity_path)] = counts.get(str(chunk.entity_path), 0) + rb.num_rows
    assert int(re.search(r"/series/gap/gap\s+(\d+) rows", out).group(1)) == counts["/series/gap/gap"] == 3001
    rec_gap, sim_gap = (float(x) for x in re.search(r"final gap ([\d.]+) mm .*simulation: ([\d.]+) mm", out).groups())
    assert rec_gap == sim_gap and rec_gap == pytest.approx(10.0, abs=1.0)  # lift-off to the 10 mm reference
    assert _floats(r"max \|s - solution\| = ([\d.e+-]+) m", out)[0] < 1e-9


def test_07_notebook_rerun(monkeypatch, capsys, tmp_path):
    from maglev.models.lift import LiftParams
    from maglev.recording import read_recording
    from maglev.studies import lift

    out = tmp_path / "nb.rrd"
    text = run_example("07_notebook_rerun.py", monkeypatch, capsys, str(out))
    ents = read_recording(out)
    # the printed peak is the recorded curve's, and the library's own curve for the same settings
    peak = _floats(r"peak s amplitude ([\d.]+) mm", text)[0]
    amp = ents["/runs/0/curve/amplitude1/s"].scalars()
    assert 1e3 * amp.max() == pytest.approx(peak, abs=1e-4)
    ref = lift.frequency_response(LiftParams(kd=70.0), 0.2, 10.0, harmonics=3)
    np.testing.assert_allclose(amp, ref.amplitude1[:, 2], rtol=1e-9)
    assert "/runs/0/curve2d/s/stable" in ents
    gap = ents["/runs/1/series/gap/gap"].scalars()
    assert 1e3 * gap[-1] == pytest.approx(_floats(r"lift-off: gap ([\d.]+) mm", text)[0], abs=1e-4)
    assert abs(gap[-1] - 0.010) < 5e-4  # the paper's lift-off settles at the 10 mm reference


def test_08_where_the_jump_is_born(monkeypatch, capsys):
    out = run_example("08_where_the_jump_is_born.py", monkeypatch, capsys)
    w, F, w_cf, F_cf = map(float, re.search(r"cusp at omega = ([\d.]+) rad/s, F = ([\d.]+) N \(closed form "
                                            r"([\d.]+) rad/s, ([\d.]+) N\)", out).groups())
    assert w == pytest.approx(w_cf, rel=1e-5) and F == pytest.approx(F_cf, rel=1e-5)
    # the closed form itself (docs/boundaries.md): w = (sqrt(3) c + sqrt(3 c^2 + 4 m k)) / 2m at c = 0.05
    assert w_cf == pytest.approx((np.sqrt(3) * 0.05 + np.sqrt(3 * 0.05**2 + 4)) / 2, rel=1e-6)
    A0 = _floats(r"folds exist from A0 = ([\d.]+) N", out)[0]
    assert 21e3 < A0 < 21.5e3 and "branches_join" in out
    assert "0 folds on 1 branch" in out and "2 folds on 2 branch" in out
    lo, hi, kp_min = map(float, re.search(r"kp = ([\d.]+) \.\. ([\d.]+) A/m for kd.*I0/delta0 = ([\d.]+) A/m",
                                          out).groups())
    assert lo == pytest.approx(kp_min, abs=1e-3) and hi == pytest.approx(kp_min, abs=1e-3)
