#!/usr/bin/python3
"""Prints the headline figures of a finished run from its summary.json.

usage: scripts/report.py RUN_DIR

For tracked particles it prints the final velocity; when the run used a single-sphere
drag law it also prints the analytic terminal velocity of each particle's fine diameter
(root of the force balance, computed here independently of the C++ code).
"""
import json
import math
import sys


def dalla_valle_terminal(d, rho_s, rho_g, eta, g):
    """Terminal velocity of a sphere with Dalla Valle's C_d0 = (0.63 + 4.8/sqrt(Re))^2."""
    def net(v):
        re = rho_g * d * v / eta
        cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
        return g * (1 - rho_g / rho_s) - 3 * rho_g * cd * v * v / (4 * rho_s * d)
    lo, hi = 1e-9, 1e3
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if net(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def ergun(v0, d, eps, rho_g, eta):
    """The Ergun pressure gradient [Pa/m] of a fixed bed (PAPER.md §4)."""
    if v0 <= 0:
        return 0.0
    return (rho_g * v0 * v0 / d) * ((1 - eps) / eps ** 3) * (150 * eta * (1 - eps) / (rho_g * v0 * d) + 1.75)


def gravity(s):
    """|g| [m/s^2] of a run, from its summary."""
    return math.sqrt(sum(c * c for c in s.get("gravity", [0, -9.81, 0])))


def di_felice_gradient(v0, d, eps, rho_g, eta):
    """Pressure gradient [Pa/m] of a uniform fixed bed under Di Felice's drag (1994) at
    superficial velocity v0: (1 - eps) F_d / (eps V_p), with
    F_d = 1/2 C_d0(Re) rho_g (pi d^2 / 4) v0^2 eps^-chi, C_d0 = (0.63 + 4.8 / sqrt(Re))^2,
    chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2) and Re = rho_g d v0 / eta."""
    if v0 <= 0:
        return 0.0
    re = rho_g * d * v0 / eta
    cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
    chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re)) ** 2)
    force = 0.5 * cd * rho_g * math.pi * d * d / 4 * v0 * v0 * eps ** -chi
    return (1 - eps) * force / (eps * math.pi * d ** 3 / 6)


def bisect(f, lo, hi, steps=100):
    """The root of an increasing f between lo and hi."""
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def columns_gradient(columns, v0, d, rho_g, eta):
    """Di Felice's gradient for a bed of parallel columns of cells: each column carries its
    own superficial velocity through its cells in series, every column has the same
    pressure drop, and the velocities average to v0. Against the uniform-bed figure this
    shows what the bed's porosity pattern (looser cells along the walls) does to it."""
    def column_velocity(gradient, column):
        return bisect(lambda v: sum(di_felice_gradient(v, d, e, rho_g, eta) for e in column) / len(column) - gradient,
                      1e-9, 100.0, 60)
    def mean_velocity_excess(gradient):  # increases with the gradient
        return sum(column_velocity(gradient, c) for c in columns) / len(columns) - v0
    return bisect(mean_velocity_excess, 0.0, 100 * di_felice_gradient(v0, d, min(min(c) for c in columns), rho_g, eta), 50)


def slab_columns(run):
    """The last frame's porosity between the two probes, as columns of cells along y (None
    when the run has no frames or no grid in its summary)."""
    try:
        import h5py
        with open(f"{run}/summary.json") as f:
            s = json.load(f)
        cells, lo, hi = s["grid"]["cells"], s["grid"]["lo"], s["grid"]["hi"]
        dy = (hi[1] - lo[1]) / cells[1]
        j0, j1 = (int(round((y - lo[1]) / dy)) for y in s["probes"])
        with h5py.File(f"{run}/run.h5", "r") as h:
            last = max(h["frames"].keys(), key=int)
            eps = h[f"frames/{last}/fields/porosity"][()]
    except (ImportError, KeyError, OSError, ValueError):
        return None
    eps = eps.reshape(int(cells[2]), int(cells[1]), int(cells[0]))  # y is the middle index either way
    return [list(eps[k, j0:j1, i]) for k in range(eps.shape[0]) for i in range(eps.shape[2])]


def is_bed(s):
    """Whether a summary is of a packed bed rather than of a few particles."""
    return s.get("bulk_packing_fraction", 0) > 0.05


def bed_figures(s):
    """The references for a bed run's measured gradient, from its summary: Ergun at the
    measured bed porosity and the fine diameter, and the bed weight per unit height at
    the porosity as packed (lift-off, PAPER.md §4)."""
    eps, d, v0 = s["bed_porosity"], s["fine_diameter"], s["inflow_velocity"]
    rho_g, eta = s["gas"]["density"], s["gas"]["viscosity"]
    g = gravity(s)
    return {"v0": v0, "d": d, "eps": eps, "ergun": ergun(v0, d, eps, rho_g, eta),
            "weight": (1 - s["initial_bed_porosity"]) * (s["particle_density"] - rho_g) * g}


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    run = sys.argv[1]
    with open(f"{run}/summary.json") as f:
        s = json.load(f)
    print(f"run: {run}  (scene {s['scene']}, status {s['status']})")
    if s.get("error"):
        print(f"  error: {s['error']}")
    print(f"  simulated {s['sim_seconds']:.4g} s in {s['wall_seconds']:.1f} s wall; "
          f"{s['particles']} particles, {s['dem_steps']} DEM steps of {s['dem_time_step']:.4g} s, "
          f"{s['particle_steps_per_second']:.3g} particle-steps/s")
    share = s.get("wall_share", {})
    if share:
        print("  wall time share: " + ", ".join(f"{k} {100 * v:.1f}%" for k, v in share.items()))
    has_bed = is_bed(s)
    if has_bed:
        print(f"  bed: height {s['bed_height']:.4f} m, bulk packing fraction {s['bulk_packing_fraction']:.4f}, "
              f"{s['mean_contacts']:.2f} contacts per particle, rms speed {s['rms_speed']:.2g} m/s"
              + (f", settled: {s['settled']}" if "settled" in s else ""))
    if "stop" in s:
        st = s["stop"]
        print(f"  run.stop_when: {st['reason']} at t = {st['time']:.4g} s, tolerance {st['tolerance']:g}"
              + ("" if st["precision_reached"] else " NOT reached"))
        for name, e in st["series"].items():
            print(f"    {name}: {e['mean']:.6g} +- {e['standard_error']:.2g} (standard error), transient to "
                  f"{e['transient_end_time']:.3g} s, correlation time {e['correlation_time']:.3g} s, "
                  f"{e['effective_samples']:.0f} effective samples")
    if "dpdy_mean" in s and has_bed:
        b = bed_figures(s)
        sem = f" (standard error of the mean {s['dpdy_sem']:.2g})" if "dpdy_sem" in s else ""
        print(f"  bed pressure gradient (second half): {s['dpdy_mean']:.5g} +- {s['dpdy_std']:.3g}{sem} Pa/m at v0 = {b['v0']:g} m/s;"
              f" Ergun {b['ergun']:.5g} Pa/m (d = {1e3 * b['d']:.3g} mm, eps = {b['eps']:.4f}), bed weight {b['weight']:.5g} Pa/m"
              f" (eps = {s['initial_bed_porosity']:.4f} as packed);"
              f" bed height growth {1e3 * s.get('bed_height_growth', 0):.2f} mm"
              + (f", mean rms particle speed {s['rms_speed_mean']:.3g} m/s" if "rms_speed_mean" in s else ""))
        if s.get("drag_law") == "di_felice" and b["v0"] > 0:
            rho_g, eta = s["gas"]["density"], s["gas"]["viscosity"]
            uniform = di_felice_gradient(b["v0"], b["d"], b["eps"], rho_g, eta)
            line = f"  Di Felice, uniform bed at eps: {uniform:.5g} Pa/m (measured / this {s['dpdy_mean'] / uniform:.3f})"
            # Only a smooth porosity field makes columns of cells in series a fair model:
            # the centre scheme's cell-to-cell scatter would dominate each column's sum.
            columns = slab_columns(run) if s.get("coupling", {}).get("porosity_scheme") == "smoothed" else None
            if columns:
                parallel = columns_gradient(columns, b["v0"], b["d"], rho_g, eta)
                line += (f"; the last frame's columns of cells in parallel: {parallel:.5g} Pa/m"
                         f" (measured / this {s['dpdy_mean'] / parallel:.3f})")
            print(line)
    g = gravity(s)
    gas = s.get("gas", {})
    for pid, t in s.get("tracked", {}).items():
        v = t["final_velocity"]
        speed = math.sqrt(sum(c * c for c in v))
        line = (f"  particle {pid}: d = {1e3 * t['diameter']:.3g} mm standing for "
                f"{1e3 * t['fine_diameter']:.3g} mm (s = {t['diameter'] / t['fine_diameter']:.3g}): "
                f"final speed {speed:.5g} m/s")
        if s.get("drag_law") == "single_sphere_dalla_valle" and gas:
            vt = dalla_valle_terminal(t["fine_diameter"], t["density"], gas["density"], gas["viscosity"], g)
            line += f"; analytic terminal {vt:.5g} m/s ({100 * (speed - vt) / vt:+.3f}%)"
        print(line)
    print(f"  results: {run}/run.h5, {run}/summary.json, logs {run}/*.log")
    return 0


if __name__ == "__main__":
    sys.exit(main())
