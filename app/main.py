"""Start the dashboard: ``serve(host, port)`` (called by ``maglev dashboard``)."""

from __future__ import annotations

import signal
import threading

from .dashboard import DEFAULT_HOST, DEFAULT_PORT, Dashboard
from .panels.state import DashboardState

ALL_INTERFACES = ("0.0.0.0", "::", "")


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, stop: threading.Event | None = None,
          state: DashboardState | None = None) -> None:
    """Run the dashboard until interrupted (or until ``stop`` is set).

    Listens on this machine only unless ``host`` says otherwise; a busy port
    raises :class:`app.dashboard.PortInUseError` before anything is served.
    ``state`` (a parsed state file, :mod:`app.panels.state`) is what every browser opens on.
    """
    dash = Dashboard(host=host, port=port, state=state)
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


if __name__ == "__main__":  # pragma: no cover
    serve()
