"""Start the dashboard: ``serve(host, port)`` (called by ``maglev dashboard``)."""

from __future__ import annotations

import signal
import threading

from maglev.kernels import switch

from .dashboard import DEFAULT_HOST, DEFAULT_PORT, Dashboard, ensure_port_free
from .panels.state import DashboardState
from .warmup import FAILED, READY, KernelWarmup

ALL_INTERFACES = ("0.0.0.0", "::", "")


def start_rerun(host: str, grpc_port: int, web_port: int, memory_limit: str):
    """The live rerun viewer, or ``(None, why)`` when its ports are taken (one line, printed)."""
    from maglev.recording.live import ViewerPortError, serve_viewer

    try:
        viewer = serve_viewer(host, grpc_port, web_port, memory_limit)
    except ViewerPortError as exc:
        note = f"{exc}; the dashboard runs without rerun logging"
        print(f"rerun logging off: {note}", flush=True)
        return None, note
    print(f"rerun viewer: {viewer.web_url}  (every browser session is its own recording; "
          f"server memory limit {viewer.memory_limit})", flush=True)
    return viewer, None


def warm_kernels() -> float:
    """Load (or, the first time after installing, compile) every numba kernel: the travel run's stepping, the
    force laws, harmonic balance's residual and Floquet product, and the shooting integrator. Returns the
    seconds it took: well under a second from numba's disk cache, about a minute of CPU the first time."""
    import time

    from maglev import kernels
    from maglev.timedomain.travel import warm

    t0 = time.perf_counter()
    warm()
    kernels.warm_up()
    return time.perf_counter() - t0


def _say(kernels: KernelWarmup) -> None:
    if kernels.state == READY and kernels.compiled_here:
        print(f"compiled the numerical kernels in {kernels.seconds:.0f} s in a separate process (once after "
              "installing; cached on disk); the dashboard answered meanwhile by the Python route", flush=True)
    elif kernels.state == FAILED:
        print("the numerical kernels could not be compiled or loaded: the dashboard keeps the slower Python route",
              flush=True)


def start_kernels() -> KernelWarmup:
    """The kernels for this dashboard: loaded from numba's cache, or compiled in another process first."""
    kernels = KernelWarmup(warm_kernels)
    kernels.listen(_say)
    if not switch.cache_filled():
        print("numba's cache is empty (a first start after installing): compiling the kernels in a separate "
              "process; the dashboard answers at once by the slower Python route meanwhile", flush=True)
        return kernels.start(filled=False)
    return kernels.start(filled=True)


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, stop: threading.Event | None = None,
          rerun: bool = True, rerun_grpc_port: int = 9876, rerun_web_port: int = 9090,
          rerun_memory_limit: str = "256MiB", state: DashboardState | None = None) -> None:
    """Run the dashboard until interrupted (or until ``stop`` is set).

    Listens on this machine only unless ``host`` says otherwise; a busy port
    raises :class:`app.dashboard.PortInUseError` before anything is served.
    ``rerun=True`` (the default) also serves a rerun viewer on the same
    ``host``, ports ``rerun_grpc_port`` / ``rerun_web_port``, and logs each
    browser's runs to it; when those ports are taken, the dashboard starts
    anyway without rerun logging and says so.
    ``state`` (a parsed state file, :mod:`app.panels.state`) is what every browser opens on.
    """
    ensure_port_free(host, port)  # a taken dashboard port is an error before any rerun server starts
    # the compiled kernels: loaded from numba's cache (or compiled once, elsewhere), never in a slider callback
    kernels = start_kernels()
    viewer, note = start_rerun(host, rerun_grpc_port, rerun_web_port, rerun_memory_limit) if rerun else (None, None)
    try:
        dash = Dashboard(host=host, port=port, rerun=viewer, rerun_note=note, state=state, kernels=kernels)
    except BaseException:
        if viewer is not None:
            viewer.close()
        raise
    shared = host in ALL_INTERFACES
    shown = "localhost" if shared else host
    where = "  (shared on the network: every interface)" if shared else ""
    print(f"Maglev Studio dashboard: http://{shown}:{dash.port}{where}  (Ctrl+C to stop)", flush=True)
    stop = stop or threading.Event()
    if threading.current_thread() is threading.main_thread():
        # `docker stop` and service managers send SIGTERM: shut down like Ctrl+C
        signal.signal(signal.SIGTERM, lambda *_: stop.set())
    try:
        while not stop.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        dash.stop()
        if viewer is not None:
            viewer.close()


if __name__ == "__main__":  # pragma: no cover
    serve()
