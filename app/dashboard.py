"""The dashboard: one viser server, one :class:`Session` per browser.

Every browser gets its own GUI (``client.gui``), scene (``client.scene``),
workers and animation thread, created on connect and closed on disconnect;
a reload is a new client and starts clean on the embedded defaults
(``LiftParams()``, ``GuidewayParams()``, preset ``K``).
"""

from __future__ import annotations

import logging
import socket
import threading
from collections.abc import Callable

import viser

from maglev import geometry as geo

from .animation import Animator
from .assets import data_url
from .panels.coupled import CoupledPanel
from .panels.guideway import GuidewayPanel
from .panels.lift import LiftPanel
from .rerun_session import add_controls, open_session_log, wire_panels
from .scene import VehicleScene

log = logging.getLogger(__name__)

DEFAULT_HOST = "127.0.0.1"  # this machine only; "0.0.0.0" shares the dashboard on the network
DEFAULT_PORT = 8080


class PortInUseError(OSError):
    """The requested port is taken (viser would silently move to the next one)."""


def ensure_port_free(host: str, port: int) -> None:
    """Raise :class:`PortInUseError` (one line) when ``host:port`` cannot be listened on.

    ``port=0`` (any free port) is always fine. The probe binds the way the
    server does (``SO_REUSEADDR``), so a port left in TIME_WAIT counts as free.
    """
    if port == 0:
        return
    try:
        family, kind, proto, _, addr = socket.getaddrinfo(host or None, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)[0]
    except socket.gaierror as exc:
        raise PortInUseError(f"cannot listen on host {host!r}: {exc.strerror}") from exc
    with socket.socket(family, kind, proto) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(addr)
        except OSError as exc:
            raise PortInUseError(_busy(host, port)) from exc


def _busy(host: str, port: int) -> str:
    return f"port {port} on {host or '0.0.0.0'} is already in use (another dashboard?): stop it or choose another --port"

STUDY_A = "A - Lift"
STUDY_B = "B - Guideway"
STUDY_C = "C - Coupled"
BRAND = (31, 111, 209)
PLOT_PANEL_WIDTH = 560


class Session:
    """The per-browser state: panels, scene, animation."""

    def __init__(self, client: viser.ClientHandle, *, autoplay: bool = True, rerun=None, rerun_note: str | None = None) -> None:
        self.client = client
        self._closed = False
        gui = client.gui
        gui.configure_theme(
            titlebar_content={
                "buttons": None,
                "image": {"image_url_light": data_url("logo.svg"), "image_url_dark": None, "image_alt": "Maglev Studio", "href": None},
            },
            control_width="large",
            dark_mode=False,
            show_logo=False,
            show_share_button=False,
            brand_color=BRAND,
        )
        gui.main_panel.dock_right()
        client.camera.position = (geo.SPAN / 2 + 7.0, -28.0, 6.5)
        client.camera.look_at = (geo.SPAN / 2, 0.0, -2.5)
        client.camera.up_direction = (0.0, 0.0, 1.0)

        self.scene = VehicleScene(client.scene, a=geo.SPAN / 2)
        self.study = gui.add_button_group("study", (STUDY_A, STUDY_B, STUDY_C), hint="Study A: two-stage suspension under aerodynamic lift; Study B: elastic guideway and full-state feedback; Study C: the whole vehicle on the elastic guideway")
        # plots live in a panel docked on the left; controls stay in the main panel on the right
        self.plots_a = gui.add_panel()
        tab_a = self.plots_a.add_tab("Study A plots")
        self.plots_b = gui.add_panel(visible=False)
        tab_b = self.plots_b.add_tab("Study B plots")
        self.plots_c = gui.add_panel(visible=False)
        tab_c = self.plots_c.add_tab("Study C plots")
        for panel in (self.plots_a, self.plots_b, self.plots_c):
            panel.dock_left()
            panel.set_width(PLOT_PANEL_WIDTH)
        self.lift = LiftPanel(gui, tab_a, on_track=lambda tr: self._track("lift", tr), send_file=self._send, exaggeration=self._ex, flush=client.flush)
        self.guideway = GuidewayPanel(gui, tab_b, on_track=lambda tr: self._track("guideway", tr), send_file=self._send, exaggeration=self._ex, visible=False)
        self.coupled = CoupledPanel(gui, tab_c, on_track=lambda tr: self._track("coupled", tr), send_file=self._send, exaggeration=self._ex, visible=False)
        self.animator = Animator(client, self.scene, exaggeration=100.0, autoplay=autoplay)
        self.study.on_click(lambda e: self.open(e.target.value))
        self.session_log = open_session_log(rerun, client.client_id)  # the rerun lab notebook (NO_LOG when off)
        wire_panels(self.session_log, self.lift, self.guideway, self.coupled)
        add_controls(gui, self.session_log, rerun, self._send, rerun_note)
        self.active = STUDY_A
        self.lift.request_curve()
        self.guideway.request_simulation()

    def _ex(self) -> float:
        return float(self.animator.exaggeration.value)

    def _send(self, name: str, data: bytes) -> None:
        self.client.send_file_download(name, data, save_immediately=True)

    def _track(self, study: str, track) -> None:
        animator = getattr(self, "animator", None)
        if animator is not None and not self._closed:
            animator.set_track(study, track)

    def open(self, which: str) -> None:
        """Show one study's panel; the 3D scene follows it."""
        self.active = which
        a, c = which == STUDY_A, which == STUDY_C
        self.lift.folder.visible = a
        self.guideway.folder.visible = not (a or c)
        self.coupled.folder.visible = self.plots_c.visible = c
        if c:
            self.coupled.ensure_curve()  # traced the first time Study C is opened
        self.plots_a.visible = a
        self.plots_b.visible = not (a or c)
        self.animator.set_active("lift" if a else "coupled" if c else "guideway")
        if not (a or c):
            self.scene.set_magnet_position(self.guideway.defaults.a)
        else:
            self.scene.set_magnet_position(geo.SPAN / 2)

    def close(self) -> None:
        self._closed = True
        self.animator.close()
        self.lift.close()
        self.guideway.close()
        self.session_log.close()
        self.coupled.close()


class Dashboard:
    """The server and its sessions."""

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, autoplay: bool = True, on_session: Callable[[Session], None] | None = None, rerun=None, rerun_note: str | None = None) -> None:
        """Listen on ``host:port`` exactly: a taken port raises :class:`PortInUseError`.

        ``autoplay=False`` starts each client's animation paused (tests and benchmarks:
        software WebGL redrawing at 30 fps competes with the solvers for the CPU).
        ``rerun`` (a :class:`maglev.recording.live.LiveViewer`) logs every browser's runs to its own
        recording; ``rerun_note`` says why rerun logging is off when it is ``None``.
        """
        ensure_port_free(host, port)
        self.server = viser.ViserServer(host=host, port=port, label="Maglev Studio")
        if port != 0 and self.server.get_port() != port:  # taken between the probe and the start
            self.server.stop()
            raise PortInUseError(_busy(host, port))
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()
        self._on_session = on_session

        @self.server.on_client_connect
        def _(client: viser.ClientHandle) -> None:
            try:
                session = Session(client, autoplay=autoplay, rerun=rerun, rerun_note=rerun_note)
            except Exception:  # noqa: BLE001 - one broken client must not stop the server
                log.exception("could not set up the dashboard for client %s", client.client_id)
                return
            with self._lock:
                self.sessions[client.client_id] = session
            if self._on_session is not None:
                self._on_session(session)

        @self.server.on_client_disconnect
        def _(client: viser.ClientHandle) -> None:
            with self._lock:
                session = self.sessions.pop(client.client_id, None)
            if session is not None:
                session.close()

    @property
    def port(self) -> int:
        return int(self.server.get_port())

    def stop(self) -> None:
        with self._lock:
            sessions = list(self.sessions.values())
            self.sessions.clear()
        for s in sessions:
            s.close()
        self.server.stop()
