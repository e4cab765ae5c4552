"""The Python twin of a kernel module: its own source executed once more with ``numba.njit`` as the identity.

Every kernel a twin calls is Python as well (a dispatcher's ``.py_func`` would still call the compiled
kernels beneath it), so a twin compiles nothing. :mod:`maglev.kernels.switch` sends calls here on the
Python route, and :mod:`maglev.kernels.numpy_law` runs a law with branches through its twin; both import
this module, which imports neither.
"""

from __future__ import annotations

import builtins
import importlib
import importlib.util
import threading
import types

_lock = threading.Lock()
_twins: dict[str, types.ModuleType] = {}


def _no_jit(*args, **_options):
    """``numba.njit`` for a twin: ``@njit`` and ``@njit(...)`` both leave the function as it is."""
    if len(args) == 1 and callable(args[0]):
        return args[0]
    return lambda fn: fn


_FAKE_NUMBA = types.ModuleType("numba")
_FAKE_NUMBA.njit = _no_jit
_FAKE_NUMBA.jit = _no_jit
_FAKE_NUMBA.prange = range


def _importer(name, globals=None, locals=None, fromlist=(), level=0):  # noqa: A002  (builtins.__import__'s names)
    """``__import__`` inside a twin: numba is the stand-in, sibling kernel modules are twins too."""
    if level == 0 and name == "numba":
        return _FAKE_NUMBA
    if level > 0:
        package = (globals or {}).get("__package__") or __package__
        full = importlib.util.resolve_name("." * level + name, package)
        if full.startswith(__package__ + ".") and fromlist:
            return twin(full)
    return builtins.__import__(name, globals, locals, fromlist, level)


def twin(module_name: str) -> types.ModuleType:
    """The Python twin of the kernel module ``module_name`` (``maglev.kernels.aft``, …), built once."""
    with _lock:
        mod = _twins.get(module_name)
    if mod is not None:
        return mod
    original = importlib.import_module(module_name)
    path = original.__file__
    with open(path, encoding="utf-8") as fh:
        code = compile(fh.read(), path, "exec")
    mod = types.ModuleType(module_name + "[python]")
    local_builtins = dict(vars(builtins))
    local_builtins["__import__"] = _importer
    mod.__dict__.update(__file__=path, __package__=original.__package__, __builtins__=local_builtins)
    exec(code, mod.__dict__)  # noqa: S102  (the package's own source, with njit as the identity)
    with _lock:
        return _twins.setdefault(module_name, mod)


def python_twin(kernel):
    """The Python twin of the compiled function ``kernel`` (every kernel it calls in Python as well)."""
    fn = getattr(kernel, "py_func", kernel)
    return getattr(twin(fn.__module__), fn.__name__)
