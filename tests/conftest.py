"""Shared pytest configuration."""

from __future__ import annotations

import os
import shutil
import time
from contextlib import contextmanager

import pytest

CHROMIUM = "/usr/bin/chromium"
#: a test outside the ``slow`` set may take this long (its call, wall clock); more is named at the end of the run,
#: and fails the test where ``MAGLEV_SLOW_STRICT=1`` (not on CI by default: a loaded machine's wall clock is no
#: verdict, and a 5.1 s test must not turn CI red; run it strict on a quiet machine to re-mark by measurement)
SLOW_LIMIT = float(os.environ.get("MAGLEV_SLOW_LIMIT", "5"))
_too_slow: list[tuple[str, float, float]] = []  # (test id, wall s, CPU s of this process)


#: session fixtures worth computing once per run: under pytest-xdist every test that uses one runs in one worker
#: (``--dist loadgroup``), so the run pays for it once, not once per worker
SHARED_ONCE = ("dask_client", "default_lift_curve", "fold_curve_25kN")


def _xdist_group(item) -> str | None:
    """The group a test runs in under ``--dist loadgroup``: the first shared session result it uses, else its
    module when it uses a module fixture (a dashboard, a traced curve: built once, in one worker), else none (the
    test goes to whichever worker is free)."""
    defs = getattr(getattr(item, "_fixtureinfo", None), "name2fixturedefs", {})
    for name in SHARED_ONCE:
        if name in defs:
            return name
    if any(d and d[-1].scope == "module" for d in defs.values()):
        return item.nodeid.split("::", 1)[0]
    return None


def pytest_collection_modifyitems(config, items):
    """Browser tests need Debian's chromium; on CI (CI=true) its absence is a failure, not a skip. Each test gets
    its pytest-xdist group (see :func:`_xdist_group`; the mark is inert without xdist)."""
    for item in items:
        group = _xdist_group(item)
        if group is not None and item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(group))
    have = os.path.exists(CHROMIUM) or shutil.which("chromium") is not None
    if have or os.environ.get("CI") == "true":
        return
    skip = pytest.mark.skip(reason="needs /usr/bin/chromium (apt-get install chromium); .ci/run installs it")
    for item in items:
        if "browser" in item.keywords:
            item.add_marker(skip)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    """Time each test's call (setup and shared fixtures excluded) in wall and CPU seconds."""
    wall, cpu = time.perf_counter(), time.process_time()
    yield
    item.user_properties.append(("call_cpu_s", time.process_time() - cpu))
    item.user_properties.append(("call_wall_s", time.perf_counter() - wall))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """The guard: a passing test outside the ``slow`` set whose call takes over :data:`SLOW_LIMIT` seconds is
    named at the end of the run, and with ``MAGLEV_SLOW_STRICT=1`` it fails, so the ``slow`` mark follows
    measurement. Browser tests are timed and named the same way, but never failed: a real browser's start-up and
    first render are theirs to pay. The finding rides on the report (``over_slow_limit``), so that under
    pytest-xdist the controller, which prints the summary, receives it from the worker that ran the test."""
    outcome = yield
    rep = outcome.get_result()
    if rep.when != "call" or not rep.passed or "slow" in item.keywords:
        return
    props = dict(item.user_properties)
    wall, cpu = props.get("call_wall_s", rep.duration), props.get("call_cpu_s", float("nan"))
    if wall <= SLOW_LIMIT:
        return
    rep.user_properties = [*rep.user_properties, ("over_slow_limit", [wall, cpu])]
    if os.environ.get("MAGLEV_SLOW_STRICT") == "1" and "browser" not in item.keywords:
        rep.outcome = "failed"
        rep.longrepr = (f"{item.nodeid} took {wall:.1f} s (CPU {cpu:.1f} s in this process), over the {SLOW_LIMIT:g} s "
                        "a test outside the slow set may take: mark it @pytest.mark.slow or make it faster")


def pytest_runtest_logreport(report):
    """Collects the guard's findings where the summary is printed (the only process, or xdist's controller)."""
    if report.when == "call":
        found = dict(report.user_properties).get("over_slow_limit")
        if found is not None:
            _too_slow.append((report.nodeid, float(found[0]), float(found[1])))


def pytest_terminal_summary(terminalreporter):
    if _too_slow:
        terminalreporter.section(f"tests outside the slow set over {SLOW_LIMIT:g} s (mark them slow)")
        for nodeid, wall, cpu in sorted(_too_slow, key=lambda r: -r[1]):
            terminalreporter.write_line(f"{wall:7.1f} s wall {cpu:7.1f} s CPU  {nodeid}")


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels(tmp_path_factory):
    """Every numba kernel compiled (or loaded from its disk cache) once, before the first test: a clean
    machine's first compile takes about a minute of CPU (bench/README.md), and a browser test's timeout
    should measure the dashboard, not that. Later runs load the cache in well under a second."""
    from app.main import warm_kernels

    with _one_worker_at_a_time(tmp_path_factory, "numba-kernels"):
        warm_kernels()


@contextmanager
def _one_worker_at_a_time(tmp_path_factory, name: str):
    """Under pytest-xdist, an exclusive lock shared by the run's workers (their base temp folder's parent is
    common), so that on an empty numba cache one worker compiles and the others then load what it wrote,
    instead of each compiling the same kernels at once. Without xdist it takes nothing."""
    if os.environ.get("PYTEST_XDIST_WORKER") is None:
        yield
        return
    import fcntl

    with open(tmp_path_factory.getbasetemp().parent / f"{name}.lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


@pytest.fixture(scope="module")
def server():
    """A viser server on a free local port, shared by one test module's panels (no browser needed)."""
    import viser

    s = viser.ViserServer(host="127.0.0.1", port=0)
    yield s
    s.stop()


# --------------------------------------------------------------------------- expensive results, computed once
# Shared by every module that needs them (a test must not modify them). Each is what its users computed
# themselves before, with the same arguments.


@pytest.fixture(scope="session")
def dask_client():
    """One local Dask cluster with two worker processes for the whole run (a test must not stop its workers)."""
    from maglev.maps import connect

    client, close, _ = connect(workers=2)
    client.wait_for_workers(2)
    yield client
    close()


@pytest.fixture(scope="session")
def default_lift_curve():
    """Study A's default curve, 0.2-30 Hz, without stability (the library's checks of H and methods on)."""
    from maglev.models.lift import LiftParams
    from maglev.studies.lift import frequency_response

    return frequency_response(LiftParams(), stability=False)


@pytest.fixture(scope="session")
def fold_curve_25kN():
    """kp = 5000 A/m, kd = 40 under the paper's 25 kN, taylor3, 26 points: the curve folds near 0.9 Hz (its
    users test stability and the kernels, not the checks in H or between methods, which are off)."""
    from maglev.models.lift import LiftParams
    from maglev.studies.lift import frequency_response

    return frequency_response(LiftParams(kp=5000, kd=40, A0=25000.0), force="taylor3", max_points=26,
                              h_check=False, agreement=False)
