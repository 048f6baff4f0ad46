"""The plots of scripts/study (Debian's python3-matplotlib), from its rows and summary lines:

- bed_<bed>.png: the paper-style figure, the bed pressure gradient against the inflow
  velocity with one-standard-deviation bars per configuration, Ergun at the measured
  porosity and the bed-weight line;
- time_vs_error.png: one point per bed and configuration, wall time (log) against the error
  below lift-off (against the reference, or against Ergun without one), the Pareto front
  drawn and the references marked;
- speedup_vs_s.png: T_ref / T against the coarse ratio s beside the paper's Table 3, the
  ideal s^4.5 of constant stiffness (s^3 fewer grains, s^1.5 longer steps) and the s^3 of
  kappa-scaled contacts (when a study has coarse beds with references);
- cross_section_<bed>.png: a slice through the bed in its last frame, particles coloured by
  their vertical velocity (the paper's figure 6), at the bed's highest velocity."""
import os

from report import ergun
import study_metrics as m

PAPER_TABLE_3 = [(1.5, 4.22), (2.0, 15.73), (3.0, 68.64)]  # s, T / T_CGM (PAPER.md)
REFERENCE = "reference"


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_bed(plt, path, bed, rows):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ok = [r for r in rows if "dpdy_mean" in r]
    for config in dict.fromkeys(r["config"] for r in ok):
        c = sorted((r for r in ok if r["config"] == config), key=lambda r: r["velocity"])
        style = dict(color="black", marker="s", lw=1.5) if config == REFERENCE else dict(marker="o", lw=1)
        ax.errorbar([r["velocity"] for r in c], [r["dpdy_mean"] for r in c], yerr=[r["dpdy_std"] for r in c],
                    label=config, capsize=3, **style)
    if ok:
        r0 = ok[0]
        # Ergun at the porosity of the reference's fixed beds (else the first configuration's).
        first = [r for r in ok if r["config"] == REFERENCE] or [r for r in ok if r["config"] == ok[0]["config"]]
        fixed = [r for r in first if m.fixed_bed(r["dpdy_mean"], r["dpdy_std"])] or first
        eps = m.mean([r["bed_porosity"] for r in fixed])
        top = max(r["velocity"] for r in ok)
        v = [top * i / 100 for i in range(1, 101)]
        ax.plot(v, [ergun(x, r0["fine_diameter"], eps, r0["gas"]["density"], r0["gas"]["viscosity"]) for x in v],
                "--", color="grey", label=f"Ergun, eps = {eps:.3f}")
        ax.axhline(m.mean([r["weight"] for r in ok]), color="red", lw=1, ls=":", label="bed weight")
        ax.set_ylim(0, 1.5 * max(max(r["dpdy_mean"] + r["dpdy_std"] for r in ok), r0["weight"]))
    ax.set_xlabel("inflow velocity v0 [m/s]")
    ax.set_ylabel("bed pressure gradient [Pa/m]")
    ax.set_title(f"bed {bed}")
    if ok:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_time_vs_error(plt, path, lines):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    pts = [(100 * e["error"], e["wall_seconds"], e) for e in lines if e["error"] is not None and e["wall_seconds"]]
    refs = [e for e in lines if e["config"] == REFERENCE and e["wall_seconds"]]
    for x, y, e in pts:
        if e["config"] == REFERENCE:
            continue
        ax.scatter(x, y, s=25)
        ax.annotate(f"{e['bed']}/{e['config']}", (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
    for e in refs:
        ax.scatter(0, e["wall_seconds"], marker="*", s=120, color="black")
        ax.annotate(f"{e['bed']} reference", (0, e["wall_seconds"]), fontsize=7, xytext=(3, -9),
                    textcoords="offset points")
    front = m.pareto_front([(x, y) for x, y, e in pts if e["config"] != REFERENCE] +
                           [(0.0, e["wall_seconds"]) for e in refs])
    if len(front) > 1:
        ax.step([p[0] for p in front], [p[1] for p in front], where="post", color="grey", lw=1, label="Pareto front")
        ax.legend(fontsize=8)
    ax.set_yscale("log")
    ax.set_xlabel("error below lift-off [%] (against the reference, else Ergun)")
    ax.set_ylabel("wall time [s]")
    ax.set_title("run time against error")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_speedup(plt, path, lines):
    pts = [(e["s_ratio"], e["speedup"], e) for e in lines if e.get("speedup") and e.get("s_ratio")
           and e["s_ratio"] > 1.01]
    if not pts:
        return False
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for s, x, e in pts:
        ax.scatter(s, x, color="C0")
        ax.annotate(f"{e['bed']}/{e['config']}", (s, x), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.scatter([p[0] for p in PAPER_TABLE_3], [p[1] for p in PAPER_TABLE_3], marker="x", color="C3", s=50,
               label="paper, Table 3")
    top = max(6.0, max(p[0] for p in pts))
    s = [1 + (top - 1) * i / 100 for i in range(101)]
    ax.plot(s, [x ** 4.5 for x in s], "--", color="grey", label="ideal s^4.5 (constant stiffness)")
    # kappa-scaled contacts keep the fine grains' contact time: only the count falls.
    ax.plot(s, [x ** 3 for x in s], ":", color="grey", label="ideal s^3 (kappa-scaled contacts)")
    ax.set_yscale("log")
    ax.set_xlabel("coarse ratio s = d_c / d_f")
    ax.set_ylabel("T_ref / T_CGM")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def plot_cross_section(plt, path, r):
    """Particles within one diameter of the box's middle plane in z, coloured by vy."""
    import h5py
    import numpy as np
    with h5py.File(os.path.join(r["run"], "run.h5"), "r") as h:
        last = max(h["frames"].keys(), key=int)
        x = h[f"frames/{last}/particles/position"][()]
        v = h[f"frames/{last}/particles/velocity"][()]
        radius = h[f"frames/{last}/particles/radius"][()]
        t = float(h[f"frames/{last}"].attrs["time"])
    zc = 0.5 * (x[:, 2].min() + x[:, 2].max())
    sel = np.abs(x[:, 2] - zc) < 2 * radius  # a slab one diameter thick each side
    fig, ax = plt.subplots(figsize=(3.6, 6.4))
    lim = max(float(np.abs(v[sel, 1]).max()) if sel.any() else 0.0, 1e-6)
    # Marker area in points^2 from the radius in metres at this figure's scale (approximate).
    span = float(x[:, 1].max() - x[:, 1].min()) or 1.0
    size = (2 * radius[sel] / span * 6.4 * 72 * 0.8) ** 2
    sc = ax.scatter(x[sel, 0], x[sel, 1], c=v[sel, 1], s=size, cmap="coolwarm", vmin=-lim, vmax=lim)
    fig.colorbar(sc, ax=ax, label="vertical velocity [m/s]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{r['bed']}/{r['config']}, v0 = {r['velocity']} m/s, t = {t:.3g} s", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_all(out, rows, lines):
    """Writes every plot the rows allow into `out`; returns their paths."""
    plt = pyplot()
    made = []
    for bed in dict.fromkeys(r["bed"] for r in rows):
        bed_rows = [r for r in rows if r["bed"] == bed]
        p = os.path.join(out, f"bed_{bed}.png")
        plot_bed(plt, p, bed, bed_rows)
        made.append(p)
        ok = [r for r in bed_rows if r["status"] == "ok"]
        if ok:
            variants = [r for r in ok if r["config"] != REFERENCE] or ok
            top = max(variants, key=lambda r: r["velocity"])
            p = os.path.join(out, f"cross_section_{bed}.png")
            try:
                plot_cross_section(plt, p, top)
                made.append(p)
            except (OSError, KeyError, ValueError):
                pass  # a run without frames
    p = os.path.join(out, "time_vs_error.png")
    plot_time_vs_error(plt, p, lines)
    made.append(p)
    p = os.path.join(out, "speedup_vs_s.png")
    if plot_speedup(plt, p, lines):
        made.append(p)
    return made
