"""The dashboard's kernel warm-up (:mod:`app.warmup`) and the CLI's first run on an empty numba cache: the
Python route while the kernels are built elsewhere, then the compiled kernels."""

from __future__ import annotations

import threading

from app.warmup import COMPILING, READY, KernelWarmup
from maglev import cli
from maglev.kernels import switch
from tests.support.browser import wait_until


def test_empty_cache_takes_the_python_route_until_the_build_is_done():
    gate, seen = threading.Event(), []
    loaded = []
    w = KernelWarmup(lambda: loaded.append(switch.compiled()) or 0.1, build=lambda: gate.wait(30) and 0)
    w.listen(lambda k: seen.append((k.state, switch.compiled())))
    try:
        w.start(filled=False)
        assert w.state == COMPILING and not switch.compiled()
        assert "Compiling the numerical kernels" in w.notice()[0]
        gate.set()
        assert wait_until(lambda: w.state == READY, 30)
        assert switch.compiled() and loaded == [False]  # loaded on the Python route, then switched over
        assert seen[-1] == (READY, True) and "ready" in w.notice()[0]
    finally:
        switch.use_compiled(True)


def test_a_failed_build_keeps_the_python_route_and_says_so():
    w = KernelWarmup(lambda: 0.0, build=lambda: 1)
    try:
        w.start(filled=False)
        assert wait_until(lambda: w.state == "failed", 30)
        assert not switch.compiled() and w.notice()[1] == "error"
    finally:
        switch.use_compiled(True)


def test_a_filled_cache_loads_at_once_and_says_nothing():
    w = KernelWarmup(lambda: 0.0, build=lambda: 1 / 0)  # the build is never run
    w.start(filled=True)
    assert switch.compiled()
    assert wait_until(lambda: w.state == READY, 30)
    assert w.notice() is None


def test_cli_on_an_empty_cache_takes_the_python_route_and_builds_in_the_background(monkeypatch, capsys):
    started = []
    monkeypatch.setattr(switch, "cache_filled", lambda *a: False)
    monkeypatch.setattr(switch, "build_cache", lambda **kw: started.append(kw))
    try:
        assert cli.main(["lift", "frc", "--fmin", "0.5", "--fmax", "2"]) == 0
        assert not switch.compiled() and started == [{"wait": False}]
    finally:
        switch.use_compiled(True)
    out = capsys.readouterr()
    assert "not compiled yet" in out.err and "not yet compared with shooting" in out.out


def test_cli_on_a_filled_cache_compiles_nothing_elsewhere(monkeypatch):
    monkeypatch.setattr(switch, "build_cache", lambda **kw: 1 / 0)
    assert switch.cache_filled()  # the session's kernels are built
    assert cli.main(["lift", "frc", "--fmin", "0.5", "--fmax", "2"]) == 0 and switch.compiled()
