"""The test suite's guard: a test outside the ``slow`` set over the limit is named, and fails when strict."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest_plugins = ["pytester"]

INNER = '''
import time
import pytest

def test_quick():
    pass

def test_dawdles():
    time.sleep(0.6)

@pytest.mark.slow
def test_marked():
    time.sleep(0.6)
'''


def _run(pytester, monkeypatch, strict: bool, *args: str):
    conftest = Path(__file__).with_name("conftest.py").read_text()
    pytester.makeconftest(conftest.replace("def compiled_kernels(", "def compiled_kernels_unused("))
    pytester.makeini("[pytest]\nmarkers =\n    slow: slow\n    browser: browser\n")
    pytester.makepyfile(test_inner=INNER)
    monkeypatch.setenv("MAGLEV_SLOW_LIMIT", "0.3")
    monkeypatch.setenv("MAGLEV_SLOW_STRICT", "1" if strict else "0")
    return pytester.runpytest("-p", "no:cacheprovider", *args)


def test_strict_an_unmarked_slow_test_fails_and_a_marked_one_passes(pytester, monkeypatch):
    result = _run(pytester, monkeypatch, strict=True)
    result.assert_outcomes(passed=2, failed=1)
    result.stdout.fnmatch_lines(["*test_dawdles took * s*mark it @pytest.mark.slow*",
                                 "*tests outside the slow set over 0.3 s*", "*test_inner.py::test_dawdles"])


def test_not_strict_it_is_named_but_passes(pytester, monkeypatch):
    result = _run(pytester, monkeypatch, strict=False)
    result.assert_outcomes(passed=3)
    result.stdout.fnmatch_lines(["*tests outside the slow set over 0.3 s*", "*test_inner.py::test_dawdles"])


@pytest.mark.slow  # two worker processes start: 3 s idle, 11-40 s on the loaded machine
def test_under_xdist_the_controller_names_what_a_worker_timed(pytester, monkeypatch):
    """Two workers run the tests; the summary (printed by the controller) still names the slow one and fails it
    when strict, and the strict failure's message comes from the worker that ran it."""
    pytest.importorskip("xdist")
    result = _run(pytester, monkeypatch, True, "-n", "2", "--dist", "loadgroup")
    result.assert_outcomes(passed=2, failed=1)
    result.stdout.fnmatch_lines(["*tests outside the slow set over 0.3 s*", "*test_inner.py::test_dawdles"])
    assert "test_marked" not in result.stdout.str().split("tests outside the slow set")[1]


def test_the_readmes_test_command_is_what_ci_runs_verbatim():
    root = Path(__file__).resolve().parents[1]
    ci = (root / ".ci" / "run").read_text().strip().splitlines()[-1].strip()
    readme = [line.strip() for line in (root / "README.md").read_text().splitlines()]
    i = readme.index("Install and run the tests:")
    assert ci == 'pip install ".[test]" && python -m pytest -n 2 --dist loadgroup'
    assert ci == next(x for x in readme[i + 1:] if x)
    assert 'export NUMBA_CACHE_DIR=' in (root / ".ci" / "run").read_text()  # the kernels' cache outlives the venv
