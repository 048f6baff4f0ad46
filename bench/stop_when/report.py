#!/usr/bin/python3
"""What run.stop_when saved on a sweep, and how far its standard errors can be trusted.

usage: bench/stop_when/report.py SWEEP_DIR [FIXED_SECONDS]

For each run of a `scripts/sweep ... --set 'run.stop_when={...}'` folder: why and when it
stopped, its wall time, and what a run of FIXED_SECONDS (default 2, the paper's protocol)
would have cost at the same speed: the run's own cost per coupling step (summary.json
per_step_ms: dem, fluid, mapping, forces, messaging) times the steps of FIXED_SECONDS, plus
what the run spent outside its steps. Then, for every run that was not steady, the
standard error of the mean of the bed pressure gradient after the detected transient by
the coupler (the larger of batch means and its own Sokal estimate) beside two estimates computed here, independently: the
autocorrelation integrated with Sokal's automatic window (M >= 5 tau_int) and the
Flyvbjerg-Petersen blocking levels (pairs averaged at each level, while 8 blocks remain).
"""
import json
import os
import sys

import h5py
import numpy as np

PARTS = ("dem", "fluid", "mapping", "forces", "messaging")


def sokal_se(x):
    n = len(x)
    xm = x - x.mean()
    acf = np.correlate(xm, xm, "full")[n - 1:] / np.arange(n, 0, -1) / xm.var()
    tau = 0.5
    for m in range(1, n // 2):
        tau = 0.5 + acf[1:m + 1].sum()
        if m >= 5 * tau:
            break
    return np.sqrt(x.var() * 2 * tau / n), tau


def blocking_se(x):
    levels, y = [], np.asarray(x, dtype=float)
    while len(y) >= 8:
        levels.append(np.sqrt(y.var(ddof=1) / len(y)))
        y = 0.5 * (y[0:len(y) // 2 * 2:2] + y[1:len(y) // 2 * 2:2])
    return levels


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    folder, fixed = sys.argv[1], float(sys.argv[2]) if len(sys.argv) == 3 else 2.0
    runs = sorted((d for d in os.listdir(folder) if os.path.exists(os.path.join(folder, d, "summary.json"))),
                  key=lambda d: float(d.rsplit("_", 1)[-1]) if d.rsplit("_", 1)[-1].replace(".", "").isdigit() else d)
    total, total_fixed = 0.0, 0.0
    print(f"| run | stopped | at [s] | dp/dy [Pa/m] | standard error | wall [s] | fixed {fixed:g} s [s] |")
    print("|---|---|---|---|---|---|---|")
    unsteady = []
    for d in runs:
        s = json.load(open(os.path.join(folder, d, "summary.json")))
        step = sum(s["per_step_ms"][p] for p in PARTS) / 1e3
        outside = s["wall_seconds"] - step * s["coupling_steps"]
        estimate = outside + step * round(fixed / s["coupling_interval"])
        stop = s["stop"]
        reason = stop["reason"] + ("" if stop["precision_reached"] else ", not reached")
        print(f"| {d} | {reason} | {s['sim_seconds']:.3g} | {s['dpdy_mean']:.1f} | {s['dpdy_sem']:.2g} | "
              f"{s['wall_seconds']:.1f} | {estimate:.0f} |")
        total += s["wall_seconds"]
        total_fixed += estimate
        if stop["reason"] != "steady":
            unsteady.append((d, s))
    print(f"| all | | | | | {total:.0f} ({total / 60:.1f} min) | {total_fixed:.0f} ({total_fixed / 60:.1f} min) |")
    if unsteady:
        print("\nstandard error of the mean after the transient: coupler (larger of batch means and Sokal), Sokal window, blocking levels")
    for d, s in unsteady:
        e = s["stop"]["series"]["bed_pressure_gradient"]
        with h5py.File(os.path.join(folder, d, "run.h5")) as f:
            t, x = f["series/time"][()], f["series/bed_pressure_gradient"][()]
        x = x[t >= e["transient_end_time"] - 1e-12]
        se, tau = sokal_se(x)
        levels = ", ".join(f"{v:.0f}" for v in blocking_se(x))
        print(f"  {d}: n = {len(x)}, coupler {e['standard_error']:.0f}, Sokal {se:.0f} "
              f"(tau_int {tau * s['coupling_interval']:.3g} s), blocking {levels}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
