"""An independent replay checker for exported trajectories (`duet run --trajectories DIR`).

    /usr/bin/python3 analysis/replay.py [--instances FILE ...] [--results FILE ...] [--json OUT]
                                        [--tolerance M] TRAJ_DIR_OR_FILES...

Every run's joint trajectory is replayed through this package's own kinematic and collision model
(panda_model.py, written from docs/panda.md, sharing nothing with the C++ planner), and
the physical truths of docs/design.md §8 are checked at every sample: joint position, velocity and
acceleration limits, continuity and rest, grasps, upright places on free slots, collisions, the
makespan, and in coordinated scenes each arm's delay and end. One line per violation, then a
summary; exit 0 when everything holds, 1 when something is violated, 2 for bad input (one line,
nothing written). analysis/README.md, "Replay", has the definitions, tolerances and the collision
model's error bound.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import panda_model as pm
from .report import _rounded, write_file_atomic
from .results import (COORDINATIONS, INSTANCES_FORMAT, InputError, _Cursor, _found, json_object, load_results_file,
                      read_json)

FORMATS = ("duet.trajectory/1", "duet.trajectory/2")
SUMMARY_FORMAT = "duet.replay/1"
ACTIONS = ("pick", "standby", "place")

# Tolerances (analysis/README.md, "Replay").
POSITION_TOL = 1e-9  # rad beyond [q_min, q_max]: float noise, not motion
LIMIT_REL_TOL = 1e-6  # relative, on finite-difference velocities and accelerations
CONTINUITY_TOL = 1e-9  # rad: step joins, standby start, robots that hold still, rest slack
GRASP_POS_TOL = 1e-3  # m
GRASP_HEIGHT_TOL = 1e-9  # m: a recorded grasp height against the scene's grasps range (float noise)
# A recorded grasp's depth (the TCP short of the object's axis) is at most half the finger pads' depth
# along the approach (panda_model's finger box, 19 mm): the object's axis stays between the pads.
PAD_HALF_DEPTH = pm.FINGER_HALF[2]  # 0.0095 m
GRASP_KEYS = ("yaw_step_deg", "yaw_arc_deg", "depth_step", "depth_max", "height_step", "floor_clearance",
              "top_clearance")
ANGLE_TOL = 0.01  # rad: grasp axes horizontal, placed object upright
TILT_TOL = math.radians(0.5)  # rad beyond the scene's carried_tilt_max_deg: the planner checks it every ~1 cm of motion
SLOT_TOL = 1e-3  # m: base on the slot (height and centre)
SLOT_MATCH = 0.05  # m: a place within this of a slot's centre (x, y) uses that slot
SUPPORT_ALLOWANCE = 0.02  # m: a carried object may touch the surface it rests on while this close to it
COLLISION_TOL = 1e-3  # m of penetration (--tolerance)
MAKESPAN_TOL = 1e-9  # s
COORDINATION_HOLD_TOL = 1e-9  # rad: a delayed arm before its delay, an arm after its end, an arm not in `arms`
COORDINATION_END_TOL = 1e-6  # s: a step's last sample against max over its arms of delay_s + duration_s
NEAR = 0.02  # m: pairs closer than this get an exact distance (deepest penetration, clearance)
SUPPORT_RADIUS = 0.01  # m: min_clearance counts the support once the object is this far (sideways) from where it stood

KINDS = ("position_limit", "velocity_limit", "acceleration_limit", "continuity", "grasp", "upright_place",
         "carried_tilt", "slot_reuse", "collision", "makespan", "coordination")
CATEGORIES = ("arm-shelf", "arm-table", "arm-object", "arm-arm", "self", "carried-shelf", "carried-table",
              "carried-object", "carried-arm", "carried-self", "carried-carried")
CLEARANCE_CATEGORIES = ("carried-shelf", "carried-table", "carried-object", "carried-arm", "carried-self",
                        "carried-carried")


# --- the inputs -------------------------------------------------------------------------------


@dataclass
class Robot:
    id: int
    base: np.ndarray  # (3,)
    yaw: float
    standby: np.ndarray  # (7,)
    slots: np.ndarray  # (K, 3)


@dataclass
class Grasps:
    """The scene's grasp sampling (its "grasps" key; docs/formats.md): the replay uses the height range's
    clearances, from floor_clearance to the object's height less top_clearance."""

    yaw_step_deg: float
    yaw_arc_deg: float
    depth_step: float
    depth_max: float
    height_step: float
    floor_clearance: float
    top_clearance: float


@dataclass
class Scene:
    width: float
    depth: float
    height: float
    wall: float
    robots: List[Robot]  # by id
    grasp_height: float
    velocity: np.ndarray  # (7,) rad/s, scaling applied
    acceleration: np.ndarray  # (7,) rad/s², scaling applied
    velocity_scaling: float
    acceleration_scaling: float
    close_s: float
    open_s: float
    carried_tilt_max: Optional[float] = None  # rad; None: the scene sets no bound (files before it)
    coordination: str = "composite"  # "coordinated": shared steps' arms timed apart, steps with `arms`
    grasps: Optional[Grasps] = None  # None: the five-yaw set at grasp_height on the axis (scenes before it)


@dataclass
class Obj:
    id: int
    x: float
    y: float
    r: float
    h: float


@dataclass
class Action:
    robot: int
    action: str
    object: int
    carrying: Optional[bool]
    grasp: Optional[Tuple[float, float]] = None  # a pick's recorded (height, depth), scenes with grasps


@dataclass
class Arm:
    """One moving arm of a step of a coordinated scene (the step's `arms`)."""

    robot: int
    duration: float  # its own timed motion, s
    delay: float  # its start's delay from the step's start, s

    @property
    def end(self) -> float:
        return self.delay + self.duration


@dataclass
class Step:
    index: int
    actions: List[Action]
    moving: List[int]
    present: List[int]
    carrying: Dict[int, Optional[int]]
    duration: float
    samples: np.ndarray  # (n, 1 + 7 M)
    arms: Optional[List[Arm]] = None  # coordinated scenes: each moving arm's duration and delay
    sequential: Optional[bool] = None


@dataclass
class Trajectory:
    path: str
    name: str  # for messages: the file name
    format: str
    instance: str
    method: str
    success: bool
    timed: bool
    steps: List[Step]
    makespan: Optional[float]
    scene: Scene
    objects: Dict[int, Obj]
    target: Optional[int]


def _number(c: _Cursor, lo: float = -math.inf, hi: float = math.inf, positive: bool = False) -> float:
    v = c.number(lo, hi)
    if not math.isfinite(v):
        c.fail(f"expected a finite number, found {json.dumps(c.value)}")
    if positive and not v > 0:
        c.fail(f"expected a positive number, found {json.dumps(c.value)}")
    return v


def _vector(c: _Cursor, n: int, positive: bool = False) -> np.ndarray:
    items = c.items()
    if len(items) != n:
        c.fail(f"expected {n} numbers, found {len(items)}")
    return np.array([_number(i, positive=positive) for i in items])


def parse_scene(c: _Cursor) -> Scene:
    if not isinstance(c.value, dict):
        c.fail(f"expected an object, found {_found(c.value)}")
    shelf = c.at("shelf")
    width, depth, height, wall = (_number(shelf.at(k), positive=True) for k in ("width", "depth", "height", "wall"))
    robots: List[Robot] = []
    rc = c.at("robots")
    for r in rc.items():
        rid = r.at("id").integer(1)
        if any(x.id == rid for x in robots):
            r.at("id").fail(f"robot {rid} listed twice")
        slots_c = r.at("place_slots")
        slots = [_vector(s, 3) for s in slots_c.items()]
        robots.append(Robot(rid, _vector(r.at("base"), 3), _number(r.at("base_yaw")), _vector(r.at("standby"), 7),
                            np.array(slots).reshape(-1, 3)))
    if not robots:
        rc.fail("expected at least one robot")
    robots.sort(key=lambda x: x.id)
    limits = c.at("limits")
    vs = _number(limits.at("velocity_scaling"), positive=True)
    as_ = _number(limits.at("acceleration_scaling"), positive=True)
    vel = _vector(limits.at("velocity"), 7, positive=True)
    acc = _vector(limits.at("acceleration"), 7, positive=True)
    gripper = c.at("gripper")
    tilt = None
    if isinstance(c.value, dict) and "carried_tilt_max_deg" in c.value:
        tilt = math.radians(_number(c.at("carried_tilt_max_deg"), 0.0, 180.0, positive=True))
    coordination = "composite"  # absent in scenes before it
    if c.has("coordination"):
        coordination = c.at("coordination").string()
        if coordination not in COORDINATIONS:
            c.at("coordination").fail(f'expected one of {", ".join(COORDINATIONS)}, found "{coordination}"')
    grasps = None  # absent in scenes before it
    if c.has("grasps"):
        g = c.at("grasps")
        if not isinstance(g.value, dict):
            g.fail(f"expected an object, found {_found(g.value)}")
        grasps = Grasps(*(_number(g.at(k), 0.0) for k in GRASP_KEYS))
    return Scene(width, depth, height, wall, robots, _number(c.at("grasp_height"), 0.0),
                 vel * vs, acc * as_, vs, as_, _number(gripper.at("close_s"), 0.0), _number(gripper.at("open_s"), 0.0),
                 tilt, coordination, grasps)


def parse_objects(c: _Cursor) -> Dict[int, Obj]:
    out: Dict[int, Obj] = {}
    for o in c.items():
        oid = o.at("id").integer(0)
        if oid in out:
            o.at("id").fail(f"object {oid} listed twice")
        out[oid] = Obj(oid, _number(o.at("x")), _number(o.at("y")), _number(o.at("r"), positive=True),
                       _number(o.at("h"), positive=True))
    return out


def _target(c: _Cursor, objects: Dict[int, Obj]) -> int:
    t = c.integer(0)
    if t not in objects:
        c.fail(f"target {t} is not among the objects")
    return t


@dataclass
class InstanceSet:
    path: str
    scene: Scene
    instances: Dict[str, Tuple[Dict[int, Obj], int]]


def load_instances(path: str) -> InstanceSet:
    top = json_object(read_json(path), path)
    fmt = top.at("format")
    if fmt.value != INSTANCES_FORMAT:
        fmt.fail(f'expected "{INSTANCES_FORMAT}", found {json.dumps(fmt.value)}')
    scene = parse_scene(top.at("scene"))
    instances: Dict[str, Tuple[Dict[int, Obj], int]] = {}
    for inst in top.at("instances").items():
        iid = inst.at("id").string()
        if iid in instances:
            inst.at("id").fail(f'instance "{iid}" listed twice')
        objects = parse_objects(inst.at("objects"))
        instances[iid] = (objects, _target(inst.at("target"), objects))
    return InstanceSet(path, scene, instances)


def _samples(c: _Cursor, width: int) -> np.ndarray:
    rows = c.value
    if not isinstance(rows, list):
        c.fail(f"expected an array, found {_found(rows)}")
    for i, row in enumerate(rows):  # types first, so that numpy sees numbers only
        if type(row) is not list or len(row) != width:
            got = f"{len(row)} numbers" if type(row) is list else _found(row)
            _Cursor(row, c.file, c.line, f"{c.pointer}/{i}").fail(
                f"expected a sample row of {width} numbers ([t, 7 joints per robot]), found {got}")
        for j, v in enumerate(row):
            if type(v) not in (int, float):
                _Cursor(v, c.file, c.line, f"{c.pointer}/{i}/{j}").fail(f"expected a number, found {_found(v)}")
    if not rows:
        c.fail("expected at least one sample")
    arr = np.array(rows, dtype=float)
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = map(int, np.argwhere(bad)[0])
        _Cursor(rows[i][j], c.file, c.line, f"{c.pointer}/{i}/{j}").fail("expected a finite number")
    dt = np.diff(arr[:, 0])
    if (dt <= 0).any():
        i = int(np.argmax(dt <= 0)) + 1
        _Cursor(rows[i], c.file, c.line, f"{c.pointer}/{i}/0").fail(
            f"sample times must increase, found {arr[i, 0]!r} after {arr[i - 1, 0]!r}")
    return arr


def _arms(sc: _Cursor, moving: List[int]) -> Tuple[Optional[List[Arm]], Optional[bool]]:
    """A step's `arms` and `sequential` (coordinated scenes; both or neither): each arm of `moving`
    once, in robot order, with its duration_s and delay_s (finite, >= 0)."""
    if not sc.has("arms") and not sc.has("sequential"):
        return None, None
    if not sc.has("arms") or not sc.has("sequential"):
        sc.fail(f'missing key "{"sequential" if sc.has("arms") else "arms"}" (a coordinated step has both '
                f'"arms" and "sequential")')
    arms: List[Arm] = []
    ac = sc.at("arms")
    for a in ac.items():
        robot = a.at("robot").integer(1)
        if arms and robot <= arms[-1].robot:
            a.at("robot").fail(f"expected the arms in robot order, each once: robot {robot} after robot {arms[-1].robot}")
        arms.append(Arm(robot, _number(a.at("duration_s"), 0.0), _number(a.at("delay_s"), 0.0)))
    if [a.robot for a in arms] != sorted(moving):
        ac.fail(f"lists robots {[a.robot for a in arms]}, but the step's moving robots are {sorted(moving)}")
    return arms, sc.at("sequential").boolean()


def load_trajectory(path: str, instance_sets: Sequence[InstanceSet]) -> Trajectory:
    top = json_object(read_json(path), path)
    fmt_c = top.at("format")
    if fmt_c.value not in FORMATS:
        fmt_c.fail(f"expected {' or '.join(json.dumps(f) for f in FORMATS)}, found {json.dumps(fmt_c.value)}")
    fmt = fmt_c.value
    instance = top.at("instance").string()
    method = top.at("method").string()
    success = top.at("success").boolean()
    timed = top.at("timed").boolean() if top.has("timed") else True
    if fmt == "duet.trajectory/2":
        scene = parse_scene(top.at("scene"))
        objects = parse_objects(top.at("objects"))
        target: Optional[int] = _target(top.at("target"), objects)
    else:
        found = [s for s in instance_sets if instance in s.instances]
        if not found:
            given = ", ".join(s.path for s in instance_sets) or "none given"
            top.at("instance").fail(f'instance "{instance}" is in no --instances file ({given}); a '
                                    f"duet.trajectory/1 file needs its instance set")
        scene = found[0].scene
        objects, target = found[0].instances[instance]
    ids = [r.id for r in scene.robots]
    width = 1 + 7 * len(ids)
    steps: List[Step] = []
    for k, sc in enumerate(top.at("steps").items()):
        if sc.has("step") and sc.at("step").integer(0) != k:
            sc.at("step").fail(f"expected {k} (steps in order)")
        actions: List[Action] = []
        for ac in sc.at("actions").items():
            robot = ac.at("robot").integer(1)
            if robot not in ids:
                ac.at("robot").fail(f"robot {robot} is not in the scene (robots {ids})")
            name = ac.at("action").string()
            if name not in ACTIONS:
                ac.at("action").fail(f'expected one of {", ".join(ACTIONS)}, found "{name}"')
            obj = ac.at("object").integer(0)
            if obj not in objects:
                ac.at("object").fail(f"object {obj} is not among the instance's objects")
            carrying = ac.at("carrying").boolean() if ac.has("carrying") else None
            if fmt == "duet.trajectory/2" and name == "standby" and carrying is None:
                ac.fail('missing key "carrying" (a duet.trajectory/2 standby says whether it carries)')
            if any(a.robot == robot for a in actions):
                ac.at("robot").fail(f"robot {robot} has two actions in one step")
            grasp = None
            if ac.has("grasp"):
                gc = ac.at("grasp")
                if name != "pick":
                    gc.fail(f'is written only for a pick, but the action is "{name}"')
                if scene.grasps is None:
                    gc.fail('is written only in scenes that sample grasps, but the scene has no "grasps"')
                if not isinstance(gc.value, dict):
                    gc.fail(f"expected an object, found {_found(gc.value)}")
                grasp = (_number(gc.at("height")), _number(gc.at("depth")))
            actions.append(Action(robot, name, obj, carrying, grasp))
        mc = sc.at("moving")
        moving = [m.integer(1) for m in mc.items()]
        for i, m in enumerate(moving):
            if m not in ids or m in moving[:i]:
                mc.items()[i].fail(f"expected a robot of the scene listed once, found {m}")
        pc = sc.at("objects_present")
        present = [p.integer(0) for p in pc.items()]
        for i, p in enumerate(present):
            if p not in objects or p in present[:i]:
                pc.items()[i].fail(f"expected an object of the instance listed once, found {p}")
        cc = sc.at("carrying")
        carrying_map: Dict[int, Optional[int]] = {}
        for rid in ids:
            v = cc.at(str(rid))
            if v.value is None:
                carrying_map[rid] = None
            else:
                o = v.integer(0)
                if o not in objects:
                    v.fail(f"object {o} is not among the instance's objects")
                carrying_map[rid] = o
        duration = _number(sc.at("duration_s"), 0.0)
        samples = _samples(sc.at("samples"), width)
        arms, sequential = _arms(sc, moving)
        if scene.coordination == "coordinated" and arms is None:
            sc.fail('missing key "arms" (the scene\'s coordination is "coordinated": every step has its arms)')
        if scene.coordination == "composite" and arms is not None:
            sc.at("arms").fail('is written only in coordinated scenes, but the scene is composite (its '
                               '"coordination" is absent or "composite")')
        steps.append(Step(k, actions, moving, present, carrying_map, duration, samples, arms, sequential))
    makespan = None
    if top.has("makespan_s") and top.value["makespan_s"] is not None:
        makespan = _number(top.at("makespan_s"), 0.0)
    traj = Trajectory(path, os.path.basename(path), fmt, instance, method, success, timed, steps, makespan,
                      scene, objects, target)
    _check_bookkeeping(traj, top)
    return traj


def _check_bookkeeping(traj: Trajectory, top: _Cursor) -> None:
    """The file's own bookkeeping (objects_present, carrying, standby flags) must agree with its
    actions, or the replay would not know which objects are where: bad input, not a violation."""
    holding: Dict[int, Optional[int]] = {r.id: None for r in traj.scene.robots}
    last: Dict[int, Optional[str]] = {r.id: None for r in traj.scene.robots}
    present = set(traj.objects)
    for step in traj.steps:
        sc = top.at("steps").items()[step.index]
        for rid, obj in holding.items():
            if step.carrying[rid] != obj:
                sc.at("carrying").at(str(rid)).fail(
                    f"says {json.dumps(step.carrying[rid])}, but the actions before this step leave robot {rid} "
                    f"holding {json.dumps(obj)}")
        if set(step.present) != present:
            extra, missing = sorted(set(step.present) - present), sorted(present - set(step.present))
            sc.at("objects_present").fail(f"disagrees with the picks before this step (extra {extra}, missing {missing})")
        for i, a in enumerate(step.actions):
            ac = sc.at("actions").items()[i]
            if a.action == "pick":
                if holding[a.robot] is not None:
                    ac.fail(f"robot {a.robot} picks object {a.object} while holding object {holding[a.robot]}")
                if a.object not in present:
                    ac.fail(f"object {a.object} is not in the shelf at this step")
            elif a.action == "place":
                if holding[a.robot] != a.object:
                    ac.fail(f"robot {a.robot} places object {a.object} but holds {json.dumps(holding[a.robot])}")
            else:
                inferred = last[a.robot] == "pick"
                if a.carrying is not None and a.carrying != inferred:
                    ac.at("carrying").fail(f"says {json.dumps(a.carrying)}, but robot {a.robot}'s previous action "
                                           f"was {json.dumps(last[a.robot])}")
                a.carrying = inferred  # duet.trajectory/1: after a pick it carries, after a place it is empty
        for a in step.actions:
            if a.action == "pick":
                holding[a.robot] = a.object
                present.discard(a.object)
            elif a.action == "place":
                holding[a.robot] = None
            last[a.robot] = a.action


def trajectory_paths(args: Sequence[str]) -> List[str]:
    out: List[str] = []
    for a in args:
        if os.path.isdir(a):
            names = sorted(n for n in os.listdir(a) if n.endswith(".json") or n.endswith(".json.gz"))
            if not names:
                raise InputError(a, "no trajectory files (*.json, *.json.gz) in this folder")
            out += [os.path.join(a, n) for n in names]
        else:
            out.append(a)
    return out


# --- findings ---------------------------------------------------------------------------------


@dataclass
class Violation:
    file: str
    kind: str
    step: Optional[int]
    t: Optional[float]
    what: str
    amount: float
    unit: str
    category: Optional[str] = None
    samples: int = 1

    def line(self) -> str:
        where = [] if self.step is None else [f"step {self.step}"]
        if self.t is not None:
            where.append(f"t = {self.t:.3f} s")
        extra = [f"by {self.amount:.6g} {self.unit}"] if self.unit else []
        if self.samples > 1:
            extra.append(f"{self.samples} samples")
        tail = f" ({'; '.join(extra)})" if extra else ""
        return f"{self.file}: {', '.join(where) or 'run'}: {self.kind}: {self.what}{tail}"
    def as_dict(self) -> Dict[str, Any]:
        return {"file": self.file, "kind": self.kind, "category": self.category, "step": self.step, "t": self.t,
                "what": self.what, "amount": self.amount, "unit": self.unit, "samples": self.samples}


@dataclass
class Worst:
    """The worst value of one checked quantity: excess = value − limit (> 0: violated)."""

    excess: float
    value: float
    limit: float
    unit: str
    where: str

    def as_dict(self) -> Dict[str, Any]:
        return {"excess": self.excess, "value": self.value, "limit": self.limit, "unit": self.unit, "where": self.where}


@dataclass
class Report:
    tolerance: float
    violations: List[Violation] = field(default_factory=list)
    worst: Dict[str, Dict[str, Worst]] = field(default_factory=dict)
    # collision: category → (depth, where): the deepest penetration (negative: closest approach)
    deepest: Dict[str, Tuple[float, str]] = field(default_factory=dict)
    clearance: Dict[str, Tuple[float, str]] = field(default_factory=dict)
    runs: List[Dict[str, Any]] = field(default_factory=list)
    samples: int = 0
    steps: int = 0
    tables: bool = True

    def note(self, kind: str, quantity: str, excess: float, value: float, limit: float, unit: str, where: str) -> None:
        per = self.worst.setdefault(kind, {})
        w = per.get(quantity)
        if w is None or excess > w.excess:
            per[quantity] = Worst(float(excess), float(value), float(limit), unit, where)

    def deep(self, category: str, depth: float, where: str) -> None:
        d = self.deepest.get(category)
        if d is None or depth > d[0]:
            self.deepest[category] = (float(depth), where)

    def clear(self, category: str, distance: float, where: str) -> None:
        d = self.clearance.get(category)
        if d is None or distance < d[0]:
            self.clearance[category] = (float(distance), where)


# --- the checks -------------------------------------------------------------------------------


def _fmt_t(t: float) -> str:
    return f"t = {t:.3f} s"


class RunChecker:
    """All checks of one trajectory; appends to a Report."""

    def __init__(self, traj: Trajectory, report: Report, tables: bool = True):
        self.tr, self.rep, self.tables = traj, report, tables
        self.sc = traj.scene
        self.ids = [r.id for r in self.sc.robots]
        self.found: List[Violation] = []
        # all samples of the run, steps concatenated (a step's last sample is the next one's first)
        self.bounds: List[Tuple[int, int]] = []
        start = 0
        for s in traj.steps:
            self.bounds.append((start, start + len(s.samples)))
            start += len(s.samples)
        self.n = start
        if self.n:
            allq = np.concatenate([s.samples for s in traj.steps])
            self.t = allq[:, 0]
            self.q = {rid: allq[:, 1 + 7 * k:8 + 7 * k] for k, rid in enumerate(self.ids)}
            self.frames = {r.id: pm.fk(self.q[r.id], pm.base_transform(r.base, r.yaw)) for r in self.sc.robots}
            self.caps = {rid: pm.pieces_world(f) for rid, f in self.frames.items()}
        self.slabs, self.slab_names, self.slab_support = self._slabs()
        self.shelf_cols = np.flatnonzero(~self.slab_table)
        self.table_cols = np.flatnonzero(self.slab_table)

    # -- helpers --

    def add(self, kind: str, step: Optional[int], t: Optional[float], what: str, amount: float, unit: str,
            category: Optional[str] = None, samples: int = 1) -> None:
        self.found.append(Violation(self.tr.name, kind, step, None if t is None else float(t), what, float(amount),
                                    unit, category, samples))

    def step_of(self, sample: int) -> int:
        """The step whose samples include this index of the concatenated samples."""
        return next(k for k, (a, b) in enumerate(self.bounds) if a <= sample < b)

    def where(self, step: Optional[int], t: Optional[float] = None, extra: str = "") -> str:
        parts = [self.tr.name]
        if step is not None:
            parts.append(f"step {step}")
        if t is not None:
            parts.append(_fmt_t(t))
        return ", ".join(parts) + (f": {extra}" if extra else "")

    def _slabs(self):
        """The shelf's slabs (docs/design.md §3: floor below z = 0, ceiling above the height, side walls, back
        wall beyond the depth, each `wall` thick; the front y < 0 open) and, unless --no-tables, one
        table per robot and slot height: the slots' bounding box grown by SLOT_MATCH, a solid block
        from the robots' mounting plane (the lowest base z) up to the slots' z. The scene has no
        tables (the planner does not model them), so they are their own collision categories."""
        s = self.sc
        w2, t = s.width / 2, s.wall
        boxes = [  # (name, lo, hi, support z or None, table?)
            ("floor", (-w2 - t, 0.0, -t), (w2 + t, s.depth + t, 0.0), 0.0, False),
            ("ceiling", (-w2 - t, 0.0, s.height), (w2 + t, s.depth + t, s.height + t), None, False),
            ("left wall", (-w2 - t, 0.0, -t), (-w2, s.depth + t, s.height + t), None, False),
            ("right wall", (w2, 0.0, -t), (w2 + t, s.depth + t, s.height + t), None, False),
            ("back wall", (-w2 - t, s.depth, -t), (w2 + t, s.depth + t, s.height + t), None, False),
        ]
        mount = min(r.base[2] for r in s.robots)
        for r in s.robots if self.tables else []:
            for z in sorted(set(r.slots[:, 2].tolist())):
                xy = r.slots[r.slots[:, 2] == z, :2]
                lo, hi = xy.min(axis=0) - SLOT_MATCH, xy.max(axis=0) + SLOT_MATCH
                boxes.append((f"table of robot {r.id}", (lo[0], lo[1], min(mount, z - t)), (hi[0], hi[1], z), z, True))
        lo = np.array([b[1] for b in boxes])
        hi = np.array([b[2] for b in boxes])
        support = np.array([np.nan if b[3] is None else b[3] for b in boxes])
        self.slab_table = np.array([b[4] for b in boxes])
        return ((lo + hi) / 2, (hi - lo) / 2), [b[0] for b in boxes], support

    # -- 1, 2: limits --

    def limits(self) -> None:
        sc = self.sc
        for k, step in enumerate(self.tr.steps):
            a, b = self.bounds[k]
            t = self.t[a:b]
            for rid in self.ids:
                q = self.q[rid][a:b]
                over = np.maximum(q - pm.Q_MAX, pm.Q_MIN - q)  # > 0 outside
                self._position(k, rid, t, q, over)
                if not self.tr.timed or len(t) < 2:
                    continue
                dt = np.diff(t)
                v = np.diff(q, axis=0) / dt[:, None]
                self._rate(k, rid, t[1:], v, sc.velocity, "velocity_limit", "rad/s", "|q̇|")
                if len(t) >= 3:
                    acc = 2.0 * np.diff(v, axis=0) / (t[2:] - t[:-2])[:, None]
                    self._rate(k, rid, t[1:-1], acc, sc.acceleration, "acceleration_limit", "rad/s²", "|q̈|")

    def _position(self, k, rid, t, q, over) -> None:
        i, j = np.unravel_index(np.argmax(over), over.shape)
        self.rep.note("position_limit", "excess over [q_min, q_max] (rad)", over[i, j], over[i, j], 0.0, "rad",
                      self.where(k, t[i], f"robot {rid} q{j + 1} = {q[i, j]:.6g}"))
        for j in range(7):
            bad = over[:, j] > POSITION_TOL
            if bad.any():
                i = int(np.argmax(np.where(bad, over[:, j], -np.inf)))
                bound = f"> q_max {pm.Q_MAX[j]:g}" if q[i, j] > pm.Q_MAX[j] else f"< q_min {pm.Q_MIN[j]:g}"
                self.add("position_limit", k, t[i], f"robot {rid} q{j + 1} = {q[i, j]:.6g} {bound}", over[i, j], "rad",
                         samples=int(bad.sum()))

    def _rate(self, k, rid, t, v, lim, kind, unit, sym) -> None:
        mag = np.abs(v)
        ratio = mag / lim
        i, j = np.unravel_index(np.argmax(ratio), ratio.shape)
        self.rep.note(kind, "fraction of the limit", ratio[i, j] - 1.0, ratio[i, j], 1.0, "",
                      self.where(k, t[i], f"robot {rid} joint {j + 1}: {sym} = {mag[i, j]:.6g} {unit}, limit {lim[j]:.6g}"))
        bad = mag > lim * (1 + LIMIT_REL_TOL)
        for j in np.flatnonzero(bad.any(axis=0)):
            i = int(np.argmax(np.where(bad[:, j], ratio[:, j], -np.inf)))
            self.add(kind, k, t[i], f"robot {rid} {sym} of joint {j + 1} = {mag[i, j]:.6g} {unit} > limit {lim[j]:.6g} "
                     f"(×{ratio[i, j]:.4f})", mag[i, j] - lim[j], unit, samples=int(bad[:, j].sum()))

    # -- 3: continuity --

    def continuity(self) -> None:
        prev = None
        for k, step in enumerate(self.tr.steps):
            a, b = self.bounds[k]
            t = self.t[a:b]
            for rid, robot in zip(self.ids, self.sc.robots):
                q = self.q[rid][a:b]
                if prev is None:
                    ref, what = robot.standby, "first sample differs from the scene's standby"
                else:
                    ref, what = self.q[rid][prev - 1], "first sample differs from the previous step's last"
                err = float(np.max(np.abs(q[0] - ref)))
                self.rep.note("continuity", "join (rad)", err - CONTINUITY_TOL, err, CONTINUITY_TOL, "rad",
                              self.where(k, t[0], f"robot {rid}"))
                if err > CONTINUITY_TOL:
                    j = int(np.argmax(np.abs(q[0] - ref)))
                    self.add("continuity", k, t[0], f"robot {rid}: {what} (q{j + 1}: {q[0, j]:.9g} vs {ref[j]:.9g})",
                             err, "rad")
                if rid not in step.moving and step.arms is None:  # with `arms`: the coordination check
                    hold = float(np.max(np.abs(q - q[0])))
                    self.rep.note("continuity", "still robot moves (rad)", hold - CONTINUITY_TOL, hold, CONTINUITY_TOL,
                                  "rad", self.where(k, None, f"robot {rid}"))
                    if hold > CONTINUITY_TOL:
                        i = int(np.argmax(np.max(np.abs(q - q[0]), axis=1)))
                        self.add("continuity", k, t[i], f"robot {rid} is not in moving but moves", hold, "rad")
                if self.tr.timed and len(t) >= 2:
                    for end, (i0, i1) in (("start", (0, 1)), ("end", (-2, -1))):
                        dt = t[i1] - t[i0]
                        slack = self.sc.acceleration * dt * dt + CONTINUITY_TOL
                        dq = np.abs(q[i1] - q[i0])
                        excess = dq - slack
                        j = int(np.argmax(excess))
                        self.rep.note("continuity", "rest at start and end (rad)", excess[j], dq[j], slack[j], "rad",
                                      self.where(k, t[i1], f"robot {rid} q{j + 1} at the {end}"))
                        if excess[j] > 0:
                            self.add("continuity", k, t[i1], f"robot {rid} does not {end} at rest: |Δq{j + 1}| = "
                                     f"{dq[j]:.6g} rad over {dt:.4g} s > a_max·dt² = {slack[j]:.6g}", excess[j], "rad")
            prev = b

    # -- 4, 5: grasps and places; the carried objects' poses --

    def events(self) -> None:
        """Walks the steps: grasps at the end of picks, places at the end of places; fills
        self.carry (robot → per-sample object pose while carried) and the placed objects."""
        sc = self.sc
        self.carried: Dict[int, Dict[str, np.ndarray]] = {}
        for rid in self.ids:
            self.carried[rid] = {"obj": np.full(self.n, -1), "base": np.zeros((self.n, 3)), "axis": np.zeros((self.n, 3))}
        self.placed_at: List[Tuple[int, int, np.ndarray, np.ndarray]] = []  # (step released, object, base, axis)
        self.released_hand: List[Tuple[int, int, int, int]] = []  # (robot, object, from step, to step incl.)
        self.carries: List[Dict[str, Any]] = []
        attach: Dict[int, Tuple[int, np.ndarray, np.ndarray, int]] = {}  # robot → (obj, base_local, axis_local, g0)
        used_slots: Dict[Tuple[int, int], Tuple[int, int]] = {}
        places: List[Dict[str, Any]] = []
        for k, step in enumerate(self.tr.steps):
            a, b = self.bounds[k]
            g = b - 1  # the step's last sample
            for act in step.actions:
                tcp = self.frames[act.robot][g, pm.TCP]
                rot, pos = tcp[:3, :3], tcp[:3, 3]
                obj = self.tr.objects[act.object]
                if act.action == "pick":
                    if act.grasp is None:
                        goal = np.array([obj.x, obj.y, sc.grasp_height])
                        point = f"({obj.x:g}, {obj.y:g}, {sc.grasp_height:g})"
                    else:  # H above the base, D short of the axis along the approach (the TCP's z)
                        height, depth = act.grasp
                        goal = np.array([obj.x, obj.y, height]) - depth * rot[:, 2]
                        point = (f"({goal[0]:.4f}, {goal[1]:.4f}, {goal[2]:.4f}: height {height:g}, depth "
                                 f"{depth:g})")
                        self._grasp_hold(k, act, obj, height, depth)
                    err = float(np.linalg.norm(pos - goal))
                    approach = float(math.asin(min(1.0, abs(rot[2, 2]))))
                    opening = float(math.asin(min(1.0, abs(rot[2, 1]))))
                    w = self.where(k, self.t[g], f"robot {act.robot} picks object {act.object}")
                    self.rep.note("grasp", "TCP offset from the grasp point (m)", err - GRASP_POS_TOL, err, GRASP_POS_TOL, "m", w)
                    self.rep.note("grasp", "approach axis off horizontal (rad)", approach - ANGLE_TOL, approach, ANGLE_TOL, "rad", w)
                    self.rep.note("grasp", "opening axis off horizontal (rad)", opening - ANGLE_TOL, opening, ANGLE_TOL, "rad", w)
                    if err > GRASP_POS_TOL:
                        self.add("grasp", k, self.t[g], f"robot {act.robot}'s TCP is {err * 1000:.2f} mm from object "
                                 f"{act.object}'s grasp point {point}", err, "m")
                    if approach > ANGLE_TOL:
                        self.add("grasp", k, self.t[g], f"robot {act.robot}'s approach axis (TCP z) is {approach:.4f} rad "
                                 f"off horizontal at the pick of object {act.object}", approach - ANGLE_TOL, "rad")
                    if opening > ANGLE_TOL:
                        self.add("grasp", k, self.t[g], f"robot {act.robot}'s opening axis (TCP y) is {opening:.4f} rad "
                                 f"off horizontal at the pick of object {act.object}", opening - ANGLE_TOL, "rad")
                    # rigidly attached from here: the object's base centre and axis in the TCP frame
                    base_local = rot.T @ (np.array([obj.x, obj.y, 0.0]) - pos)
                    axis_local = rot.T @ np.array([0.0, 0.0, 1.0])
                    attach[act.robot] = (act.object, base_local, axis_local, g)
                elif act.action == "place":
                    oid, base_local, axis_local, g0 = attach.pop(act.robot)
                    self._carry(act.robot, oid, base_local, axis_local, g0, g, placed=True)
                    base = rot @ base_local + pos
                    axis = rot @ axis_local
                    places.append(self._place(k, act.robot, obj, base, axis, used_slots))
                    self.placed_at.append((k, oid, base, axis))
                    nxt = next((j for j in range(k + 1, len(self.tr.steps))
                                if any(x.robot == act.robot for x in self.tr.steps[j].actions)), len(self.tr.steps) - 1)
                    self.released_hand.append((act.robot, oid, k + 1, nxt))
        for rid, (oid, base_local, axis_local, g0) in attach.items():  # still carried when the run ends
            self._carry(rid, oid, base_local, axis_local, g0, self.n - 1, placed=False)
        self.places = places

    def _grasp_hold(self, k: int, act: Action, obj: Obj, height: float, depth: float) -> None:
        """A pick's recorded grasp against the scene's grasps: its depth in [0, PAD_HALF_DEPTH] (the
        object's axis between the finger pads), its height in [floor_clearance, h − top_clearance]."""
        grasps = self.sc.grasps
        assert grasps is not None  # the loader refuses "grasp" in scenes without "grasps"
        g = self.bounds[k][1] - 1
        w = self.where(k, self.t[g], f"robot {act.robot} picks object {act.object}")
        # excess over the nearer end of the range (> 0: outside it)
        d_excess = max(-depth, depth - PAD_HALF_DEPTH) + 0.0
        self.rep.note("grasp", "grasp depth outside [0, half the pads' depth] (m)", d_excess, depth,
                      PAD_HALF_DEPTH if depth > PAD_HALF_DEPTH / 2 else 0.0, "m", w)
        if d_excess > 0:
            self.add("grasp", k, self.t[g], f"robot {act.robot}'s grasp of object {act.object} is {depth * 1000:.2f} mm "
                     f"deep, outside [0, {PAD_HALF_DEPTH * 1000:g}] mm (the object's axis between the finger pads)",
                     d_excess, "m")
        lo, hi = grasps.floor_clearance, obj.h - grasps.top_clearance
        h_excess = max(lo - height, height - hi) + 0.0
        self.rep.note("grasp", "grasp height outside [floor_clearance, h − top_clearance] (m)",
                      h_excess - GRASP_HEIGHT_TOL, height, hi if height - hi > lo - height else lo, "m", w)
        if h_excess > GRASP_HEIGHT_TOL:
            side = "above h − top_clearance" if height > hi else "below floor_clearance"
            self.add("grasp", k, self.t[g], f"robot {act.robot}'s grasp of object {act.object} is at height "
                     f"{height:g} m, {side} (allowed {lo:g} … {hi:g} m for its h = {obj.h:g} m)", h_excess, "m")

    def _carry(self, rid, oid, base_local, axis_local, g0, g1, placed) -> None:
        f = self.frames[rid][g0:g1 + 1, pm.TCP]
        rot, pos = f[:, :3, :3], f[:, :3, 3]
        c = self.carried[rid]
        c["obj"][g0:g1 + 1] = oid
        c["base"][g0:g1 + 1] = np.einsum("sij,j->si", rot, base_local) + pos
        c["axis"][g0:g1 + 1] = np.einsum("sij,j->si", rot, axis_local)
        self.carries.append({"robot": rid, "object": oid, "g0": g0, "g1": g1, "placed": placed})
        bound = self.sc.carried_tilt_max
        if bound is None or g1 < g0:
            return
        # The scene's upright bound, on every sample from the grasp to the release.
        tilt = np.arccos(np.clip(c["axis"][g0:g1 + 1, 2], -1.0, 1.0))
        i = int(np.argmax(tilt))
        worst = float(tilt[i])
        k = self.step_of(g0 + i)
        self.rep.note("carried_tilt", "carried object's axis off vertical (rad)", worst - bound - TILT_TOL, worst,
                      bound + TILT_TOL, "rad", self.where(k, self.t[g0 + i], f"robot {rid} carries object {oid}"))
        if worst > bound + TILT_TOL:
            self.add("carried_tilt", k, self.t[g0 + i], f"robot {rid} carries object {oid} tilted "
                     f"{math.degrees(worst):.2f} deg from upright, beyond the scene's {math.degrees(bound):g} deg",
                     worst - bound, "rad")

    def _place(self, k, rid, obj, base, axis, used_slots) -> Dict[str, Any]:
        robot = next(r for r in self.sc.robots if r.id == rid)
        tilt = float(math.acos(max(-1.0, min(1.0, axis[2]))))
        rest = base if axis[2] >= 0 else base + obj.h * axis  # the lower end face: the top, if inverted
        g = self.bounds[k][1] - 1
        w = self.where(k, self.t[g], f"robot {rid} places object {obj.id}")
        self.rep.note("upright_place", "axis off vertical (rad)", tilt - ANGLE_TOL, tilt, ANGLE_TOL, "rad", w)
        if tilt > ANGLE_TOL:
            state = "upside down" if tilt > math.pi / 2 else "tilted"
            self.add("upright_place", k, self.t[g], f"robot {rid} places object {obj.id} {state}: axis "
                     f"{tilt:.4f} rad ({math.degrees(tilt):.1f}°) from vertical", tilt - ANGLE_TOL, "rad")
        info = {"step": k, "robot": rid, "object": obj.id, "slot": None, "tilt_rad": tilt,
                "rest": [float(v) for v in rest]}
        if len(robot.slots) == 0:
            self.add("upright_place", k, self.t[g], f"robot {rid} has no place slots", 0.0, "")
            return info
        dxy = np.linalg.norm(robot.slots[:, :2] - rest[:2], axis=1)
        i = int(np.argmin(dxy))
        dz = float(rest[2] - robot.slots[i, 2])
        info.update({"slot": i if dxy[i] <= SLOT_MATCH else None, "dxy_m": float(dxy[i]), "dz_m": dz})
        self.rep.note("upright_place", "base off the slot's centre (m)", dxy[i] - SLOT_TOL, dxy[i], SLOT_TOL, "m", w)
        self.rep.note("upright_place", "base above (+) or below (−) the slot (m)", abs(dz) - SLOT_TOL, dz, SLOT_TOL, "m", w)
        if dxy[i] > SLOT_MATCH:
            self.add("upright_place", k, self.t[g], f"robot {rid} releases object {obj.id} at ({rest[0]:.4f}, {rest[1]:.4f}, "
                     f"{rest[2]:.4f}), on none of its slots (nearest: slot {i}, {dxy[i] * 1000:.1f} mm away)", dxy[i], "m")
            return info
        if dxy[i] > SLOT_TOL:
            self.add("upright_place", k, self.t[g], f"object {obj.id}'s base is {dxy[i] * 1000:.2f} mm from the centre "
                     f"of robot {rid}'s slot {i}", dxy[i] - SLOT_TOL, "m")
        if abs(dz) > SLOT_TOL:
            self.add("upright_place", k, self.t[g], f"object {obj.id}'s base is {abs(dz) * 1000:.2f} mm "
                     f"{'above' if dz > 0 else 'below'} robot {rid}'s slot {i}", abs(dz) - SLOT_TOL, "m")
        key = (rid, i)
        if key in used_slots:
            first_step, first_obj = used_slots[key]
            self.add("slot_reuse", k, self.t[g], f"robot {rid}'s slot {i} gets object {obj.id}, but object {first_obj} "
                     f"was placed there in step {first_step}", 0.0, "")
        else:
            used_slots[key] = (k, obj.id)
        return info

    # -- 7: makespan --

    def makespan(self, records: Optional[Dict[Tuple[str, str], Any]]) -> None:
        sc = self.sc
        for k, step in enumerate(self.tr.steps):
            if not self.tr.timed:
                break
            gripper = max([sc.close_s if a.action == "pick" else sc.open_s if a.action == "place" else 0.0
                           for a in step.actions] + [0.0])
            motion = float(step.samples[-1, 0] - step.samples[0, 0])
            err = abs(step.duration - (motion + gripper))
            self.rep.note("makespan", "step duration − (motion + gripper) (s)", err - MAKESPAN_TOL, err, MAKESPAN_TOL, "s",
                          self.where(k))
            if err > MAKESPAN_TOL:
                self.add("makespan", k, None, f"duration_s {step.duration:.9g} differs from the motion "
                         f"({motion:.9g} s) + gripper ({gripper:g} s)", err, "s")
        total = math.fsum(s.duration for s in self.tr.steps)
        if self.tr.makespan is None:
            if self.tr.success and self.tr.timed:
                self.add("makespan", None, None, "a successful timed run without makespan_s", 0.0, "")
        else:
            err = abs(self.tr.makespan - total)
            self.rep.note("makespan", "makespan_s − Σ duration_s (s)", err - MAKESPAN_TOL, err, MAKESPAN_TOL, "s", self.where(None))
            if err > MAKESPAN_TOL:
                self.add("makespan", None, None, f"makespan_s {self.tr.makespan:.12g} differs from the sum of the steps' "
                         f"duration_s {total:.12g}", err, "s")
        if records is not None:
            rec = records.get((self.tr.instance, self.tr.method))
            if rec is None:
                return
            mine, theirs = self.tr.makespan, rec.makespan_s
            if mine is None and theirs is None:
                return
            if mine is None or theirs is None:
                self.add("makespan", None, None, f"the results record ({rec.file}:{rec.line}) has makespan_s "
                         f"{theirs!r}, the trajectory {mine!r}", 0.0, "")
                return
            err = abs(mine - theirs)
            self.rep.note("makespan", "makespan_s − results record (s)", err - MAKESPAN_TOL, err, MAKESPAN_TOL, "s",
                          self.where(None))
            if err > MAKESPAN_TOL:
                self.add("makespan", None, None, f"makespan_s {mine:.12g} differs from the results record's {theirs:.12g} "
                         f"({rec.file}:{rec.line})", err, "s")

    # -- 8: coordinated steps --

    def coordination(self, records: Optional[Dict[Tuple[str, str], Any]]) -> None:
        """Steps with `arms` (coordinated scenes): each listed arm holds its start configuration (the
        step's first sample) at every sample up to its delay_s and its goal (the step's last sample) from
        delay_s + duration_s on; the robots not listed hold still; the step's last sample is at
        max(delay_s + duration_s). With --results, the arms are the record's step_arms. `timed: false`
        files keep only the check of the robots not listed (their times mean nothing)."""
        tol = COORDINATION_HOLD_TOL
        for k, step in enumerate(self.tr.steps):
            if step.arms is None:
                continue
            a, b = self.bounds[k]
            t = self.t[a:b]
            listed = {arm.robot: arm for arm in step.arms}
            for rid in self.ids:
                q = self.q[rid][a:b]
                from_start = np.max(np.abs(q - q[0]), axis=1)
                arm = listed.get(rid)
                if arm is None:
                    i = int(np.argmax(from_start))
                    self.rep.note("coordination", "robot not in arms moves (rad)", from_start[i] - tol, from_start[i],
                                  tol, "rad", self.where(k, t[i], f"robot {rid}"))
                    if from_start[i] > tol:
                        self.add("coordination", k, t[i], f"robot {rid} is not in arms but moves", from_start[i], "rad",
                                 samples=int((from_start > tol).sum()))
                    continue
                if not self.tr.timed:
                    continue
                for quantity, mask, dev, what in (
                        ("delayed arm moves before its delay (rad)", t <= arm.delay, from_start,
                         f"robot {rid} moves before its delay_s {arm.delay:.6g} s (from its start configuration)"),
                        ("arm moves after its end (rad)", t >= arm.end, np.max(np.abs(q - q[-1]), axis=1),
                         f"robot {rid} moves after its end, delay_s + duration_s = {arm.end:.6g} s (from its goal)")):
                    if not mask.any():
                        continue
                    d = np.where(mask, dev, -np.inf)
                    i = int(np.argmax(d))
                    self.rep.note("coordination", quantity, d[i] - tol, d[i], tol, "rad", self.where(k, t[i], f"robot {rid}"))
                    if d[i] > tol:
                        self.add("coordination", k, t[i], what, d[i], "rad", samples=int((d > tol).sum()))
            if not self.tr.timed:
                continue
            end = max(arm.end for arm in step.arms)
            err = abs(float(t[-1]) - end)
            self.rep.note("coordination", "last sample − max(delay + duration) (s)", err - COORDINATION_END_TOL, err,
                          COORDINATION_END_TOL, "s", self.where(k))
            if err > COORDINATION_END_TOL:
                self.add("coordination", k, t[-1], f"the step's motion ends at t = {t[-1]:.9g} s, not at "
                         f"max(delay_s + duration_s) = {end:.9g} s", err, "s")
        rec = records.get((self.tr.instance, self.tr.method)) if records is not None else None
        if rec is None:
            return
        mine = [None if s.arms is None else (tuple((x.robot, x.duration, x.delay) for x in s.arms), s.sequential)
                for s in self.tr.steps]
        theirs = getattr(rec, "step_arms", None)
        if theirs is None:  # composite scenes, and unsuccessful runs (the record keeps none)
            return
        theirs = [(tuple((x.robot, x.duration_s, x.delay_s) for x in e.arms), e.sequential) for e in theirs]
        if len(theirs) != len(mine):
            self.add("coordination", None, None, f"the results record ({rec.file}:{rec.line}) has {len(theirs)} "
                     f"step_arms entries for {len(mine)} steps", 0.0, "")
            return

        def text(e) -> str:
            arms = ", ".join(f"robot {r} {d!r} s from {w!r} s" for r, d, w in e[0])
            return f"[{arms}]{', sequential' if e[1] else ''}"

        for k, (m, r) in enumerate(zip(mine, theirs)):
            if m is None:
                self.add("coordination", k, None, f"the step has no arms, but the results record's step_arms/{k} is "
                         f"{text(r)} ({rec.file}:{rec.line})", 0.0, "")
            elif m != r:
                self.add("coordination", k, None, f"the step's arms {text(m)} differ from the results record's "
                         f"step_arms/{k} {text(r)} ({rec.file}:{rec.line})", 0.0, "")

    # -- 6: collisions --

    def collisions(self) -> None:
        """Every sample, raw geometry. For each category the pairs whose bounding spheres come within
        NEAR get an exact distance; penetrations deeper than the tolerance are violations."""
        if not self.n:
            return
        self._support_masks()
        for k, step in enumerate(self.tr.steps):
            a, b = self.bounds[k]
            self._collide_step(k, step, a, b)

    def _support_masks(self) -> None:
        """Per robot and sample, whether the slabs an object rests on (the shelf floor, the tables) are
        exempt for its carried object: in the collision check while its lowest point is within
        SUPPORT_ALLOWANCE of the slab's top; in min_clearance while it is within SUPPORT_RADIUS
        (sideways) of where it was picked or where it is released."""
        centre, half = self.slabs
        support = np.flatnonzero(~np.isnan(self.slab_support))
        self.support_exempt: Dict[int, np.ndarray] = {}  # (n, slabs) collision exemptions
        self.support_exempt_clear: Dict[int, np.ndarray] = {}
        for rid in self.ids:
            c = self.carried[rid]
            nb = len(self.slab_names)
            ex = np.zeros((self.n, nb), bool)
            exc = np.zeros((self.n, nb), bool)
            held = c["obj"] >= 0
            if held.any():
                r, h = self._radii(c["obj"])
                low = self._lowest(c["base"], c["axis"], r, h)
                for j in support:
                    ex[:, j] = held & (np.abs(low - self.slab_support[j]) <= SUPPORT_ALLOWANCE)
            for carry in (x for x in self.carries if x["robot"] == rid):
                sl = slice(carry["g0"], carry["g1"] + 1)
                base = c["base"][sl]
                r, h = self._radii(c["obj"][sl])
                low = self._lowest(base, c["axis"][sl], r, h)
                start, end = base[0, :2], base[-1, :2]
                # still beside where it was picked (it has not yet moved SUPPORT_RADIUS sideways), or
                # already beside where it is released (it will not move that far from it again)
                near = ~np.logical_or.accumulate(np.linalg.norm(base[:, :2] - start, axis=1) > SUPPORT_RADIUS)
                if carry["placed"]:
                    far = np.linalg.norm(base[:, :2] - end, axis=1) > SUPPORT_RADIUS
                    near |= ~np.logical_or.accumulate(far[::-1])[::-1]
                for j in support:
                    exc[sl, j] |= near
            self.support_exempt[rid] = ex
            self.support_exempt_clear[rid] = exc

    def _radii(self, ids: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        r = np.array([self.tr.objects[int(i)].r if i >= 0 else 0.0 for i in np.atleast_1d(ids)])
        h = np.array([self.tr.objects[int(i)].h if i >= 0 else 0.0 for i in np.atleast_1d(ids)])
        return r, h

    @staticmethod
    def _lowest(base, axis, r, h) -> np.ndarray:
        tilt = np.sqrt(np.maximum(0.0, 1.0 - axis[:, 2] ** 2))
        ends = np.minimum(base[:, 2], base[:, 2] + h * axis[:, 2])
        return ends - r * tilt

    def _statics(self, k: int, step: Step):
        """Objects standing still during step k: the shelf's present objects and the released ones."""
        names, base, axis, r, h, ids = [], [], [], [], [], []
        for oid in step.present:
            o = self.tr.objects[oid]
            names.append(f"object {oid}")
            base.append((o.x, o.y, 0.0))
            axis.append((0.0, 0.0, 1.0))
            r.append(o.r), h.append(o.h), ids.append(oid)
        for ks, oid, b, ax in self.placed_at:
            if ks < k:
                o = self.tr.objects[oid]
                names.append(f"object {oid} (released)")
                base.append(b), axis.append(ax), r.append(o.r), h.append(o.h), ids.append(oid)
        return (names, np.array(base, float).reshape(-1, 3), np.array(axis, float).reshape(-1, 3), np.array(r, float),
                np.array(h, float), ids)

    def _hand_exempt(self, k: int, step: Step, rid: int) -> set:
        out = {a.object for a in step.actions if a.robot == rid and a.action == "pick"}
        out |= {oid for (r, oid, k0, k1) in self.released_hand if r == rid and k0 <= k <= k1}
        return out

    def _report_pairs(self, k, category, sd, t, label, *, exempt=None, clear_exempt=None) -> None:
        """sd (S, X): signed distances of X pairs at each sample (inf: farther than NEAR); label(x) names
        pair x. Violations are grouped by pair within the step; the deepest goes to the report."""
        if sd.size == 0:
            return
        tol = self.rep.tolerance
        sd_c = sd if exempt is None else np.where(exempt, np.inf, sd)
        if np.isfinite(sd_c).any():
            i, x = np.unravel_index(np.argmin(sd_c), sd_c.shape)
            self.rep.deep(category, -sd_c[i, x], self.where(k, t[i], label(x)))
        bad = sd_c < -tol
        for x in np.flatnonzero(bad.any(axis=0)):
            i = int(np.argmin(sd_c[:, x]))
            self.add("collision", k, t[i], f"{category}: {label(x)} penetrate {-sd_c[i, x] * 1000:.2f} mm",
                     -sd_c[i, x], "m", category, samples=int(bad[:, x].sum()))
        if category in CLEARANCE_CATEGORIES:
            sd_k = sd if clear_exempt is None else np.where(clear_exempt, np.inf, sd)
            if np.isfinite(sd_k).any():
                i, x = np.unravel_index(np.argmin(sd_k), sd_k.shape)
                self.rep.clear(category, sd_k[i, x], self.where(k, t[i], label(x)))

    def _collide_step(self, k: int, step: Step, a: int, b: int) -> None:
        t = self.t[a:b]
        s = b - a
        centre, half = self.slabs
        names, sbase, saxis, sr, sh, sids = self._statics(k, step)
        pn = pm.PIECE_NAME
        carried = {}
        for rid in self.ids:
            oid = step.carrying[rid]  # held through the step (a pick attaches at its end, a place releases at its end)
            if oid is not None:
                c = self.carried[rid]
                assert (c["obj"][a:b] == oid).all()
                o = self.tr.objects[oid]
                carried[rid] = (oid, c["base"][a:b], c["axis"][a:b], np.full(s, o.r), np.full(s, o.h))
        for rid in self.ids:
            p0, p1 = self.caps[rid][0][a:b], self.caps[rid][1][a:b]
            mid = (p0 + p1) / 2
            rb = np.linalg.norm(p1 - p0, axis=-1) / 2 + pm.PIECE_RADIUS  # (S, P) bounding-sphere radii
            rad = pm.PIECE_RADIUS
            # arm pieces vs the shelf's slabs and the slot tables
            lb = pm.sd_box(mid[:, :, None, :], centre, half) - rb[:, :, None]
            sd = self._exact(lb, lambda idx: pm.segment_min(
                p0[idx[0], idx[1]], p1[idx[0], idx[1]],
                lambda p: pm.sd_box(p, centre[idx[2]], half[idx[2]])) - rad[idx[1]])
            for category, cols in (("arm-shelf", self.shelf_cols), ("arm-table", self.table_cols)):
                self._report_pairs(k, category, sd[:, :, cols].reshape(s, -1), t,
                                   lambda x, rid=rid, cols=cols: f"robot {rid} {pn[x // len(cols)]} and the "
                                                                 f"{self.slab_names[cols[x % len(cols)]]}")
            # arm pieces vs still objects
            if len(names):
                lb = pm.sd_cylinder(mid[:, :, None, :], sbase, saxis, sr, sh) - rb[:, :, None]
                sd = self._exact(lb, lambda idx: pm.segment_min(
                    p0[idx[0], idx[1]], p1[idx[0], idx[1]],
                    lambda p: pm.sd_cylinder(p, sbase[idx[2]], saxis[idx[2]], sr[idx[2]], sh[idx[2]])) - rad[idx[1]])
                hand_ok = self._hand_exempt(k, step, rid)
                ex = np.zeros((1,) + sd.shape[1:], bool)
                for o, oid in enumerate(sids):
                    if oid in hand_ok:  # the pick's target, or the object this hand has just released
                        ex[0, pm.HAND_PIECES, o] = True
                self._report_pairs(k, "arm-object", sd.reshape(s, -1), t,
                                   lambda x, rid=rid: f"robot {rid} {pn[x // len(names)]} and {names[x % len(names)]}",
                                   exempt=np.broadcast_to(ex, sd.shape).reshape(s, -1))
            # self-collision: bodies at least three apart
            i, j = pm.SELF_PAIRS[:, 0], pm.SELF_PAIRS[:, 1]
            sd = pm.segment_segment_distance(p0[:, i], p1[:, i], p0[:, j], p1[:, j]) - rad[i] - rad[j]
            sd = np.where(sd < NEAR, sd, np.inf)
            self._report_pairs(k, "self", sd, t, lambda x, rid=rid: f"robot {rid} {pn[i[x]]} and {pn[j[x]]}")
            # arm vs arm
            for rid2 in self.ids:
                if rid2 <= rid:
                    continue
                q0, q1 = self.caps[rid2][0][a:b], self.caps[rid2][1][a:b]
                mid2 = (q0 + q1) / 2
                rb2 = np.linalg.norm(q1 - q0, axis=-1) / 2 + pm.PIECE_RADIUS
                lb = np.linalg.norm(mid[:, :, None] - mid2[:, None], axis=-1) - rb[:, :, None] - rb2[:, None]
                sd = self._exact(lb, lambda idx: pm.segment_segment_distance(
                    p0[idx[0], idx[1]], p1[idx[0], idx[1]], q0[idx[0], idx[2]], q1[idx[0], idx[2]])
                    - rad[idx[1]] - rad[idx[2]])
                sd = np.where(sd < NEAR, sd, np.inf)
                npc = len(pn)
                self._report_pairs(k, "arm-arm", sd.reshape(s, -1), t,
                                   lambda x, rid=rid, rid2=rid2: f"robot {rid} {pn[x // npc]} and robot {rid2} {pn[x % npc]}")
        for rid, (oid, base, axis, r, h) in carried.items():
            self._collide_carried(k, step, a, b, t, rid, oid, base, axis, r, h, carried, (names, sbase, saxis, sr, sh))

    @staticmethod
    def _exact(lb: np.ndarray, exact) -> np.ndarray:
        """lb: lower bounds of the signed distances (any shape); the pairs under NEAR get exact(idx)."""
        sd = np.full(lb.shape, np.inf)
        idx = np.nonzero(lb < NEAR)
        if len(idx[0]):
            sd[idx] = exact(idx)
        return sd

    def _collide_carried(self, k, step, a, b, t, rid, oid, base, axis, r, h, carried, statics) -> None:
        s = b - a
        centre, half = self.slabs
        names, sbase, saxis, sr, sh = statics
        bound = np.sqrt(r ** 2 + (h / 2) ** 2)  # the carried cylinder's bounding sphere
        cmid = base + axis * (h / 2)[:, None]
        what = f"object {oid} (carried by robot {rid})"
        # vs the shelf's slabs and the tables
        lb = pm.sd_box(cmid[:, None, :], centre, half) - bound[:, None]
        sd = self._exact(lb, lambda idx: pm.cylinder_box(base[idx[0]], axis[idx[0]], r[idx[0]], h[idx[0]],
                                                         centre[idx[1]], half[idx[1]]))
        for category, cols in (("carried-shelf", self.shelf_cols), ("carried-table", self.table_cols)):
            self._report_pairs(k, category, sd[:, cols], t, lambda x, cols=cols: f"{what} and the {self.slab_names[cols[x]]}",
                               exempt=self.support_exempt[rid][a:b][:, cols],
                               clear_exempt=self.support_exempt_clear[rid][a:b][:, cols])
        # vs still objects; vs the objects the arms of higher ids carry (each such pair once)
        still = [(names[o], np.broadcast_to(sbase[o], (s, 3)), np.broadcast_to(saxis[o], (s, 3)),
                  np.full(s, sr[o]), np.full(s, sh[o])) for o in range(len(names))]
        moving = [(f"object {c[0]} (carried by robot {r2})",) + c[1:] for r2, c in carried.items() if r2 > rid]
        for category, others in (("carried-object", still), ("carried-carried", moving)):
            if not others:
                continue
            ob = np.stack([o[1] for o in others], axis=1)  # (S, O, 3)
            oa = np.stack([o[2] for o in others], axis=1)
            orad = np.stack([o[3] for o in others], axis=1)
            oh = np.stack([o[4] for o in others], axis=1)
            omid = ob + oa * (oh / 2)[..., None]
            lb = np.linalg.norm(omid - cmid[:, None], axis=-1) - bound[:, None] - np.sqrt(orad ** 2 + (oh / 2) ** 2)
            sd = self._exact(lb, lambda idx, ob=ob, oa=oa, orad=orad, oh=oh: pm.cylinder_cylinder(
                base[idx[0]], axis[idx[0]], r[idx[0]], h[idx[0]], ob[idx], oa[idx], orad[idx], oh[idx]))
            self._report_pairs(k, category, sd, t, lambda x, others=others: f"{what} and {others[x][0]}")
        # vs the arms' pieces: the other arms whole, its own arm but the hand and fingers
        for rid2 in self.ids:
            p0, p1 = self.caps[rid2][0][a:b], self.caps[rid2][1][a:b]
            mid = (p0 + p1) / 2
            rb = np.linalg.norm(p1 - p0, axis=-1) / 2 + pm.PIECE_RADIUS
            lb = np.linalg.norm(mid - cmid[:, None], axis=-1) - rb - bound[:, None]
            if rid2 == rid:
                lb[:, pm.HAND_PIECES] = np.inf
            sd = self._exact(lb, lambda idx: pm.segment_min(
                p0[idx], p1[idx], lambda p: pm.sd_cylinder(p, base[idx[0]], axis[idx[0]], r[idx[0]], h[idx[0]]))
                - pm.PIECE_RADIUS[idx[1]])
            category = "carried-self" if rid2 == rid else "carried-arm"
            self._report_pairs(k, category, sd, t,
                               lambda x, rid2=rid2: f"{what} and robot {rid2} {pm.PIECE_NAME[x]}")

    # -- all --

    def run(self, records) -> List[Violation]:
        if self.n:
            self.limits()
            self.continuity()
            self.events()
            self.collisions()
        else:
            self.places = []
        self.makespan(records)
        self.coordination(records)
        return self.found


# --- the command line -------------------------------------------------------------------------


def check(trajectories: Sequence[Trajectory], records=None, tolerance: float = COLLISION_TOL,
          tables: bool = True) -> Report:
    report = Report(tolerance, tables=tables)
    for tr in trajectories:
        found = RunChecker(tr, report, tables)
        v = found.run(records)
        report.violations += v
        report.steps += len(tr.steps)
        report.samples += sum(len(s.samples) for s in tr.steps)
        counts = {kind: sum(1 for x in v if x.kind == kind) for kind in KINDS}
        report.runs.append({"file": tr.name, "path": tr.path, "instance": tr.instance, "method": tr.method,
                            "success": tr.success, "steps": len(tr.steps),
                            "samples": sum(len(s.samples) for s in tr.steps),
                            "violations": {k: n for k, n in counts.items() if n}, "places": found.places})
    return report


def summary_dict(report: Report) -> Dict[str, Any]:
    counts = {kind: sum(1 for v in report.violations if v.kind == kind) for kind in KINDS}
    return _rounded({
        "format": SUMMARY_FORMAT,
        "runs": len(report.runs), "steps": report.steps, "samples": report.samples,
        "violations": counts,
        "worst": {kind: {q: w.as_dict() for q, w in report.worst.get(kind, {}).items()} for kind in KINDS},
        "collision": {c: {"violations": sum(1 for v in report.violations if v.category == c),
                          "deepest_m": report.deepest[c][0] if c in report.deepest else None,
                          "where": report.deepest[c][1] if c in report.deepest else None} for c in CATEGORIES},
        "min_clearance": {c: {"m": report.clearance[c][0], "where": report.clearance[c][1]} if c in report.clearance
                          else None for c in CLEARANCE_CATEGORIES},
        "tolerances": {"position_rad": POSITION_TOL, "limits_relative": LIMIT_REL_TOL, "continuity_rad": CONTINUITY_TOL,
                       "grasp_m": GRASP_POS_TOL, "angle_rad": ANGLE_TOL, "slot_m": SLOT_TOL,
                       "slot_match_m": SLOT_MATCH, "support_allowance_m": SUPPORT_ALLOWANCE,
                       "collision_m": report.tolerance, "makespan_s": MAKESPAN_TOL, "near_m": NEAR,
                       "coordination_rad": COORDINATION_HOLD_TOL, "coordination_end_s": COORDINATION_END_TOL,
                       "support_radius_m": SUPPORT_RADIUS},
        "model": {"capsules": "panda.md's franka_ros capsules, raw radii",
                  "fingers": "two capsules per finger box (inside it; at most "
                             f"{pm.FINGER_UNDERESTIMATE_M * 1000:.1f} mm short at its corners)",
                  "cylinder_lines": pm.CYLINDER_LINES, "line_search_iterations": pm.GSS_ITERATIONS,
                  "tables": report.tables},
        "runs_checked": report.runs,
        "violation_list": [v.as_dict() for v in report.violations],
    })


def render_summary(report: Report, elapsed: Optional[float] = None) -> List[str]:
    d = summary_dict(report)
    lines = [f"replay: {d['runs']} runs, {d['steps']} steps, {d['samples']} samples checked; "
             f"{sum(d['violations'].values())} violations"]
    for kind in KINDS:
        lines.append(f"  {kind}: {d['violations'][kind]} violations")
        for q, w in d["worst"][kind].items():
            lines.append(f"    worst {q}: {w['value']:.6g} (limit {w['limit']:.6g}, excess {w['excess']:+.3g}) at {w['where']}")
        if kind == "collision":
            for c, e in d["collision"].items():
                depth = "no pair within 20 mm" if e["deepest_m"] is None else \
                    (f"deepest penetration {e['deepest_m'] * 1000:.3f} mm" if e["deepest_m"] > 0
                     else f"closest approach {-e['deepest_m'] * 1000:.3f} mm")
                lines.append(f"    {c}: {e['violations']} violations; {depth}" + (f" at {e['where']}" if e["where"] else ""))
    mins = [(v["m"], c, v["where"]) for c, v in d["min_clearance"].items() if v is not None]
    if mins:
        m, c, w = min(mins)
        lines.append(f"  min_clearance (carried objects): {m * 1000:.3f} mm ({c}) at {w}")
        for c, v in d["min_clearance"].items():
            lines.append(f"    {c}: " + ("> 20 mm" if v is None else f"{v['m'] * 1000:.3f} mm at {v['where']}"))
    else:
        lines.append("  min_clearance (carried objects): nothing within 20 mm")
    if elapsed is not None:
        lines.append(f"  time: {elapsed:.1f} s")
    return lines


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:
        sys.stderr.write(f"duet-replay: {message} (see --help)\n")
        sys.exit(2)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = _Parser(prog="replay.py", description="Replays exported duet trajectories through an independent "
                     "Panda model and checks limits, continuity, grasps, places, collisions and makespans.")
    parser.add_argument("paths", nargs="*", metavar="TRAJ_DIR_OR_FILES",
                        help="duet.trajectory/1 or /2 files (.json or .json.gz), or folders of them; put them "
                             "before --instances/--results, or end those lists with --")
    parser.add_argument("--instances", nargs="+", action="extend", default=[], metavar="FILE",
                        help="duet.instances/1 files: scenes and objects of duet.trajectory/1 files")
    parser.add_argument("--results", nargs="+", action="extend", default=[], metavar="FILE",
                        help="duet.results/1 files: each run's makespan_s is compared with its trajectory's")
    parser.add_argument("--json", metavar="OUT", help="write the summary as JSON (atomically)")
    parser.add_argument("--no-tables", action="store_true",
                        help="do not model the slot tables (the scene has none; the planner ignores them)")
    parser.add_argument("--tolerance", type=float, default=COLLISION_TOL, metavar="M",
                        help="penetration depth reported as a collision, m (default %(default)g)")
    args = parser.parse_args(argv)
    if not args.paths:
        parser.error("no trajectory files or folders given (put them before --instances and --results, "
                     "whose lists take every file that follows, or end those lists with --)")
    if not (args.tolerance >= 0 and math.isfinite(args.tolerance)):
        parser.error(f"--tolerance must be a non-negative number, found {args.tolerance}")
    start = time.perf_counter()
    try:
        sets = [load_instances(p) for p in args.instances]
        records = None
        if args.results:
            records = {}
            for p in args.results:
                for r in load_results_file(p).runs:
                    records[(r.instance, r.method)] = r
        trajectories = [load_trajectory(p, sets) for p in trajectory_paths(args.paths)]
        if records is not None:
            for tr in trajectories:
                if (tr.instance, tr.method) not in records:
                    raise InputError(tr.path, f"no run record for instance {tr.instance}, method {tr.method} "
                                              f"in the --results files", None, "/instance")
        report = check(trajectories, records, args.tolerance, not args.no_tables)
        if args.json:
            if os.path.isdir(args.json):
                raise InputError(args.json, "is a folder (--json names a file)")
            body = json.dumps(summary_dict(report), indent=1, sort_keys=True, ensure_ascii=False) + "\n"
            write_file_atomic(args.json, body.encode("utf-8"))
    except InputError as e:
        sys.stderr.write(f"duet-replay: {e}\n")
        return 2
    for v in report.violations:
        print(v.line())
    for line in render_summary(report, time.perf_counter() - start):
        print(line)
    return 1 if report.violations else 0
