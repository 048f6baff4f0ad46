"""Runs of scripts/run as the sweep and the study use them: a scene checked with its
overrides (`coupler --check`), and a run directory that holds a finished run of that scene.

A run is kept when its summary.json says "ok" for the same scene hash (the scene text
after every override); the hash does not cover the contents of a particle file the scene
reads."""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
RUN = os.path.join(HERE, "run")


def coupler():
    return os.path.join(os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")), "coupler", "coupler")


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


def finished(run_dir, scene_hash):
    """The summary of a finished ("ok") run of the scene with this hash in run_dir, else None."""
    s = summary(run_dir)
    return s if s and s.get("status") == "ok" and s.get("scene_hash") == scene_hash else None


def start_args(run_dir, scene_hash):
    """How scripts/run takes up run_dir for the scene with this hash, which has not finished
    there: ["--resume", run_dir] when it holds a checkpoint of a run of the same scene that was
    interrupted or killed (its summary says "interrupted" or still "running"), so that the
    run goes on from it; else ["--overwrite"] (replacing whatever run is there)."""
    s = summary(run_dir)
    if (s and s.get("scene_hash") == scene_hash and s.get("status") in ("interrupted", "running")
            and os.path.exists(os.path.join(run_dir, "checkpoint.h5"))):
        return ["--resume", run_dir]
    return ["--overwrite"]
