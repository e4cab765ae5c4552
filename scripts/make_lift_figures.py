"""Figures and numbers of the Study A reproduction report (docs/reproduction-lift.md).

    pip install matplotlib          # script-only dependency, never imported by maglev/
    python scripts/make_lift_figures.py [--out docs/figures] [--only NAME ...]

Writes ``docs/figures/lift_*.png`` and prints the numbers quoted in the report
(also written as ``docs/figures/lift_numbers.json``):

- ``lift_ihb_vs_ti.png``   paper Fig. 2: IHB amplitude-frequency curve of the magnet with
                            time-integration (solve_ivp) steady states overlaid, and a time trace.
- ``lift_linear_vs_nonlinear.png``  paper Figs. 3-4: magnet motion and spectrum, linear vs taylor3.
- ``lift_kp_family.png``   paper Figs. 5-7: offset a30 and first-harmonic amplitude vs f for kp.
- ``lift_kd_family.png``   paper Figs. 8-10: the same for kd.
- ``lift_cl_sweep.png``    paper Figs. 11-14: a30 and amplitude vs C_L at f = 1 Hz.
- ``lift_harmonics.png``   claim 3: harmonics 1-3 and |a30| against the lift amplitude A0.

Every curve is computed with the public API of ``maglev.studies.lift``; nothing is
hard-coded. Parameters are the defaults of ``LiftParams`` (Table 2 of the paper is
missing, see ``LiftParams.info()``) unless a figure says otherwise.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from maglev.models.lift import LiftParams  # noqa: E402
from maglev.studies.lift import (  # noqa: E402
    frequency_response,
    linear_modes,
    parameter_sweep,
    periodic_solution,
    time_simulation,
)

MM = 1e3  # m -> mm
S = 2  # index of the magnet DOF s in (z_c, z_f, s)
KP_FAMILY = (700.0, 1000.0, 2000.0, 5000.0, 7000.0)
KD_FAMILY = (10.0, 30.0, 50.0, 70.0)
CL_CASES = (0.0, -1.6, 1.6)

NUMBERS: dict = {}


def _stable_mask(curve) -> np.ndarray:
    return np.array([bool(p.stable) if p.stable is not None else True for p in curve.points])


def _plot_curve(ax, x, y, stable, color, label):
    """Solid where stable, dotted where unstable (like the usual FRC convention)."""
    y_st = np.where(stable, y, np.nan)
    y_un = np.where(~stable, y, np.nan)
    ax.plot(x, y_st, "-", color=color, lw=1.5, label=label)
    if np.any(~stable):
        ax.plot(x, y_un, ":", color=color, lw=1.5)


def _steady_amplitude(sim, dof: int, k: int) -> float:
    st = sim.steady
    amp = st["amplitude"] if isinstance(st, dict) else st.amplitude
    return float(np.asarray(amp)[dof, k])


def _steady_a0(sim, dof: int) -> float:
    st = sim.steady
    a0 = st["a0"] if isinstance(st, dict) else st.a0
    return float(np.asarray(a0)[dof])


# ---------------------------------------------------------------------------


def fig_ihb_vs_ti(out: Path, params: LiftParams) -> None:
    """Paper Fig. 2: IHB against time integration."""
    t0 = time.perf_counter()
    curve = frequency_response(params, 0.2, 30.0, harmonics=5, stability=True)
    t_hb = time.perf_counter() - t0
    f = np.asarray(curve.values)
    amp = curve.amplitude1[:, S] * MM
    a0 = curve.a0[:, S] * MM
    stable = _stable_mask(curve)
    f_ti = np.array([0.3, 0.6, 0.8, 0.9, 1.0, 1.1, 1.3, 1.6, 2.0, 3.0, 5.0, 8.0, 12.0, 18.0, 25.0])
    ti_amp, ti_a0, hb_amp_at, hb_a0_at = [], [], [], []
    t1 = time.perf_counter()
    for fi in f_ti:
        sim = time_simulation(params, float(fi), periods=_periods(params, fi))
        ti_amp.append(_steady_amplitude(sim, S, 0) * MM)
        ti_a0.append(_steady_a0(sim, S) * MM)
        p = periodic_solution(params, float(fi), harmonics=5)
        hb_amp_at.append(float(p.amplitude[S, 0]) * MM)
        hb_a0_at.append(float(p.a0[S]) * MM)
    t_ti = time.perf_counter() - t1
    ti_amp, ti_a0 = np.array(ti_amp), np.array(ti_a0)
    hb_amp_at, hb_a0_at = np.array(hb_amp_at), np.array(hb_a0_at)
    rel = np.abs(ti_amp - hb_amp_at) / hb_amp_at
    NUMBERS["fig2"] = {
        "points": len(f),
        "hb_seconds": t_hb,
        "ti_seconds": t_ti,
        "ti_frequencies": f_ti.tolist(),
        "max_rel_amplitude_diff": float(rel.max()),
        "max_abs_a0_diff_mm": float(np.max(np.abs(ti_a0 - hb_a0_at))),
        "peak_amplitude_mm": float(amp.max()),
        "peak_frequency_hz": float(f[int(np.argmax(amp))]),
        "all_stable": bool(stable.all()),
    }

    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
    ax = axs[0]
    _plot_curve(ax, f, amp, stable, "C0", "IHB, H = 5 (dotted: unstable)")
    ax.plot(f_ti, ti_amp, "o", mfc="none", color="C3", label="time integration (steady state)")
    ax.set_xscale("log")
    ax.set_xlabel("lift frequency f [Hz]")
    ax.set_ylabel("magnet first-harmonic amplitude |s1| [mm]")
    ax.set_title("Amplitude-frequency curve (paper Fig. 2)")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)

    ax = axs[1]
    _plot_curve(ax, f, a0, stable, "C0", "IHB a30")
    ax.plot(f_ti, ti_a0, "o", mfc="none", color="C3", label="time integration (mean of last period)")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xscale("log")
    ax.set_xlabel("lift frequency f [Hz]")
    ax.set_ylabel("magnet vibration centre a30 [mm] (+ = gap opens)")
    ax.set_title("Offset of the vibration centre")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)

    ax = axs[2]
    f_tr = 1.0
    p = periodic_solution(params, f_tr, harmonics=5)
    sim = time_simulation(params, f_tr, periods=_periods(params, f_tr))
    T = 1.0 / f_tr
    t = np.asarray(sim.t)
    keep = t >= t[-1] - 3 * T
    tt = t[keep]
    ax.plot(tt - tt[0], np.asarray(sim.q)[S, keep] * MM, color="C3", lw=2.5, alpha=0.5, label="time integration")
    ax.plot(tt - tt[0], p.displacement(tt)[S] * MM, "--", color="C0", lw=1.2, label="IHB (H = 5)")
    ax.set_xlabel("t - t0 [s] (last 3 periods)")
    ax.set_ylabel("magnet displacement s [mm]")
    ax.set_title(f"Time trace at f = {f_tr:g} Hz")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    NUMBERS["fig2"]["trace_max_abs_diff_mm"] = float(
        np.max(np.abs(np.asarray(sim.q)[S, keep] - p.displacement(tt)[S])) * MM
    )
    fig.suptitle(_param_caption(params), fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "lift_ihb_vs_ti.png", dpi=110)
    plt.close(fig)


def _periods(params, f: float) -> int:
    """Enough periods for the slowest linear mode to decay by 1e-5."""
    sigma = float(np.min(-np.real(linear_modes(params).eigenvalues)))
    return int(max(30, np.ceil(np.log(1e5) / sigma * f) + 10))


def _param_caption(params: LiftParams, **extra) -> str:
    d = params.as_dict()
    d.update(extra)
    keys = ("kp", "kd", "C_L", "A0", "delta0", "m_e", "lift_convention")
    return "  ".join(f"{k}={d[k]:g}" if isinstance(d[k], float) else f"{k}={d[k]}" for k in keys)


def fig_linear_vs_nonlinear(out: Path, params: LiftParams) -> None:
    """Paper Figs. 3-4: the linear model has no offset and no higher harmonics."""
    p0 = params.replace(kp=1000.0, kd=10.0, C_L=0.0)
    f = 1.0
    sol = {m: periodic_solution(p0, f, force=m, harmonics=5) for m in ("linear", "taylor3", "exact")}
    NUMBERS["linear_vs_nonlinear"] = {
        m: {
            "a0_mm": float(s.a0[S] * MM),
            "harmonics_mm": (s.amplitude[S] * MM).tolist(),
            "validity": {
                "peak_gap_ratio": s.validity.peak_gap_ratio,
                "peak_current_ratio": s.validity.peak_current_ratio,
                "taylor_error": s.validity.taylor_error,
            },
        }
        for m, s in sol.items()
    }
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    t = np.linspace(0, 2.0 / f, 400)
    for (m, s), c in zip(sol.items(), ("C2", "C0", "C1")):
        axs[0].plot(t, s.displacement(t)[S] * MM, color=c, label=m)
        k = np.arange(0, s.harmonics + 1)
        amps = np.concatenate([[abs(s.a0[S])], s.amplitude[S]]) * MM
        off = {"linear": -0.25, "taylor3": 0.0, "exact": 0.25}[m]
        axs[1].bar(k + off, amps, width=0.25, color=c, label=m)
    axs[0].axhline(0, color="k", lw=0.5)
    axs[0].set_xlabel("t [s]")
    axs[0].set_ylabel("magnet displacement s [mm]")
    axs[0].set_title(f"Magnet motion, f = {f:g} Hz")
    axs[0].legend(fontsize=8)
    axs[0].grid(True, alpha=0.3)
    axs[1].set_yscale("log")
    axs[1].set_xlabel("harmonic order k (0 = |a30|, the offset)")
    axs[1].set_ylabel("amplitude [mm]")
    axs[1].set_title("Spectrum (paper Figs. 3-4)")
    axs[1].legend(fontsize=8)
    axs[1].grid(True, alpha=0.3, which="both")
    fig.suptitle(_param_caption(p0), fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "lift_linear_vs_nonlinear.png", dpi=110)
    plt.close(fig)


def _family(out: Path, params: LiftParams, name: str, values, fname: str, title: str, base: dict) -> None:
    fig, axs = plt.subplots(2, len(CL_CASES), figsize=(15, 7), sharex=True)
    numbers = {}
    for j, cl in enumerate(CL_CASES):
        for i, v in enumerate(values):
            p = params.replace(**base, C_L=cl, **{name: v})
            curve = frequency_response(p, 0.2, 30.0, harmonics=5, stability=True)
            f = np.asarray(curve.values)
            st = _stable_mask(curve)
            a0 = curve.a0[:, S] * MM
            amp = curve.amplitude1[:, S] * MM
            _plot_curve(axs[0, j], f, a0, st, f"C{i}", f"{name}={v:g}")
            _plot_curve(axs[1, j], f, amp, st, f"C{i}", f"{name}={v:g}")
            ipk = int(np.argmax(amp))
            numbers[f"C_L={cl:g},{name}={v:g}"] = {
                "peak_frequency_hz": float(f[ipk]),
                "peak_amplitude_mm": float(amp[ipk]),
                "a0_at_peak_mm": float(a0[ipk]),
                "a0_max_abs_mm": float(a0[int(np.argmax(np.abs(a0)))]),
                "complete": bool(curve.complete),
                "all_stable": bool(st.all()),
                "message": curve.message,
            }
        axs[0, j].set_title(f"C_L = {cl:g}")
        axs[0, j].axhline(0, color="k", lw=0.5)
        axs[1, j].set_xlabel("lift frequency f [Hz]")
        for ax in axs[:, j]:
            ax.set_xscale("log")
            ax.grid(True, which="both", alpha=0.3)
    axs[0, 0].set_ylabel("offset a30 [mm] (+ = gap opens)")
    axs[1, 0].set_ylabel("first-harmonic amplitude [mm]")
    axs[0, 0].legend(fontsize=8)
    fig.suptitle(title + "    " + _param_caption(params.replace(**base)), fontsize=9)
    fig.tight_layout()
    fig.savefig(out / fname, dpi=110)
    plt.close(fig)
    NUMBERS[fname.removesuffix(".png")] = numbers


def fig_kp_family(out: Path, params: LiftParams) -> None:
    _family(out, params, "kp", KP_FAMILY, "lift_kp_family.png", "kp family (paper Figs. 5-7), kd = 10", {"kd": 10.0})


def fig_kd_family(out: Path, params: LiftParams) -> None:
    _family(out, params, "kd", KD_FAMILY, "lift_kd_family.png", "kd family (paper Figs. 8-10), kp = 1000", {"kp": 1000.0})


def fig_cl_sweep(out: Path, params: LiftParams) -> None:
    """Paper Figs. 11-14: offset and amplitude against C_L at f = 1 Hz."""
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    numbers = {}
    for col, (name, values, base) in enumerate(
        (("kp", KP_FAMILY, {"kd": 10.0}), ("kd", KD_FAMILY, {"kp": 1000.0}))
    ):
        for i, v in enumerate(values):
            p = params.replace(**base, **{name: v})
            curve = parameter_sweep(p, "C_L", -1.6, 1.6, f=1.0, harmonics=5, stability=True)
            x = np.asarray(curve.values)
            st = _stable_mask(curve)
            _plot_curve(axs[0, col], x, curve.a0[:, S] * MM, st, f"C{i}", f"{name}={v:g}")
            _plot_curve(axs[1, col], x, curve.amplitude1[:, S] * MM, st, f"C{i}", f"{name}={v:g}")
            numbers[f"{name}={v:g}"] = {
                "C_L": [float(x[0]), float(x[-1])],
                "a0_mm": [float(curve.a0[0, S] * MM), float(curve.a0[-1, S] * MM)],
                "amp_mm": [float(curve.amplitude1[0, S] * MM), float(curve.amplitude1[-1, S] * MM)],
                "complete": bool(curve.complete),
                "message": curve.message,
            }
        fixed = ", ".join(f"{k} = {v:g}" for k, v in base.items())
        axs[0, col].set_title(f"varying {name} ({fixed}), f = 1 Hz")
        axs[1, col].set_xlabel("lift coefficient C_L (> 0: upward)")
        axs[0, col].axhline(0, color="k", lw=0.5)
        axs[0, col].legend(fontsize=8)
        for ax in axs[:, col]:
            ax.grid(True, alpha=0.3)
    axs[0, 0].set_ylabel("offset a30 [mm] (+ = gap opens)")
    axs[1, 0].set_ylabel("first-harmonic amplitude [mm]")
    fig.suptitle("C_L sweeps (paper Figs. 11-14)    " + _param_caption(params), fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "lift_cl_sweep.png", dpi=110)
    plt.close(fig)
    NUMBERS["lift_cl_sweep"] = numbers


def fig_harmonics(out: Path, params: LiftParams) -> None:
    """Claim 3: higher harmonics and offset grow faster than the first harmonic."""
    p = params.replace(kp=1000.0, kd=10.0, C_L=0.0)
    curve = parameter_sweep(p, "A0", 2000.0, 40000.0, f=1.0, harmonics=5, stability=True)
    A0 = np.asarray(curve.values)
    amps = np.array([pt.amplitude[S] for pt in curve.points]) * MM
    a0 = np.abs(curve.a0[:, S]) * MM
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    for k in range(3):
        axs[0].loglog(A0, amps[:, k], label=f"harmonic {k + 1}")
    axs[0].loglog(A0, a0, "k--", label="|a30| (offset)")
    axs[0].set_xlabel("lift amplitude A0 [N]")
    axs[0].set_ylabel("magnet amplitude [mm]")
    axs[0].set_title("Harmonics against forcing (f = 1 Hz)")
    axs[0].legend(fontsize=8)
    axs[0].grid(True, which="both", alpha=0.3)
    a1 = amps[:, 0]
    axs[1].semilogx(a1, amps[:, 1] / a1, label="|s2| / |s1|")
    axs[1].semilogx(a1, amps[:, 2] / a1, label="|s3| / |s1|")
    axs[1].semilogx(a1, a0 / a1, "k--", label="|a30| / |s1|")
    axs[1].set_xlabel("first-harmonic amplitude |s1| [mm]")
    axs[1].set_ylabel("ratio to the first harmonic")
    axs[1].set_title("Relative weight of the nonlinear content")
    axs[1].legend(fontsize=8)
    axs[1].grid(True, which="both", alpha=0.3)
    fig.suptitle(_param_caption(p), fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "lift_harmonics.png", dpi=110)
    plt.close(fig)
    # log-log slopes: a cubic-free quadratic effect gives |s2|, |a30| ~ A0^2, |s3| ~ A0^3
    sl = lambda y: float(np.polyfit(np.log(A0[: len(A0) // 3]), np.log(y[: len(A0) // 3]), 1)[0])  # noqa: E731
    NUMBERS["lift_harmonics"] = {
        "A0_range": [float(A0[0]), float(A0[-1])],
        "slope_s1": sl(amps[:, 0]),
        "slope_s2": sl(amps[:, 1]),
        "slope_s3": sl(amps[:, 2]),
        "slope_a0": sl(a0),
        "ratio_s2_s1": [float(amps[0, 1] / a1[0]), float(amps[-1, 1] / a1[-1])],
        "ratio_s3_s1": [float(amps[0, 2] / a1[0]), float(amps[-1, 2] / a1[-1])],
        "ratio_a0_s1": [float(a0[0] / a1[0]), float(a0[-1] / a1[-1])],
        "complete": bool(curve.complete),
        "message": curve.message,
    }


FIGURES = {
    "ihb_vs_ti": fig_ihb_vs_ti,
    "linear_vs_nonlinear": fig_linear_vs_nonlinear,
    "kp_family": fig_kp_family,
    "kd_family": fig_kd_family,
    "cl_sweep": fig_cl_sweep,
    "harmonics": fig_harmonics,
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Make the Study A figures for docs/reproduction-lift.md")
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"), help="output folder")
    ap.add_argument("--only", nargs="*", choices=sorted(FIGURES), help="make only these figures")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    params = LiftParams()
    d = params.derived()
    modes = linear_modes(params)
    NUMBERS["defaults"] = {
        "params": params.as_dict(),
        "I0": d.I0,
        "F_L0": d.F_L0,
        "kp_min": d.kp_min,
        "mu": list(map(float, d.mu)),
        "modes_hz": [float(x) for x in modes.frequencies_hz],
        "damping": [float(x) for x in modes.damping_ratios],
    }
    for name in args.only or FIGURES:
        t0 = time.perf_counter()
        FIGURES[name](out, params)
        print(f"{name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    path = out / "lift_numbers.json"
    old = json.loads(path.read_text()) if (args.only and path.exists()) else {}
    old.update(NUMBERS)
    path.write_text(json.dumps(old, indent=1, default=float) + "\n")
    print(json.dumps(NUMBERS, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
