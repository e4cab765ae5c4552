"""The ride view's widgets (built into :class:`app.panels.ride.RidePanel`)."""

from __future__ import annotations

from maglev.models.coupled import CONTROLLERS, GUIDEWAYS
from maglev.models.irregularity import SPECTRA
from maglev.models.magnet_force import FORCE_MODELS

from .common import DelayedProgress, help_box, status_html
from .coupled import GAIN_RANGES, GAINS

HELP = """The rail's random vertical profile (a track spectrum, scaled by **level**, between the band's
shortest and longest wavelength) passes under the magnet at the chosen **speed**. It moves the rail, so it
enters only through the gap, for the magnet's force and for the controller.

- **Spectral method** (always shown, rigid guideway): the linearised loop's response |H|² times the rail's
  spectrum; fast, so every slider redraws at once. The table gives the car-body acceleration (plain and
  ISO 2631-1 Wk-weighted, with its comfort band), Sperling's ride index, the gap change and how often the
  gap closes to the skids, and the coil current.
- **Monte Carlo**: seeded samples through the nonlinear magnet on the rigid or the flexible guideway
  (spans passing under the vehicle), mean and 95 % interval; a status other than *complete* says why the
  result is outside the model.
- **Why the two differ**: on the flexible guideway (the default) each span bends under the passing vehicle
  and drives the car body once per span, on top of the roughness, which is all the spectral method sees.
  "Monte Carlo on the rigid guideway" runs the same model as the spectral method: its interval then holds
  the spectral value (the comparison under the run says so).
- The speed chart marks ISO 2631-1's comfort bands (dashed): above 0.315 m/s² the ride stops being
  "not uncomfortable". The 3D view runs the vehicle over the rough rail; the orange line is the rail along
  the span, exaggerated (factor labelled)."""


def build(panel, gui) -> None:
    """Create every control of ``panel`` (its attributes are the handles)."""
    d = panel.defaults
    gui.add_markdown("Study C's vehicle over a rough guideway: comfort and safety margins against speed.")
    panel.spectrum = gui.add_dropdown("spectrum", (*SPECTRA, "uploaded table"), initial_value=SPECTRA[0],
                                      hint="German high-speed track spectra (low or high disturbance), or a table")
    panel.upload = gui.add_upload_button("Upload PSD table (CSV)", mime_type=".csv,.txt",
                                         hint="header 'wavelength [m]' or 'Omega [rad/m]', then S [m^2/(rad/m)]")
    panel.level = gui.add_slider("level", min=0.0, max=5.0, step=0.05, initial_value=1.0,
                                 hint="factor on the rail's amplitude (the PSD scales with its square)")
    panel.band = gui.add_vector2("band lambda [m]", (1.0, 100.0), min=(0.1, 0.2), max=(1000.0, 5000.0),
                                 hint="shortest and longest wavelength applied")
    panel.speed = gui.add_slider("speed [km/h]", min=10.0, max=600.0, step=5.0, initial_value=300.0)
    with gui.add_folder("Controller", expand_by_default=False):
        panel.controller = gui.add_dropdown("controller", CONTROLLERS, initial_value=d.controller)
        panel.kp = gui.add_slider("kp [A/m]", min=600.0, max=6000.0, step=10.0, initial_value=float(d.kp))
        panel.kd = gui.add_slider("kd [A s/m]", min=0.0, max=200.0, step=1.0, initial_value=float(d.kd))
        panel.gains = {}
        for name in GAINS:
            lo, hi, step = GAIN_RANGES[name]
            panel.gains[name] = gui.add_slider(name, min=lo, max=hi, step=step, initial_value=float(getattr(d, name)))
    panel.status = gui.add_html(status_html("Open the view to compute the ride ..."))
    panel.indices = gui.add_html("")
    with gui.add_folder("Monte Carlo (nonlinear)", expand_by_default=True):
        panel.guideway = gui.add_dropdown("guideway", GUIDEWAYS, initial_value=d.guideway,
                                          hint="flexible: the multi-span guideway (spans passing); rigid: no beam")
        panel.force = gui.add_dropdown("force model", FORCE_MODELS, initial_value="taylor3")
        panel.seeds = gui.add_slider("samples", min=1, max=32, step=1, initial_value=4)
        panel.length = gui.add_slider("length [m]", min=100.0, max=5000.0, step=100.0, initial_value=1000.0,
                                      hint="travelled per sample")
        panel.run_button = gui.add_button("Monte Carlo run", hint="seeded samples at this speed")
        panel.like_button = gui.add_button("Monte Carlo on the rigid guideway",
                                           hint="the spectral method's guideway: the two methods on the same model")
        panel.curve_button = gui.add_button("Speed curve (Monte Carlo)",
                                            hint="one sample at each of 12 speeds from 50 to 600 km/h")
        panel.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
        panel._progress = DelayedProgress(panel.progress, delay=0.25)
        panel.run_info = gui.add_html("")
    help_box(gui, HELP)
    with gui.add_folder("Export", expand_by_default=False):
        panel.export = gui.add_button_group("export", ("Result CSV", "Result JSON", "Curve CSV", "Recording (.rrd)"),
                                            hint="the last result's PSDs or JSON, the speed curve, a recording")
        panel.export_info = gui.add_html("")
