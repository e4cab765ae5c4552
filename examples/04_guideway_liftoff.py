"""Study B: lift-off of one levitation point under an elastic guideway beam.

Shows:
- the paper's four gain vectors (``PRESETS``: K, K1, K2, K3) on the nonlinear
  closed loop (``maglev.studies.guideway.simulate``), lift-off from a 16 mm gap
  to the 10 mm reference with the beam unloaded at rest;
- the trade-off the paper reports: from K1 to K3 the magnet ripple falls while
  the gap ripple grows;
- the beam's static sag under the vehicle, ``phi^2 F0 / omega1^2``.

Run: ``python examples/04_guideway_liftoff.py`` (about a second).
Set ``MAGLEV_EXAMPLE_FAST=1`` for a shorter run.
"""

from __future__ import annotations

import os

from maglev.models.guideway import PRESETS, GuidewayParams
from maglev.studies import guideway


def main() -> None:
    t_end = 1.5 if os.environ.get("MAGLEV_EXAMPLE_FAST") else 3.0
    params = GuidewayParams()
    d = params.derived()
    print(f"equilibrium: i0 = {d.i0:.3f} A, F0 = {d.F0:.0f} N, static beam sag {d.static_deflection * 1e3:.3f} mm")
    print(f"{'gain':>4}  {'reach':>8}  {'magnet ripple':>13}  {'gap ripple':>10}  {'final gap':>9}")
    for name in PRESETS:
        sim = guideway.simulate(params, name, scenario="liftoff", t_end=t_end)
        reach = "n/a" if sim.reach_time is None else f"{sim.reach_time:.3f} s"
        print(
            f"{name:>4}  {reach:>8}  {sim.ripple['magnet'] * 1e3:10.3f} mm  {sim.ripple['gap'] * 1e3:7.3f} mm"
            f"  {sim.gap[-1] * 1e3:6.3f} mm"
        )


if __name__ == "__main__":
    main()
