"""Animation of the 3D scene: one background thread per client at 25 frames per second.

Each study hands the animator a :class:`Track` (sampled displacements over
time); the animator shows the track of the study whose panel is open.
"speed 1 = real time" in every study: a Study A track (one period of a periodic
solution) loops seamlessly, a Study B track (the simulated run) loops
after holding its last frame a second (an unstable run ends with
the magnet at the rail); Study C's travel run moves the guideway under the
vehicle. Exaggeration follows the one policy of :mod:`maglev.geometry`
(every motion x20, a body without room at x20 reduced, each label saying
so), or one factor for all that the user chooses.

One time cursor: :meth:`Animator.on_time` registers callbacks that receive
``(study, t)`` — the track's own time (s, the plots' x axis) of the instant
the 3D scene shows — about ten times a second while playing and at once when
the user scrubs; :attr:`Animator.current_time` reads it.

Threads: the animation thread, GUI callbacks and the panels' workers all
reach the animator. viser runs a handle's ``on_update`` synchronously on the
thread that set the value, so "this update is ours, not the user's" is a
thread-local flag (:meth:`Animator._programmatic`), never a shared one; the
animator's own state is under ``_lock`` and the scene's under
``VehicleScene.lock``. A drawing error is logged (with its traceback, then
once a minute while it repeats) and shown in the 3D folder; an error in an
``on_time`` listener is logged and that listener is kept.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable

import numpy as np

from maglev import geometry as geo

from .connection import connection_open
from .quiet import Quiet
from .scene import VehicleScene, camera_view, frame_camera
from .track import Track, auto_exaggeration, auto_exaggerations

log = logging.getLogger(__name__)

FPS = 25.0  # frames sent per second: above the 20 fps target, below what software WebGL redraws
CURSOR_HZ = 10.0  # time slider, gap gauge and time-cursor callbacks
HOLD_END = 1.0  # s of wall time a run's last frame is held before it loops
GAUGE_PX_PER_MM, GAUGE_MAX_MM = 3.0, 20.0  # the gap gauge's scale and range
CONTACT_GAP = 1e-6  # [m] a gap at or below this (rounding of a drawn contact frame) reads as contact
EX_MIN, EX_MAX = geo.EXAGGERATION_MIN, geo.EXAGGERATION_MAX
POLICY, ONE_FACTOR = f"x{geo.SCALE:g}, reduced to fit", "one factor (you choose)"
CAMERA_BUTTONS = ("side", "section", "follow")
ERROR_REPEAT = 60.0  # [s] between log lines of a drawing error that keeps happening
NO_SCENE = {"duffing": "The Duffing oscillator has no 3D picture: its curve and sweeps are on the plots."}


def gauge_html(gap: float, gap0: float) -> str:
    """The air gap drawn to scale under the rail (GAUGE_PX_PER_MM): green; amber below half; red near contact."""
    ratio = gap / gap0 if gap0 > 0 else 1.0
    color = "#d21e1e" if ratio < 0.25 else "#d98a00" if ratio < 0.5 else "#2e8b57"
    px_mm = GAUGE_PX_PER_MM
    g = float(np.clip(gap * 1e3, 0.0, GAUGE_MAX_MM)) * px_mm
    nom = gap0 * 1e3 * px_mm
    state = "CONTACT" if gap <= CONTACT_GAP else "near contact" if ratio < 0.25 else ""
    return (
        '<div style="font-size:0.8em; padding: 0 0.75em">'
        f'<svg width="240" height="{int(22 + GAUGE_MAX_MM * px_mm + 14)}" role="img" aria-label="air gap gauge">'
        '<rect x="10" y="4" width="150" height="14" fill="#48505a"/>'
        '<text x="166" y="15" font-size="11" fill="#333">rail</text>'
        f'<line x1="10" x2="160" y1="{18 + nom:.1f}" y2="{18 + nom:.1f}" stroke="#888" stroke-dasharray="4 3"/>'
        f'<text x="166" y="{22 + nom:.1f}" font-size="11" fill="#666">nominal {gap0 * 1e3:g} mm</text>'
        f'<rect x="30" y="{18 + g:.1f}" width="110" height="14" fill="{color}"/>'
        f'<text x="34" y="{29 + g:.1f}" font-size="10" fill="white">magnet</text>'
        "</svg>"
        f'<div><b style="color:{color}">air gap {gap * 1e3:.2f} mm</b> {state} '
        f"(drawn to scale, {px_mm:g} px per mm)</div></div>"
    )


class Animator:
    """Play/pause, speed, time slider, camera presets and exaggeration for one client's scene."""

    def __init__(self, client, scene: VehicleScene, *, exaggeration: float = geo.SCALE, autoplay: bool = True) -> None:
        self.client = client
        self.scene = scene
        self._lock = threading.Lock()  # the animator's state below
        self._camera_lock = threading.Lock()  # camera writes come from the animation thread and GUI callbacks
        self._quiet = Quiet()  # per thread: "the GUI update being made is ours" (see _programmatic)
        self._tracks: dict[str, Track] = {}
        self._auto: dict[str, tuple[geo.Exaggeration, float]] = {}  # the policy's factors per study's track
        self._active = "lift"
        self._t = 0.0
        self._playing = bool(autoplay)
        self._stop = threading.Event()
        self._dirty = True
        self._user_one: dict[str, float] = {}  # one factor the user chose, per study
        self._callbacks: list[Callable[[str, float], None]] = []
        self._callback_errors: dict[int, float] = {}  # id(callback) -> when its error was last logged
        self._camera = "opening"
        self._framed_a: float | None = None
        self._last_cursor = -1.0
        self._error_logged = -np.inf
        self.errors = 0  # drawing errors (tests read it)
        self._failing = False
        self.frames = 0  # frames drawn (tests read it)
        self._build_gui(client.gui, float(exaggeration), autoplay)
        self.set_camera("opening")
        self._thread = threading.Thread(target=self._run, name="maglev-animation", daemon=True)
        self._thread.start()

    def _build_gui(self, gui, exaggeration: float, autoplay: bool) -> None:
        self.folder = gui.add_folder("3D view", expand_by_default=True)  # hidden for a study without a 3D picture
        with self.folder:
            self.info = gui.add_markdown("*No motion yet.*")
            self.play = gui.add_button("Pause" if autoplay else "Play", hint="play or pause the animation")
            self.speed = gui.add_slider("speed", min=0.02, max=2.0, step=0.02, initial_value=1.0,
                                        hint="playback speed: speed 1 = real time (one simulated second per second)")
            self.time = gui.add_slider("time [s]", min=0.0, max=1.0, step=0.001, initial_value=0.0,
                                       hint="the instant shown, the same as the plots' time cursor (drag to scrub)")
            self.camera = gui.add_button_group("camera", CAMERA_BUTTONS,
                                               hint="side view, section along the track, or follow the car body")
            self.gauge = gui.add_html(gauge_html(geo.NOMINAL_GAP, geo.NOMINAL_GAP))
            self.ex_mode = gui.add_dropdown(
                "exaggeration", (POLICY, ONE_FACTOR), initial_value=POLICY,
                hint=f"every motion x{geo.SCALE:g} (the 10 mm gap drawn 20 cm), a body without room drawn smaller; "
                     "or one factor of your choice for every body")
            self.exaggeration = gui.add_slider("factor", min=EX_MIN, max=EX_MAX, step=1.0, initial_value=exaggeration,
                                               hint="every displacement drawn this many times larger",
                                               visible=False)
            self.ex_note = gui.add_markdown("")
        self.play.on_click(lambda _e: self.toggle_play())
        self.camera.on_click(lambda e: self.set_camera(e.target.value))
        self.time.on_update(lambda _e: self._user_scrubbed())
        self.ex_mode.on_update(lambda _e: self._mode_changed())
        self.exaggeration.on_update(lambda _e: self._user_factor())
        self._mode_changed()

    # -- GUI updates: the user's, or ours --------------------------------------------
    def _programmatic(self):
        """Mark GUI values set inside as ours: their ``on_update`` runs on this thread and ignores them."""
        return self._quiet()

    def _ours(self) -> bool:
        return bool(self._quiet)

    def _user_scrubbed(self) -> None:
        if self._ours():
            return
        with self._lock:
            self._t = float(self.time.value)
            self._dirty = True
            self._last_cursor = -1.0  # report the scrubbed instant at once

    def _user_factor(self) -> None:
        if not self._ours():
            with self._lock:
                self._user_one[self._active] = float(self.exaggeration.value)
        self._update_ex_note()
        self._mark_dirty()

    def _mode_changed(self) -> None:
        self.exaggeration.visible = self.ex_mode.value == ONE_FACTOR
        self._update_ex_note()
        self._mark_dirty()

    def _mark_dirty(self) -> None:
        with self._lock:
            self._dirty = True

    # -- public --------------------------------------------------------------
    @property
    def playing(self) -> bool:
        with self._lock:
            return self._playing

    @property
    def active(self) -> str:
        with self._lock:
            return self._active

    @property
    def current_time(self) -> float:
        """The instant the scene shows, in the active track's own time (s); 0 without a track."""
        with self._lock:
            tr = self._tracks.get(self._active)
            return float(tr.t[0]) + self._t if tr is not None and tr.t.size else 0.0

    def on_time(self, callback: Callable[[str, float], None]) -> Callable[[str, float], None]:
        """Call ``callback(study, t)`` with the shown instant (the track's time, s) at ~10 Hz and on scrubbing.

        ``study`` is "lift", "guideway" or "coupled". Runs on the animation
        thread; an exception in a callback is logged (once a minute while it
        repeats) and the animation keeps going. Returns the callback.
        """
        with self._lock:
            self._callbacks.append(callback)
        return callback

    def toggle_play(self) -> None:
        with self._lock:
            self._playing = not self._playing
            playing = self._playing
        self.play.label = "Pause" if playing else "Play"

    def seek(self, t: float) -> None:
        """Show the instant ``t`` (s, the track's own time), as scrubbing the time slider does."""
        with self._lock:
            tr = self._tracks.get(self._active)
            t0 = float(tr.t[0]) if tr is not None and tr.t.size else 0.0
            self._t = float(np.clip(float(t) - t0, 0.0, tr.duration if tr is not None else 0.0))
            self._dirty = True
            self._last_cursor = -1.0

    def set_camera(self, preset: str) -> None:
        """Move the camera to a preset of :func:`app.scene.camera_view` ("follow" then tracks the car body)."""
        a = self.scene.a
        camera_view(preset, a)  # an unknown preset raises ParameterError
        with self._lock:
            self._camera = preset
            self._framed_a = a
        camera = getattr(self.client, "camera", None)
        if camera is not None:
            with self._camera_lock:
                frame_camera(camera, preset, a, self._car_offset())

    def set_track(self, study: str, track: Track | None) -> None:
        auto = (auto_exaggerations(track), auto_exaggeration(track)) if track is not None else None
        with self._lock:
            if track is None:
                self._tracks.pop(study, None)
                self._auto.pop(study, None)
            else:
                self._tracks[study] = track
                self._auto[study] = auto
            active = study == self._active
            if active:
                self._t = 0.0
                self._dirty = True
        if active:
            self.scene.clear_trails()
            self._refresh_time_slider()
            self._apply_exaggeration()

    def set_active(self, study: str) -> None:
        """Show the track of ``study`` ("lift", "guideway", "coupled"; "duffing" hides the vehicle)."""
        with self._lock:
            if study == self._active:
                return
            self._active = study
            self._t = 0.0
            self._dirty = True
        self.scene.set_visible(study not in NO_SCENE)
        self.folder.visible = study not in NO_SCENE  # no play, camera or exaggeration controls without a picture
        self.scene.clear_trails()
        self._refresh_time_slider()
        self._apply_exaggeration()

    def track(self, study: str | None = None) -> Track | None:
        with self._lock:
            return self._tracks.get(study or self._active)

    def factors(self) -> geo.Exaggeration:
        """The exaggeration the scene draws with now: the policy's for the active track, or one factor."""
        if self.ex_mode.value == ONE_FACTOR:
            return geo.Exaggeration.uniform(float(self.exaggeration.value))
        with self._lock:
            auto = self._auto.get(self._active)
        if auto is not None:
            return auto[0]
        s = geo.SCALE
        return geo.Exaggeration(beam=s, gap=geo.gap_exaggeration(geo.NOMINAL_GAP), frame=s, car=s)

    def close(self) -> None:
        self._stop.set()
        if threading.current_thread() is not self._thread:
            self._thread.join(2.0)

    # -- internals -------------------------------------------------------------
    def _apply_exaggeration(self) -> None:
        """The one-factor slider shows the user's choice for this study, else the policy's one factor."""
        with self._lock:  # the track and its factors in one read: set_track(study, None) removes both at once
            tr, auto = self._tracks.get(self._active), self._auto.get(self._active)
            one = None if auto is None else self._user_one.get(self._active, auto[1])
        if tr is not None and one is not None:
            beam = np.asarray(tr.z_g) - (0.0 if tr.rail is None or tr.x is None else np.interp(tr.x, *tr.rail))
            rigid = not np.any(np.abs(beam) > 1e-12) and (tr.spans is None or not np.any(tr.spans))
            self.scene.set_rigid_guideway(rigid, rough_rail=tr.rail is not None)
            if float(self.exaggeration.value) != one:
                with self._programmatic():
                    self.exaggeration.value = one
        self._update_ex_note()

    def _update_ex_note(self) -> None:
        ex = self.factors()
        if self.ex_mode.value == ONE_FACTOR:
            text = f"**Every displacement drawn x{ex.gap:g}** (your factor), every body alike."
        else:
            text = (f"**Every motion drawn x{geo.SCALE:g}** (1 mm = 2 cm), the factor that draws the "
                    f"{geo.NOMINAL_GAP * 1e3:g} mm air gap {geo.DRAWN_GAP * 100:g} cm high: the magnet touches "
                    "the rail when the gap closes, in every study.")
            reduced = [text for key, text in ex.labels().items() if key != "scale"]
            if reduced:
                text += " No room at that scale: " + ", ".join(reduced) + "."
        active = self.active
        if active == "lift":
            text += " Study A's guideway is rigid."
        if active in NO_SCENE:
            text = NO_SCENE[active]
        if self.ex_note.content != text:
            self.ex_note.content = text

    def _refresh_time_slider(self) -> None:
        tr = self.track()
        dur = tr.duration if tr is not None else 1.0
        with self._programmatic():
            mx = float(f"{max(dur, 1e-3):.4g}")
            if abs(float(self.time.max) - mx) > 1e-9:
                self.time.max = mx
                self.time.step = float(f"{max(dur / 500.0, 1e-4):.3g}")
            if self.time.value != 0.0:
                self.time.value = 0.0
        self._show_info(tr)

    def _show_info(self, tr: Track | None) -> None:
        active = self.active
        if active in NO_SCENE:
            text = NO_SCENE[active]
        elif tr is None:
            text = "*No motion yet.*"
        elif tr.periodic:
            text = f"{tr.title}: one period (T = {tr.duration:.3g} s) looped; speed 1 = real time."
        elif tr.spans is not None:
            text = (f"{tr.title}: {tr.duration:.2f} s run; speed 1 = real time. The vehicle stays in view "
                    "and the guideway moves under it.")
        else:
            text = f"{tr.title}: {tr.duration:.2f} s run; speed 1 = real time."
        if self.info.content != text:
            self.info.content = text

    def _car_offset(self) -> float:
        with self.scene.lock:  # the pose and its exaggeration as one frame drew them
            return geo.drawn_offsets(**vars(self.scene.pose), exaggeration=self.scene.exaggeration)["car"]

    def _advance(self, dt: float) -> tuple[Track, float] | None:
        """Step the clock; the track and time to draw, or ``None`` when nothing changed."""
        with self._lock:
            tr = self._tracks.get(self._active)
            if tr is None or tr.duration <= 0 or self._active in NO_SCENE:
                return None
            if self._playing:
                self._t += dt * float(self.speed.value)
                if tr.periodic and self._t > tr.duration:
                    self._t %= tr.duration
                elif self._t > tr.duration + HOLD_END:  # a run's last frame (the gap closed?) stays a moment
                    self._t = 0.0
            elif not self._dirty:
                return None
            self._dirty = False
            return tr, min(self._t, tr.duration)

    def _place_vehicle(self, tr: Track, t: float) -> None:
        """A travelling vehicle stands mid-span (the guideway moves); a track with ``x`` puts it there."""
        travel = tr.spans is not None
        x = self.scene.span / 2 if travel else tr.position(t)
        if x is not None and abs(self.scene.a - x) > 1e-9:
            self.scene.set_magnet_position(x)

    def _draw(self, tr: Track, t: float, now: float) -> None:
        self._place_vehicle(tr, t)
        with self.client.atomic():
            self.scene.show(tr.pose(t), self.factors(), gap0=tr.gap0, travel=tr.travel_state(t), rail=tr.rail)
            with self._lock:
                camera, framed = self._camera, self._framed_a
            if self.scene.a != framed:  # the vehicle was moved (another study)
                self.set_camera(camera)
            elif camera == "follow" and getattr(self.client, "camera", None) is not None:
                with self._camera_lock:
                    frame_camera(self.client.camera, "follow", self.scene.a, self._car_offset())
        if now - self._last_cursor < 1.0 / CURSOR_HZ or not connection_open(self.client):
            return
        self._last_cursor = now
        with self._programmatic():
            self.time.value = round(min(t, float(self.time.max)), 6)
        html = gauge_html(tr.gap(t), tr.gap0)
        if self.gauge.content != html:
            self.gauge.content = html
        with self._lock:
            callbacks, study = list(self._callbacks), self._active
        for cb in callbacks:
            try:
                cb(study, float(tr.t[0]) + t)
            except Exception:  # a plot's failure must not stop the animation: logged, the listener kept
                if now - self._callback_errors.get(id(cb), -np.inf) >= ERROR_REPEAT:
                    self._callback_errors[id(cb)] = now
                    log.exception("3D view: a time-cursor listener failed (%r); logged once a minute", cb)

    def _drawing_failed(self, exc: Exception) -> None:
        """Log a drawing error (traceback first, then once a minute) and say so in the 3D folder."""
        self.errors += 1
        self._failing = True
        now = time.monotonic()
        if now - self._error_logged >= ERROR_REPEAT:
            self._error_logged = now
            log.warning("3D view: drawing a frame failed (%d so far; retried every 0.2 s, logged once a minute)",
                        self.errors, exc_info=exc)
        try:
            text = f"**3D view: drawing failed** ({type(exc).__name__}: {exc}); retrying. See the server log."
            if self.info.content != text:
                self.info.content = text
        except Exception:  # noqa: BLE001 - the client is gone: the log line above is what remains
            log.debug("3D view: cannot show the drawing error", exc_info=True)

    def _run(self) -> None:
        dt = 1.0 / FPS
        next_frame = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if now < next_frame:
                self._stop.wait(next_frame - now)
                continue
            next_frame = max(next_frame + dt, now)
            if not connection_open(self.client):  # the browser left: its session closes this animator soon
                return
            step = self._advance(dt)
            if step is None:
                continue
            try:
                self._draw(*step, now)
                self.frames += 1
                if self._failing:  # drawing works again: the error note gives way to the track's info
                    self._failing = False
                    self._show_info(step[0])
            except Exception as exc:  # noqa: BLE001 - logged and shown, the animation keeps trying
                if self._stop.is_set():
                    return
                self._drawing_failed(exc)
                with self._lock:
                    self._dirty = True  # redraw this frame when it works again
                self._stop.wait(0.2)
