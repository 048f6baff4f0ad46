#!/usr/bin/python3
"""bench/stability/classify.py on synthetic runs with known classes: each of refused,
stopped, crashed, accurate, inaccurate, and each silent failure its checks name."""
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


def run_dir(d, overlap=0.004, gradient=1000.0, position=(0.05, 0.1, 0.05)):
    """A run.h5 with two series rows and one frame of one particle."""
    with h5py.File(os.path.join(d, "run.h5"), "w") as h:
        h["series/max_overlap_ratio"] = np.array([0.003, overlap])
        h["series/bed_pressure_gradient"] = np.array([gradient, gradient])
        h["frames/0/particles/position"] = np.array([position])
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


if __name__ == "__main__":
    unittest.main()
