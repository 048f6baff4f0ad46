#!/usr/bin/python3
"""The study's metrics on synthetic data with known answers (scripts/study_metrics.py)."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import study_metrics as m  # noqa: E402


class LiftOff(unittest.TestCase):
    def test_the_ergun_form_of_the_fixed_branch_is_solved_for_the_weight(self):
        # A fixed branch of exactly g = 300 v + 2800 v^2 (the 6 mm bed's shape), then
        # fluidised points above the weight and at 0.9 of it: the root of
        # 300 v + 2800 v^2 = 5800, computed here by the quadratic formula.
        curve = lambda v: 300 * v + 2800 * v * v  # noqa: E731
        root = (-300 + math.sqrt(300 ** 2 + 4 * 2800 * 5800)) / (2 * 2800)
        v = [0.4, 0.8, 1.2, 1.6, 1.8]
        for tail in ([7000.0, 6500.0], [0.9 * 5800, 0.9 * 5800]):
            g = [curve(x) for x in v[:3]] + tail
            got, how = m.lift_off_velocity(v, g, 5800.0, [True, True, True, False, False])
            self.assertEqual(how, "fit")
            self.assertAlmostEqual(got, root, places=9)
        # The order of the points does not matter.
        g = [curve(x) for x in v[:3]] + [7000.0, 6500.0]
        self.assertAlmostEqual(m.lift_off_velocity(v[::-1], g[::-1], 5800.0, [False, False, True, True, True])[0],
                               root, places=9)

    def test_the_answer_lies_between_the_last_fixed_and_the_next_velocity(self):
        v, g = [0.4, 0.8, 1.2, 1.3], [400.0, 800.0, 1200.0, 5000.0]
        self.assertAlmostEqual(m.lift_off_velocity(v, g, 5800.0, [True, True, True, False])[0], 1.3, places=12)

    def test_one_fixed_point_and_one_above_the_weight_are_interpolated(self):
        # The line between (1.2, 1200) and (1.6, 1600) meets 1300 at 1.3.
        got, how = m.lift_off_velocity([1.2, 1.6], [1200.0, 1600.0], 1300.0, [True, False])
        self.assertEqual(how, "crossing")
        self.assertAlmostEqual(got, 1.3, places=12)

    def test_a_curve_that_does_not_bracket_lift_off_has_no_answer(self):
        self.assertEqual(m.lift_off_velocity([0.4, 0.8], [400.0, 800.0], 1000.0, [True, True]), (None, ""))
        self.assertEqual(m.lift_off_velocity([1.2, 1.6], [1200.0, 1600.0], 1000.0, [False, False]), (None, ""))
        self.assertEqual(m.lift_off_velocity([0.4, 1.6], [400.0, 900.0], 1000.0, [True, False]), (None, ""))

    def test_the_ergun_intersection_solves_the_ergun_equation(self):
        # At the velocity found, Ergun (written out here) equals the weight to 1e-9.
        d, eps, rho, eta = 0.006, 0.41, 1.2, 1.8e-5
        weight = (1 - eps) * (1000 - rho) * 9.81
        v = m.ergun_lift_off(d, eps, rho, eta, weight)
        ergun = (rho * v * v / d) * ((1 - eps) / eps ** 3) * (150 * eta * (1 - eps) / (rho * v * d) + 1.75)
        self.assertAlmostEqual(ergun / weight, 1.0, places=9)
        self.assertTrue(1.0 < v < 2.0, v)  # the 6 mm bed lifts off near 1.4 m/s (docs/RESULTS.md)


class Frequency(unittest.TestCase):
    def test_a_sine_on_a_mean_gives_its_frequency(self):
        # 4 Hz sampled at 1 kHz over 1 s: an exact bin, the mean (5000) removed.
        t = [i * 1e-3 for i in range(1000)]
        x = [5000 + 300 * math.sin(2 * math.pi * 4 * s) for s in t]
        self.assertAlmostEqual(m.dominant_frequency(t, x), 4.0, delta=1.0)

    def test_the_largest_of_two_tones_wins_and_noise_free_constants_have_none(self):
        t = [i * 2e-3 for i in range(500)]
        x = [100 * math.sin(2 * math.pi * 3 * s) + 250 * math.sin(2 * math.pi * 11 * s) for s in t]
        self.assertAlmostEqual(m.dominant_frequency(t, x), 11.0, delta=1.0)
        self.assertIsNone(m.dominant_frequency(t, [7.0] * len(t)))
        self.assertIsNone(m.dominant_frequency(t[:5], x[:5]))


class WindowAndPareto(unittest.TestCase):
    def test_the_window_keeps_the_samples_from_its_start(self):
        t = [0.0, 0.5, 1.0, 1.5, 2.0]
        self.assertEqual(m.window(t, [1, 2, 3, 4, 5], 1.0), [3, 4, 5])
        self.assertAlmostEqual(m.mean(m.window(t, [1, 2, 3, 4, 5], 1.0)), 4.0)

    def test_the_pareto_front_drops_points_beaten_on_error_and_time(self):
        pts = [(0.0, 100.0), (1.0, 10.0), (2.0, 20.0), (3.0, 5.0), (0.5, 200.0)]
        self.assertEqual(m.pareto_front(pts), [(0.0, 100.0), (1.0, 10.0), (3.0, 5.0)])

    def test_relative_needs_both_numbers(self):
        self.assertAlmostEqual(m.relative(102.0, 100.0), 0.02)
        self.assertIsNone(m.relative(None, 100.0))
        self.assertIsNone(m.relative(1.0, 0.0))


if __name__ == "__main__":
    unittest.main()
