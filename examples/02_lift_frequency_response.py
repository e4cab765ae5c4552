"""Study A: amplitude-frequency curves of the two-stage suspension under periodic lift.

Shows:
- the linear modes of the vehicle (``linear_modes``): the first one is the car
  body bouncing on the secondary suspension, ``sqrt(k_s/m_c)/2pi ~ 1.03 Hz``;
- the harmonic-balance frequency response (``frequency_response``, pseudo-
  arclength continuation, Floquet stability) for the paper's gains
  ``kp in {1000, 2000, 5000, 7000}`` A/m at ``kd = 70`` A*s/m;
- the paper's claims: the magnet amplitude peaks near the first mode, larger
  ``kp`` lowers it, and the vibration centre ``a0`` of the magnet shifts
  (positive for small ``kp``, negative for large ones).

Run: ``python examples/02_lift_frequency_response.py`` (a few seconds).
``MAGLEV_EXAMPLE_FAST=1`` uses a narrower frequency range.
"""

from __future__ import annotations

import os

import numpy as np

from maglev.models.lift import LiftParams
from maglev.studies import lift


def main() -> None:
    fmax = 5.0 if os.environ.get("MAGLEV_EXAMPLE_FAST") else 30.0
    base = LiftParams(kd=70.0)
    modes = lift.linear_modes(base)
    print("linear modes [Hz]:", ", ".join(f"{f:.3f}" for f in modes.frequencies_hz))
    print(f"{'kp':>6}  {'peak |s| amplitude':>18}  {'at f':>8}  {'a0 of s there':>13}  {'points':>6}  folds")
    for kp in (1000.0, 2000.0, 5000.0, 7000.0):
        curve = lift.frequency_response(base.replace(kp=kp), 0.2, fmax)
        amp = curve.amplitude1[:, 2]  # the magnet, s
        i = int(np.argmax(amp))
        folds = ", ".join(f"{f.value:.3f} Hz" for f in curve.folds) or "none"
        print(f"{kp:6.0f}  {amp[i] * 1e3:15.4f} mm  {curve.values[i]:6.3f} Hz  {curve.a0[i, 2] * 1e3:+10.4f} mm"
              f"  {len(curve.points):6d}  {folds}")
        if not curve.complete:
            print(f"        ({curve.status}: {curve.message})")


if __name__ == "__main__":
    main()
