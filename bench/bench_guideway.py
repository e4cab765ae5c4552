"""Study B benchmark: a 3 s lift-off simulation and a 200-gain sweep, against baselines in this process.

Run from the repository root::

    python bench/bench_guideway.py            # about 30 s
    python bench/bench_guideway.py --quick    # a smoke run

Cases, each the median of repeated runs:

1. ``simulate(GuidewayParams(), "K")``: the default 3 s lift-off (ideal current,
   RK45 with rtol 1e-6 on a float-only right-hand side, 3001 output samples,
   indices and ripple included). **Baseline**: a plain ``solve_ivp`` RK45 run of
   the same equations written the obvious way with numpy arrays and default
   tolerances (no events, no post-processing).
2. ``gain_sweep(..., index=0, -900, 10000, n=200)`` (the paper's f1 range, Fig. 13):
   all stable gains integrated together by the batched Rosenbrock scheme.
   **Baseline**: the same 200 gains run one by one through ``simulate`` (run
   once; it takes seconds). The indices of both are compared first.

Targets (on the 2-core reference machine): one simulation <= 50 ms,
a 200-gain sweep <= 2 s. The script prints whether each is met; exit code 1 if
the sweep and the one-by-one runs disagree by more than 1 %.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from _common import machine_line, median_time  # noqa: E402  (also puts the checkout on sys.path)


def plain_rk45(params, K, t_end, rtol=1e-3, atol=1e-6):
    """The obvious implementation: numpy rhs, default solve_ivp tolerances."""
    from scipy.integrate import solve_ivp

    from maglev.studies.guideway import DEFAULT_INITIAL_GAP, precompensation

    d = params.derived()
    K = np.asarray(K, float)
    N, M = precompensation(params)
    xeq = np.array([d.static_deflection, 0.0, params.z0 + d.static_deflection, 0.0])

    def rhs(t, y):
        i = max(d.i0 - K @ (y - xeq), 0.0)
        F = params.C * i**2 / (y[2] - y[0]) ** 2
        return np.array([y[1], -2 * params.eta * params.omega1 * y[1] - params.omega1**2 * y[0]
                         + params.phi_a**2 * F, y[3], (d.F0 - F) / params.m_e])

    return solve_ivp(rhs, (0.0, t_end), [0.0, 0.0, DEFAULT_INITIAL_GAP, 0.0], method="RK45",
                     t_eval=np.linspace(0.0, t_end, 3001), rtol=rtol, atol=atol)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few repetitions, 20 gains")
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--json", dest="json_path", default=None, help="write the numbers as JSON")
    args = ap.parse_args(argv)
    repeat = args.repeats or (2 if args.quick else 9)
    n_gains = 20 if args.quick else 200


    from maglev.models.guideway import PRESETS, GuidewayParams
    from maglev.studies import guideway as gw

    print(machine_line())
    p = GuidewayParams()
    K = PRESETS["K"]

    t_sim = median_time(lambda: gw.simulate(p, K), repeat)
    t_plain = median_time(lambda: plain_rk45(p, K, 3.0), repeat)
    t_plain6 = median_time(lambda: plain_rk45(p, K, 3.0, rtol=1e-6, atol=1e-10), repeat)
    # accuracy of each against a tight LSODA run of the same lift-off (max gap error)
    ref = gw.simulate(p, K, rtol=1e-10, atol=1e-13, method="LSODA")
    e_sim = float(np.max(np.abs(gw.simulate(p, K).gap - ref.gap)))
    e_plain = float(np.max(np.abs(np.diff(plain_rk45(p, K, 3.0).y[[0, 2]], axis=0)[0] - ref.gap)))

    start, stop = gw.SWEEP_RANGES[0]
    t_sweep = median_time(lambda: gw.gain_sweep(p, K, 0, start, stop, n_gains), max(1, repeat // 3))
    sw = gw.gain_sweep(p, K, 0, start, stop, n_gains)
    t0 = time.perf_counter()
    loop = []
    for v in sw.values:
        k = K.copy()
        k[0] = v
        loop.append(gw.simulate(p, k).indices["alpha"] if gw.closed_loop(p, k).stable else np.nan)
    t_loop = time.perf_counter() - t0
    loop = np.array(loop)
    ok = sw.valid & np.isfinite(loop)
    err = float(np.max(np.abs(np.asarray(sw.alpha.data)[ok] / loop[ok] - 1))) if ok.any() else 0.0

    rows = [
        ("simulate: 3 s lift-off, K", t_sim, "<= 50 ms", t_sim <= 0.050),
        (f"  (max gap error {e_sim:.1e} m)", 0.0, "", None),
        ("  baseline: plain solve_ivp RK45, numpy rhs", t_plain, "", None),
        (f"  (default rtol 1e-3: max gap error {e_plain:.1e} m)", 0.0, "", None),
        ("  baseline: the same at rtol 1e-6 (as simulate)", t_plain6, "", None),
        (f"gain_sweep: {n_gains} gains of f1 (batched)", t_sweep, "<= 2 s" if n_gains == 200 else "",
         (t_sweep <= 2.0) if n_gains == 200 else None),
        (f"  baseline: {n_gains} x simulate, one by one", t_loop, "", None),
    ]
    print(f"{'case':<48} {'median':>10}  target")
    for name, t, target, met in rows:
        if t == 0.0:
            print(name)
            continue
        flag = "" if met is None else ("met" if met else "NOT met")
        print(f"{name:<48} {t * 1e3:>8.1f} ms  {target} {flag}")
    print(f"ratio plain RK45 / simulate:        {t_plain / t_sim:.2f}x (default tolerances)")
    print(f"ratio plain RK45 rtol 1e-6 / simulate: {t_plain6 / t_sim:.2f}x (same tolerance)")
    print(f"ratio one-by-one / batched sweep:   {t_loop / t_sweep:.1f}x")
    print(f"sweep vs one-by-one alpha: max relative difference {err:.2e} ({int(ok.sum())} gains)")
    out = {"simulate_s": t_sim, "plain_rk45_s": t_plain, "plain_rk45_tight_s": t_plain6,
           "simulate_gap_error_m": e_sim, "plain_gap_error_m": e_plain, "sweep_s": t_sweep, "loop_s": t_loop,
           "n_gains": n_gains, "ratio_plain": t_plain / t_sim, "ratio_loop": t_loop / t_sweep,
           "sweep_vs_loop_rel": err}
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(out, indent=2) + "\n")
    return 0 if err < 1e-2 else 1


if __name__ == "__main__":
    sys.exit(main())
