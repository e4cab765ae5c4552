"""Where the jump is born: stability boundaries in two parameters, by continuation.

Shows:
- the Duffing oscillator's fold curve in (omega, F) (``maglev.boundaries.stability_boundary``): its two folds
  meet at a **cusp**, below which the response has no jump; the cusp against the single-harmonic closed form;
- Study A at kp 5000, kd 40 (taylor3): the fold curve in (f, A0) and the lowest A0 at which folds exist, where
  two branches of the frequency curve join (not a cusp), with the curves either side of it;
- the equilibrium's boundary in (kp, kd): the line kp = I0/delta0.

Run: ``python examples/08_where_the_jump_is_born.py`` (a few seconds).
"""

from __future__ import annotations

import math

from maglev.boundaries import stability_boundary
from maglev.models.duffing import DuffingParams
from maglev.models.lift import LiftParams
from maglev.studies.duffing import DuffingModel
from maglev.studies.lift import LiftModel


def duffing_cusp() -> None:
    p = DuffingParams()
    b = stability_boundary(DuffingModel(p), "fold", "F", 0.005, 0.3, range1=(0.5 / (2 * math.pi), 3 / (2 * math.pi)),
                           harmonics=1, key1="omega", scale1=2 * math.pi)
    (cusp,) = [q for q in b.codim2 if q.kind == "cusp"]
    # the closed form: G = dG/dz = d2G/dz2 = 0 for the single-harmonic amplitude equation in z = A^2
    w = (math.sqrt(3) * p.c + math.sqrt(3 * p.c**2 + 4 * p.m * p.k)) / (2 * p.m)
    d = p.k - p.m * w * w
    a, bq, cq = 9 / 16 * p.k3**2, 1.5 * p.k3 * d, d * d + (p.c * w) ** 2
    z = -bq / (3 * a)
    F = math.sqrt(a * z**3 + bq * z**2 + cq * z)
    print(f"Duffing: {len(b.curves[0])} fold points; cusp at omega = {cusp.p1 * 2 * math.pi:.6f} rad/s, "
          f"F = {cusp.p2:.7f} N (closed form {w:.6f} rad/s, {F:.7f} N)")


def lift_junction() -> None:
    b = stability_boundary(LiftModel(LiftParams(kp=5000.0, kd=40.0)), "fold", "A0", 15e3, 30e3, range1=(0.5, 2.0))
    (q,) = [q for q in b.codim2 if q.kind in ("cusp", "branches_join", "isola")]
    print(f"Study A: folds exist from A0 = {q.p2:.1f} N (f = {q.p1:.4f} Hz): {q.kind}")
    for side in q.details.get("either_side", []):
        print(f"  at A0 = {side['A0']:.0f} N: {len(side['folds'])} folds on {side['branches']} branch(es)")


def equilibrium_line() -> None:
    b = stability_boundary(LiftModel(LiftParams()), "equilibrium", "kd", 5.0, 120.0, p1="kp")
    c = b.curves[0]
    print(f"equilibrium: kp = {c.p1.min():.3f} .. {c.p1.max():.3f} A/m for kd 5 .. 120 "
          f"({set(c.extra['crossing'])} crossing; I0/delta0 = {LiftParams().derived().kp_min:.3f} A/m)")


def main() -> None:
    duffing_cusp()
    lift_junction()
    equilibrium_line()


if __name__ == "__main__":
    main()
