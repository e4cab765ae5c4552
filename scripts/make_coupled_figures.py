"""Figures and numbers of the Study C document (docs/coupled.md).

    python scripts/make_coupled_figures.py [--out docs/figures]

Writes ``docs/figures/coupled_*.png`` and ``docs/figures/coupled_numbers.json``:

- ``coupled_frc.png``      amplitude-frequency curves (A0 = 5 kN) of car body, magnet, gap and beam on the
                            rigid and the elastic guideway, PD and LQR state feedback, with time-integration
                            steady states overlaid.
- ``coupled_veering.png``  the car-body and beam mode frequencies against the beam frequency omega1: the two
                            resonances repel where they would cross.
- ``coupled_travel.png``   a travel run over 10 spans at 300 km/h: gap, beam under the vehicle, midspans.
- ``coupled_speeds.png``   the 50-speed sweep of the largest gap change and midspan deflection, with the
                            span-passing speeds v = f L of the car-body and beam modes.

Every number comes from the public API of ``maglev.studies.coupled``; nothing is hard-coded.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from maglev.models.coupled import CoupledParams  # noqa: E402
from maglev.studies.coupled import (  # noqa: E402
    frequency_response,
    linear_modes,
    lqr_design,
    periodic_solution,
    speed_sweep,
    time_simulation,
    travel,
)


def _frc(out: Path, numbers: dict) -> None:
    base = CoupledParams(A0=5000.0)
    K = lqr_design(base).K
    cases = [("rigid, PD", base.replace(guideway="rigid"), "k:"), ("elastic, PD", base, "C0-"),
             ("elastic, LQR", base.with_gains(K), "C3--")]
    names = {"z_c": "car body z_c", "z_e": "magnet z_e", "s": "gap change s", "z_g": "beam z_g"}
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for label, p, style in cases:
        c = frequency_response(p, 0.3, 5.0)
        numbers[f"frc {label}"] = {"status": c.status.value, "points": len(c.points), "seconds": c.seconds}
        cols = {"z_c": c.amplitude1[:, 0], "z_e": c.amplitude1[:, 2], "s": c.gap_amplitude1}
        if p.flexible:
            cols["z_g"] = c.amplitude1[:, 3]
        for ax, key in zip(axes.ravel(), names, strict=True):
            if key in cols:
                ax.plot(c.values, 1e3 * cols[key], style, label=label)
    for f in (0.98, 1.35):  # time integration at the two resonances, elastic PD
        sol = periodic_solution(base, f)
        sim = time_simulation(base, f, periods=150, initial=periodic_solution(base.replace(A0=4000.0), f))
        amp = sim.steady["amplitude"][:, 0]
        b = np.array([0.0, 0.0, 1.0, -1.0])
        gap = np.hypot(b @ sim.steady["cos"][:, 0], b @ sim.steady["sin"][:, 0])
        for ax, val in zip(axes.ravel(), (amp[0], amp[2], gap, amp[3]), strict=True):
            ax.plot([f], [1e3 * val], "ko", mfc="none")
        numbers[f"HB vs TI at {f} Hz"] = float(np.max(np.abs(amp / sol.amplitude[:, 0] - 1)))
    for ax, key in zip(axes.ravel(), names, strict=True):
        ax.set_title(names[key])
        ax.set_ylabel("first-harmonic amplitude [mm]")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("lift frequency f [Hz]")
    axes[0, 0].legend()
    axes[0, 1].plot([], [], "ko", mfc="none", label="time integration")
    axes[0, 1].legend()
    fig.suptitle("Study C: A0 = 5 kN, taylor3 force, H = 5 (circles: time integration, elastic PD)")
    fig.tight_layout()
    fig.savefig(out / "coupled_frc.png", dpi=110)
    plt.close(fig)


def _veering(out: Path, numbers: dict) -> None:
    w = np.linspace(4.0, 12.0, 81)
    car, beam = [], []
    for wi in w:
        m = linear_modes(CoupledParams(omega1=wi))
        osc = [(f, lab) for f, lab, z in zip(m.frequencies_hz, m.labels, m.damping_ratios, strict=True) if z < 1][:2]
        car.append(min(osc)[0])
        beam.append(max(osc)[0])
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.plot(w / (2 * np.pi), car, "C0", label="lower mode")
    ax.plot(w / (2 * np.pi), beam, "C3", label="upper mode")
    ax.plot(w / (2 * np.pi), w / (2 * np.pi), "k:", label="beam alone, f = omega1 / 2 pi")
    ax.axhline(linear_modes(CoupledParams(guideway="rigid")).frequencies_hz[0], color="0.5", ls="--",
               label="car body on a rigid rail")
    ax.axvline(CoupledParams().omega1 / (2 * np.pi), color="0.7", lw=0.8)
    ax.set_xlabel("beam frequency omega1 / 2 pi [Hz]")
    ax.set_ylabel("coupled mode frequency [Hz]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("Car-body and beam modes repel (default beam: grey line)")
    fig.tight_layout()
    fig.savefig(out / "coupled_veering.png", dpi=110)
    plt.close(fig)
    numbers["min mode separation [Hz]"] = float(np.min(np.array(beam) - np.array(car)))


def _travel(out: Path, numbers: dict) -> None:
    p = CoupledParams()
    r = travel(p, 300.0)
    numbers["travel 300 km/h"] = r.to_dict()
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    axes[0].plot(r.x, 1e3 * r.gap)
    axes[0].set_ylabel("gap change s [mm]")
    axes[1].plot(r.x, 1e3 * r.deflection, label="beam under the vehicle")
    axes[1].plot(r.x, 1e3 * r.q[0], label="car body z_c")
    axes[1].axhline(1e3 * r.static_sag, color="0.5", ls="--", label="static sag at midspan")
    axes[1].set_ylabel("[mm]")
    axes[1].legend(fontsize=8)
    for k in range(r.midspan.shape[0]):
        axes[2].plot(r.x, 1e3 * r.midspan[k], lw=0.8)
    axes[2].set_ylabel("midspan deflections [mm]")
    axes[2].set_xlabel("vehicle position x = v t [m]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"Travel over {int(p.n_spans)} spans at 300 km/h (PD, {int(p.n_modes)} modes per span): "
                 f"{r.status.value}")
    fig.tight_layout()
    fig.savefig(out / "coupled_travel.png", dpi=110)
    plt.close(fig)


def _speeds(out: Path, numbers: dict) -> None:
    sw = speed_sweep(CoupledParams(), 50.0, 600.0, 50)
    numbers["speed sweep"] = {"seconds": sw.seconds, "status": sw.status.value, "resonance_kmh": sw.resonance_kmh}
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    bad = np.array([s.value != "complete" for s in sw.statuses])
    axes[0].plot(sw.v_kmh, 1e3 * sw.max_gap, "C0.-")
    axes[0].plot(sw.v_kmh[bad], 1e3 * sw.max_gap[bad], "rx", label="run not complete")
    axes[0].set_ylabel("max |s| [mm]")
    axes[0].legend(fontsize=8)
    axes[1].plot(sw.v_kmh, 1e3 * sw.max_midspan, "C3.-", label="max midspan deflection")
    axes[1].plot(sw.v_kmh, 1e3 * sw.max_deflection, "C2.-", label="max deflection under the vehicle")
    axes[1].set_ylabel("[mm]")
    axes[1].set_xlabel("speed v [km/h]")
    axes[1].legend(fontsize=8)
    for ax in axes:
        for lab, v in sw.resonance_kmh.items():
            ax.axvline(v, color="0.5", ls="--", lw=0.8)
            ax.text(v, ax.get_ylim()[1], f"v = f L ({lab}) ", fontsize=7, va="top", ha="right", rotation=90)
        ax.grid(alpha=0.3)
    fig.suptitle("Speed sweep over 10 spans (PD, taylor3)")
    fig.tight_layout()
    fig.savefig(out / "coupled_speeds.png", dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    numbers: dict = {}
    for fn in (_frc, _veering, _travel, _speeds):
        fn(out, numbers)
    (out / "coupled_numbers.json").write_text(json.dumps(numbers, indent=2, default=str) + "\n", encoding="utf-8")
    print(json.dumps(numbers, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
