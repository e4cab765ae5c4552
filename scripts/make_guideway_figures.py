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

MM = 1e3


def _finish(fig, axs, path: Path, legend: bool = True) -> None:
    """Grid (and legend) on every axis, then write and close the figure."""
    for a in np.atleast_1d(axs):
        if legend:
            a.legend(fontsize=8)
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    fig.clf()


def fig_poles(plt, p: GuidewayParams, out: Path) -> None:
    """Paper Fig. 3: open-loop poles, zeros and the presets' closed-loop poles."""
    ol = gw.open_loop(p)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ol.poles.real, ol.poles.imag, "x", ms=10, mew=2, label="open-loop poles")
    ax.plot(ol.zeros.real, ol.zeros.imag, "o", ms=10, mfc="none", mew=2, label="zeros (voltage → gap)")
    for name, c in zip(PRESETS, ("C2", "C3", "C4", "C5"), strict=True):
        cl = gw.closed_loop(p, name).poles
        ax.plot(cl.real, cl.imag, ".", color=c, ms=8, label=f"closed loop {name}")
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Re [1/s]")
    ax.set_ylabel("Im [1/s]")
    ax.set_title("Study B: poles and zeros (paper Fig. 3)")
    _finish(fig, ax, out / "guideway_poles.png")
    plt.close(fig)
    print("open-loop poles:", np.round(ol.poles, 4), "zeros:", np.round(ol.zeros, 4))


def fig_liftoff(plt, p: GuidewayParams, out: Path):
    """Paper Figs. 5-7: lift-off with K. Returns the run."""
    d = p.derived()
    s = gw.simulate(p, "K")
    fig, axs = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    axs[0].plot(s.t, s.gap * MM, label="gap")
    axs[0].axhline(p.z0 * MM, color="k", ls="--", lw=0.8, label="reference z0")
    axs[0].set_ylabel("gap z [mm]")
    axs[1].plot(s.t, s.z_e * MM, label="magnet z_e")
    axs[1].plot(s.t, s.z_g * MM, label="beam z_g")
    axs[1].axhline(d.static_deflection * MM, color="C1", ls=":", lw=0.8, label="static deflection g0")
    axs[1].set_ylabel("displacement [mm]")
    axs[2].plot(s.t, s.current, label="current")
    axs[2].set_ylabel("current [A]")
    axs[2].set_xlabel("t [s]")
    axs[0].set_title(f"lift-off from {gw.DEFAULT_INITIAL_GAP * MM:g} mm with K (paper Figs. 5-7)")
    _finish(fig, axs, out / "guideway_liftoff.png")
    plt.close(fig)
    print(f"K: reach {s.reach_time:.3f} s, magnet ripple {s.ripple['magnet'] * MM:.3f} mm, "
          f"gap ripple {s.ripple['gap'] * MM:.4f} mm, beam peak {s.z_g.max() * MM:.3f} mm")
    return s


def fig_gains(plt, p: GuidewayParams, s, out: Path) -> None:
    """Paper Figs. 10-12: K1, K2, K3 trade tracking for vibration suppression."""
    fig, axs = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for name in ("K1", "K2", "K3"):
        r = gw.simulate(p, name)
        axs[0].plot(r.t, (r.z_e - r.z_e_ref) * MM, label=f"{name}: ripple {r.ripple['magnet'] * MM:.2f} mm")
        axs[1].plot(r.t, (r.gap - p.z0) * MM, label=f"{name}: ripple {r.ripple['gap'] * MM:.2f} mm")
        print(f"{name}: reach {r.reach_time}, magnet ripple {r.ripple['magnet'] * MM:.3f} mm, "
              f"gap ripple {r.ripple['gap'] * MM:.3f} mm, alpha {r.indices['alpha']:.4g}")
    axs[0].set_ylabel("z_e − (z0 + g0) [mm]")
    axs[1].set_ylabel("z − z0 [mm]")
    axs[1].set_xlabel("t [s]")
    for a in axs:
        a.set_ylim(-2.5, 2.5)
        a.axvline(s.ripple_start, color="k", lw=0.6, ls=":")
    axs[0].set_title("tracking traded for vibration suppression (paper Figs. 10-12)")
    _finish(fig, axs, out / "guideway_gains.png")
    plt.close(fig)


def fig_cancel(plt, p: GuidewayParams, s, out: Path) -> None:
    """Paper Figs. 8-9: pole-zero cancellation against K."""
    dz = gw.cancel_zeros(p, "K")
    c = gw.simulate(p, dz.K)
    fig, axs = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    axs[0].plot(s.t, (s.gap - p.z0) * 1e6, label=f"K: gap ripple {s.ripple['gap'] * 1e6:.1f} µm")
    axs[0].plot(c.t, (c.gap - p.z0) * 1e6, label=f"K, zeros cancelled: {c.ripple['gap'] * 1e6:.3f} µm")
    axs[0].set_ylim(-60, 60)
    axs[0].set_ylabel("z − z0 [µm]")
    axs[1].plot(s.t, s.z_e * MM, label="K")
    axs[1].plot(c.t, c.z_e * MM, "--", label="K, zeros cancelled")
    axs[1].set_ylabel("z_e [mm]")
    axs[1].set_xlabel("t [s]")
    axs[0].set_title("pole-zero cancellation (paper Figs. 8-9)")
    _finish(fig, axs, out / "guideway_cancel.png")
    plt.close(fig)
    print(f"cancel: K = {np.round(dz.K, 2)}, gap ripple {c.ripple['gap'] * MM:.2e} mm "
          f"(was {s.ripple['gap'] * MM:.4f}), magnet ripple {c.ripple['magnet'] * MM:.3f} mm")


def fig_sweeps(plt, p: GuidewayParams, n: int, out: Path) -> None:
    """Paper Figs. 13-16: one gain swept, the others held at K."""
    for j, (a, b) in enumerate(gw.SWEEP_RANGES):
        sw = gw.gain_sweep(p, "K", j, a, b, n)
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for name in ("alpha", "beta", "gamma"):
            ax.plot(sw.values, getattr(sw, name).filled(np.nan) * MM, label=name)
        bad = ~sw.valid
        if bad.any():
            ax.fill_between(sw.values, 0, 1, where=bad, transform=ax.get_xaxis_transform(),
                            color="red", alpha=0.12, label="unstable (not integrated)")
        ax.set_xlabel(f"{sw.name} [{gw.GAIN_UNITS[sw.name]}] (others = K)")
        ax.set_ylabel("index [mm·s]")
        ax.set_title(f"sweep of {sw.name}, lift-off, 3 s (paper Fig. {13 + j}); {sw.seconds:.2f} s")
        _finish(fig, ax, out / f"guideway_sweep_f{j + 1}.png")
        plt.close(fig)
        v = sw.valid
        print(f"sweep {sw.name} ({sw.status.value}): {sw.message}; alpha {sw.alpha.min():.3g}..{sw.alpha.max():.3g}, "
              f"beta {sw.beta.min():.3g}..{sw.beta.max():.3g}, gamma {sw.gamma.min():.3g}..{sw.gamma.max():.3g}"
              f"; stable from {sw.values[v].min() if v.any() else None} to {sw.values[v].max() if v.any() else None}")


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
    fig_poles(plt, p, out)
    s = fig_liftoff(plt, p, out)
    fig_gains(plt, p, s, out)
    fig_cancel(plt, p, s, out)
    fig_sweeps(plt, p, args.n, out)
    print(f"figures written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
