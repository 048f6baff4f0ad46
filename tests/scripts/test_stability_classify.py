#!/usr/bin/python3
"""bench/stability/classify.py on synthetic runs with known classes: each of refused,
stopped, crashed, accurate, inaccurate, and each silent failure its checks name; the knobs
of a map from a grid or from variant names, and a whole study classified and drawn with the
velocity as an axis."""
import csv
import json
import os
import sys
import tempfile
import unittest

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench", "stability"))
import classify as c  # noqa: E402

GRID = {"lo": [0.0, 0.0, 0.0], "hi": [0.1, 0.3, 0.1]}
OK = {"status": "ok", "dpdy_mean": 1000.0, "grid": GRID, "pressure_solve": {"max_final_residual": 1e-9},
      "coupling": {"worst_momentum_residual": 1e-12, "worst_solid_volume_residual": 1e-12}}


def run_dir(d, overlap=0.004, gradient=1000.0, position=(0.05, 0.1, 0.05), count=1):
    """A run.h5 with two series rows and one frame of `count` particles at `position`."""
    with h5py.File(os.path.join(d, "run.h5"), "w") as h:
        h["series/max_overlap_ratio"] = np.array([0.003, overlap])
        h["series/bed_pressure_gradient"] = np.array([gradient, gradient])
        h["frames/0/particles/position"] = np.array([position] * count)
    return d


class Classes(unittest.TestCase):
    ref = {"dpdy_mean": "1000.0", "dpdy_sem": "0.1"}

    def test_refused_stopped_and_crashed_keep_their_messages(self):
        self.assertEqual(c.classify({}, {"status": "bad_input", "error": "k: too big"}, None, ""),
                         ("refused", "k: too big"))
        self.assertEqual(c.classify({}, {"status": "failed", "error": "CFL"}, None, ""), ("stopped", "CFL"))
        self.assertEqual(c.classify({}, None, None, "")[0], "crashed")

    def test_two_percent_of_the_reference_divides_accurate_from_inaccurate(self):
        self.assertEqual(c.classify({"dpdy_mean": "1019.0", "dpdy_sem": "0.1"}, OK, self.ref, "")[0], "accurate")
        self.assertEqual(c.classify({"dpdy_mean": "1021.0", "dpdy_sem": "0.1"}, OK, self.ref, "")[0], "inaccurate")
        # A fluidised mean known to +-30 (each): within twice the combined error, 85, counts.
        noisy = {"dpdy_mean": "1000.0", "dpdy_sem": "30"}
        self.assertEqual(c.classify({"dpdy_mean": "1080.0", "dpdy_sem": "30"}, OK, noisy, "")[0], "accurate")
        self.assertEqual(c.classify({"dpdy_mean": "1090.0", "dpdy_sem": "30"}, OK, noisy, "")[0], "inaccurate")

    def test_a_silent_reason_makes_an_ok_run_silent(self):
        self.assertEqual(c.classify({"dpdy_mean": "1000.0"}, OK, self.ref, "overlap 0.06"), ("silent", "overlap 0.06"))


class SilentChecks(unittest.TestCase):
    def test_a_sound_run_has_no_reason(self):
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(c.silent_reason(OK, run_dir(d)), "")

    def test_each_check_names_what_it_found(self):
        with tempfile.TemporaryDirectory() as d:
            self.assertIn("overlap 0.06", c.silent_reason(OK, run_dir(d, overlap=0.06)))
        with tempfile.TemporaryDirectory() as d:
            self.assertIn("non-finite values in series bed_pressure_gradient",
                          c.silent_reason(OK, run_dir(d, gradient=float("nan"))))
        with tempfile.TemporaryDirectory() as d:
            self.assertIn("particle 0 outside the box along y", c.silent_reason(OK, run_dir(d, position=(0.05, 0.31, 0.05))))
        with tempfile.TemporaryDirectory() as d:
            unconverged = {**OK, "pressure_solve": {"max_final_residual": 1e-3}}
            self.assertIn("pressure residual", c.silent_reason(unconverged, run_dir(d)))
        with tempfile.TemporaryDirectory() as d:
            leaky = {**OK, "coupling": {"worst_momentum_residual": 1e-3, "worst_solid_volume_residual": 0.0}}
            self.assertIn("worst_momentum_residual", c.silent_reason(leaky, run_dir(d)))
        with tempfile.TemporaryDirectory() as d:
            self.assertIn("1 of 3 particles lost", c.silent_reason({**OK, "particles": 3}, run_dir(d, count=2)))
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(c.silent_reason({**OK, "particles": 3}, run_dir(d, count=3)), "")
        # The floor on 2% of 1000 cells per step over 10 steps is silent; on 0.5% it is not.
        floored = {**OK, "grid": {**GRID, "cells": [10, 10, 10]}, "coupling_steps": 10,
                   "coupling": {"porosity_floor_hits": 200, "min_porosity_before_floor": -0.8}}
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(c.silent_reason(floored, run_dir(d)),
                             "porosity floor on 2% of the cells per coupling step (porosity before it down to -0.8)")
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(c.silent_reason({**floored, "coupling": {"porosity_floor_hits": 50}}, run_dir(d)), "")

    def test_notes_name_the_porosity_floor_and_a_large_overlap(self):
        self.assertEqual(c.notes(OK), "")
        floored = {**OK, "max_overlap_ratio": 0.02,
                   "coupling": {"porosity_floor_hits": 12, "min_porosity_before_floor": -0.4}}
        self.assertEqual(c.notes(floored), "porosity floor hit 12 times (porosity before it down to -0.4); "
                                           "overlap 0.02 of a diameter at the end")
        self.assertEqual(c.notes(OK, overlap=0.03), "peak overlap 0.03 of a diameter")
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(c.peak_overlap(run_dir(d, overlap=0.004)), 0.004)


class Knobs(unittest.TestCase):
    rows = [{"config": "reference"}, {"config": "exchange=explicit,interval=0.001"},
            {"config": "exchange=implicit,interval=0.001"}, {"config": "exchange=explicit,interval=0.002"}]

    def test_a_grid_names_the_knobs(self):
        study = {"grid": {"dem.stiffness": ["1.0e3", 1.0e4], "coupling.interval": [1.0e-3]}}
        self.assertEqual(c.knobs(study, self.rows), ["stiffness", "interval"])
        self.assertEqual(c.axis_values(study, self.rows, "stiffness"), ["1.0e3", "10000.0"])

    def test_without_a_grid_the_variant_names_do(self):
        self.assertEqual(c.knobs({}, self.rows), ["exchange", "interval"])
        self.assertEqual(c.axis_values({}, self.rows, "exchange"), ["explicit", "implicit"])
        self.assertEqual(c.axis_values({}, self.rows, "interval"), ["0.001", "0.002"])

    def test_a_value_may_hold_commas(self):
        self.assertEqual(c.config_values("cells=[5, 15, 5],porosity_scheme=centre"),
                         {"cells": "[5, 15, 5]", "porosity_scheme": "centre"})


class Table(unittest.TestCase):
    def test_a_map_as_a_table_with_deviations_and_messages(self):
        grid = {("1", "a"): ("accurate", "+0.50% of the reference"),
                ("2", "a"): ("stopped", "fluid_service (pid 1) failed: fluid step 3: the explicit terms would grow"),
                ("1", "b"): ("refused", "dem.time_step_fraction: too big (refused by dem_service)")}
        self.assertEqual(c.grid_table("t", "x", "y", [["1", "2"], ["a", "b"]], grid).splitlines(),
                         ["t:", "", "| y \\ x | 1 | 2 |", "|---|---|---|",
                          "| a | accurate (+0.50%) | stopped: fluid step 3: the explicit terms would grow |",
                          "| b | refused: dem.time_step_fraction: too big |  |"])


class WholeStudy(unittest.TestCase):
    def test_the_velocity_across_and_a_further_knob_as_panels(self):
        """Three knobs (two grid keys and v0): v0 across, stiffness down, one map per friction."""
        import yaml
        with tempfile.TemporaryDirectory() as d:
            study = {"name": "t", "grid": {"dem.stiffness": [1.0e4, 1.0e5], "dem.friction": [0.1, 0.5]}}
            with open(os.path.join(d, "t.yaml"), "w") as f:
                yaml.safe_dump(study, f, sort_keys=False)
            rows = []
            configs = ["reference"] + [f"stiffness={k},friction={m}" for k in ("10000.0", "100000.0") for m in ("0.1", "0.5")]
            for config in configs:
                for v in ("1.0", "2.0"):
                    r = os.path.join(d, config, v)
                    os.makedirs(r)
                    run_dir(r)
                    g = 1000.0 if config != "stiffness=100000.0,friction=0.5" else 1100.0
                    with open(os.path.join(r, "summary.json"), "w") as f:
                        json.dump({**OK, "dpdy_mean": g}, f)
                    rows.append({"bed": "b", "config": config, "velocity": v, "status": "ok", "dpdy_mean": g,
                                 "dpdy_sem": 0.0, "run": r})
            with open(os.path.join(d, "study.csv"), "w") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)
            self.assertEqual(c.main([os.path.join(d, "t.yaml"), d, "--across", "v0", "--down", "stiffness"]), 0)
            self.assertEqual(sorted(p for p in os.listdir(d) if p.endswith(".png")),
                             ["map_b_friction=0.1.png", "map_b_friction=0.5.png"])
            with open(os.path.join(d, "stability.md")) as f:
                text = f.read()
            self.assertIn("accurate 8, inaccurate 2", text)
            self.assertIn("| b | 2.0 | 100000.0 | 0.5 | inaccurate | +10.00% of the reference |  |", text)


if __name__ == "__main__":
    unittest.main()
