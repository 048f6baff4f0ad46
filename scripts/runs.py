"""Runs of scripts/run as the sweep and the study use them: a scene checked with its
overrides (`coupler --check`), and a run directory that holds a finished run of that scene.

A run is kept when its summary.json says "ok" for the same result hash: the hash of the scene
text after every override, less the keys that cannot change its results (thread counts,
timeouts, the checkpoint interval, run.skip.quiet_steps: `coupler --check` prints it), so
that a run made with other thread counts is kept too. A summary written before result
hashes is matched by its scene hash (same_scene). Neither hash covers the contents of a particle file the scene reads."""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
RUN = os.path.join(HERE, "run")


def build_dir():
    """The build the runs use: BUILD_DIR, else build/ of the tree."""
    return os.environ.get("BUILD_DIR", os.path.join(ROOT, "build"))


def coupler():
    return os.path.join(build_dir(), "coupler", "coupler")


def check(scene, sets):
    """`coupler SCENE --check` with the overrides `sets` (["--set", "k=v", ...]): the fields it
    prints (name, scene_hash, services, ...), or None with its message when the scene is bad."""
    p = subprocess.run([coupler(), scene, "--check", "--guards-warn"] + sets, capture_output=True, text=True)
    if p.returncode != 0:
        return None, (p.stdout + p.stderr).strip()
    return dict(line.split(": ", 1) for line in p.stdout.splitlines() if ": " in line), ""


def check_or_exit(scene, sets):
    """check(), exiting with the coupler's status and message on a bad scene."""
    fields, message = check(scene, sets)
    if fields is None:
        sys.stderr.write(message + "\n")
        sys.exit(2)
    return fields


def summary(run_dir):
    """run_dir's summary.json, or None when it has none (or an unreadable one)."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def same_scene(s, scene):
    """Whether summary `s` is of a run of `scene` (the fields check() printed for it): the
    same result hash. A summary without one (an older build) is matched by its scene hash:
    the same as the scene's, or as the scene's result hash (a scene without the keys the
    result hash leaves out hashes the same both ways)."""
    if "result_hash" in s:
        return s["result_hash"] == scene["result_hash"]
    return s.get("scene_hash") in (scene["scene_hash"], scene["result_hash"])


def finished(run_dir, scene):
    """The summary of a finished ("ok") run of `scene` (check()'s fields) in run_dir, else None."""
    s = summary(run_dir)
    return s if s and s.get("status") == "ok" and same_scene(s, scene) else None


def start_args(run_dir, scene):
    """How scripts/run takes up run_dir for `scene` (check()'s fields), which has not finished
    there: ["--resume", run_dir] when it holds a checkpoint of a run of the same scene that was
    interrupted or killed (its summary says "interrupted" or still "running"), so that the
    run goes on from it; else ["--overwrite"] (replacing whatever run is there)."""
    s = summary(run_dir)
    if (s and same_scene(s, scene) and s.get("status") in ("interrupted", "running")
            and os.path.exists(os.path.join(run_dir, "checkpoint.h5"))):
        return ["--resume", run_dir]
    return ["--overwrite"]
