"""What ``maglev lift`` and ``maglev coupled`` share for periodic orbits: the ``--method`` option and the
paragraphs printed for an orbit and for a curve (any study's: the DOFs come from the result)."""

from __future__ import annotations

import argparse
import math

import numpy as np

METHOD_HELP = ("periodic orbits by hb (harmonic balance), shooting (the period map of the time integration) or "
               "auto (default: harmonic balance while it converges, shooting where the orbit switches: current "
               "clipped, rail contact, set-down, or the check in H fails)")


def add_method_option(p: argparse.ArgumentParser, default: str = "auto") -> None:
    p.add_argument("--method", default=default, choices=("hb", "shooting", "auto"), help=METHOD_HELP)


def _gap_amplitude(sol) -> float:
    _, gc, gs = sol.gap_coefficients
    return float(np.hypot(gc[0], gs[0]))


def solution_summary(sol) -> str:
    """The paragraph printed for a periodic solution."""
    st = {True: "stable", False: "unstable", None: "stability not computed"}[sol.stable]
    how = f"H = {sol.harmonics}" if sol.method == "hb" else "shooting"
    a1 = sol.amplitude[:, 0] * 1e3
    lines = [
        f"f = {sol.f:g} Hz, force = {sol.force}, {how}: {sol.message}, {st}",
        "first-harmonic amplitude [mm]: " + ", ".join(f"{d} {a:.4g}" for d, a in zip(sol.dofs, a1, strict=True))
        + ("" if "s" in sol.dofs else f", gap s {1e3 * _gap_amplitude(sol):.4g}"),
        "offset a0 [mm]: " + ", ".join(f"{d} {a * 1e3:.4g}" for d, a in zip(sol.dofs, sol.a0, strict=True)),
    ]
    fr = {k: v for k, v in sol.validity.fractions.items() if v > 0}
    if fr:
        lines.append("share of the period: " + ", ".join(f"{k.replace('_', ' ')} {100 * v:.3g} %"
                                                          for k, v in fr.items()))
    if sol.h_change is not None:
        lines.append(f"check in H: {sol.harmonics + 2} harmonics move the gap's amplitude and offset by "
                     f"{100 * sol.h_change:.3g} %" if math.isfinite(sol.h_change) else
                     "check in H: the orbit could not be solved with 2 more harmonics")
    if sol.instability:
        lines.append(f"loses stability by {sol.instability.replace('_', ' ')}")
    lines += ["warning: " + w for w in sol.validity.warnings]
    return "\n".join(lines)


def _methods_line(curve) -> str:
    m = curve.methods
    n_shot = int(np.sum(m == "shooting"))
    if curve.method != "auto":
        return curve.method
    return f"auto: {len(m) - n_shot} by harmonic balance, {n_shot} by shooting"


def curve_summary(curve) -> str:
    """The paragraph printed for a frequency or parameter curve."""
    n_unst = sum(1 for s in curve.stable if s is False)
    lines = [f"{len(curve.points)} points in {curve.seconds * 1e3:.0f} ms ({curve.force}, H = {curve.harmonics}, "
             f"{_methods_line(curve)}): {curve.message}"
             + ("" if curve.complete else " (the points found do not cover the range)")]
    if curve.points:
        g = curve.gap_amplitude1
        i = int(np.argmax(g))
        lines.append(f"largest gap amplitude {g[i] * 1e3:.4g} mm at {curve.parameter} = {curve.values[i]:.4g} "
                     f"{curve.unit}; {n_unst} unstable point{'' if n_unst == 1 else 's'}")
        A = curve.amplitude1
        lines += [f"largest {d} amplitude {A[:, j].max() * 1e3:.4g} mm" for j, d in enumerate(curve.dofs) if d != "s"]
    hc, ma = curve.h_convergence, curve.method_agreement
    if hc is not None:
        change = (f"change by up to {100 * hc.max_difference:.3g} %" if math.isfinite(hc.max_difference)
                  else "could not all be solved (no convergence)")
        lines.append(f"check in H: with {hc.harmonics} harmonics the orbits at {len(hc.points)} points {change} "
                     f"(tolerance {100 * hc.tolerance:g} %)")
    if ma is not None:
        used = [r for r in ma.points if r["applies"]]
        lines.append(f"methods: harmonic balance and shooting differ by up to {100 * ma.max_difference:.3g} % at "
                     f"{len(used)} of {len(ma.points)} points (where both apply; tolerance {100 * ma.tolerance:g} %)"
                     if used else "methods: harmonic balance does not apply at the checked points (the orbits "
                     "switch), so shooting alone answers there")
    lines += [f"fold ({fd.direction}) at {curve.parameter} = {fd.value:.5g} {curve.unit}" for fd in curve.folds]
    lines += [f"note: {n}" for n in curve.notes]
    return "\n".join(lines)
