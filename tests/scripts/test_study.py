#!/usr/bin/python3
"""scripts/study through the real processes on a tiny bed (tests/process/tiny_bed.yaml):
study file errors exit 2 naming the entry before anything runs; a study stopped by Ctrl-C
keeps its finished points and goes on without rerunning them; study.csv holds the runs'
own summary.json numbers, and every plot is written; another output directory takes every
point from the records the first kept, and tabulates the same; a point stopped and resumed
costs its processes together. BUILD_DIR names the build."""
import csv
import json
import os
import signal
import subprocess
import tempfile
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
STUDY = os.path.join(ROOT, "scripts", "study")
BED = os.path.join(ROOT, "tests", "process", "tiny_bed.yaml")

TINY = f"""
name: tiny
velocities: [0.5, 3.0]
set: {{run.duration: 0.04, dem.threads: 1, fluid.threads: 1}}
beds:
  - name: b6
    scene: {BED}
    reference: {BED}
variants:
  - name: coarse
    set: {{particles.fill.fine_diameter: 0.003}}
"""


def write(directory, text):
    path = os.path.join(directory, "study.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


class BadStudies(unittest.TestCase):
    def refused(self, text, *expected):
        with tempfile.TemporaryDirectory() as d:
            p = subprocess.run([STUDY, write(d, text), "--out", os.path.join(d, "out")], capture_output=True,
                               text=True, timeout=120)
            self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
            for e in expected:
                self.assertIn(e, p.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "out", "b6")), "a point ran before the check")

    def test_an_unknown_key_names_its_entry(self):
        self.refused(TINY + "  - name: typo\n    sett: {coupling.interval: 2.0e-3}\n",
                     "variants[1] (typo)", "unknown key 'sett'")

    def test_a_bad_override_names_the_entry_and_the_scene_key(self):
        self.refused(TINY + "  - name: negative\n    set: {coupling.interval: -1.0}\n",
                     "variants[1] (negative)", "coupling.interval")

    def test_a_grid_that_is_not_lists_of_values_is_refused(self):
        self.refused(TINY + "grid: {coupling.interval: 2.0e-3}\n", "'grid' must map scene keys")

    def test_a_grid_adds_a_variant_per_combination(self):
        # 2 x 2 values: 4 variants, each at 2 velocities, beside the reference and 'coarse'.
        text = TINY + "grid: {coupling.interval: [1.0e-3, 2.0e-3], dem.time_step_fraction: [0.05, 0.1]}\n"
        with tempfile.TemporaryDirectory() as d:
            p = subprocess.run([STUDY, write(d, text), "--out", os.path.join(d, "out"), "--report", "--no-plots"],
                               capture_output=True, text=True, timeout=120)
            self.assertIn("study tiny: 12 points", p.stdout)
            self.assertIn("| b6 | interval=0.002,time_step_fraction=0.1 | 0.5 | not run |", p.stdout)

    def test_an_unknown_bed_is_named(self):
        self.refused(TINY + "  - name: elsewhere\n    beds: [b7]\n", "variants[1] (elsewhere)", "unknown bed 'b7'")


class RefusedPoints(unittest.TestCase):
    def test_a_point_the_dem_refuses_is_reported_with_its_message_and_kept(self):
        # A DEM step of 0.2 contact times exceeds the DEM's stable bound for a packing: the
        # DEM service refuses it at the handshake (bad_input, naming the key and the largest
        # value it allows). The study exits 1, lists the point with that message, and does
        # not run it again for the same scene.
        text = TINY.replace("velocities: [0.5, 3.0]", "velocities: [0.5]") + (
            "  - name: too_long\n    set: {dem.time_step_fraction: 0.2}\n")
        with tempfile.TemporaryDirectory() as d:
            path, out = write(d, text), os.path.join(d, "out")
            first = subprocess.run([STUDY, path, "--out", out, "--no-plots"], capture_output=True, text=True,
                                   timeout=300)
            self.assertEqual(first.returncode, 1, first.stdout + first.stderr)
            with open(os.path.join(out, "study.md")) as f:
                md = f.read()
            self.assertIn("b6 / too_long / v0 = 0.5 m/s: bad_input: dem.time_step_fraction", md)
            again = subprocess.run([STUDY, path, "--out", out, "--no-plots"], capture_output=True, text=True,
                                   timeout=300)
            self.assertEqual(again.returncode, 1, again.stdout + again.stderr)
            self.assertIn("b6 / too_long / v0 = 0.5 m/s: kept", again.stdout)
            self.assertIn("study tiny: 3 points, 3 finished before", again.stdout)


class TinyStudy(unittest.TestCase):
    def test_it_stops_on_ctrl_c_goes_on_tabulates_the_runs_and_keeps_their_records(self):
        with tempfile.TemporaryDirectory() as d:
            records = os.path.join(d, "records")
            path, out = write(d, TINY + f"records: {records}\n"), os.path.join(d, "out")
            # Ctrl-C once the first point has finished: the finished one is kept.
            proc = subprocess.Popen([STUDY, path, "--out", out, "--no-plots"], stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, text=True)
            lines = []
            for line in proc.stdout:
                lines.append(line)
                if ": done in " in line:
                    proc.send_signal(signal.SIGINT)
                    break
            rest, _ = proc.communicate(timeout=60)
            self.assertEqual(proc.returncode, 130, "".join(lines) + rest)
            first = lines[-1].split(":")[0].lstrip("= ").strip()  # "b6 / reference / v0 = 0.5 m/s"
            summaries = []
            for root, _, files in os.walk(out):
                if "summary.json" in files:
                    with open(os.path.join(root, "summary.json")) as f:
                        summaries.append((root, json.load(f)["status"]))
            kept = [r for r, s in summaries if s == "ok"]
            self.assertGreaterEqual(len(kept), 1, summaries)
            mtimes = {r: os.stat(os.path.join(r, "summary.json")).st_mtime_ns for r in kept}

            p = subprocess.run([STUDY, path, "--out", out, "--jobs", "2"], capture_output=True, text=True,
                               timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            self.assertIn(f"== {first}: kept", p.stdout)
            for r, t in mtimes.items():
                self.assertEqual(os.stat(os.path.join(r, "summary.json")).st_mtime_ns, t, r)

            with open(os.path.join(out, "study.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), 4)
            for r in rows:
                self.assertEqual(r["status"], "ok", r)
                with open(os.path.join(r["run"], "summary.json")) as f:
                    s = json.load(f)
                for key in ("dpdy_mean", "dpdy_std", "wall_seconds", "sim_seconds", "bed_porosity"):
                    self.assertEqual(float(r[key]), s[key], key)
                if "resumed_from_time" in s:  # the point Ctrl-C stopped, if it had a checkpoint by then
                    self.assertGreater(s["wall_seconds_before"], 0.0)
                    with open(os.path.join(r["run"], "study_point.json")) as f:
                        cost = json.load(f)
                    self.assertEqual(len(cost["segments"]), 2, cost)
                    self.assertAlmostEqual(float(r["cpu_seconds"]), sum(x["cpu_seconds"] for x in cost["segments"]))
                self.assertEqual(float(r["velocity"]), s["inflow_velocity"])
                # s = d_c / d_f: 1 resolved, 2 for 6 mm grains standing for 3 mm.
                self.assertAlmostEqual(float(r["s_ratio"]), 1.0 if r["config"] == "reference" else 2.0, places=9)
                if r["config"] == "coarse":
                    ref = next(q for q in rows if q["config"] == "reference" and q["velocity"] == r["velocity"])
                    self.assertAlmostEqual(float(r["dev_ref"]),
                                           (s["dpdy_mean"] - float(ref["dpdy_mean"])) / float(ref["dpdy_mean"]))
            with open(os.path.join(out, "study.md")) as f:
                self.assertIn("Cheapest on bed b6: within 2% below lift-off:", f.read())
            for name in ("study.md", "bed_b6.png", "cross_section_b6.png", "time_vs_error.png", "speedup_vs_s.png"):
                self.assertGreater(os.path.getsize(os.path.join(out, name)), 1000, name)

            # Another output directory (another machine, a fresh checkout): every point comes
            # from its record, nothing runs, and the table is the same but for where it came from.
            other = os.path.join(d, "other")
            p = subprocess.run([STUDY, path, "--out", other, "--no-plots"], capture_output=True, text=True,
                               timeout=120)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            self.assertEqual(p.stdout.count(": kept the record "), 4, p.stdout)
            self.assertEqual(sorted(os.listdir(other)), ["study.csv", "study.md"])
            with open(os.path.join(other, "study.csv")) as f:
                again = list(csv.DictReader(f))
            self.assertEqual(len(again), 4)
            for a, b in zip(rows, again):
                self.assertTrue(b["run"].startswith(records), b["run"])
                self.assertLess(os.path.getsize(b["run"]), 100_000, b["run"])
                self.assertEqual({k: v for k, v in a.items() if k != "run"}, {k: v for k, v in b.items() if k != "run"})


def load_study():
    """scripts/study as a module (it has no .py suffix)."""
    import importlib.machinery
    import importlib.util
    import sys
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    loader = importlib.machinery.SourceFileLoader("study_script", STUDY)
    spec = importlib.util.spec_from_loader("study_script", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


class VelocityOverrides(unittest.TestCase):
    """A velocity given as {velocity: V, set: {...}} sets its own points alone, under the
    variant's own overrides, so that a knob of the interval still wins at that velocity."""

    def setUp(self):
        self.study = load_study()

    def points(self, text):
        with tempfile.TemporaryDirectory() as d:
            _, points = self.study.load(write(d, text), {})
            return {(p["config"], p["velocity"]): p["sets"] for p in points}

    def test_the_overrides_reach_that_velocity_only(self):
        text = TINY.replace("velocities: [0.5, 3.0]",
                            "velocities: [0.5, {velocity: 3.0, set: {coupling.interval: auto}}]")
        text += "  - name: coupling_2ms\n    set: {coupling.interval: 2.0e-3}\n"
        sets = self.points(text)
        self.assertEqual(len(sets), 6)
        self.assertNotIn("coupling.interval", sets[("reference", 0.5)])
        self.assertEqual(sets[("reference", 3.0)]["coupling.interval"], "auto")
        self.assertEqual(sets[("coarse", 3.0)]["coupling.interval"], "auto")
        self.assertEqual(sets[("coupling_2ms", 3.0)]["coupling.interval"], "0.002")
        self.assertEqual(sets[("coarse", 3.0)]["gas.inflow_velocity"], "3.0")

    def test_a_bad_velocity_entry_is_named(self):
        for entry, message in (("{velocity: fast}", "velocities[1]: a velocity must be a number"),
                               ("{velocity: 3.0, sett: {}}", "unknown key 'sett'"),
                               ("0.5", "gives a velocity twice")):
            text = TINY.replace("velocities: [0.5, 3.0]", f"velocities: [0.5, {entry}]")
            with self.assertRaises(self.study.StudyError) as e:
                self.points(text)
            self.assertIn(message, str(e.exception))


class RunOrder(unittest.TestCase):
    def test_the_cheapest_points_run_first_in_the_files_order_among_equals(self):
        study = load_study()
        def point(name, particles, duration, dt):
            return {"name": name, "check": {"particles": str(particles), "run_duration": str(duration),
                                            "dem_time_step_estimate": str(dt)}}
        pending = [point("resolved 2 mm", 291914, 2.0, 1.0e-5), point("coarse a", 10374, 2.0, 4.0e-5),
                   point("no step", 10, 1.0, 0), point("resolved 4 mm", 35640, 2.0, 2.0e-5),
                   point("coarse b", 10374, 2.0, 4.0e-5), point("short", 10374, 0.5, 4.0e-5)]
        self.assertEqual([p["name"] for p in study.run_order(pending)],
                         ["short", "coarse a", "coarse b", "resolved 4 mm", "resolved 2 mm", "no step"])


class Only(unittest.TestCase):
    def test_only_keeps_the_named_beds_and_configurations_and_refuses_a_name_that_matches_nothing(self):
        study = load_study()
        points = [{"bed": b, "config": c} for b in ("4mm", "3mm") for c in ("reference", "constant_k")]
        self.assertEqual(study.selected(points, []), points)
        self.assertEqual([(p["bed"], p["config"]) for p in study.selected(points, ["4mm", "3mm/reference"])],
                         [("4mm", "reference"), ("4mm", "constant_k"), ("3mm", "reference")])
        for bad in ("2mm", "3mm/kappa_k"):
            with self.assertRaises(study.StudyError) as e:
                study.selected(points, [bad])
            self.assertIn(f"--only {bad}", str(e.exception))


class NoReferenceYet(unittest.TestCase):
    def test_a_bed_whose_reference_has_no_point_yet_splits_at_the_theorys_lift_off(self):
        # 3 mm grains at porosity 0.39 in air, 6,000 Pa/m of bed weight: Ergun reaches the
        # weight at about 0.8 m/s, so 0.2 and 0.4 m/s are fixed beds, measured within 1% of Ergun.
        study = load_study()
        from report import ergun
        gas = {"density": 1.2, "viscosity": 1.8e-5}
        rows = [{"bed": "b", "config": "reference", "velocity": v, "status": "not run"} for v in (0.2, 0.4)]
        for v in (0.2, 0.4):
            e = ergun(v, 0.003, 0.39, gas["density"], gas["viscosity"])
            rows.append({"bed": "b", "config": "coarse", "velocity": v, "status": "ok", "dpdy_mean": 1.01 * e,
                         "dpdy_std": 0.001 * e, "weight": 6000.0, "fine_diameter": 0.003,
                         "initial_bed_porosity": 0.39, "gas": gas, "dev_ergun": 0.01, "wall_seconds": 1.0,
                         "cpu_seconds": 1.0, "s_ratio": 2.0})
        line = next(e for e in study.summaries(rows) if e["config"] == "coarse")
        v_theory = study.m.ergun_lift_off(0.003, 0.39, gas["density"], gas["viscosity"], 6000.0)
        self.assertGreater(v_theory, 0.5)
        self.assertAlmostEqual(line["lift_off_theory"], v_theory)
        self.assertAlmostEqual(line["fixed_dev_ergun"], 0.01)


class Usage:
    def __init__(self, user, system):
        self.ru_utime, self.ru_stime = user, system


class Costs(unittest.TestCase):
    """A point's cost over the processes that ran it: the study's segments (study_point.json)
    and the coupler's wall time of a resumed run."""

    def setUp(self):
        self.study = load_study()
        self.dir = tempfile.TemporaryDirectory()
        self.point = {"dir": self.dir.name}

    def tearDown(self):
        self.dir.cleanup()

    def summary(self, **fields):
        with open(os.path.join(self.dir.name, "summary.json"), "w") as f:
            json.dump(fields, f)

    def test_a_point_stopped_and_resumed_costs_both_processes(self):
        self.summary(status="interrupted", sim_seconds=0.02, checkpoint={"time": 0.02})
        first = self.study.record_segment(self.point, Usage(3.0, 0.5), 4.0, 130)
        self.assertEqual(first["cpu_seconds"], 3.5)
        # The next launch resumes it: the segments recorded are taken up again.
        self.point = {"dir": self.dir.name, "segments": self.study.point_segments(self.dir.name)}
        self.summary(status="ok", sim_seconds=0.04, resumed_from_time=0.02, wall_seconds_before=3.9)
        cost = self.study.record_segment(self.point, Usage(2.0, 0.25), 2.5, 0)
        self.assertEqual(cost["cpu_seconds"], 3.5 + 2.25)
        self.assertEqual(cost["wall_seconds"], 4.0 + 2.5)
        self.assertEqual(len(cost["segments"]), 2)

    def test_a_resumed_point_whose_first_process_was_not_recorded_has_no_cpu_time(self):
        # Killed without the study's record (a crash): the resumed process alone is known.
        self.summary(status="ok", sim_seconds=0.04, resumed_from_time=0.02, wall_seconds_before=3.9)
        self.assertIsNone(self.study.record_segment(self.point, Usage(2.0, 0.25), 2.5, 0)["cpu_seconds"])
        # Recorded, but resumed from a later checkpoint than the record's.
        self.summary(status="interrupted", sim_seconds=0.01, checkpoint={"time": 0.01})
        self.point = {"dir": self.dir.name}
        self.study.record_segment(self.point, Usage(1.0, 0.0), 1.0, 130)
        self.summary(status="ok", sim_seconds=0.04, resumed_from_time=0.02, wall_seconds_before=3.9)
        self.assertIsNone(self.study.record_segment(self.point, Usage(2.0, 0.0), 2.5, 0)["cpu_seconds"])

    def test_a_run_resumed_by_an_older_coupler_is_not_costed(self):
        self.assertTrue(self.study.costed({"status": "ok", "wall_seconds": 5.0}))
        self.assertTrue(self.study.costed({"resumed_from_time": 0.02, "wall_seconds_before": 3.9}))
        self.assertFalse(self.study.costed({"resumed_from_time": 0.02, "wall_seconds_before": None}))
        self.assertFalse(self.study.costed({"resumed_from_time": 0.02}))
        # Such a point, not yet run again, is tabulated as not run (its old summary not read).
        self.summary(status="ok", sim_seconds=0.04, resumed_from_time=0.02)
        self.assertEqual(self.study.failure(self.dir.name)["status"], "not run")


if __name__ == "__main__":
    unittest.main()
