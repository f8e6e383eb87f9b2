"""Shared helpers: fixture paths, hand-made results files, and the command line."""

import copy
import json
import os
import subprocess
import sys

import pytest

TESTS = os.path.dirname(os.path.abspath(__file__))
ANALYSIS = os.path.dirname(TESTS)
REPO = os.path.dirname(ANALYSIS)
FIXTURES = os.path.join(TESTS, "fixtures")
PAPER_DIR = os.path.join(REPO, "paper_results")
SCRIPT = os.path.join(ANALYSIS, "report.py")
REGIMES_SCRIPT = os.path.join(ANALYSIS, "regimes.py")

sys.path.insert(0, ANALYSIS)

MOTION = [os.path.join(FIXTURES, f"motion-n{n}.jsonl") for n in (12, 16, 20)]
TASK = [os.path.join(FIXTURES, f"task-n{n}.jsonl") for n in (12, 16, 20)]
CLAIM = os.path.join(FIXTURES, "claim-n20.jsonl")
FIVE = os.path.join(FIXTURES, "five-n20.jsonl")  # motion-n20 plus "mine" (MINE): a copy of GREEDY's runs

METHODS = [{"label": "SEARCH", "name": "search", "offline": True},
           {"label": "GREEDY", "name": "greedy", "offline": False},
           {"label": "DISTANCE", "name": "distance", "offline": False},
           {"label": "RANDOM", "name": "random", "offline": False}]


def header(objects=20, motion="rrtconnect", methods=None):
    return {"format": "duet.results/1", "header": {
        "commit": "test", "host": "test", "date": "2022-01-01T00:00:00Z",
        "instances": {"count": 1, "generator": {"count": 1, "objects": objects, "seed": 1}},
        "methods": copy.deepcopy(methods or METHODS),
        "parameters": {"motion": motion, "time_limit_s": 200.0, "max_replans": 20}}}


def run(instance="i0", method="search", objects=20, success=True, makespan=10.0, switches=1, relocated=2,
        **extra):
    """A valid run record; keyword arguments override or add fields."""
    rec = {"instance": instance, "method": method, "objects": objects, "success": success,
           "failure": None if success else "no plan", "relocated": relocated, "switches": switches,
           "switching_rate": switches / (relocated - 1) if relocated >= 2 else None, "replans": 0,
           "tamp_time_s": 0.5, "tamp_time_per_task_s": 0.5 / max(relocated, 1), "sequence": [], "steps": []}
    if success and makespan is not None:
        rec["makespan_s"] = makespan
        rec["makespan_trapezoid_s"] = makespan
    rec.update(extra)
    return rec


def write_jsonl(path, records):
    """records: dicts (dumped as JSON) or str (written as is)."""
    with open(path, "w") as f:
        for r in records:
            f.write((r if isinstance(r, str) else json.dumps(r)) + "\n")
    return str(path)


def read_records(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def cli(args, cwd=None, script=SCRIPT):
    return subprocess.run(["/usr/bin/python3", script] + list(args), cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def duet_binary():
    """The duet tool, for tests that make real files with it: $DUET_BINARY, else build/experiments/duet in
    this checkout, else in the main worktree of this one (git's common folder); None if there is none."""
    candidates = [os.environ.get("DUET_BINARY"), os.path.join(REPO, "build", "experiments", "duet")]
    try:
        common = subprocess.run(["git", "rev-parse", "--path-format=absolute", "--git-common-dir"], cwd=REPO,
                                capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        common = ""
    if common:
        candidates.append(os.path.join(os.path.dirname(common), "build", "experiments", "duet"))
    for path in candidates:
        if path and os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    return None


@pytest.fixture
def dataset_motion():
    from duet_analysis.results import load_results
    return load_results(MOTION)


@pytest.fixture
def paper():
    from duet_analysis.results import load_paper_tables
    return load_paper_tables(PAPER_DIR)
