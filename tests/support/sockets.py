"""Which addresses a set of processes listens on, read from ``ss -ltnp`` (Linux; tests only)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess

_PID = re.compile(r"pid=(\d+)")


def have_ss() -> bool:
    return shutil.which("ss") is not None


def children(pid: int) -> set[int]:
    """``pid`` and every process below it (from /proc; the children of every thread, not only the main one's: a
    Dask cluster started from a worker thread is that thread's)."""
    found, todo = {pid}, [pid]
    while todo:
        p = todo.pop()
        kids = []
        try:
            for task in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{task}/children") as fh:
                    kids += [int(k) for k in fh.read().split()]
        except OSError:
            continue
        todo += [k for k in kids if k not in found]
        found.update(kids)
    return found


def listening(pids: set[int] | None = None) -> list[tuple[str, int]]:
    """``(address, port)`` of every TCP socket in LISTEN state held by ``pids`` (default: this process tree)."""
    pids = children(os.getpid()) if pids is None else pids
    out = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
    found = []
    for line in out.splitlines():
        cols = line.split()
        if len(cols) < 4 or not {int(p) for p in _PID.findall(line)} & pids:
            continue
        addr, _, port = cols[3].rpartition(":")
        found.append((addr.strip("[]"), int(port)))
    return sorted(found)


def on_every_interface(found: list[tuple[str, int]]) -> list[tuple[str, int]]:
    """The sockets of ``found`` reachable from the network (bound to 0.0.0.0, ``*`` or ``::``)."""
    return [(a, p) for a, p in found if a in ("0.0.0.0", "*", "::", "")]
