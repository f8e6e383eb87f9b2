"""The replay checker (analysis/replay.py): its own Panda model against panda.md, its distance
primitives against brute force, the known violations of the old fixtures, one synthetic case per
kind built from a clean real run, and bad input (exit 2, one line, nothing written)."""

import copy
import gzip
import json
import math
import os
import subprocess

import numpy as np
import pytest

from conftest import ANALYSIS, FIXTURES, duet_binary, header, run, write_jsonl
from duet_analysis import panda_model as pm
from duet_analysis.replay import (KINDS, Report, RunChecker, check, load_instances, load_trajectory,
                                  summary_dict)
from duet_analysis.results import InputError, load_results_file

REPLAY = os.path.join(ANALYSIS, "replay.py")
INSTANCES = os.path.join(FIXTURES, "instances-n12-s2022.json")
GREEDY = os.path.join(FIXTURES, "n12-s2022-0001__greedy.json.gz")  # places object 10 upside down in step 6
SEARCH = os.path.join(FIXTURES, "n12-s2022-0023__search.steps0-4.json.gz")  # q7 beyond its limit in step 4

READY = [0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4]


def cli(args, cwd=None):
    return subprocess.run(["/usr/bin/python3", REPLAY] + list(args), cwd=cwd, capture_output=True, text=True,
                          timeout=300)


def read_doc(path):
    with open(path, "rb") as f:
        data = f.read()
    return json.loads(gzip.decompress(data) if path.endswith(".gz") else data)


def instances_doc():
    with open(INSTANCES) as f:
        return json.load(f)


def clean_doc():
    """The first task of the greedy fixture (robot 2 picks object 2, carries it out, places it on slot
    0 and returns): every check holds on it."""
    doc = read_doc(GREEDY)
    doc["steps"] = doc["steps"][:4]
    doc["makespan_s"] = math.fsum(s["duration_s"] for s in doc["steps"])
    return doc


def as_v2(doc):
    """The same run as a duet.trajectory/2 file: scene, objects and target embedded, standby flags."""
    inst = instances_doc()
    v2 = copy.deepcopy(doc)
    v2["format"] = "duet.trajectory/2"
    v2["scene"] = inst["scene"]
    found = next(i for i in inst["instances"] if i["id"] == doc["instance"])
    v2["objects"], v2["target"] = found["objects"], found["target"]
    last = {}
    for step in v2["steps"]:
        for a in step["actions"]:
            if a["action"] == "standby":
                a["carrying"] = last.get(a["robot"]) == "pick"
            last[a["robot"]] = a["action"]
    return v2


def write(tmp_path, doc, name="n12-s2022-0001__greedy.json"):
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return str(p)


def replay(tmp_path, doc, **kw):
    """Violations of one run, in process."""
    path = write(tmp_path, doc)
    sets = [] if doc["format"] == "duet.trajectory/2" else [load_instances(INSTANCES)]
    return check([load_trajectory(path, sets)], **kw)


def kinds(report):
    return sorted({v.kind for v in report.violations})


# --- the model --------------------------------------------------------------------------------


@pytest.mark.parametrize("q,position", [([0.0] * 7, (0.088, 0.0, 0.8226)), (READY, (0.3069, 0.0, 0.4869))])
def test_fk_check_values_of_panda_md(q, position):
    tcp = pm.fk(np.array([q]))[0, pm.TCP]
    assert tcp[:3, 3] == pytest.approx(position, abs=5e-5)
    assert tcp[:3, 2] == pytest.approx((0.0, 0.0, -1.0), abs=1e-12)  # TCP z = −z


def test_base_pose_moves_the_whole_arm():
    base = pm.base_transform((-0.3, -0.35, -0.4), math.pi / 2)
    tcp = pm.fk(np.array([READY]), base)[0, pm.TCP]
    # the robot's x is the world's y: the "ready" TCP 0.3069 m ahead of a base facing +y
    assert tcp[:3, 3] == pytest.approx((-0.3, -0.35 + 0.3069, -0.4 + 0.4869), abs=5e-5)


def test_finger_capsules_lie_inside_the_finger_boxes_within_the_stated_bound():
    half = np.array(pm.FINGER_HALF)
    rng = np.random.default_rng(3)
    fingers = [p for p in pm.PIECES if p.name == "finger"]
    for sign in (1.0, -1.0):
        centre = np.array([0.0, sign * pm.FINGER_Y, pm.TCP_Z])
        caps = [p for p in fingers if p.a[1] * sign > 0]
        assert len(caps) == 2
        # points of the capsules are inside the box
        t = rng.random((2000, 1))
        dirs = rng.normal(size=(2000, 3))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        for c in caps:
            p = np.array(c.a) + t * (np.array(c.b) - np.array(c.a)) + dirs * c.radius * rng.random((2000, 1))
            assert (np.abs(p - centre) <= half + 1e-12).all()
        # every point of the box is within FINGER_UNDERESTIMATE_M of the capsules' union
        box = centre + (rng.random((20000, 3)) * 2 - 1) * half
        corners = centre + np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        box = np.vstack([box, corners])
        gap = np.min([_point_segment(box, np.array(c.a), np.array(c.b)) - c.radius for c in caps], axis=0)
        assert gap.max() <= pm.FINGER_UNDERESTIMATE_M + 1e-12
        assert gap.max() == pytest.approx(pm.FINGER_UNDERESTIMATE_M, abs=1e-9)  # the corners


def _point_segment(p, a, b):
    d = b - a
    t = np.clip(((p - a) @ d) / (d @ d), 0, 1)
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def _segments(rng, n, scale=0.3):
    p0 = rng.normal(size=(n, 3)) * scale
    return p0, p0 + rng.normal(size=(n, 3)) * scale


def _dense(p0, p1, k=2001):
    t = np.linspace(0, 1, k)
    return p0[:, None, :] + t[None, :, None] * (p1 - p0)[:, None, :]


def test_segment_min_is_the_exact_minimum_over_the_segment():
    rng = np.random.default_rng(7)
    p0, p1 = _segments(rng, 300)
    pts = _dense(p0, p1)
    centre, half = np.array([0.05, -0.02, 0.1]), np.array([0.1, 0.2, 0.02])
    gss = pm.segment_min(p0, p1, lambda p: pm.sd_box(p, centre, half))
    brute = pm.sd_box(pts, centre, half).min(axis=1)
    spacing = np.linalg.norm(p1 - p0, axis=1) / 2000
    assert (gss <= brute + 1e-12).all()
    assert (gss >= brute - spacing - 1e-12).all()  # brute's own sampling error
    base, axis = np.array([0.0, 0.1, 0.0]), np.array([0.0, 0.0, 1.0])
    gss = pm.segment_min(p0, p1, lambda p: pm.sd_cylinder(p, base, axis, 0.03, 0.15))
    brute = pm.sd_cylinder(pts, base, axis, 0.03, 0.15).min(axis=1)
    assert (gss <= brute + 1e-12).all() and (gss >= brute - spacing - 1e-12).all()


def test_segment_segment_distance_against_brute_force():
    rng = np.random.default_rng(11)
    p0, p1 = _segments(rng, 200)
    q0, q1 = _segments(rng, 200)
    q1[:20] = q0[:20] + (p1[:20] - p0[:20])  # parallel pairs
    exact = pm.segment_segment_distance(p0, p1, q0, q1)
    a, b = _dense(p0, p1, 401), _dense(q0, q1, 401)
    brute = np.array([np.min(np.linalg.norm(a[i][:, None] - b[i][None], axis=-1)) for i in range(200)])
    assert (exact <= brute + 1e-12).all()
    assert (brute - exact).max() < 0.003  # the brute force's grid


def test_signed_distances_inside_and_outside():
    assert pm.sd_box(np.array([0.0, 0.0, 0.5]), np.zeros(3), np.ones(3) * 0.25) == pytest.approx(0.25)
    assert pm.sd_box(np.array([0.0, 0.0, 0.2]), np.zeros(3), np.ones(3) * 0.25) == pytest.approx(-0.05)
    up = np.array([0.0, 0.0, 1.0])
    assert pm.sd_cylinder(np.array([0.1, 0.0, 0.05]), np.zeros(3), up, 0.03, 0.1) == pytest.approx(0.07)
    assert pm.sd_cylinder(np.array([0.0, 0.0, 0.09]), np.zeros(3), up, 0.03, 0.1) == pytest.approx(-0.01)
    assert pm.sd_cylinder(np.array([0.0, 0.0, 0.09]), np.array([0.0, 0.0, 0.1]), -up, 0.03, 0.1) == pytest.approx(-0.01)


def _surface(b, a, r, h, n_ang=721, n_len=81, n_rad=21):
    """Dense points on a cylinder's surface (brute force)."""
    u = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    ang = np.linspace(0, 2 * np.pi, n_ang)[:, None, None]
    ring = np.cos(ang) * u + np.sin(ang) * v
    side = b + ring * r + np.linspace(0, 1, n_len)[None, :, None] * h * a
    disc = ring * r * np.linspace(0, 1, n_rad)[None, :, None]
    return np.concatenate([side.reshape(-1, 3), (b + disc).reshape(-1, 3), (b + disc + h * a).reshape(-1, 3)])


def test_cylinder_cylinder_distance_against_brute_force():
    rng = np.random.default_rng(5)
    n = 40
    b1 = rng.normal(size=(n, 3)) * 0.05
    a1 = rng.normal(size=(n, 3)) * np.array([0.3, 0.3, 1.0])
    a1 /= np.linalg.norm(a1, axis=1, keepdims=True)
    a1[:10] = (0.0, 0.0, 1.0)  # parallel pairs: exact
    b2 = b1 + rng.normal(size=(n, 3)) * np.array([0.08, 0.08, 0.05])
    a2 = np.tile([0.0, 0.0, 1.0], (n, 1))
    r1, h1, r2, h2 = np.full(n, 0.03), np.full(n, 0.15), np.full(n, 0.025), np.full(n, 0.12)
    sd = pm.cylinder_cylinder(b1, a1, r1, h1, b2, a2, r2, h2)
    for i in range(n):
        brute = min(pm.sd_cylinder(_surface(b1[i], a1[i], r1[i], h1[i]), b2[i], a2[i], r2[i], h2[i]).min(),
                    pm.sd_cylinder(_surface(b2[i], a2[i], r2[i], h2[i]), b1[i], a1[i], r1[i], h1[i]).min())
        brute_error = 0.03 * 2 * math.pi / 720  # the brute force's own angular spacing
        if brute > 0.001:  # separated: the model may miss at most its chord bound, never undercut
            assert sd[i] >= brute - brute_error - 1e-9
            assert sd[i] <= brute + pm.CYLINDER_CHORD * 0.03 + 1e-9
            if i < 10:
                assert sd[i] == pytest.approx(brute, abs=brute_error + 1e-6)
        elif brute < -0.001:
            assert sd[i] < 0


def test_cylinder_box_is_exact_at_a_vertical_edge_and_at_faces():
    # a wall's front edge (x = 0.55, y = 0) and an upright object passing it at any angle
    centre, half = np.array([[0.56, 0.26, 0.425]]), np.array([[0.01, 0.26, 0.445]])
    rng = np.random.default_rng(2)
    for _ in range(50):
        phi = rng.uniform(np.pi / 2, 2 * np.pi)  # from outside the slab's quarter
        gap = rng.uniform(-0.004, 0.01)
        r, h = 0.03, 0.15
        c = np.array([0.55, 0.0, 0.0]) + (r + gap) * np.array([np.cos(phi), np.sin(phi), 0.0])
        base = c + np.array([0.0, 0.0, 0.1])
        d = pm.cylinder_box(base[None], np.array([[0.0, 0.0, 1.0]]), np.array([r]), np.array([h]), centre, half)[0]
        inside = (c[0] > 0.55) and (c[1] > 0.0)
        if not inside and (c[0] <= 0.55 and c[1] <= 0.0):  # nearest feature: the edge
            assert d == pytest.approx(gap, abs=1e-5)
    # an upright object 2 mm into the floor's top face, and 3 mm above it
    floor_c, floor_h = np.array([[0.0, 0.26, -0.01]]), np.array([[0.57, 0.26, 0.01]])
    for z, want in ((-0.002, -0.002), (0.003, 0.003)):
        d = pm.cylinder_box(np.array([[0.1, 0.2, z]]), np.array([[0.0, 0.0, 1.0]]), np.array([0.03]),
                            np.array([0.1]), floor_c, floor_h)[0]
        assert d == pytest.approx(want, abs=1e-9)
    # tilted by 0.2 rad: the lowest rim point, within the face bound
    tilt = 0.2
    axis = np.array([[np.sin(tilt), 0.0, np.cos(tilt)]])
    d = pm.cylinder_box(np.array([[0.1, 0.2, 0.02]]), axis, np.array([0.03]), np.array([0.1]), floor_c, floor_h)[0]
    assert d == pytest.approx(0.02 - 0.03 * np.sin(tilt), abs=1e-6)


# --- the known violations of the old fixtures -------------------------------------------------


def test_finds_the_upside_down_place_of_greedy_0001():
    report = check([load_trajectory(GREEDY, [load_instances(INSTANCES)])])
    upright = [v for v in report.violations if v.kind == "upright_place"]
    assert upright and upright[0].step == 6
    assert "robot 2 places object 10 upside down" in upright[0].what
    assert upright[0].amount == pytest.approx(math.pi - 0.01, abs=1e-6)
    places = report.runs[0]["places"]
    assert [(p["step"], p["object"], p["slot"]) for p in places] == [(2, 2, 0), (6, 10, 2)]
    assert places[0]["tilt_rad"] < 1e-6 and places[1]["tilt_rad"] == pytest.approx(math.pi)


def test_finds_q7_beyond_its_limit_in_search_0023():
    report = check([load_trajectory(SEARCH, [load_instances(INSTANCES)])])
    q7 = [v for v in report.violations if v.kind == "position_limit"]
    assert [(v.step, v.what.split(" = ")[0]) for v in q7] == [(4, "robot 1 q7"), (4, "robot 2 q7")]
    assert [round(float(v.what.split(" = ")[1].split()[0]), 5) for v in q7] == [2.92488, 2.92483]
    assert all("> q_max 2.8973" in v.what for v in q7)
    assert q7[0].amount == pytest.approx(2.92488 - 2.8973, abs=1e-5)


def test_command_line_on_the_fixtures_exits_1_and_writes_the_summary(tmp_path):
    out = tmp_path / "replay.json"
    proc = cli([GREEDY, SEARCH, "--instances", INSTANCES, "--json", str(out)])
    assert proc.returncode == 1, proc.stderr
    lines = proc.stdout.splitlines()
    assert any("n12-s2022-0001__greedy.json.gz: step 6" in l and "upside down" in l for l in lines)
    assert any("step 4" in l and "position_limit: robot 1 q7 = 2.92488 > q_max 2.8973" in l for l in lines)
    summary = json.loads(out.read_text())
    assert summary["format"] == "duet.replay/1"
    assert summary["runs"] == 2 and summary["violations"]["position_limit"] == 2
    assert summary["violations"]["upright_place"] >= 1
    assert set(summary["violations"]) == set(KINDS)
    assert sum(summary["violations"].values()) == len(summary["violation_list"])
    assert [n for n in os.listdir(tmp_path) if n != "replay.json"] == []  # no temporary file left
    assert "replay: 2 runs" in proc.stdout and "time:" in proc.stdout


def test_a_folder_of_trajectories_is_read_whole(tmp_path):
    folder = tmp_path / "traj"
    folder.mkdir()
    for p in (GREEDY, SEARCH):
        (folder / os.path.basename(p)).write_bytes(open(p, "rb").read())
    (folder / "notes.txt").write_text("not a trajectory")
    proc = cli([str(folder), "--instances", INSTANCES])
    assert proc.returncode == 1 and "replay: 2 runs" in proc.stdout


# --- synthetic cases: each built from the clean run ------------------------------------------


def test_the_clean_run_passes(tmp_path):
    report = replay(tmp_path, clean_doc())
    assert report.violations == []
    assert report.samples == sum(len(s["samples"]) for s in clean_doc()["steps"])
    proc = cli([write(tmp_path, clean_doc()), "--instances", INSTANCES])
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 violations" in proc.stdout


def test_the_same_run_as_trajectory_2_gives_the_same_findings(tmp_path):
    for doc in (clean_doc(), read_doc(GREEDY)):
        a = summary_dict(replay(tmp_path, doc))
        b = summary_dict(replay(tmp_path, as_v2(doc)))
        assert a["violation_list"] == b["violation_list"] and a["worst"] == b["worst"]


def test_carried_objects_beyond_the_scenes_tilt_bound(tmp_path):
    # The greedy fixture (the first preset, no bound) turns object 10 over in transit.
    doc = as_v2(read_doc(GREEDY))
    assert "carried_tilt_max_deg" not in doc["scene"]
    assert "carried_tilt" not in kinds(replay(tmp_path, doc))
    doc["scene"]["carried_tilt_max_deg"] = 30
    report = replay(tmp_path, doc)
    tilted = [v for v in report.violations if v.kind == "carried_tilt"]
    assert tilted and all("beyond the scene's 30 deg" in v.what for v in tilted)
    assert any("object 10" in v.what for v in tilted)
    worst = max(v.amount for v in tilted)
    assert math.pi - math.radians(30) - 0.01 < worst <= math.pi - math.radians(30) + 1e-9  # upside down
    doc["scene"]["carried_tilt_max_deg"] = 180
    assert "carried_tilt" not in kinds(replay(tmp_path, doc))


def test_bad_input_carried_tilt_bound(tmp_path):
    doc = as_v2(clean_doc())
    doc["scene"]["carried_tilt_max_deg"] = -5
    path = write(tmp_path, doc)
    proc = cli([path])
    assert proc.returncode == 2
    assert "/scene/carried_tilt_max_deg" in proc.stderr and proc.stdout == ""


def test_a_sample_pushed_past_the_position_limit(tmp_path):
    doc = clean_doc()
    row = doc["steps"][1]["samples"][40]
    row[14] = 2.95  # robot 2's q7
    report = replay(tmp_path, doc)
    pos = [v for v in report.violations if v.kind == "position_limit"]
    assert len(pos) == 1 and pos[0].step == 1 and pos[0].t == pytest.approx(row[0])
    assert pos[0].what.startswith("robot 2 q7 = 2.95 > q_max 2.8973")
    assert pos[0].amount == pytest.approx(2.95 - 2.8973)
    assert "velocity_limit" in kinds(report) and "acceleration_limit" in kinds(report)  # the spike is a jerk too


def test_a_step_run_faster_than_the_limits(tmp_path):
    doc = clean_doc()
    step = doc["steps"][1]
    for row in step["samples"]:
        row[0] *= 0.95
    step["duration_s"] = step["samples"][-1][0]  # a standby: no gripper time
    doc["makespan_s"] = math.fsum(s["duration_s"] for s in doc["steps"])
    report = replay(tmp_path, doc)
    assert kinds(report) == ["acceleration_limit", "velocity_limit"]
    v = [x for x in report.violations if x.kind == "velocity_limit"]
    assert all(x.step == 1 for x in v)
    # the clean step reaches a joint's limit exactly: 5 % less time is 1/0.95 of it
    assert any("(×1.0526)" in x.what for x in v)


def test_a_teleport_between_steps(tmp_path):
    doc = clean_doc()
    for row in doc["steps"][2]["samples"]:
        row[8] += 0.02  # robot 2's q1 jumps at the start of step 2 and back at the start of step 3
    report = replay(tmp_path, doc)
    cont = [v for v in report.violations if v.kind == "continuity"]
    assert [(v.step, v.what.split(":")[0]) for v in cont] == [(2, "robot 2"), (3, "robot 2")]
    assert all("differs from the previous step's last" in v.what for v in cont)
    assert all(v.amount == pytest.approx(0.02) for v in cont)


def test_a_robot_that_moves_while_not_moving_and_a_start_away_from_standby(tmp_path):
    doc = clean_doc()
    for row in doc["steps"][0]["samples"][10:]:
        row[1] += 1e-6  # robot 1 is not in step 0's moving
    report = replay(tmp_path, doc)
    cont = [v for v in report.violations if v.kind == "continuity"]
    assert any(v.step == 0 and "robot 1 is not in moving but moves" in v.what for v in cont)
    v2 = as_v2(clean_doc())
    v2["scene"]["robots"][1]["standby"][0] += 0.001
    report = replay(tmp_path, v2)
    assert any(v.step == 0 and "first sample differs from the scene's standby" in v.what for v in report.violations)


def test_a_step_that_does_not_start_at_rest(tmp_path):
    doc = clean_doc()
    samples = doc["steps"][1]["samples"]
    samples[1][8] = samples[0][8] + 0.01  # robot 2's q1 leaps 0.01 rad in the first 10 ms
    report = replay(tmp_path, doc)
    rest = [v for v in report.violations if v.kind == "continuity"]
    assert len(rest) == 1 and rest[0].step == 1 and "robot 2 does not start at rest: |Δq1|" in rest[0].what
    assert kinds(report) == ["acceleration_limit", "continuity"]  # 1 rad/s: under the velocity limit


def test_a_capsule_pushed_into_the_back_wall(tmp_path):
    doc = as_v2(clean_doc())
    # the arm's deepest reach into the shelf: the end of the pick (step 0), from this model's FK
    last = np.array(doc["steps"][0]["samples"][-1])
    robot = doc["scene"]["robots"][1]
    frames = pm.fk(last[None, 8:15], pm.base_transform(robot["base"], robot["base_yaw"]))
    a, b = pm.pieces_world(frames)
    reach = float(np.max(np.maximum(a[0, :, 1], b[0, :, 1]) + pm.PIECE_RADIUS))
    doc["scene"]["shelf"]["depth"] = reach - 0.005  # the back wall 5 mm into the arm
    report = replay(tmp_path, doc)
    hits = [v for v in report.violations if v.kind == "collision"]
    assert hits and {v.category for v in hits} == {"arm-shelf"}
    assert all("and the back wall" in v.what for v in hits)
    deepest = max(hits, key=lambda v: v.amount)
    assert deepest.step == 0 and deepest.amount == pytest.approx(0.005, abs=2e-5)
    assert kinds(report) == ["collision"]


def test_an_object_placed_5_mm_above_its_slot(tmp_path):
    doc = as_v2(clean_doc())
    for slot in doc["scene"]["robots"][1]["place_slots"]:
        slot[2] -= 0.005  # the table 5 mm lower: the object is released 5 mm above it
    report = replay(tmp_path, doc)
    assert kinds(report) == ["upright_place"]
    (v,) = report.violations
    assert v.step == 2 and "object 2's base is 5.00 mm above robot 2's slot 0" in v.what
    assert v.amount == pytest.approx(0.004, abs=1e-9)


def test_a_grasp_2_mm_off_the_object(tmp_path):
    doc = as_v2(clean_doc())
    doc["objects"][2]["x"] += 0.002
    report = replay(tmp_path, doc)
    grasp = [v for v in report.violations if v.kind == "grasp"]
    assert len(grasp) == 1 and grasp[0].step == 0 and "2.00 mm from object 2's grasp point" in grasp[0].what
    # attached where it stood: the base lands 2 mm off the slot's centre
    assert any(v.kind == "upright_place" and "2.00 mm from the centre of robot 2's slot 0" in v.what
               for v in report.violations)


def test_a_slot_used_twice(tmp_path):
    path = write(tmp_path, clean_doc())
    checker = RunChecker(load_trajectory(path, [load_instances(INSTANCES)]), Report(1e-3))
    checker.run(None)
    obj = checker.tr.objects[2]
    used = {}
    for _ in range(2):
        checker._place(2, 2, obj, np.array([0.7, -0.15, 0.0]), np.array([0.0, 0.0, 1.0]), used)
    reuse = [v for v in checker.found if v.kind == "slot_reuse"]
    assert len(reuse) == 1 and "robot 2's slot 0" in reuse[0].what


def test_makespans_against_the_steps_and_the_results(tmp_path):
    doc = clean_doc()
    doc["makespan_s"] += 0.1
    report = replay(tmp_path, doc)
    assert kinds(report) == ["makespan"]
    assert report.violations[0].amount == pytest.approx(0.1)
    doc = clean_doc()
    traj = write(tmp_path, doc)
    good = write_jsonl(tmp_path / "good.jsonl", [header(objects=12), run(instance=doc["instance"], method="greedy",
                                                                          objects=12, makespan=doc["makespan_s"])])
    assert cli([traj, "--instances", INSTANCES, "--results", good]).returncode == 0
    bad = write_jsonl(tmp_path / "bad.jsonl", [header(objects=12), run(instance=doc["instance"], method="greedy",
                                                                        objects=12, makespan=doc["makespan_s"] + 1)])
    proc = cli([traj, "--instances", INSTANCES, "--results", bad])
    assert proc.returncode == 1 and "differs from the results record's" in proc.stdout


def test_a_step_duration_that_is_not_motion_plus_gripper(tmp_path):
    doc = clean_doc()
    doc["steps"][0]["duration_s"] -= 0.5  # the pick's gripper time forgotten
    doc["makespan_s"] = math.fsum(s["duration_s"] for s in doc["steps"])
    report = replay(tmp_path, doc)
    assert kinds(report) == ["makespan"] and report.violations[0].step == 0


def test_tolerance_flag_and_tables_flag(tmp_path):
    path = write(tmp_path, read_doc(GREEDY))
    with_tables = cli([path, "--instances", INSTANCES])
    assert "arm-table" in with_tables.stdout
    no_tables = cli([path, "--instances", INSTANCES, "--no-tables"])
    assert "and the table of robot" not in no_tables.stdout
    assert no_tables.returncode == 1  # the upside-down place remains
    loose = cli([path, "--instances", INSTANCES, "--tolerance", "1"])
    assert "collision: arm-table" not in loose.stdout


# --- bad input: one line, exit 2, nothing written ---------------------------------------------


def _bad(tmp_path, args, expected):
    out = tmp_path / "summary.json"
    proc = cli(list(args) + ["--json", str(out)])
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("duet-replay: ")
    assert expected in lines[0], lines[0]
    assert not out.exists()
    return lines[0]


def test_bad_input_not_json(tmp_path):
    p = tmp_path / "x.json"
    p.write_text('{"format": "duet.trajectory/1", "steps": [')
    line = _bad(tmp_path, [str(p), "--instances", INSTANCES], "not valid JSON")
    assert line.startswith(f"duet-replay: {p}: (document): ")


def test_bad_input_wrong_format(tmp_path):
    doc = clean_doc()
    doc["format"] = "duet.trajectory/9"
    p = write(tmp_path, doc)
    line = _bad(tmp_path, [p, "--instances", INSTANCES], 'expected "duet.trajectory/1" or "duet.trajectory/2"')
    assert line.startswith(f"duet-replay: {p}: /format: ")


def test_bad_input_missing_instance_for_a_v1_file(tmp_path):
    p = write(tmp_path, clean_doc())
    line = _bad(tmp_path, [p], 'instance "n12-s2022-0001" is in no --instances file')
    assert line.startswith(f"duet-replay: {p}: /instance: ")


def test_bad_input_after_good_files_still_writes_nothing(tmp_path):
    doc = clean_doc()
    doc["steps"][1]["samples"][3][5] = "fast"
    good = write(tmp_path, clean_doc(), "a.json")
    bad = write(tmp_path, doc, "b.json")
    line = _bad(tmp_path, [good, bad, "--instances", INSTANCES], "expected a number, found a string")
    assert f"{bad}: /steps/1/samples/3/5: " in line


@pytest.mark.parametrize("edit,pointer,message", [
    (lambda d: d["steps"][1]["samples"].__setitem__(2, [0.0] * 15), "/steps/1/samples/2/0", "sample times must increase"),
    (lambda d: d["steps"][1]["samples"][2].pop(), "/steps/1/samples/2", "expected a sample row of 15 numbers"),
    (lambda d: d["steps"][1]["carrying"].__setitem__("2", None), "/steps/1/carrying/2", "leave robot 2 holding 2"),
    (lambda d: d["steps"][2]["objects_present"].append(2), "/steps/2/objects_present", "extra [2]"),
    (lambda d: d["steps"][0]["actions"][0].__setitem__("action", "grab"), "/steps/0/actions/0/action", "expected one of"),
    (lambda d: d["steps"][0]["actions"][0].__setitem__("robot", 3), "/steps/0/actions/0/robot", "not in the scene"),
])
def test_bad_input_inconsistent_files(tmp_path, edit, pointer, message):
    doc = clean_doc()
    edit(doc)
    p = write(tmp_path, doc)
    line = _bad(tmp_path, [p, "--instances", INSTANCES], message)
    assert f"{p}: {pointer}: " in line


def test_bad_input_v2_standby_flag_against_the_actions(tmp_path):
    doc = as_v2(clean_doc())
    doc["steps"][1]["actions"][0]["carrying"] = False
    p = write(tmp_path, doc)
    _bad(tmp_path, [p], "/steps/1/actions/0/carrying: says false")
    del doc["steps"][1]["actions"][0]["carrying"]
    p = write(tmp_path, doc)
    _bad(tmp_path, [p], 'missing key "carrying"')


def test_bad_input_results_without_the_run_and_bad_flags(tmp_path):
    p = write(tmp_path, clean_doc())
    other = write_jsonl(tmp_path / "r.jsonl", [header(objects=12), run(instance="n12-s2022-0099", method="greedy",
                                                                         objects=12)])
    _bad(tmp_path, [p, "--instances", INSTANCES, "--results", other], "no run record for instance n12-s2022-0001")
    _bad(tmp_path, ["--instances", INSTANCES], "no trajectory files or folders given")
    _bad(tmp_path, [p, "--instances", INSTANCES, "--tolerance", "-1"], "--tolerance")
    empty = tmp_path / "empty"
    empty.mkdir()
    _bad(tmp_path, [str(empty)], "no trajectory files")


def test_loader_errors_are_input_errors():
    with pytest.raises(InputError) as e:
        load_instances(GREEDY)
    assert "/format" in str(e.value)


# --- two carried objects; coordinated steps --------------------------------------------------


def two_carriers(dx):
    """The clean run with a second carrier: robot 1's base dx to the right of robot 2's (same yaw,
    standby and slots shifted), following robot 2's joints exactly and picking, carrying and placing
    a copy of object 2 set dx to its right. Both carry their objects in steps 1 and 2, the two
    cylinders parallel and dx apart (centre to centre)."""
    doc = as_v2(clean_doc())
    robots = {r["id"]: r for r in doc["scene"]["robots"]}
    r1, r2 = robots[1], robots[2]
    r1["base"] = [r2["base"][0] + dx, r2["base"][1], r2["base"][2]]
    r1["base_yaw"] = r2["base_yaw"]
    r1["standby"] = list(r2["standby"])
    r1["place_slots"] = [[x + dx, y, z] for x, y, z in r2["place_slots"]]
    obj2 = next(o for o in doc["objects"] if o["id"] == 2)
    twin = max(o["id"] for o in doc["objects"]) + 1
    doc["objects"].append(dict(obj2, id=twin, x=obj2["x"] + dx))
    for step in doc["steps"]:
        for row in step["samples"]:
            row[1:8] = row[8:15]
        step["actions"] = [dict(a, robot=1, object=twin) for a in step["actions"]] + step["actions"]
        step["moving"] = [1, 2]
        step["carrying"]["1"] = twin if step["carrying"]["2"] == 2 else None
        if 2 in step["objects_present"]:
            step["objects_present"].append(twin)
    return doc, twin, obj2["r"]


def axes_apart(tmp_path, doc, dx):
    """The least distance between the two carried cylinders' axes over steps 1 and 2: the offset dx
    along the world's x, less its part along the (old fixture's slightly tilted) axis."""
    checker = RunChecker(load_trajectory(write(tmp_path, doc), []), Report(1e-3))
    checker.run(None)
    a, b = checker.bounds[1][0], checker.bounds[2][1]
    axis = checker.carried[2]["axis"][a:b]
    return float(np.min(dx * np.sqrt(1.0 - axis[:, 0] ** 2)))


def test_two_carried_objects_that_overlap_are_carried_carried(tmp_path):
    dx = 0.04
    doc, twin, r = two_carriers(dx)
    report = replay(tmp_path, doc)
    pair = [v for v in report.violations if v.category == "carried-carried"]
    assert pair, [v.line() for v in report.violations]
    assert {v.step for v in pair} == {1, 2}  # both carry in steps 1 and 2, once per step and pair
    assert all(v.what.startswith(f"carried-carried: object {twin} (carried by robot 1) and object 2 (carried by "
                                 f"robot 2) penetrate") for v in pair)
    # parallel cylinders whose axes are d apart (d ≤ dx, as they tilt): 2r − d deep
    d = axes_apart(tmp_path, doc, dx)
    assert d <= dx and max(v.amount for v in pair) == pytest.approx(2 * r - d, abs=1e-6)
    # no longer a carried-object pair, and reported from one side only
    assert not any("carried by" in v.what.split(" and ", 1)[1] for v in report.violations
                   if v.category == "carried-object")
    s = summary_dict(report)
    assert s["collision"]["carried-carried"]["violations"] == len(pair)
    assert s["collision"]["carried-carried"]["deepest_m"] == pytest.approx(2 * r - d, abs=1e-6)
    assert s["min_clearance"]["carried-carried"]["m"] == pytest.approx(d - 2 * r, abs=1e-6)


def test_two_carried_objects_apart_give_their_clearance(tmp_path):
    _, _, r = two_carriers(0.0)
    dx = 2 * r + 0.01
    doc, twin, _ = two_carriers(dx)
    report = replay(tmp_path, doc)
    assert not any(v.category == "carried-carried" for v in report.violations)
    assert "arm-arm" in {v.category for v in report.violations}  # the arms 8 cm apart do collide
    clearance, where = report.clearance["carried-carried"]
    assert clearance == pytest.approx(axes_apart(tmp_path, doc, dx) - 2 * r, abs=1e-6)
    assert 0 < clearance <= 0.01
    assert f"object {twin} (carried by robot 1) and object 2 (carried by robot 2)" in where


def coordinated(doc):
    """The run as a coordinated scene writes it: each step's arms (here one, at once) and sequential."""
    doc = as_v2(doc)
    doc["scene"]["coordination"] = "coordinated"
    for step in doc["steps"]:
        motion = step["samples"][-1][0]
        step["arms"] = [{"robot": rid, "duration_s": motion, "delay_s": 0.0} for rid in sorted(step["moving"])]
        step["sequential"] = False
    return doc


def test_coordinated_steps_of_the_clean_run_pass(tmp_path):
    doc = coordinated(clean_doc())
    report = replay(tmp_path, doc)
    assert report.violations == []
    traj = load_trajectory(write(tmp_path, doc), [])
    assert traj.steps[1].arms[0].robot == 2 and traj.steps[1].sequential is False
    assert summary_dict(report)["violations"]["coordination"] == 0


def test_a_delayed_arm_that_moves_before_its_delay(tmp_path):
    doc = coordinated(clean_doc())
    step = doc["steps"][1]
    motion = step["samples"][-1][0]
    # robot 2 said to start 50 ms late (and so to end with the step), but it starts at once
    step["arms"][0].update(delay_s=0.05, duration_s=motion - 0.05)
    report = replay(tmp_path, doc)
    assert kinds(report) == ["coordination"]
    (v,) = report.violations
    assert v.step == 1 and v.what.startswith("robot 2 moves before its delay_s 0.05 s")
    assert 0 < v.t <= 0.05 and v.samples == sum(1 for row in step["samples"] if 0 < row[0] <= 0.05)
    assert v.amount == pytest.approx(max(max(abs(a - b) for a, b in zip(row[8:15], step["samples"][0][8:15]))
                                         for row in step["samples"] if row[0] <= 0.05))
    # one sample off its start before the delay is enough
    doc = coordinated(clean_doc())
    step = doc["steps"][1]
    step["arms"][0].update(delay_s=0.0, duration_s=motion)
    assert replay(tmp_path, doc).violations == []


def test_an_arm_that_moves_after_its_end_and_a_step_that_ends_late(tmp_path):
    doc = coordinated(clean_doc())
    motion = doc["steps"][1]["samples"][-1][0]
    doc["steps"][1]["arms"][0]["duration_s"] = motion - 0.05
    doc["steps"][2]["arms"][0]["duration_s"] += 0.01
    report = replay(tmp_path, doc)
    assert kinds(report) == ["coordination"]
    after = [v for v in report.violations if "after its end" in v.what]
    assert len(after) == 1 and after[0].step == 1 and after[0].t >= motion - 0.05
    late = [v for v in report.violations if "the step's motion ends at" in v.what]
    assert [v.step for v in late] == [1, 2]  # step 1's one arm now ends 50 ms before its last sample
    assert late[0].amount == pytest.approx(0.05) and late[1].amount == pytest.approx(0.01)


def test_a_robot_not_in_arms_that_moves_is_a_coordination_violation(tmp_path):
    doc = coordinated(clean_doc())
    for row in doc["steps"][0]["samples"][10:]:
        row[1] += 1e-6  # robot 1 is in neither moving nor arms
    report = replay(tmp_path, doc)
    coord = [v for v in report.violations if v.kind == "coordination"]
    assert len(coord) == 1 and coord[0].step == 0 and coord[0].what == "robot 1 is not in arms but moves"
    assert coord[0].amount == pytest.approx(1e-6) and coord[0].samples == len(doc["steps"][0]["samples"]) - 10
    # the continuity check keeps the join to step 1, not the still robot (reported once, above)
    cont = [v for v in report.violations if v.kind == "continuity"]
    assert [(v.step, "differs from the previous step's last" in v.what) for v in cont] == [(1, True)]


def test_arms_against_the_results_record(tmp_path):
    doc = coordinated(clean_doc())
    traj = write(tmp_path, doc)
    steps = [[{"action": a["action"], "object": a["object"], "robot": a["robot"]} for a in s["actions"]]
             for s in doc["steps"]]
    arms = [{"arms": s["arms"], "sequential": s["sequential"]} for s in doc["steps"]]
    rec = run(instance=doc["instance"], method="greedy", objects=12, makespan=doc["makespan_s"], steps=steps,
              step_durations_s=[s["duration_s"] for s in doc["steps"]], step_arms=arms)
    good = write_jsonl(tmp_path / "good.jsonl", [header(objects=12), rec])
    proc = cli([traj, "--results", good])
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rec["step_arms"][2]["sequential"] = True
    bad = write_jsonl(tmp_path / "bad.jsonl", [header(objects=12), rec])
    proc = cli([traj, "--results", bad])
    assert proc.returncode == 1
    assert "step 2: coordination: the step's arms" in proc.stdout and "results record's step_arms/2" in proc.stdout


def test_bad_input_arms(tmp_path):
    doc = coordinated(clean_doc())
    doc["steps"][1]["arms"].insert(0, {"robot": 1, "duration_s": 1.0, "delay_s": 0.0})
    _bad(tmp_path, [write(tmp_path, doc)], "/steps/1/arms: lists robots [1, 2], but the step's moving robots are [2]")
    doc = coordinated(clean_doc())
    del doc["steps"][2]["sequential"]
    _bad(tmp_path, [write(tmp_path, doc)], '/steps/2: missing key "sequential"')
    doc = coordinated(clean_doc())
    doc["steps"][0]["arms"][0]["delay_s"] = -0.01
    _bad(tmp_path, [write(tmp_path, doc)], "/steps/0/arms/0/delay_s: expected a number >= 0")


@pytest.fixture(scope="module")
def coordinated_run_files(tmp_path_factory):
    """A real coordinated run (the paper preset, 2 instances of 16 objects, SEARCH and GREEDY) made with
    the duet binary, with its trajectory files."""
    duet = duet_binary()
    if duet is None:
        pytest.skip("no duet binary (set DUET_BINARY or build build/experiments/duet)")
    folder = tmp_path_factory.mktemp("coordinated-run")
    inst, results, traj = folder / "i.json", folder / "r.jsonl", folder / "traj"
    subprocess.run([duet, "generate", "--scene", "paper", "--objects", "16", "--count", "2", "--seed", "5",
                    "--out", str(inst)], check=True, capture_output=True, timeout=120)
    subprocess.run([duet, "run", "--instances", str(inst), "--methods", "search,greedy", "--no-progress",
                    "--trajectories", str(traj), "--out", str(results)], check=True, capture_output=True, timeout=300)
    return str(results), sorted(str(p) for p in traj.iterdir())


def test_a_real_coordinated_run_replays_without_violations(coordinated_run_files):
    results, paths = coordinated_run_files
    assert paths
    trajectories = [load_trajectory(p, []) for p in paths]
    assert all(s.arms is not None for tr in trajectories for s in tr.steps)  # a coordinated scene
    records = {(r.instance, r.method): r for r in load_results_file(results).runs}
    report = check(trajectories, records)
    assert report.violations == [], [v.line() for v in report.violations]
    assert summary_dict(report)["violations"]["coordination"] == 0


def test_a_real_delayed_arm_moved_before_its_delay(coordinated_run_files, tmp_path):
    _, paths = coordinated_run_files
    found = None
    for p in paths:
        doc = read_doc(p)
        for k, step in enumerate(doc["steps"]):
            for arm in step.get("arms", []):
                if arm["delay_s"] > 0 and sum(1 for row in step["samples"] if 0 < row[0] < arm["delay_s"]):
                    found = found or (doc, k, arm)
    if found is None:
        pytest.skip("no step of this run has a delayed arm (the planner found no conflict to wait for)")
    doc, k, arm = found
    step = doc["steps"][k]
    ids = [r["id"] for r in doc["scene"]["robots"]]
    col = 1 + 7 * ids.index(arm["robot"])
    i = next(i for i, row in enumerate(step["samples"]) if 0 < row[0] < arm["delay_s"])
    assert replay(tmp_path, doc).violations == []
    step["samples"][i][col] += 1e-6  # q1 of the delayed arm, before its delay
    report = replay(tmp_path, doc)
    assert kinds(report) == ["coordination"], [v.line() for v in report.violations]
    (v,) = report.violations
    assert v.step == k and v.t == pytest.approx(step["samples"][i][0])
    assert v.what.startswith(f"robot {arm['robot']} moves before its delay_s") and v.amount == pytest.approx(1e-6)


def test_bad_input_arms_against_the_scenes_coordination(tmp_path):
    doc = coordinated(clean_doc())
    del doc["steps"][3]["arms"], doc["steps"][3]["sequential"]
    _bad(tmp_path, [write(tmp_path, doc)], '/steps/3: missing key "arms" (the scene\'s coordination is "coordinated"')
    doc = coordinated(clean_doc())
    del doc["scene"]["coordination"]
    _bad(tmp_path, [write(tmp_path, doc)], "/steps/0/arms: is written only in coordinated scenes")
    doc = coordinated(clean_doc())
    doc["scene"]["coordination"] = "parallel"
    _bad(tmp_path, [write(tmp_path, doc)], '/scene/coordination: expected one of composite, coordinated, found "parallel"')


# --- grasps sampled by the scene: each pick's recorded height and depth ------------------------

GRASPS = {"yaw_step_deg": 10.0, "yaw_arc_deg": 60.0, "depth_step": 0.005, "depth_max": 0.009, "height_step": 0.025,
          "floor_clearance": 0.05, "top_clearance": 0.015}


def with_grasps(doc, height=0.08, depth=0.0):
    """The clean run as a scene with grasps writes it: the pick (robot 2, object 2 of h 0.1211, TCP at
    its axis at grasp_height 0.08) records its grasp."""
    doc = as_v2(doc)
    doc["scene"]["grasps"] = dict(GRASPS)
    (pick,) = doc["steps"][0]["actions"]
    assert pick["action"] == "pick" and pick["object"] == 2
    pick["grasp"] = {"height": height, "depth": depth}
    return doc


def _pick_tcp(tmp_path, doc):
    """Robot 2's TCP (rotation, position) at the end of step 0, the pick, by this package's own model."""
    checker = RunChecker(load_trajectory(write(tmp_path, doc), []), Report(1e-3))
    tcp = checker.frames[2][checker.bounds[0][1] - 1, pm.TCP]
    return tcp[:3, :3], tcp[:3, 3]


def test_a_recorded_grasp_that_agrees_with_the_tcp_passes(tmp_path):
    report = replay(tmp_path, with_grasps(clean_doc()))
    assert report.violations == [], [v.line() for v in report.violations]
    worst = summary_dict(report)["worst"]["grasp"]
    assert worst["grasp height outside [floor_clearance, h − top_clearance] (m)"]["value"] == pytest.approx(0.08)
    assert worst["grasp depth outside [0, half the pads' depth] (m)"]["limit"] == 0.0
    # without the scene's grasps the quantities are not there: files before them read as before
    assert "grasp height outside [floor_clearance, h − top_clearance] (m)" not in \
        summary_dict(replay(tmp_path, as_v2(clean_doc())))["worst"]["grasp"]


def test_a_recorded_height_that_disagrees_with_the_tcp_is_a_grasp_violation(tmp_path):
    report = replay(tmp_path, with_grasps(clean_doc(), height=0.1))
    assert kinds(report) == ["grasp"], [v.line() for v in report.violations]
    (v,) = report.violations
    assert v.step == 0 and "robot 2's TCP is 20.00 mm from object 2's grasp point" in v.what
    assert "height 0.1, depth 0" in v.what and v.amount == pytest.approx(0.02, abs=1e-6)


def test_a_recorded_depth_moves_the_grasp_point_along_the_approach(tmp_path):
    # The TCP is on the axis; a record of 5 mm short of it puts the grasp point 5 mm back along TCP z.
    report = replay(tmp_path, with_grasps(clean_doc(), depth=0.005))
    (v,) = report.violations
    assert v.kind == "grasp" and "5.00 mm from object 2's grasp point" in v.what and "depth 0.005" in v.what
    # Move the object 5 mm forward along the approach: now the TCP is 5 mm short of its axis, as recorded,
    # and the pick passes. The attachment is computed from where the object really is relative to the TCP,
    # so the place lands the object's base 5 mm off the slot's centre: the place follows the pick.
    doc = with_grasps(clean_doc(), depth=0.005)
    rot, pos = _pick_tcp(tmp_path, doc)
    z = rot[:, 2]
    assert abs(z[2]) < 0.01  # the approach is horizontal
    obj = next(o for o in doc["objects"] if o["id"] == 2)
    assert math.hypot(obj["x"] - pos[0], obj["y"] - pos[1]) < 1e-3  # the fixture's TCP is on the axis
    obj["x"] += 0.005 * z[0]
    obj["y"] += 0.005 * z[1]
    report = replay(tmp_path, doc)
    assert not [v for v in report.violations if v.kind == "grasp"], [v.line() for v in report.violations]
    off = [v for v in report.violations if v.kind == "upright_place"]
    assert len(off) == 1 and "mm from the centre of robot 2's slot 0" in off[0].what
    assert off[0].amount + 1e-3 == pytest.approx(0.005 * math.hypot(z[0], z[1]), abs=2e-4)


@pytest.mark.parametrize("height,depth,message,amount", [
    (0.08, 0.012, "is 12.00 mm deep, outside [0, 9.5] mm", 0.0025),
    (0.08, -0.001, "is -1.00 mm deep, outside [0, 9.5] mm", 0.001),
    (0.04, 0.0, "is at height 0.04 m, below floor_clearance (allowed 0.05 … 0.1061 m for its h = 0.1211 m)", 0.01),
    (0.11, 0.0, "is at height 0.11 m, above h − top_clearance (allowed 0.05 … 0.1061 m", 0.0039),
])
def test_a_grasp_outside_the_scenes_range_is_a_grasp_violation(tmp_path, height, depth, message, amount):
    report = replay(tmp_path, with_grasps(clean_doc(), height, depth))
    assert kinds(report) == ["grasp"]
    ranged = [v for v in report.violations if "robot 2's grasp of object 2" in v.what]
    assert len(ranged) == 1 and message in ranged[0].what, [v.line() for v in report.violations]
    assert ranged[0].amount == pytest.approx(amount, abs=1e-9)
    # and the TCP, at the axis at 0.08, is away from the recorded point too
    assert any("from object 2's grasp point" in v.what for v in report.violations)


def test_the_ends_of_the_height_range_are_allowed_to_rounding(tmp_path):
    for height in (0.05 - 5e-10, 0.1211 - 0.015 + 5e-10):
        report = replay(tmp_path, with_grasps(clean_doc(), height))
        assert not [v for v in report.violations if "robot 2's grasp of object 2" in v.what]
    report = replay(tmp_path, with_grasps(clean_doc(), 0.05 - 2e-9))
    assert any("below floor_clearance" in v.what for v in report.violations)


def test_bad_input_grasps(tmp_path):
    doc = with_grasps(clean_doc())
    doc["steps"][2]["actions"][0]["grasp"] = {"height": 0.08, "depth": 0.0}
    _bad(tmp_path, [write(tmp_path, doc)], '/steps/2/actions/0/grasp: is written only for a pick, but the action is '
                                           '"place"')
    doc = with_grasps(clean_doc())
    del doc["scene"]["grasps"]
    _bad(tmp_path, [write(tmp_path, doc)], '/steps/0/actions/0/grasp: is written only in scenes that sample grasps')
    doc = with_grasps(clean_doc())
    doc["steps"][0]["actions"][0]["grasp"] = {"height": "high", "depth": 0.0}
    _bad(tmp_path, [write(tmp_path, doc)], "/steps/0/actions/0/grasp/height: expected a number, found a string")
    doc = with_grasps(clean_doc())
    del doc["steps"][0]["actions"][0]["grasp"]["depth"]
    _bad(tmp_path, [write(tmp_path, doc)], '/steps/0/actions/0/grasp: missing key "depth"')
    doc = with_grasps(clean_doc())
    del doc["scene"]["grasps"]["top_clearance"]
    _bad(tmp_path, [write(tmp_path, doc)], '/scene/grasps: missing key "top_clearance"')
    doc = with_grasps(clean_doc())
    doc["scene"]["grasps"] = [1]
    _bad(tmp_path, [write(tmp_path, doc)], "/scene/grasps: expected an object, found an array")


@pytest.fixture(scope="module")
def grasp_run_files(tmp_path_factory):
    """A real run in a scene that samples grasps: the default preset, whose "grasps" key is the grid's
    defaults, 3 instances of 20 objects (seed 4: its runs hold objects both off the axis and off the
    nominal height, which the checks below need), SEARCH and GREEDY, with trajectory files."""
    duet = duet_binary()
    if duet is None:
        pytest.skip("no duet binary (set DUET_BINARY or build build/experiments/duet)")
    folder = tmp_path_factory.mktemp("grasp-run")
    inst, results, traj = folder / "i.json", folder / "r.jsonl", folder / "traj"
    subprocess.run([duet, "generate", "--scene", "paper", "--objects", "20", "--count", "3", "--seed", "4",
                    "--out", str(inst)], check=True, capture_output=True, timeout=120)
    assert json.loads(inst.read_text())["scene"]["grasps"] == GRASPS
    subprocess.run([duet, "run", "--instances", str(inst), "--methods", "search,greedy", "--no-progress",
                    "--trajectories", str(traj), "--out", str(results)], check=True, capture_output=True, timeout=300)
    return str(results), sorted(str(p) for p in traj.iterdir())


def _placed_grasps(doc):
    """(step, action index, grasp) of every pick whose object is placed later in the run."""
    held, out = {}, []
    for k, step in enumerate(doc["steps"]):
        for i, a in enumerate(step["actions"]):
            if a["action"] == "pick":
                held[a["robot"]] = (k, i, a.get("grasp"))
            elif a["action"] == "place":
                out.append(held.pop(a["robot"]))
    return out


def test_a_real_run_with_sampled_grasps_replays_without_violations(grasp_run_files):
    results, paths = grasp_run_files
    assert paths
    docs = [read_doc(p) for p in paths]
    assert all(d["scene"]["grasps"] == GRASPS for d in docs)
    picks = [a for d in docs for s in d["steps"] for a in s["actions"] if a["action"] == "pick"]
    assert picks and all("grasp" in a for a in picks)
    placed = [g for d in docs for _, _, g in _placed_grasps(d)]
    nominal = docs[0]["scene"]["grasp_height"]
    # the run holds objects off the axis and off the nominal height, and places them: the places follow the picks
    assert any(g["depth"] > 0 for g in placed), placed
    assert any(abs(g["height"] - nominal) > 1e-6 for g in placed), placed
    records = {(r.instance, r.method): r for r in load_results_file(results).runs}
    report = check([load_trajectory(p, []) for p in paths], records)
    assert report.violations == [], [v.line() for v in report.violations]


def test_a_real_grasp_recorded_wrong_is_flagged(grasp_run_files, tmp_path):
    _, paths = grasp_run_files
    found = next(((read_doc(p), k, i) for p in paths for k, i, g in _placed_grasps(read_doc(p)) if g["depth"] > 0),
                 None)
    assert found is not None
    doc, k, i = found
    grasp = doc["steps"][k]["actions"][i]["grasp"]
    depth = grasp["depth"]
    grasp["depth"] = 0.0  # as if held on the axis: the TCP is `depth` short of the recorded point
    report = replay(tmp_path, doc)
    assert kinds(report) == ["grasp"], [v.line() for v in report.violations]
    (v,) = report.violations
    assert v.step == k and v.amount == pytest.approx(depth, abs=1e-6)
    grasp["depth"] = depth
    grasp["height"] += 0.01
    (v,) = replay(tmp_path, doc).violations
    assert v.kind == "grasp" and v.amount == pytest.approx(0.01, abs=1e-6)
    grasp["height"] -= 0.01
    height = grasp["height"]
    act = doc["steps"][k]["actions"][i]
    del act["grasp"]  # without it, as before: the goal is the object's axis at grasp_height
    (v,) = replay(tmp_path, doc).violations
    obj = next(o for o in doc["objects"] if o["id"] == act["object"])
    g = doc["scene"]["grasp_height"]
    assert v.kind == "grasp" and v.what.endswith(f"grasp point ({obj['x']:g}, {obj['y']:g}, {g:g})")
    assert v.amount == pytest.approx(math.hypot(depth, height - g), abs=1e-6)  # the approach is horizontal
