"""Helpers shared by the benchmark scripts: the machine line and median timing."""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a script from a checkout without installing
    sys.path.insert(0, str(ROOT))


def median_time(fn: Callable[[], Any], repeat: int, clock: Callable[[], float] = time.perf_counter) -> float:
    """Median time of ``fn()`` over ``repeat`` runs, after one warm-up run (s).

    ``clock`` is wall time by default; ``time.process_time`` measures this process's CPU time.
    """
    fn()
    times = []
    for _ in range(max(1, repeat)):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return statistics.median(times)


def machine_info() -> dict[str, Any]:
    """Cores, CPU model and library versions: the context every benchmark prints first."""
    import scipy

    try:
        nproc = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        nproc = os.cpu_count()
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:  # pragma: no cover
        pass
    return {
        "nproc": nproc,
        "cpu": cpu,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "platform": platform.platform(),
    }


def machine_line() -> str:
    m = machine_info()
    return f"machine: {m['nproc']} cores, {m['cpu']}; python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}"
