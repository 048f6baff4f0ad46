#!/usr/bin/python3
"""Classifies every point of a stability study and draws its maps (docs/STABILITY.md).

usage: bench/stability/classify.py STUDY.yaml [OUT]

Run the study first (`scripts/study STUDY.yaml --jobs 2`; OUT defaults to
runs/study_<name>). The study's `grid` names the two knobs of the maps; its reference is
the row's settings at their defaults. Each point is one of:

  accurate      finished, its bed pressure gradient within 2% of the reference point of
                its row (bed and velocity), or within twice their combined standard error
                where that is larger (a fluidised bed's mean over a short run);
  inaccurate    finished, further from the reference than that;
  refused       bad input, refused before the run (the message names the key and a value
                that passes);
  stopped       a guard stopped the run with a message (exit 1);
  silent        finished "ok" but wrong in a way a guard should have caught: non-finite
                values, an overlap above 5% of the diameter, a pressure solve left above
                1e-6 of its residual, a solid-volume or momentum exchange residual above
                1e-6, or a particle centre outside the box at the end;
  crashed       ended without a summary.

Writes OUT/stability.md (one row per point, with the reason) and OUT/map_<bed>_v<v0>.png
per bed and velocity (the first grid key across, the second down). Kinetic energy is not
checked for growth: in a bed the gas is a source.
"""
import csv
import json
import math
import os
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
from study_plots import pyplot  # noqa: E402

CLASSES = ["accurate", "inaccurate", "refused", "stopped", "silent", "crashed"]
COLOURS = {"accurate": "#4caf50", "inaccurate": "#ffb300", "refused": "#90a4ae", "stopped": "#42a5f5",
           "silent": "#e53935", "crashed": "#6a1b9a", "": "#ffffff"}
TOLERANCE = 0.02
MAX_OVERLAP = 0.05
RESIDUAL = 1e-6


def silent_reason(s, run_dir):
    """Why a run that ended "ok" is still wrong, or ""."""
    import h5py
    import numpy as np
    for key in ("dpdy_mean", "bed_porosity", "bed_height"):
        if key in s and not math.isfinite(s[key]):
            return f"{key} is {s[key]}"
    try:
        with h5py.File(os.path.join(run_dir, "run.h5"), "r") as h:
            for name, d in h["series"].items():
                if isinstance(d, h5py.Dataset) and not np.all(np.isfinite(d[()])):
                    return f"non-finite values in series {name}"
            overlap = float(np.max(h["series/max_overlap_ratio"][()]))
            if overlap > MAX_OVERLAP:
                return f"overlap {overlap:.3g} of a diameter"
            last = max(h["frames"].keys(), key=int)
            x = h[f"frames/{last}/particles/position"][()]
    except (OSError, KeyError) as e:
        return f"run.h5 unreadable ({e})"
    lo, hi = s["grid"]["lo"], s["grid"]["hi"]
    out = [(i, k) for k in range(3) for i in np.nonzero((x[:, k] < lo[k]) | (x[:, k] > hi[k]))[0][:1]]
    if out:
        i, k = out[0]
        return f"particle {i} outside the box along {'xyz'[k]} at the end"
    if s.get("pressure_solve", {}).get("max_final_residual", 0.0) > RESIDUAL:
        return f"pressure residual {s['pressure_solve']['max_final_residual']:.2g}"
    c = s.get("coupling", {})
    for key in ("worst_momentum_residual", "worst_solid_volume_residual"):
        if c.get(key, 0.0) > RESIDUAL:
            return f"{key} {c[key]:.2g}"
    return ""


def classify(row, summary, reference, reason_if_silent):
    """(class, reason) of one point from its study.csv row, its summary (None if absent), the
    reference point's row of its bed and velocity (None if absent) and the silent check."""
    if summary is None:
        return "crashed", "no summary.json"
    status = summary.get("status")
    if status == "bad_input":
        return "refused", summary.get("error", "")
    if status != "ok":
        return "stopped", summary.get("error", "")
    if reason_if_silent:
        return "silent", reason_if_silent
    if reference is None or not reference.get("dpdy_mean") or not row.get("dpdy_mean"):
        return "accurate", "no reference to compare with"
    g, g0 = float(row["dpdy_mean"]), float(reference["dpdy_mean"])
    se = math.hypot(float(row.get("dpdy_sem") or 0.0), float(reference.get("dpdy_sem") or 0.0))
    bound = max(TOLERANCE * abs(g0), 2 * se)
    dev = (g - g0) / abs(g0)
    return ("accurate" if abs(g - g0) <= bound else "inaccurate"), f"{100 * dev:+.2f}% of the reference"


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        study = yaml.safe_load(f)
    out = sys.argv[2] if len(sys.argv) == 3 else os.path.join("runs", f"study_{study['name']}")
    keys = list(study["grid"])
    if len(keys) != 2:
        print("bench/stability/classify.py: the study's grid must have two keys (the map's axes)", file=sys.stderr)
        return 2
    axes = [[str(v) for v in study["grid"][k]] for k in keys]
    short = [k.split(".")[-1] for k in keys]
    with open(os.path.join(out, "study.csv")) as f:
        rows = list(csv.DictReader(f))
    refs = {(r["bed"], r["velocity"]): r for r in rows if r["config"] == "reference" and r["status"] == "ok"}
    results = []
    for r in rows:
        try:
            with open(os.path.join(r["run"], "summary.json")) as f:
                s = json.load(f)
        except (OSError, ValueError):
            s = None
        silent = silent_reason(s, r["run"]) if s and s.get("status") == "ok" else ""
        cls, why = classify(r, s, refs.get((r["bed"], r["velocity"])), silent)
        results.append((r, cls, why))
    lines = [f"Stability of `{sys.argv[1]}` ({out}): {', '.join(f'{c} {sum(1 for _, k, _ in results if k == c)}' for c in CLASSES)}",
             "", "| bed | v0 | " + " | ".join(short) + " | class | why |", "|" + "---|" * (4 + len(short))]
    for r, cls, why in results:
        values = dict(p.split("=", 1) for p in r["config"].split(",")) if "=" in r["config"] else {}
        lines.append(f"| {r['bed']} | {r['velocity']} | " + " | ".join(values.get(k, "(reference)") for k in short)
                     + f" | {cls} | {why.replace('|', '/')} |")
    with open(os.path.join(out, "stability.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    plt = pyplot()
    made = []
    for bed, v in dict.fromkeys((r["bed"], r["velocity"]) for r, _, _ in results):
        grid = {}
        for r, cls, why in results:
            if r["bed"] == bed and r["velocity"] == v and "=" in r["config"]:
                values = dict(p.split("=", 1) for p in r["config"].split(","))
                grid[(values[short[0]], values[short[1]])] = (cls, why)
        fig, ax = plt.subplots(figsize=(1.3 * len(axes[0]) + 2.5, 0.8 * len(axes[1]) + 1.8))
        for i, a in enumerate(axes[0]):
            for j, b in enumerate(axes[1]):
                cls, why = grid.get((a, b), ("", ""))
                ax.add_patch(plt.Rectangle((i, j), 1, 1, color=COLOURS[cls]))
                label = why.split("%")[0] + "%" if cls in ("accurate", "inaccurate") and "%" in why else cls
                ax.text(i + 0.5, j + 0.5, label, ha="center", va="center", fontsize=7)
        ax.set_xlim(0, len(axes[0]))
        ax.set_ylim(0, len(axes[1]))
        ax.set_xticks([i + 0.5 for i in range(len(axes[0]))], axes[0])
        ax.set_yticks([j + 0.5 for j in range(len(axes[1]))], axes[1])
        ax.set_xlabel(keys[0])
        ax.set_ylabel(keys[1])
        ax.set_title(f"bed {bed}, v0 = {v} m/s", fontsize=9)
        fig.tight_layout()
        path = os.path.join(out, f"map_{bed}_v{v}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        made.append(path)
    print("results: " + ", ".join([os.path.join(out, "stability.md")] + made))
    return 0


if __name__ == "__main__":
    sys.exit(main())
