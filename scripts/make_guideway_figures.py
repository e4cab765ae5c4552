"""Make the Study B figures of docs/reproduction-guideway.md (docs/figures/guideway_*.png).

Needs matplotlib, a script-only dependency (``pip install matplotlib``); the
library itself never imports it. Run from the repository root::

    python scripts/make_guideway_figures.py            # about 10 s
    python scripts/make_guideway_figures.py --out DIR

Prints the numbers quoted in the reproduction report.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from maglev.models.guideway import PRESETS, GuidewayParams  # noqa: E402
from maglev.studies import guideway as gw  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    ap.add_argument("--n", type=int, default=200, help="gains per sweep")
    args = ap.parse_args(argv)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("this script needs matplotlib: pip install matplotlib", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    p = GuidewayParams()
    d = p.derived()
    mm = 1e3

    # Fig. 3: poles and zeros
    ol = gw.open_loop(p)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ol.poles.real, ol.poles.imag, "x", ms=10, mew=2, label="open-loop poles")
    ax.plot(ol.zeros.real, ol.zeros.imag, "o", ms=10, mfc="none", mew=2, label="zeros (voltage → gap)")
    for name, c in zip(PRESETS, ("C2", "C3", "C4", "C5")):
        cl = gw.closed_loop(p, name).poles
        ax.plot(cl.real, cl.imag, ".", color=c, ms=8, label=f"closed loop {name}")
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Re [1/s]")
    ax.set_ylabel("Im [1/s]")
    ax.set_title("Study B: poles and zeros (paper Fig. 3)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "guideway_poles.png", dpi=110)
    plt.close(fig)
    print("open-loop poles:", np.round(ol.poles, 4), "zeros:", np.round(ol.zeros, 4))

    # Figs. 5-7: lift-off with K
    s = gw.simulate(p, "K")
    fig, axs = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    axs[0].plot(s.t, s.gap * mm)
    axs[0].axhline(p.z0 * mm, color="k", ls="--", lw=0.8)
    axs[0].set_ylabel("gap z [mm]")
    axs[1].plot(s.t, s.z_e * mm, label="magnet z_e")
    axs[1].plot(s.t, s.z_g * mm, label="beam z_g")
    axs[1].axhline(d.static_deflection * mm, color="C1", ls=":", lw=0.8, label="static deflection g0")
    axs[1].set_ylabel("displacement [mm]")
    axs[1].legend(fontsize=8)
    axs[2].plot(s.t, s.current)
    axs[2].set_ylabel("current [A]")
    axs[2].set_xlabel("t [s]")
    axs[0].set_title(f"lift-off from {gw.DEFAULT_INITIAL_GAP * mm:g} mm with K (paper Figs. 5-7)")
    for a in axs:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "guideway_liftoff.png", dpi=110)
    plt.close(fig)
    print(f"K: reach {s.reach_time:.3f} s, magnet ripple {s.ripple['magnet'] * mm:.3f} mm, "
          f"gap ripple {s.ripple['gap'] * mm:.4f} mm, beam mean last 3 s? peak {s.z_g.max() * mm:.3f} mm")

    # Figs. 10-12: K1, K2, K3
    fig, axs = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for name in ("K1", "K2", "K3"):
        r = gw.simulate(p, name)
        axs[0].plot(r.t, (r.z_e - r.z_e_ref) * mm, label=f"{name}: ripple {r.ripple['magnet'] * mm:.2f} mm")
        axs[1].plot(r.t, (r.gap - p.z0) * mm, label=f"{name}: ripple {r.ripple['gap'] * mm:.2f} mm")
        print(f"{name}: reach {r.reach_time}, magnet ripple {r.ripple['magnet'] * mm:.3f} mm, "
              f"gap ripple {r.ripple['gap'] * mm:.3f} mm, alpha {r.indices['alpha']:.4g}")
    axs[0].set_ylabel("z_e − (z0 + g0) [mm]")
    axs[1].set_ylabel("z − z0 [mm]")
    axs[1].set_xlabel("t [s]")
    for a in axs:
        a.set_ylim(-2.5, 2.5)
        a.axvline(s.ripple_start, color="k", lw=0.6, ls=":")
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    axs[0].set_title("tracking traded for vibration suppression (paper Figs. 10-12)")
    fig.tight_layout()
    fig.savefig(out / "guideway_gains.png", dpi=110)
    plt.close(fig)

    # Figs. 8-9: pole-zero cancellation
    dz = gw.cancel_zeros(p, "K")
    c = gw.simulate(p, dz.K)
    fig, axs = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    axs[0].plot(s.t, (s.gap - p.z0) * 1e6, label=f"K: gap ripple {s.ripple['gap'] * 1e6:.1f} µm")
    axs[0].plot(c.t, (c.gap - p.z0) * 1e6, label=f"K, zeros cancelled: {c.ripple['gap'] * 1e6:.3f} µm")
    axs[0].set_ylim(-60, 60)
    axs[0].set_ylabel("z − z0 [µm]")
    axs[1].plot(s.t, s.z_e * mm, label="K")
    axs[1].plot(c.t, c.z_e * mm, "--", label="K, zeros cancelled")
    axs[1].set_ylabel("z_e [mm]")
    axs[1].set_xlabel("t [s]")
    for a in axs:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    axs[0].set_title("pole-zero cancellation (paper Figs. 8-9)")
    fig.tight_layout()
    fig.savefig(out / "guideway_cancel.png", dpi=110)
    plt.close(fig)
    print(f"cancel: K = {np.round(dz.K, 2)}, gap ripple {c.ripple['gap'] * mm:.2e} mm "
          f"(was {s.ripple['gap'] * mm:.4f}), magnet ripple {c.ripple['magnet'] * mm:.3f} mm")

    # Figs. 13-16: sweeps
    for j, (a, b) in enumerate(gw.SWEEP_RANGES):
        sw = gw.gain_sweep(p, "K", j, a, b, args.n)
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for name in ("alpha", "beta", "gamma"):
            ax.plot(sw.values, getattr(sw, name).filled(np.nan) * mm, label=name)
        bad = ~sw.valid
        if bad.any():
            ax.fill_between(sw.values, 0, 1, where=bad, transform=ax.get_xaxis_transform(),
                            color="red", alpha=0.12, label="unstable (not integrated)")
        ax.set_xlabel(f"{sw.name} (others = K)")
        ax.set_ylabel("index [mm·s]")
        ax.set_title(f"sweep of {sw.name}, lift-off, 3 s (paper Fig. {13 + j}); {sw.seconds:.2f} s")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / f"guideway_sweep_f{j + 1}.png", dpi=110)
        plt.close(fig)
        v = sw.valid
        print(f"sweep {sw.name}: {sw.message}; alpha {sw.alpha.min():.3g}..{sw.alpha.max():.3g}, "
              f"beta {sw.beta.min():.3g}..{sw.beta.max():.3g}, gamma {sw.gamma.min():.3g}..{sw.gamma.max():.3g}"
              f"; stable from {sw.values[v].min() if v.any() else None} to {sw.values[v].max() if v.any() else None}")
    print(f"figures written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
