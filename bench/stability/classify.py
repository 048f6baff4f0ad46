#!/usr/bin/python3
"""Classifies every point of a stability study and draws its maps (docs/STABILITY.md).

usage: bench/stability/classify.py STUDY.yaml [OUT] [--across KEY] [--down KEY]

Run the study first (`scripts/study STUDY.yaml --jobs 1`; OUT defaults to
runs/study_<name>). The knobs of the maps are the study's `grid` keys, or where it has no
grid, the keys of its variants' names written as a grid's are (`exchange=explicit,
interval=0.001`: a knob that is no single scene key, such as the exchange treatment). The
first knob goes across and the second down unless --across / --down name another knob or
`v0` (the inflow velocity); every further knob, the bed and the velocity (unless it is an
axis) make one map each. The reference of a point is its bed's reference run at the same
velocity (the row's settings at their defaults). Each point is one of:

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
                1e-6, a particle centre outside the box at the end, or particles lost
                (the last frame holds other than the particles the run started with less
                those counted out through an open face),
                or the porosity floor acting on more than 1% of the gas cells per
                coupling step on average (the gas then flows through a porosity the
                particles do not have; the run warns once, at the first hit);
  crashed       ended without a summary.

The reason of a finished point also names the porosity floor where it acted (its count of
cell hits; the answer it changes is judged against the reference like any other) and the
largest overlap where it is above 1% of the diameter.

Writes OUT/stability.md (one row per point, with the reason) and OUT/map_<bed>_v<v0>.png
per bed and velocity (with _<knob>=<value> per further knob; without _v<v0> where the
velocity is an axis). Kinetic energy is not checked for growth: in a bed the gas is a source.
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
FLOOR_SHARE = 0.01  # the porosity floor acting on more than this share of the cells, per coupling step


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
    # An open domain's frames hold the particles left in the box: every other one must have
    # been counted out (summary "removed"), or it was lost.
    removed = s.get("removed", {}).get("particles", 0)
    if "particles" in s and len(x) != s["particles"] - removed:
        return (f"{s['particles'] - removed - len(x)} of {s['particles']} particles lost by the end "
                f"({removed} counted out through an open face)")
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
    cells = math.prod(s["grid"].get("cells", [0]))
    if c.get("porosity_floor_hits", 0) and s.get("coupling_steps") and cells:
        share = c["porosity_floor_hits"] / (s["coupling_steps"] * cells)
        if share > FLOOR_SHARE:
            return (f"porosity floor on {100 * share:.3g}% of the cells per coupling step (porosity before it "
                    f"down to {c.get('min_porosity_before_floor', float('nan')):.3g})")
    return ""


def peak_overlap(run_dir):
    """The largest overlap / diameter of a run's series (sampled once per coupling step), or None."""
    try:
        import h5py
        with h5py.File(os.path.join(run_dir, "run.h5"), "r") as h:
            return float(max(h["series/max_overlap_ratio"][()]))
    except (ImportError, OSError, KeyError, ValueError):
        return None


def notes(s, overlap=None):
    """What a finished run's summary says beside its class: the porosity floor's hits and a
    largest overlap (of the series where given, else at the end) above 1% of the diameter."""
    out = []
    hits = s.get("coupling", {}).get("porosity_floor_hits", 0)
    if hits:
        out.append(f"porosity floor hit {hits} times (porosity before it down to "
                   f"{s['coupling'].get('min_porosity_before_floor', float('nan')):.3g})")
    if s.get("removed", {}).get("particles", 0):
        r = s["removed"]
        out.append(f"{r['particles']} particles ({100 * r['mass_fraction']:.3g}% of the mass) left through an open face")
    if overlap is None and s.get("max_overlap_ratio", 0.0) > 0.01:
        out.append(f"overlap {s['max_overlap_ratio']:.3g} of a diameter at the end")
    elif overlap is not None and overlap > 0.01:
        out.append(f"peak overlap {overlap:.3g} of a diameter")
    return "; ".join(out)


def config_values(config):
    """The knobs of a point from its variant's name (`a=x,b=y`), {} for the reference."""
    import re
    parts = re.split(r",(?=[A-Za-z_][A-Za-z0-9_]*=)", config)  # a value may hold commas: cells=[5, 15, 5]
    return dict(p.split("=", 1) for p in parts) if "=" in config else {}


def knobs(study, rows):
    """The knobs of a study's maps: its grid keys' last parts, or else the keys of its
    variants' names in the order they first appear."""
    if study.get("grid"):
        return [k.split(".")[-1] for k in study["grid"]]
    order = []
    for r in rows:
        for k in config_values(r["config"]):
            if k not in order:
                order.append(k)
    return order


def axis_values(study, rows, knob):
    """The values of a knob in the order the study gives them."""
    if knob == "v0":
        return list(dict.fromkeys(r["velocity"] for r in rows))
    for k, values in (study.get("grid") or {}).items():
        if k.split(".")[-1] == knob:
            return [scalar(v) for v in values]
    return list(dict.fromkeys(config_values(r["config"])[knob] for r in rows if knob in config_values(r["config"])))


def scalar(value):
    """A YAML value as scripts/study names it in a grid variant."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return value
    return yaml.safe_dump(value, default_flow_style=True, width=10000).strip()


def panel_title(bed, v, keys, values):
    return ", ".join([f"bed {bed}"] + ([f"v0 = {v} m/s"] if v is not None else []) + [f"{k} = {x}" for k, x in zip(keys, values)])


def grid_table(title, x_key, y_key, axes, grid):
    """A map as a markdown table: each cell its class, with the deviation from the reference
    where it finished, or the start of the message that stopped or refused it."""
    def cell(a, b):
        cls, why = grid.get((a, b), ("", ""))
        if cls in ("accurate", "inaccurate") and "%" in why:
            return f"{cls} ({why.split('%')[0]}%)"
        if cls in ("stopped", "refused", "silent"):
            short = why.split("failed: ")[-1].split(" (refused by")[0]
            return f"{cls}: {short[:90].replace('|', '/')}"
        return cls
    lines = [f"{title}:", "", f"| {y_key} \\ {x_key} | " + " | ".join(axes[0]) + " |", "|---|" + "---|" * len(axes[0])]
    for b in axes[1]:
        lines.append(f"| {b} | " + " | ".join(cell(a, b) for a in axes[0]) + " |")
    return "\n".join(lines)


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


def main(argv):
    args, across, down = [], None, None
    it = iter(argv)
    for a in it:
        if a in ("--across", "--down"):
            value = next(it, None)
            if value is None:
                print(__doc__.strip(), file=sys.stderr)
                return 2
            across, down = (value, down) if a == "--across" else (across, value)
        else:
            args.append(a)
    if len(args) not in (1, 2):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    with open(args[0]) as f:
        study = yaml.safe_load(f)
    out = args[1] if len(args) == 2 else os.path.join("runs", f"study_{study['name']}")
    with open(os.path.join(out, "study.csv")) as f:
        rows = list(csv.DictReader(f))
    short = knobs(study, rows)
    x_key = across or next((k for k in short if k != down), None)
    rest = [k for k in short if k != x_key]
    y_key = down or (rest[0] if rest else None)
    if x_key is None or y_key is None or x_key == y_key or any(k not in short + ["v0"] for k in (x_key, y_key)):
        print(f"bench/stability/classify.py: a map needs two knobs (have {', '.join(short + ['v0'])})", file=sys.stderr)
        return 2
    panel_keys = [k for k in short if k not in (x_key, y_key)]
    axes = [axis_values(study, rows, x_key), axis_values(study, rows, y_key)]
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
        extra = notes(s, peak_overlap(r["run"])) if s and s.get("status") == "ok" else ""
        results.append((r, cls, why, extra))
    lines = [f"Stability of `{args[0]}` ({out}): {', '.join(f'{c} {sum(1 for x in results if x[1] == c)}' for c in CLASSES)}",
             "", "| bed | v0 | " + " | ".join(short) + " | class | why | notes |", "|" + "---|" * (5 + len(short))]
    for r, cls, why, extra in results:
        values = config_values(r["config"])
        lines.append(f"| {r['bed']} | {r['velocity']} | " + " | ".join(values.get(k, "(reference)") for k in short)
                     + f" | {cls} | {why.replace('|', '/')} | {extra.replace('|', '/')} |")
    with open(os.path.join(out, "stability.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    plt = pyplot()
    made, tables = [], []

    def value(r, knob):
        return r["velocity"] if knob == "v0" else config_values(r["config"]).get(knob)

    panels = dict.fromkeys((r["bed"], None if "v0" in (x_key, y_key) else r["velocity"])
                           + tuple(value(r, k) for k in panel_keys) for r, _, _, _ in results if "=" in r["config"])
    for panel in panels:
        bed, v, extra_values = panel[0], panel[1], panel[2:]
        grid = {}
        for r, cls, why, _ in results:
            if (r["bed"] != bed or "=" not in r["config"] or (v is not None and r["velocity"] != v)
                    or tuple(value(r, k) for k in panel_keys) != extra_values):
                continue
            grid[(value(r, x_key), value(r, y_key))] = (cls, why)
        tables.append(grid_table(panel_title(bed, v, panel_keys, extra_values), x_key, y_key, axes, grid))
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
        names = {k.split(".")[-1]: k for k in (study.get("grid") or {})}
        ax.set_xlabel(names.get(x_key, "v0 [m/s]" if x_key == "v0" else x_key))
        ax.set_ylabel(names.get(y_key, "v0 [m/s]" if y_key == "v0" else y_key))
        ax.set_title(panel_title(bed, v, panel_keys, extra_values), fontsize=9)
        fig.tight_layout()
        name = f"map_{bed}" + (f"_v{v}" if v is not None else "") + "".join(f"_{k}={x}" for k, x in zip(panel_keys, extra_values))
        path = os.path.join(out, name + ".png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        made.append(path)
    with open(os.path.join(out, "stability.md"), "a") as f:
        f.write("\n" + "\n\n".join(tables) + "\n")
    print("\n" + "\n\n".join(tables))
    print("results: " + ", ".join([os.path.join(out, "stability.md")] + made))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
