"""Study A: check a harmonic-balance solution against a time integration.

Shows:
- one periodic solution by harmonic balance (``periodic_solution``) and its
  validity report (peak gap and current ratios, truncation error);
- a time integration from rest (``time_simulation``, scipy ``solve_ivp``) long
  enough for the transient to die out, and the Fourier coefficients of its last
  period (``steady``);
- that the two agree: the same first-harmonic amplitude and vibration centre
  for every DOF, as the paper checks against Runge-Kutta (its Fig. 2).

Run: ``python examples/03_lift_validate_by_time_integration.py [F_HZ]`` (a few
seconds; ``MAGLEV_EXAMPLE_FAST=1`` integrates fewer periods).
"""

from __future__ import annotations

import os
import sys

import numpy as np

from maglev.models.lift import LiftParams
from maglev.studies import lift


def main() -> None:
    f = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    periods = 20 if os.environ.get("MAGLEV_EXAMPLE_FAST") else 60
    params = LiftParams(kd=70.0)
    sol = lift.periodic_solution(params, f)
    print(f"harmonic balance at f = {f:g} Hz: {sol.message}; stable: {sol.stable}")
    v = sol.validity
    print(f"validity: peak |s|/delta0 = {v.peak_gap_ratio:.3f}, peak |i|/I0 = {v.peak_current_ratio:.3f}, "
          f"taylor error = {v.taylor_error if v.taylor_error is None else f'{v.taylor_error:.2e}'}")
    for w in v.warnings:
        print("warning:", w)

    sim = lift.time_simulation(params, f, periods=periods)
    print(f"time integration: {sim.message} ({sim.status}), {sim.t.size} samples")
    agreement = lift.compare_with_time_integration(sol, sim)
    print(f"{agreement.status}: {agreement.message}")
    if sim.steady is None:
        return
    amp_hb = sol.amplitude[:, 0]
    amp_ti = sim.steady["amplitude"][:, 0]
    print(
        f"{'dof':>4}  {'HB amplitude':>14}  {'integrated':>14}  {'rel. diff':>9}"
        f"  {'HB a0':>12}  {'integrated a0':>13}"
    )
    for k, name in enumerate(sol.dofs):
        rel = agreement.first_harmonic_difference[k]
        print(f"{name:>4}  {amp_hb[k] * 1e3:11.6f} mm  {amp_ti[k] * 1e3:11.6f} mm  {rel:9.2e}"
              f"  {sol.a0[k] * 1e3:+9.6f} mm  {sim.steady['a0'][k] * 1e3:+10.6f} mm")
    worst = float(np.max(agreement.first_harmonic_difference))
    print(f"largest relative difference of the first harmonic: {worst:.2e}")


if __name__ == "__main__":
    main()
