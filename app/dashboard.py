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
from maglev.errors import MaglevError

from .animation import Animator
from .assets import data_url
from .jobs import OWNER, Throttle
from .panels.common import PRESENTATION_SCALE, esc, set_chart_scale, status_html
from .panels.coupled import CoupledPanel
from .panels.duffing import DuffingPanel
from .panels.guideway import GuidewayPanel
from .panels.lessons import LessonsPanel
from .panels.lift import LiftPanel
from .panels.map import PANEL_WIDTH as MAP_PANEL_WIDTH
from .panels.map import MapCluster, MapPanel
from .panels.ride import RidePanel
from .panels.state import DashboardState, to_toml
from .panels.state import parse as parse_state
from .panels.vehicle import VehiclePanel
from .rerun_session import add_controls, open_session_log, wire_panels
from .scene import VehicleScene
from .warmup import READY, KernelWarmup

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
        family, kind, proto, _, addr = socket.getaddrinfo(host or None, port, type=socket.SOCK_STREAM,
                                                          flags=socket.AI_PASSIVE)[0]
    except socket.gaierror as exc:
        raise PortInUseError(f"cannot listen on host {host!r}: {exc.strerror}") from exc
    with socket.socket(family, kind, proto) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(addr)
        except OSError as exc:
            raise PortInUseError(_busy(host, port)) from exc


def _busy(host: str, port: int) -> str:
    return (f"port {port} on {host or '0.0.0.0'} is already in use (another dashboard?): "
            "stop it or choose another --port")

STUDY_A = "A - Lift"
STUDY_B = "B - Guideway"
STUDY_C = "C - Coupled"
STUDY_RIDE = "Ride quality"
STUDY_VEHICLE = "Whole car"
STUDY_DUFFING = "Duffing"
STUDY_MAP = "Design map"
BRAND = (31, 111, 209)
#: the plots' docked panel: narrow enough that the 3D view keeps a third of a 1024 px screen
PLOT_PANEL_WIDTH = 340
#: CSS for the whole page: number boxes wide enough for "-12871.0"; the presentation mode's larger fonts
BASE_CSS = ".mantine-NumberInput-input, .mantine-TextInput-input {min-width: 5.5em; font-variant-numeric: tabular-nums}"
CURSOR_PERIOD = 0.25  # [s] between redraws of the time cursor on the time plots
#: presentation mode: the docked plot panel (the left dock's region and its frame) takes most of the
#: width, the 3D view yields, the control panel keeps its size; chart text grows (PRESENTATION_SCALE) and
#: the plot panel's status lines with it. The dock sizes its regions in px from the panel's width; the
#: override is the region's CSS width, so it follows the browser's width.
PLOT_DOCK = 'div[style*="position: absolute"][style*="left: 0px"]'
WIDE_PLOTS_CSS = (f"{PLOT_DOCK}:has(> div > div > [data-dock-column] .uplot), "
                  f"{PLOT_DOCK} > div > div:has(> [data-dock-column] .uplot) "
                  "{width: min(64vw, 1200px) !important} ")
PRESENTATION_CSS = (WIDE_PLOTS_CSS +
                    f"{PLOT_DOCK} .maglev-status, {PLOT_DOCK} .maglev-legend {{font-size: 1.1em !important}} "
                    ".uplot .u-title {font-size: 20px !important}")


class Session:
    """The per-browser state: panels, scene, animation."""

    def __init__(self, client: viser.ClientHandle, *, autoplay: bool = True, rerun=None, rerun_note: str | None = None,
                 state: DashboardState | None = None, map_cluster: MapCluster | None = None,
                 kernels: KernelWarmup | None = None) -> None:
        self.client = client
        self.map_cluster = map_cluster  # the dashboard's Dask cluster for design maps (None: the map view owns one)
        self._closed = False
        gui = client.gui
        gui.configure_theme(
            titlebar_content={
                "buttons": None,
                "image": {"image_url_light": data_url("logo.svg"), "image_url_dark": None,
                          "image_alt": "Maglev Studio", "href": None},
            },
            control_width="medium",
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
        self.css = gui.add_html(f"<style>{BASE_CSS}</style>")
        labels = tuple(label for label, _ in STUDY_PANELS)
        self.study = gui.add_button_group("study", labels, hint="Study A: two-stage suspension under aerodynamic lift; "
                                          "Study B: elastic guideway and full-state feedback; Study C: the whole "
                                          "vehicle on the "
                                          "elastic guideway; Duffing: the jump phenomenon")
        self.kernel_note = gui.add_html("", visible=False)  # what the numerical kernels are doing (first start)
        self.lessons_slot = gui.add_folder("Lessons", expand_by_default=True)
        # plots live in a panel docked on the left; controls stay in the main panel on the right
        self.plot_panels = {}
        self.panels = {}
        for label, make in STUDY_PANELS:
            panel = gui.add_panel(visible=(label == STUDY_A))
            tab = panel.add_tab(f"{label} plots")
            panel.dock_left()
            panel.set_width(PLOT_PANEL_WIDTH)
            self.plot_panels[label] = panel
            self.panels[label] = make(self, gui, tab)
        self.lift, self.guideway, self.duffing = (self.panels[k] for k in (STUDY_A, STUDY_B, STUDY_DUFFING))
        self.coupled, self.ride = self.panels[STUDY_C], self.panels[STUDY_RIDE]
        self.vehicle = self.panels[STUDY_VEHICLE]
        with self.lessons_slot:
            self.lessons = LessonsPanel(gui, lift=self.lift, guideway=self.guideway, duffing=self.duffing,
                                        coupled=self.coupled, ride=self.ride, vehicle=self.vehicle,
                                        open_study=self._open_lesson_study)
        self._build_view_folder(gui)
        self.animator = Animator(client, self.scene, exaggeration=100.0, autoplay=autoplay)
        self._cursor = Throttle(CURSOR_PERIOD, self._draw_cursor)
        # the time-cursor hook: the animator's time slider (moved by playback at 10 Hz, or by the user)
        slider = getattr(self.animator, "time", None)
        if slider is not None:
            slider.on_update(lambda _e: self._time_cursor())
        self.study.on_click(lambda e: self.open(e.target.value))
        self.session_log = open_session_log(rerun, client.client_id)  # the rerun lab notebook (NO_LOG when off)
        wire_panels(self.session_log, self.lift, self.guideway, self.coupled)
        self.ride.session_log = self.session_log
        add_controls(gui, self.session_log, rerun, self._send, rerun_note)
        self.active = STUDY_A
        if state is not None:
            self.apply_state(state)
        else:
            self.lift.request_curve()
            self.guideway.request_simulation()
        self.duffing.request()
        self._unlisten = None
        if kernels is not None:
            self._kernel_note(kernels)
            self._unlisten = kernels.listen(self._kernels_changed)

    def _kernel_note(self, kernels: KernelWarmup) -> None:
        note = kernels.notice()
        if note is not None:
            self.kernel_note.content = status_html(*note)
        self.kernel_note.visible = note is not None

    def _kernels_changed(self, kernels: KernelWarmup) -> None:
        """The kernels' state changed (warm-up thread): say so; once compiled, trace Study A again with them."""
        if self._closed:
            return
        self._kernel_note(kernels)
        if kernels.state == READY and kernels.compiled_here:
            self.lift.request_curve()  # the same curve by the compiled kernels, now with the shooting check

    def _build_view_folder(self, gui) -> None:
        with gui.add_folder("View and state", expand_by_default=False):
            self.presentation = gui.add_checkbox("presentation mode", False, hint="larger fonts for a projector")
            self.full_3d = gui.add_checkbox("full-screen 3D", False,
                                            hint="hide the plots: the 3D view takes the whole width")
            self.state_export = gui.add_button("Export state (TOML)", hint="the active study's parameters and "
                                               "settings; maglev dashboard --params FILE opens on it")
            self.state_import = gui.add_upload_button("Import state", mime_type=".toml,.json",
                                                      hint="a file written by Export state, or a plain --params file")
            self.state_info = gui.add_html("")
            gui.add_markdown("Tip: **«** and **»** at the top of the side panels collapse them, so the 3D view "
                             "gets the width.")
        self.presentation.on_update(lambda _e: self._restyle())
        self.full_3d.on_update(lambda _e: self._show_plots())
        self.state_export.on_click(lambda _e: self.export_state())
        self.state_import.on_upload(lambda e: self.import_state(e.target.value.name, e.target.value.content))

    def _restyle(self) -> None:
        # the Duffing view has no 3D picture: its charts take the 3D view's room
        extra = (PRESENTATION_CSS if self.presentation.value
                 else WIDE_PLOTS_CSS if getattr(self, "active", None) == STUDY_DUFFING else "")
        css = f"<style>{BASE_CSS} {extra}</style>"
        if css != self.css.content:
            self.css.content = css
            if not extra:  # the dock keeps the width it was drawn at: back to the normal one
                for label, panel in self.plot_panels.items():
                    panel.set_width(MAP_PANEL_WIDTH if label == STUDY_MAP else PLOT_PANEL_WIDTH)
        set_chart_scale(self.client.gui, PRESENTATION_SCALE if self.presentation.value else 1.0)  # chart text too

    def _show_plots(self) -> None:
        for label, panel in self.plot_panels.items():
            panel.visible = label == self.active and not self.full_3d.value

    def _time_cursor(self) -> None:
        """The animation's instant on the active study's time plots (at most 4 redraws a second)."""
        if not self._closed:
            self._cursor()

    def _draw_cursor(self) -> None:
        t = float(self.animator.time.value)
        if t <= 0.0:  # a new run rewinds the slider: no cursor to draw at its start (saves a redraw)
            return
        if self.active == STUDY_A:
            self.lift.selection.show_time(t)
        elif self.active == STUDY_B:
            self.guideway.show_time(t)

    def _ex(self) -> float:
        return float(self.animator.exaggeration.value)

    def _send(self, name: str, data: bytes) -> None:
        self.client.send_file_download(name, data, save_immediately=True)

    def _track(self, study: str, track) -> None:
        animator = getattr(self, "animator", None)
        if animator is not None and not self._closed:
            animator.set_track(study, track)

    def _open_lesson_study(self, key: str) -> None:
        self.open({"A": STUDY_A, "B": STUDY_B, "C": STUDY_C, "ride": STUDY_RIDE, "duffing": STUDY_DUFFING,
                   "vehicle": STUDY_VEHICLE}[key])

    def open(self, which: str) -> None:
        """Show one study's panel; the 3D scene follows it (Study A's scene stays for the Duffing panel)."""
        self.active = which
        for label, panel in self.panels.items():
            panel.folder.visible = label == which
        self._show_plots()
        self._restyle()
        if which == STUDY_C:
            self.coupled.ensure_curve()  # traced the first time Study C is opened
        if which == STUDY_RIDE:
            self.ride.ensure_live()
        if which == STUDY_VEHICLE:
            self.vehicle.ensure_live()
        kind = {STUDY_B: "guideway", STUDY_C: "coupled", STUDY_RIDE: "ride", STUDY_VEHICLE: "vehicle",
                STUDY_DUFFING: "duffing"}.get(which, "lift")  # no 3D for Duffing
        animator = getattr(self, "animator", None)
        if animator is not None:
            animator.set_active(kind)
        self.vehicle.set_active(which == STUDY_VEHICLE)  # the whole car draws its own 3D picture
        if which == STUDY_VEHICLE:
            self.scene.set_visible(False)
        if which == STUDY_B:
            self.scene.set_magnet_position(self.guideway.defaults.a)
        elif which not in (STUDY_C, STUDY_RIDE):
            self.scene.set_magnet_position(geo.SPAN / 2)

    # -- state files -------------------------------------------------------------------
    def export_state(self) -> tuple[str, bytes]:
        """Send the active study's state file (TOML); returns what was sent."""
        panel = self.guideway if self.active == STUDY_B else self.lift
        st = panel.state_file()
        name, data = f"maglev_state_{st.study}.toml", to_toml(st).encode()
        self._send(name, data)
        self.state_info.content = status_html(
            f"Sent {name}: open it with <code>maglev dashboard --params {name}</code>.", "ok")
        return name, data

    def import_state(self, name: str, content: bytes) -> None:
        """Open on an uploaded state file; a bad file is reported in one line and changes nothing."""
        try:
            st = parse_state(content.decode("utf-8"), json_format=name.lower().endswith(".json"))
        except (MaglevError, ValueError, UnicodeDecodeError) as exc:
            self.state_info.content = status_html(f"<b>Cannot import {esc(name)}:</b> {esc(exc)}", "error")
            return
        self.apply_state(st)
        self.state_info.content = status_html(f"Opened {esc(name)} (study {st.study}).", "ok")

    def apply_state(self, st: DashboardState) -> None:
        if st.study == "A":
            self.open(STUDY_A)
            self.lift.apply_state(st)
            self.guideway.request_simulation()
        else:
            self.open(STUDY_B)
            self.guideway.apply_state(st)
            self.lift.request_curve()

    def close(self) -> None:
        self._closed = True
        self._cursor.close()
        self.animator.close()
        for panel in self.panels.values():
            panel.close()
        self.lessons.close()
        self.session_log.close()
        if self._unlisten is not None:
            self._unlisten()


#: One entry per study button: (label, make(session, gui, plot_tab) -> panel with ``folder`` and ``close()``).
#: A new study panel is one line here.
STUDY_PANELS: list[tuple[str, Callable[[Session, object, object], object]]] = [
    (STUDY_A, lambda s, gui, tab: LiftPanel(gui, tab, on_track=lambda tr: s._track("lift", tr), send_file=s._send,
                                            exaggeration=s._ex, flush=s.client.flush)),
    (STUDY_B, lambda s, gui, tab: GuidewayPanel(gui, tab, on_track=lambda tr: s._track("guideway", tr),
                                                send_file=s._send, exaggeration=s._ex, visible=False,
                                                flush=s.client.flush)),
    (STUDY_C, lambda s, gui, tab: CoupledPanel(gui, tab, on_track=lambda tr: s._track("coupled", tr), send_file=s._send,
                                               exaggeration=s._ex, visible=False)),
    (STUDY_RIDE, lambda s, gui, tab: RidePanel(gui, tab, on_track=lambda tr: s._track("ride", tr), send_file=s._send,
                                               visible=False)),
    (STUDY_VEHICLE, lambda s, gui, tab: VehiclePanel(gui, tab, scene=lambda: s.client.scene, visible=False)),
    (STUDY_DUFFING, lambda s, gui, tab: DuffingPanel(gui, tab, visible=False)),
    (STUDY_MAP, lambda s, gui, tab: MapPanel(gui, tab, s, cluster=getattr(s, "map_cluster", None))),
]
STUDIES = tuple(label for label, _ in STUDY_PANELS)


class Dashboard:
    """The server and its sessions."""

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, autoplay: bool = True,
                 on_session: Callable[[Session], None] | None = None, rerun=None, rerun_note: str | None = None,
                 state: DashboardState | None = None, kernels: KernelWarmup | None = None) -> None:
        """Listen on ``host:port`` exactly: a taken port raises :class:`PortInUseError`.

        ``autoplay=False`` starts each client's animation paused (tests and benchmarks:
        software WebGL redrawing at 30 fps competes with the solvers for the CPU).
        ``rerun`` (a :class:`maglev.recording.live.LiveViewer`) logs every browser's runs to its own
        recording; ``rerun_note`` says why rerun logging is off when it is ``None``.
        ``state`` (a parsed state file) is what every new browser opens on.
        ``kernels`` (a started :class:`app.warmup.KernelWarmup`) is shown and followed by every session.
        """
        ensure_port_free(host, port)
        self.server = viser.ViserServer(host=host, port=port, label="Maglev Studio")
        if port != 0 and self.server.get_port() != port:  # taken between the probe and the start
            self.server.stop()
            raise PortInUseError(_busy(host, port))
        self.sessions: dict[int, Session] = {}
        self.map_cluster = MapCluster()  # started by the first design map, closed by stop()
        self._lock = threading.Lock()
        self._on_session = on_session

        @self.server.on_client_connect
        def _(client: viser.ClientHandle) -> None:
            owner = OWNER.set(client)  # the session's workers deliver nothing once this browser has left
            try:
                session = Session(client, autoplay=autoplay, rerun=rerun, rerun_note=rerun_note, state=state,
                                  map_cluster=self.map_cluster, kernels=kernels)
            except Exception:  # noqa: BLE001 - one broken client must not stop the server
                log.exception("could not set up the dashboard for client %s", client.client_id)
                return
            finally:
                OWNER.reset(owner)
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
        self.map_cluster.close()
        self.server.stop()
