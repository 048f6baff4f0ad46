#!/usr/bin/python3
"""Checks RUN_DIR/run.xdmf against RUN_DIR/run.h5 and summary.json (README.md "Output").

  check_xdmf.py RUN_DIR

run.xdmf must be a temporal collection with one step per /frames group of run.h5, at the
frame's `time`; each step a spatial collection of the particles (Polyvertex, one point per
row of the frame's particle arrays, as many as summary.json "particles") and, in a fluid
run, the gas grid (3DCoRectMesh of the cell corners of summary.json "grid" "cells", the
fields as Cell attributes). Every heavy DataItem must name a dataset of run.h5 whose shape
is its Dimensions and whose type is its NumberType and Precision. Prints what is wrong and
exits 1, or prints a one-line summary and exits 0. Debian's python3 with h5py runs it.
"""
import json
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

errors = []


def fail(message):
    errors.append(message)


def xdmf_type(dtype):
    """The (NumberType, Precision) XDMF gives a NumPy dtype."""
    kind = {"f": "Float", "i": "Int", "u": "UInt"}.get(dtype.kind)
    if kind is None:
        raise ValueError(f"no XDMF number type for {dtype}")
    if dtype.itemsize == 1:
        kind = {"Int": "Char", "UInt": "UChar"}[kind]
    return kind, str(dtype.itemsize)


def dims(item):
    return tuple(int(d) for d in item.get("Dimensions").split())


def check_item(item, run_dir, h5, where):
    """Checks one DataItem; returns the frame group an HDF item names (None for XML)."""
    shape = dims(item)
    # XDMF's defaults: Float, 4 bytes.
    declared = (item.get("NumberType", "Float"), item.get("Precision", "4"))
    fmt = item.get("Format", "XML")
    if fmt == "XML":
        values = item.text.split()
        if len(values) != math.prod(shape):
            fail(f"{where}: {len(values)} inline values for Dimensions {shape}")
        return None
    if fmt != "HDF":
        fail(f"{where}: Format {fmt}")
        return None
    file_name, _, path = item.text.strip().partition(":")
    if os.path.join(run_dir, file_name) != os.path.join(run_dir, "run.h5"):
        fail(f"{where}: names {file_name}, not run.h5 beside it")
        return None
    if path not in h5 or not isinstance(h5[path], h5py.Dataset):
        fail(f"{where}: run.h5 has no dataset {path}")
        return None
    ds = h5[path]
    if ds.shape != shape:
        fail(f"{where}: {path} has shape {ds.shape}, Dimensions say {shape}")
    if xdmf_type(ds.dtype) != declared:
        fail(f"{where}: {path} is {ds.dtype}, declared {declared}")
    match = re.fullmatch(r"(/frames/\d+)/.*", path)
    if not match:
        fail(f"{where}: {path} is not in a frame")
        return None
    return match.group(1)


def check_particles(grid, h5, frame, particles, where):
    topology, geometry = grid.find("Topology"), grid.find("Geometry")
    if geometry.get("GeometryType") != "XYZ":
        fail(f"{where}: GeometryType {geometry.get('GeometryType')}")
    rows = h5[frame + "/particles/position"].shape[0]
    points = dims(geometry.find("DataItem"))[0]
    elements = int(topology.get("NumberOfElements"))
    if not points == elements == rows == particles:
        fail(f"{where}: {points} points, {elements} vertices, {rows} rows, summary {particles}")
    for attribute in grid.findall("Attribute"):
        if attribute.get("Center") != "Node" or dims(attribute.find("DataItem"))[0] != rows:
            fail(f"{where}: attribute {attribute.get('Name')} is not one value per particle")
    names = {a.get("Name"): a.get("AttributeType") for a in grid.findall("Attribute")}
    if names != {"velocity": "Vector", "radius": "Scalar"}:
        fail(f"{where}: attributes {names}")


def check_gas(grid, cells, summary, where):
    topology, geometry = grid.find("Topology"), grid.find("Geometry")
    nx, ny, nz = cells
    if dims(topology) != (nz + 1, ny + 1, nx + 1):
        fail(f"{where}: corners {dims(topology)} for cells {cells}")
    values = {i.get("Name"): [float(v) for v in i.text.split()] for i in geometry.findall("DataItem")}
    lo, hi = summary["grid"]["lo"], summary["grid"]["hi"]
    # z, y, x: the slowest axis first.
    if not np.allclose(values["Origin"], lo[::-1], rtol=0, atol=1e-12):
        fail(f"{where}: Origin {values['Origin']}, box lo {lo}")
    spacing = [(h - l) / n for l, h, n in zip(lo, hi, cells)]
    if not np.allclose(values["Spacing"], spacing[::-1], rtol=1e-12, atol=0):
        fail(f"{where}: DxDyDz {values['Spacing']}, cells {spacing}")
    expected = {"porosity": "Scalar", "pressure": "Scalar", "gas_velocity": "Vector"}
    names = {a.get("Name"): a.get("AttributeType") for a in grid.findall("Attribute")}
    if names != expected:
        fail(f"{where}: attributes {names}")
    for attribute in grid.findall("Attribute"):
        if attribute.get("Center") != "Cell" or dims(attribute.find("DataItem"))[:3] != (nz, ny, nx):
            fail(f"{where}: {attribute.get('Name')} is not one value per cell")


def main(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    root = ET.parse(os.path.join(run_dir, "run.xdmf")).getroot()
    h5 = h5py.File(os.path.join(run_dir, "run.h5"), "r")
    frames = sorted(h5["frames"], key=int)
    temporal = root.find("Domain/Grid")
    if (temporal.get("GridType"), temporal.get("CollectionType")) != ("Collection", "Temporal"):
        fail("the top grid is not a temporal collection")
    steps = temporal.findall("Grid")
    if len(steps) != len(frames):
        fail(f"{len(steps)} time steps, {len(frames)} frames in run.h5")
    cells = summary["grid"]["cells"] if "grid" in summary else None
    named = []
    for step in steps:
        where = step.get("Name")
        if (step.get("GridType"), step.get("CollectionType")) != ("Collection", "Spatial"):
            fail(f"{where}: not a spatial collection")
        groups = {check_item(i, run_dir, h5, where) for i in step.iter("DataItem")} - {None}
        if len(groups) != 1:
            fail(f"{where}: data from frames {sorted(groups)}")
            continue
        frame = groups.pop()
        named.append(frame)
        time = float(step.find("Time").get("Value"))
        if time != h5[frame].attrs["time"]:
            fail(f"{where}: Time {time!r}, {frame} time {h5[frame].attrs['time']!r}")
        blocks = {g.find("Topology").get("TopologyType"): g for g in step.findall("Grid")}
        if set(blocks) != ({"Polyvertex", "3DCoRectMesh"} if cells else {"Polyvertex"}):
            fail(f"{where}: blocks {sorted(blocks)}")
            continue
        check_particles(blocks["Polyvertex"], h5, frame, summary["particles"], where)
        if cells:
            check_gas(blocks["3DCoRectMesh"], cells, summary, where)
    if named != [f"/frames/{n}" for n in frames]:
        fail(f"the steps name {named}, run.h5 holds frames {frames}")
    if os.path.exists(os.path.join(run_dir, "run.xdmf.tmp")):
        fail("run.xdmf.tmp left behind")
    for message in errors:
        print("check_xdmf:", message)
    if errors:
        return 1
    print(f"check_xdmf: {len(steps)} time steps, {summary['particles']} particles"
          + (f", cells {cells}" if cells else "") + ": run.xdmf matches run.h5")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
