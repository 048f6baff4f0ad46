#!/usr/bin/python3
"""What skipping saved: the table of bench/skip/run_pairs.

usage: bench/skip/report.py OUT_DIR

For each velocity: the wall time with skipping off and on, their ratio, the mean bed
pressure gradient of each (second half of the run) and its relative change, against the
standard error of the mean of the run without skipping; the fraction of particle-steps
slept, the fluid steps held and the quiet steps (no message; '-' from a build before
them). For the ramp of the inflow: the lift-off velocity of each, the inflow at which the
gradient first reaches the bed weight (1 - eps0)(rho_s - rho_g) g (eps0 the packed
porosity), interpolated between coupling steps.
"""
import glob
import json
import os
import sys

import h5py
import numpy as np


def summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def lift_off(d):
    s = summary(d)
    weight = (1.0 - s["initial_bed_porosity"]) * (s["particle_density"] - s["gas"]["density"]) * 9.81
    with h5py.File(os.path.join(d, "run.h5")) as f:
        t = f["series/time"][:]
        g = f["series/bed_pressure_gradient"][:]
    # The ramp of run_pairs: 0.6 m/s at t = 0 to 1.8 m/s at the end of the run.
    end = s["sim_seconds"]
    inflow = 0.6 + (1.8 - 0.6) * t / end
    above = np.nonzero(g >= weight)[0]
    if len(above) == 0 or above[0] == 0:
        return float("nan"), weight
    k = above[0]
    f = (weight - g[k - 1]) / (g[k] - g[k - 1])
    return float(inflow[k - 1] + f * (inflow[k] - inflow[k - 1])), weight


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    out = sys.argv[1]
    print("| v0 [m/s] | wall off [s] | wall on [s] | off / on | dpdy off [Pa/m] | dpdy on [Pa/m] "
          "| change | SEM off | slept | fluid steps held | quiet steps |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for off_dir in sorted(glob.glob(os.path.join(out, "v*_off"))):
        v = os.path.basename(off_dir)[1:-4]
        on_dir = off_dir[:-4] + "_on"
        if not os.path.exists(os.path.join(on_dir, "summary.json")):
            continue
        a, b = summary(off_dir), summary(on_dir)
        change = b["dpdy_mean"] / a["dpdy_mean"] - 1.0
        print(f"| {v} | {a['wall_seconds']:.1f} | {b['wall_seconds']:.1f} | "
              f"{a['wall_seconds'] / b['wall_seconds']:.1f} | {a['dpdy_mean']:.2f} | {b['dpdy_mean']:.2f} | "
              f"{100 * change:+.4f}% | {100 * a['dpdy_sem'] / a['dpdy_mean']:.4f}% | "
              f"{100 * b['skipped']['slept_fraction']:.1f}% | {b['skipped']['fluid_steps_held']} | "
              f"{b['skipped'].get('quiet_coupling_steps', '-')} |")
    ramp = [os.path.join(out, n) for n in ("ramp_off", "ramp_on")]
    if all(os.path.exists(os.path.join(d, "summary.json")) for d in ramp):
        (u_off, w), (u_on, _) = lift_off(ramp[0]), lift_off(ramp[1])
        a, b = summary(ramp[0]), summary(ramp[1])
        print()
        print(f"ramp 0.6 -> 1.8 m/s over {a['sim_seconds']:.1f} s, bed weight {w:.1f} Pa/m: lift-off "
              f"{u_off:.4f} m/s off, {u_on:.4f} m/s on ({100 * (u_on / u_off - 1):+.2f}%); wall "
              f"{a['wall_seconds']:.1f} s off, {b['wall_seconds']:.1f} s on; slept "
              f"{100 * b['skipped']['slept_fraction']:.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
