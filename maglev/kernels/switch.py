"""Compiled kernels or their Python twins: which route this process takes, and building numba's cache
in another process.

numba compiles a kernel on its first call (about a minute of CPU for all of them after installing, see
``bench/README.md``) and caches the machine code on disk. The compiler is Python code under the GIL, so
compiling inside an interactive process stalls it. This module lets such a process answer at once:

- :func:`use_compiled` ``(False)`` sends every call site that asks :func:`pick` (the force laws, the
  validity loops, the shooting integrator) to the kernel's *Python twin* and makes harmonic balance take
  its numpy route (residual, Python corrector, numpy monodromy), so nothing is compiled here;
- :func:`build_cache` compiles every kernel in a separate process (its own GIL), which fills the disk
  cache; the caller then loads the kernels (:func:`maglev.kernels.warm_up`, well under a second from the
  cache) and switches back with :func:`use_compiled` ``(True)``;
- :func:`cache_filled` says, without compiling, whether the disk cache already holds the kernels.

A Python twin (:mod:`maglev.kernels.twins`) is the kernel module's own source executed once more with
``numba.njit`` as the identity. The default route is the compiled one: a library user sees no change.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import subprocess
import sys

from .twins import python_twin, twin

__all__ = ["ARRAY_FORMS", "CURVE_MODULES", "build_cache", "cache_filled", "compiled", "pick", "python_route",
           "python_twin", "route", "twin", "use_compiled"]

_state = {"compiled": True}

#: the kernel modules whose dispatchers the first curve of Studies A and C needs (checked by cache_filled)
CURVE_MODULES = ("magnet", "aft", "corrector", "floquet", "shooting")


def compiled() -> bool:
    """True when this process calls the compiled kernels (the default), False on the Python routes."""
    return _state["compiled"]


def use_compiled(flag: bool) -> None:
    """Choose the compiled kernels (True) or their Python twins and numpy routes (False) for this process."""
    _state["compiled"] = bool(flag)


@contextlib.contextmanager
def route(compiled_kernels: bool):
    """``with route(False): ...`` runs the block on the Python route (and restores the previous route)."""
    before = _state["compiled"]
    use_compiled(compiled_kernels)
    try:
        yield
    finally:
        use_compiled(before)


#: kernels with an array form on the Python route (module ``numpy_law``); the others run their twin
ARRAY_FORMS = {"maglev.kernels.magnet": ("law_samples", "taylor_error_terms", "phase_counts")}


def python_route(kernel):
    """What the Python route calls for ``kernel``: its array form where one exists, else its Python twin."""
    fn = getattr(kernel, "py_func", kernel)
    if fn.__name__ in ARRAY_FORMS.get(fn.__module__, ()):
        from . import numpy_law

        return getattr(numpy_law, fn.__name__)
    return python_twin(kernel)


def pick(kernel):
    """``kernel`` on the compiled route, :func:`python_route` otherwise (see :func:`use_compiled`)."""
    return kernel if _state["compiled"] else python_route(kernel)


def _dispatchers(module_names=CURVE_MODULES):
    for name in module_names:
        mod = importlib.import_module(f"{__package__}.{name}")
        for value in vars(mod).values():
            if hasattr(value, "py_func") and getattr(value, "_cache", None) is not None \
                    and value.py_func.__module__ == mod.__name__ and value.targetoptions.get("inline") != "always":
                yield value  # an inlined helper has no cache entry of its own: its callers carry it


def cache_filled(module_names=CURVE_MODULES) -> bool:
    """True when numba's disk cache holds a fresh entry for every kernel of these modules (nothing is
    compiled or loaded to find out: the cache's index files are read)."""
    try:
        for d in _dispatchers(module_names):
            if not d._cache._cache_file._load_index():  # {} when missing, stale or of another numba
                return False
    except Exception:  # noqa: BLE001  (numba's cache layout is not public: unsure means "compile")
        return False
    return True


#: what the build process runs (a layer above this one: it traces the studies' curves)
BUILD_CODE = "from maglev.studies.warmup import build_here; build_here()"


def build_cache(*, wait: bool = True, quiet: bool = True) -> subprocess.Popen | int:
    """Compile every kernel into numba's disk cache in a separate Python process (it has its own GIL).
    ``wait``: return its exit code when it ends; else return the running process."""
    out = subprocess.DEVNULL if quiet else None
    proc = subprocess.Popen([sys.executable, "-c", BUILD_CODE], stdout=out, stderr=out, stdin=subprocess.DEVNULL,
                            env=dict(os.environ), start_new_session=not wait)
    return proc.wait() if wait else proc
