"""The worked design map of docs/maps.md: is "kd a compromise, 70 best" (lift paper, claim 4)?

    python scripts/make_map_figures.py [--out docs/figures] [--store PATH] [--workers N]

Computes the Study A map ``kp = 700:7000:10`` x ``kd = 10:70:7`` x ``C_L = -1.6, 0, 1.6``
at ``A0 = 5 kN`` (each cell the 0.2-30 Hz magnet curve, H = 5, Floquet stability
and the H+2 check) through :func:`maglev.maps.run_map` on a local Dask cluster
(the same as ``maglev map lift --grid ... --out STORE``), then writes

- ``map_claim4.png``: the peak first-harmonic magnet amplitude (top) and the
  magnet offset of largest magnitude (bottom) over (kp, kd), one column per C_L;
  cells whose status is not ``complete`` are hatched;
- ``map_claim4.json``: the numbers quoted in docs/maps.md.

Nothing is hard-coded: every number comes from the map. matplotlib is a
script-only dependency.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402
import matplotlib.patches  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from maglev.maps import make_spec, open_map, run_map  # noqa: E402

GRID = ["kp=700:7000:10", "kd=10:70:7", "C_L=-1.6,0,1.6"]
FIXED = {"A0": 5000.0}
MM = 1e3


def numbers(ds) -> dict:
    """Per C_L and kp: the kd with the smallest peak amplitude and the smallest |offset|."""
    out: dict = {"grid": GRID, "fixed": FIXED, "status_counts": {}, "cases": []}
    codes, counts = np.unique(ds["status"].values, return_counts=True)
    out["status_counts"] = {str(c): int(n) for c, n in zip(codes, counts, strict=True)}
    out["h_check_max"] = float(ds["h_check"].max())
    bad = ds["status"].values != "complete"
    out["not_complete"] = [{"kp": float(ds["kp"][i]), "kd": float(ds["kd"][j]), "C_L": float(ds["C_L"][k]),
                            "status": str(ds["status"].values[i, j, k]),
                            "valid_fraction": float(ds["valid_fraction"].values[i, j, k])}
                           for i, j, k in zip(*np.nonzero(bad), strict=True)]
    kd = ds["kd"].values
    for cl in ds["C_L"].values:
        for kp in ds["kp"].values:
            cell = ds.sel(kp=kp, C_L=cl)
            amp = cell["amp1_s"].values
            off = cell["offset_s"].values
            ok = cell["status"].values == "complete"
            row = {"C_L": float(cl), "kp": float(kp), "complete": int(ok.sum())}
            if ok.any():
                row.update({
                    "kd_min_amplitude": float(kd[ok][np.argmin(amp[ok])]),
                    "kd_min_abs_offset": float(kd[ok][np.argmin(np.abs(off[ok]))]),
                    "amp_mm_kd10": float(amp[0] * MM), "amp_mm_kd70": float(amp[-1] * MM),
                    "offset_mm_kd10": float(off[0] * MM), "offset_mm_kd70": float(off[-1] * MM),
                    "amplitude_falls_with_kd": bool(np.all(np.diff(amp[ok]) < 0)),
                })
            out["cases"].append(row)
    return out


def _panel(ax, d, z, cmap, norm):
    """One (kd, kp) heatmap of ``z`` at one C_L; cells whose status is not complete hatched."""
    kp, kd = d["kp"].values, d["kd"].values
    bad = d["status"].values != "complete"
    im = ax.pcolormesh(kd, kp, np.ma.masked_where(bad, z), cmap=cmap, norm=norm, shading="nearest")
    dkd, dkp = np.gradient(kd) if kd.size > 1 else [1.0], np.gradient(kp) if kp.size > 1 else [1.0]
    for i, j in zip(*np.nonzero(bad), strict=True):
        ax.add_patch(matplotlib.patches.Rectangle((kd[j] - dkd[j] / 2, kp[i] - dkp[i] / 2), dkd[j], dkp[i],
                                                  facecolor="0.85", edgecolor="0.3", hatch="xx", lw=0.0))
    ax.set_title(f"C_L = {float(d['C_L']):g}", fontsize=9)
    return im


def figure(ds, path: Path) -> None:
    """Rows: peak magnet amplitude; the same relative to kd = 10; the offset (symmetric log scale)."""
    fig, axes = plt.subplots(3, 3, figsize=(11, 9), sharex=True, sharey=True, constrained_layout=True)
    good = ds["status"].values == "complete"
    amp = ds["amp1_s"] * MM
    rel = ds["amp1_s"] / ds["amp1_s"].isel(kd=0)
    off = ds["offset_s"] * MM
    lim = float(np.abs(off.values[good]).max())
    norms = (matplotlib.colors.LogNorm(vmin=float(amp.values[good].min()), vmax=float(amp.values[good].max())),
             matplotlib.colors.Normalize(vmin=float(rel.values[good].min()), vmax=1.0),
             matplotlib.colors.SymLogNorm(linthresh=0.005, vmin=-lim, vmax=lim))
    rows = ((amp, "viridis", "peak first-harmonic magnet amplitude [mm]"),
            (rel, "magma", "peak amplitude / its value at kd = 10"),
            (off, "RdBu_r", "magnet offset a0 of largest |a0| [mm]"))
    for i, ((z, cmap, label), norm) in enumerate(zip(rows, norms, strict=True)):
        for j, cl in enumerate(ds["C_L"].values):
            im = _panel(axes[i, j], ds.sel(C_L=cl), z.sel(C_L=cl).values, cmap, norm)
        fig.colorbar(im, ax=axes[i, :], label=label)
    for ax in axes[:, 0]:
        ax.set_ylabel("kp [A/m]")
    for ax in axes[-1, :]:
        ax.set_xlabel("kd [A s/m]")
    fig.suptitle("Study A map, A0 = 5 kN, 0.2-30 Hz, H = 5 (hatched: status not complete)", fontsize=10)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    ap.add_argument("--store", default=None, help="keep the Zarr store here (default: a temporary directory)")
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = make_spec("lift", GRID, params=FIXED)
    with tempfile.TemporaryDirectory() as tmp:
        store = Path(args.store) if args.store else Path(tmp) / "claim4.zarr"
        run = run_map(spec, store, workers=args.workers, on_progress=lambda p: print(p.line(), file=sys.stderr))
        print(run.message, f"in {run.seconds:.1f} s on {run.workers} workers")
        ds = open_map(store)
    nums = numbers(ds)
    nums["run"] = {k: v for k, v in run.to_dict().items() if k not in ("store",)}
    (out / "map_claim4.json").write_text(json.dumps(nums, indent=2))
    figure(ds, out / "map_claim4.png")
    for row in nums["cases"]:
        if row["kp"] in (700.0, 1400.0, 2100.0, 7000.0) and "kd_min_amplitude" in row:
            print(f"C_L {row['C_L']:5.2g} kp {row['kp']:6.0f}: amp {row['amp_mm_kd10']:.3g} -> "
                  f"{row['amp_mm_kd70']:.3g} mm (kd 10 -> 70, min at kd {row['kd_min_amplitude']:g}); offset "
                  f"{row['offset_mm_kd10']:.3g} -> {row['offset_mm_kd70']:.3g} mm (min |a0| at kd "
                  f"{row['kd_min_abs_offset']:g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
