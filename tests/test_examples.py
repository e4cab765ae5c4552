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
    for kp, amp, f_peak, a0 in rows:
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
