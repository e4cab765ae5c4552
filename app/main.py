"""Start the dashboard: ``serve(host, port)`` (called by ``maglev dashboard``)."""

from __future__ import annotations

import signal
import threading

from .dashboard import Dashboard


def serve(host: str = "0.0.0.0", port: int = 8080, *, stop: threading.Event | None = None) -> None:
    """Run the dashboard until interrupted (or until ``stop`` is set).

    A busy port makes viser take the next free one; the address actually
    used is printed.
    """
    dash = Dashboard(host=host, port=port)
    shown = "localhost" if host in ("0.0.0.0", "::", "") else host
    print(f"Maglev Studio dashboard: http://{shown}:{dash.port}  (Ctrl+C to stop)", flush=True)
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
