"""Animation of the 3D scene: one background thread per client at ~30 fps.

Each study hands the animator a :class:`Track` (sampled displacements over
time); the animator shows the track of the study whose panel is open.
Study A tracks are one period of a periodic solution, looped and played in
slow motion (one period lasts ``PERIOD_SECONDS / speed``); Study B tracks
are the simulated run, played at ``speed`` times real time and looped after
a short pause.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np

from maglev import geometry as geo

from .scene import Pose, VehicleScene

FPS = 30.0
PERIOD_SECONDS = 2.0  # wall-clock duration of one Study A period at speed 1
EX_MIN, EX_MAX = geo.EXAGGERATION_MIN, geo.EXAGGERATION_MAX


def auto_exaggeration(track: Track) -> float:
    """The exaggeration of :func:`maglev.geometry.auto_exaggeration` for the track's displacements."""
    return geo.auto_exaggeration((track.z_c, track.z_f, track.z_e, track.z_g))


@dataclass
class Track:
    """Displacements (m, downward positive) sampled at times ``t`` (s)."""

    t: np.ndarray
    z_c: np.ndarray
    z_f: np.ndarray
    z_e: np.ndarray
    z_g: np.ndarray
    periodic: bool  # Study A: loop seamlessly in slow motion; Study B: real time
    title: str = ""
    x: np.ndarray | None = None  # vehicle position along the guideway [m] (None: the vehicle stays put)
    spans: np.ndarray | None = None  # (n_spans, len(t)) midspan deflection of each span [m] (None: one span, z_g)

    def position(self, t: float) -> float | None:
        """The vehicle's position along the guideway at track time ``t`` [m], or ``None`` if it stays put."""
        return None if self.x is None else float(np.interp(float(self.t[0]) + float(t), self.t, self.x))

    def span_deflections(self, t: float) -> np.ndarray | None:
        """Each span's midspan deflection at track time ``t`` [m] (``None``: a single span)."""
        if self.spans is None:
            return None
        tt = float(self.t[0]) + float(t)
        return np.array([np.interp(tt, self.t, w) for w in np.atleast_2d(self.spans)])

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if self.t.size > 1 else 0.0

    def pose(self, t: float) -> Pose:
        tt = float(self.t[0]) + float(t)
        return Pose(*(float(np.interp(tt, self.t, arr)) for arr in (self.z_c, self.z_f, self.z_e, self.z_g)))


class Animator:
    """Play/pause, speed, time slider and exaggeration for one client's scene."""

    def __init__(self, client, scene: VehicleScene, *, exaggeration: float = 100.0, autoplay: bool = True) -> None:
        self.client = client
        self.scene = scene
        gui = client.gui
        self._lock = threading.Lock()
        self._tracks: dict[str, Track] = {}
        self._active = "lift"
        self._t = 0.0
        self._playing = bool(autoplay)
        self._setting_slider = False
        self._stop = threading.Event()
        self._dirty = True
        self._setting_ex = False
        self._user_ex: dict[str, float] = {}  # factors the user chose, per study
        self._auto_ex: dict[str, float] = {}
        self.frames = 0  # frames drawn (tests read it)

        with gui.add_folder("3D animation", expand_by_default=True):
            self.info = gui.add_markdown("*No motion yet.*")
            self.play = gui.add_button("Pause" if autoplay else "Play", hint="play or pause the animation")
            self.speed = gui.add_slider("speed", min=0.05, max=2.0, step=0.05, initial_value=1.0, hint="playback speed")
            self.time = gui.add_slider("time [s]", min=0.0, max=1.0, step=0.001, initial_value=0.0, hint="position in the run (drag to scrub)")
            self.exaggeration = gui.add_slider(
                "exaggeration", min=EX_MIN, max=EX_MAX, step=1.0, initial_value=float(exaggeration),
                hint="displacements are drawn this many times larger than they are",
            )
        self.ex_note = gui.add_markdown("")
        self._update_ex_note()

        @self.play.on_click
        def _(_event) -> None:
            with self._lock:
                self._playing = not self._playing
                playing = self._playing
            self.play.label = "Pause" if playing else "Play"

        @self.time.on_update
        def _(_event) -> None:
            if self._setting_slider:
                return
            with self._lock:
                self._t = float(self.time.value)
                self._dirty = True

        @self.exaggeration.on_update
        def _(_event) -> None:
            self._update_ex_note()
            if not self._setting_ex:
                with self._lock:
                    self._user_ex[self._active] = float(self.exaggeration.value)
            with self._lock:
                self._dirty = True

        self._thread = threading.Thread(target=self._run, name="maglev-animation", daemon=True)
        self._thread.start()

    # -- public --------------------------------------------------------------
    @property
    def playing(self) -> bool:
        with self._lock:
            return self._playing

    @property
    def active(self) -> str:
        with self._lock:
            return self._active

    def set_track(self, study: str, track: Track | None) -> None:
        with self._lock:
            if track is None:
                self._tracks.pop(study, None)
            else:
                self._tracks[study] = track
            if track is not None:
                self._auto_ex[study] = auto_exaggeration(track)
            if study == self._active:
                self._t = 0.0
                self._dirty = True
        if study == self.active:
            self._refresh_time_slider()
            self._apply_exaggeration()

    def set_active(self, study: str) -> None:
        with self._lock:
            if study == self._active:
                return
            self._active = study
            self._t = 0.0
            self._dirty = True
        self._refresh_time_slider()
        self._apply_exaggeration()

    def _apply_exaggeration(self) -> None:
        with self._lock:
            ex = self._user_ex.get(self._active, self._auto_ex.get(self._active))
        if ex is None or ex == float(self.exaggeration.value):
            return
        self._setting_ex = True
        try:
            self.exaggeration.value = ex
        finally:
            self._setting_ex = False

    def track(self, study: str | None = None) -> Track | None:
        with self._lock:
            return self._tracks.get(study or self._active)

    def close(self) -> None:
        self._stop.set()
        if threading.current_thread() is not self._thread:
            self._thread.join(2.0)

    # -- internals -------------------------------------------------------------
    def _update_ex_note(self) -> None:
        ex = float(self.exaggeration.value)
        self.ex_note.content = f"**Displacements exaggerated x{ex:g}** in the 3D view (the beam bends in its first mode)."

    def _refresh_time_slider(self) -> None:
        tr = self.track()
        dur = tr.duration if tr is not None else 1.0
        self._setting_slider = True
        try:
            mx = float(f"{max(dur, 1e-3):.4g}")
            if abs(float(self.time.max) - mx) > 1e-9:
                self.time.max = mx
                self.time.step = float(f"{max(dur / 500.0, 1e-4):.3g}")
            if self.time.value != 0.0:
                self.time.value = 0.0
        finally:
            self._setting_slider = False
        if tr is None:
            text = "*No motion yet.*"
        elif tr.periodic:
            text = f"{tr.title} - one period looped, played in {PERIOD_SECONDS:g} s at speed 1."
        else:
            text = f"{tr.title} - {tr.duration:.2f} s run, speed 1 is real time."
        if self.info.content != text:
            self.info.content = text

    def _run(self) -> None:
        dt = 1.0 / FPS
        last_slider = 0.0
        next_frame = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if now < next_frame:
                self._stop.wait(next_frame - now)
                continue
            next_frame = max(next_frame + dt, now)
            with self._lock:
                tr = self._tracks.get(self._active)
                if tr is None or tr.duration <= 0:
                    continue
                if self._playing:
                    rate = float(self.speed.value)
                    if tr.periodic:
                        rate *= tr.duration / PERIOD_SECONDS
                    self._t += dt * rate
                    if self._t > tr.duration:
                        self._t = self._t % tr.duration if tr.periodic else 0.0
                elif not self._dirty:
                    continue
                t = self._t
                self._dirty = False
            try:
                pose = tr.pose(t)
                x = tr.position(t)
                if x is not None:  # a travelling vehicle: drawn on the one span of the scene, span after span
                    self.scene.a = x % self.scene.span
                with self.client.atomic():
                    self.scene.show(pose, float(self.exaggeration.value))
                if now - last_slider > 0.1:  # the slider follows at 10 Hz
                    last_slider = now
                    self._setting_slider = True
                    try:
                        self.time.value = round(min(t, float(self.time.max)), 6)
                    finally:
                        self._setting_slider = False
                self.frames += 1
            except Exception:  # the client went away between frames
                if self._stop.is_set():
                    return
                time.sleep(0.2)
