"""The Duffing oscillator's jump: the textbook check of the harmonic-balance engine.

Shows:
- the amplitude-frequency curve of ``m x'' + c x' + k x + k3 x^3 = F cos(w t)``
  by harmonic balance and pseudo-arclength continuation
  (``maglev.studies.duffing.frequency_response``), which follows the curve
  around both turning points (folds);
- Floquet stability: the middle branch between the folds is unstable, so a
  slow sweep up jumps down at the upper fold and a sweep down jumps up at the
  lower one;
- the one-harmonic curve agrees with its closed form
  (``maglev.models.duffing.single_harmonic_amplitudes``).

Run: ``python examples/01_duffing_jump.py`` (well under a second).
"""

from __future__ import annotations

import numpy as np

from maglev.models.duffing import DuffingParams, single_harmonic_amplitudes
from maglev.studies import duffing


def main() -> None:
    params = DuffingParams()  # m = k = 1, c = 0.05, k3 = 1 (hardening), F = 0.1
    curve = duffing.frequency_response(params, 0.5, 3.0, harmonics=1)
    print(f"{curve.message} in {curve.seconds * 1e3:.0f} ms")
    amp = curve.amplitude1
    i = int(np.argmax(amp))
    print(f"peak amplitude {amp[i]:.4f} m at omega = {curve.omega[i]:.4f} rad/s")
    for fold in curve.folds:
        print(f"fold at omega = {fold.value:.4f} rad/s")
    stable = np.array([bool(s) for s in curve.stable])
    print(f"{stable.sum()} stable and {(~stable).sum()} unstable points")
    # largest distance of each HB point to the nearest closed-form amplitude at its frequency
    err = max(np.min(np.abs(single_harmonic_amplitudes(params, p.omega) - p.amplitude[0])) for p in curve.points)
    print(f"largest difference to the closed form: {err:.2e} m")


if __name__ == "__main__":
    main()
