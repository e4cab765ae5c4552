"""The "How to read this" texts of the study panels, in plain words (markdown)."""

from __future__ import annotations

LIFT = (
    "**The curve.** Each point is a periodic motion of the magnet (and frame and car body) at one "
    "lift frequency, found by harmonic balance. Solid: stable (a small push dies away, you would see it "
    "in practice); dashed red: unstable (it exists mathematically but the vehicle drifts off it); rings: "
    "folds, where the curve turns back and the response can *jump*.\n\n"
    "**Offset a0.** The centre of the magnet's vibration moves away from the nominal gap: the "
    "nonlinear magnet force is not symmetric. Small kp gives a positive offset, large kp a negative one.\n\n"
    "**Why a curve has a gap.** Near the car-body resonance at large forcing, the model with the "
    "paper's cubic force has no periodic motion at all: the branch turns back at a fold and never "
    "returns. The gap is honest: there is nothing to draw there.\n\n"
    '**"Current reverses".** The coil current I0 + i would become negative during part of the '
    "period. A real magnet cannot push (it only attracts), so the result is outside the model's "
    "range: read it as a warning, not as a prediction."
)

GUIDEWAY = (
    "**The gains.** `K = [f1 f2 f3 f4]` multiply the beam displacement z_g, its velocity, the magnet "
    "displacement z_e and its velocity; the current command is `u' = -K x` plus the precompensation "
    "that holds the 10 mm gap.\n\n"
    "**The indices.** alpha = the integral of |gap - 10 mm| (how well the gap is held), "
    "beta = the same for the magnet's position, gamma = for the beam's deflection. Smaller is better; "
    "they trade off against each other: a gain that holds the gap tightly can shake the beam.\n\n"
    "**The pole map.** Every closed-loop pole must lie left of the imaginary axis (Re < 0) for a "
    "stable loop; the farther left, the faster the motion decays. Rings are zeros: a pole sitting on "
    "a zero cancels (pole-zero cancellation), so that motion no longer shows in the gap.\n\n"
    "**Ripple.** The small oscillation left after lift-off: the lightly damped beam mode seen by "
    "the magnet."
)
