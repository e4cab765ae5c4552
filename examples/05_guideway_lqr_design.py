"""Study B: controller design on the reduced (fast current loop) model.

Shows:
- the open-loop poles and zeros of the 5th-order model and the near
  cancellation of the beam's pole pair by the zero pair (``open_loop``);
- an LQR gain from weights ``Q``, ``R`` (``lqr_design``, python-control) and its
  closed-loop poles;
- the paper's pole-zero cancellation (``cancel_zeros``), which moves the two
  closed-loop poles nearest the zeros onto them, and what it does to the gap
  ripple in the nonlinear lift-off.

Run: ``python examples/05_guideway_lqr_design.py`` (about a second).
"""

from __future__ import annotations

import os

import numpy as np

from maglev.models.guideway import GuidewayParams
from maglev.studies import guideway


def fmt(values) -> str:
    return ", ".join(f"{complex(v).real:.4f}{complex(v).imag:+.4f}i" for v in np.atleast_1d(values))


def main() -> None:
    t_end = 1.5 if os.environ.get("MAGLEV_EXAMPLE_FAST") else 3.0
    params = GuidewayParams()
    ol = guideway.open_loop(params)
    print("open-loop poles:", fmt(ol.poles))
    print("zeros          :", fmt(ol.zeros))
    print(f"ranks: controllability {ol.controllability_rank}, observability {ol.observability_rank}")

    # weights chosen for this example: gap and magnet position matter, beam less
    design = guideway.lqr_design(params, Q=[1e6, 1.0, 1e7, 1.0], R=1.0)
    print("\nLQR K =", np.array2string(design.K, precision=4), f"({design.message})")
    print("closed-loop poles:", fmt(design.poles))

    cancelled = guideway.cancel_zeros(params, design.K)
    print("\nzeros cancelled K =", np.array2string(cancelled.K, precision=4))
    print("closed-loop poles:", fmt(cancelled.poles))

    for label, K in (("LQR", design.K), ("LQR + cancellation", cancelled.K)):
        sim = guideway.simulate(params, K, t_end=t_end)
        print(f"{label:>20}: gap ripple {sim.ripple['gap'] * 1e3:.3f} mm, "
              f"magnet ripple {sim.ripple['magnet'] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
