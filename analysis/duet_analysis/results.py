"""Loading and validation of `duet.results/1` files (docs/design.md §12) and the paper's tables.

Every problem with an input becomes one `InputError` naming the file, the line, the JSON
pointer (RFC 6901) and what is wrong, so that the command line can print one line and exit 2
instead of a traceback. Fields that the analysis does not use are allowed and ignored.
"""

from __future__ import annotations

import gzip
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

# The results schema as the C++ side defines it (`duet schema`; pinned by the Schema tests on both
# sides): the format, the record keys and when they appear, the name tables.
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "schema.json"), encoding="utf-8") as _f:
    SCHEMA: Dict[str, Any] = json.load(_f)

RESULTS_FORMAT = SCHEMA["format"]
PAPER_FORMAT = "duet.paper_table/1"
INSTANCES_FORMAT = "duet.instances/1"
# Every key a run record may carry -> when: "always", "motion" (planned with motion), "makespan"
# (a successful motion run), "coordinated" (a successful motion run of a scene whose "coordination"
# is "coordinated").
RECORD_KEYS: Dict[str, str] = {key: when for key, when in SCHEMA["record_keys"]}
RECORD_WHENS: Tuple[str, ...] = ("always", "motion", "makespan", "coordinated")
# How a scene plans the steps in which several arms move (its "coordination" key; absent: composite).
COORDINATIONS: Tuple[str, ...] = ("composite", "coordinated")
# The gripper's actuation when the header carries no scene.gripper (the presets' times).
DEFAULT_GRIPPER_S = 0.5
# step_arms' invariant: step_durations_s[i] = max(delay_s + duration_s) + gripper, to rounding.
STEP_ARMS_TOL = 1e-9  # relative, or absolute in seconds, whichever is larger
DELAY_GRID_S = 0.001  # delay_s is a multiple of it
# What the record's "failure" begins with (experiments' name table, planners/outcome.cpp).
FAILURES: Tuple[str, ...] = tuple(SCHEMA["failures"])
# The record keys this reader uses (the rest is allowed and ignored).
RECORD_FIELDS_READ = ("instance", "method", "objects", "success", "failure", "relocated", "switches",
                      "switching_rate", "replans", "tamp_time_s", "tamp_time_per_task_s", "makespan_s",
                      "makespan_trapezoid_s", "task_planning_time_s", "motion_planning_time_s",
                      "timing_time_s", "replan_log", "replan_causes", "step_durations_s", "step_arms", "steps")

# The breakdown of tamp_time_s that newer results carry (Fig. 7b's stacked bars).
BREAKDOWN_FIELDS = ("task_planning_time_s", "motion_planning_time_s", "timing_time_s")

# A failure with this prefix is an exception inside duet (experiments/sweep.cpp), not the method
# failing; duet run --resume runs such records again.
INTERNAL_ERROR = "internal error"
assert INTERNAL_ERROR in FAILURES


class InputError(Exception):
    """Bad input: where (file, line, JSON pointer) and what is wrong, in one line."""

    def __init__(self, file: str, message: str, line: Optional[int] = None, pointer: str = ""):
        self.file = file
        self.line = line
        self.pointer = pointer
        self.message = message
        where = file if line is None else f"{file}:{line}"
        # The C++ side writes "(document)" for the empty pointer (core/json_io.cpp).
        super().__init__(f"{where}: {pointer or '(document)'}: {message}")


@dataclass(frozen=True)
class Method:
    name: str  # lower case, as in the records ("search")
    label: str  # as in the paper's tables ("SEARCH")
    offline: Optional[bool] = None


# Why a replan happened (`replan_log[].cause`, docs/design.md §6 and §8): no IK solution inside the joint limits
# for any grasp candidate; solutions, but every one collides; a goal, but no RRTConnect path within
# the iteration budget; a test's failure model.
REPLAN_CAUSES: Tuple[str, ...] = tuple(SCHEMA["replan_causes"])
# What a colliding solution touched first (`replan_log[].collisions`); "objects" maps object ids.
BLOCKERS: Tuple[str, ...] = tuple(SCHEMA["blockers"])


# replan_log[].nearest's joint values: seven, each within this many radians (the C++ reader's bound).
NEAREST_JOINTS = 7
NEAREST_Q_MAX = 10.0


@dataclass(frozen=True)
class NearestSolution:
    """`replan_log[].nearest`: the colliding IK solution nearest the arm's configuration (radians) and
    its first contact in the atlas's words ("link 7 / object 3")."""

    q: Tuple[float, ...]
    contact: str


@dataclass(frozen=True)
class ReplanEntry:
    """One replan of a motion run: the failed (step, robot, object), where the object stood, why."""

    step: int
    robot: int
    object: int
    x: float
    y: float
    r: float
    cause: str
    solutions: Optional[int]  # IK solutions inside the limits (cause "collision": all of them collide)
    collisions: Tuple[Tuple[str, int], ...]  # first contacts: (blocker, count), objects as "object 3"
    # The failure atlas (cause "collision", newer files; () and None in older ones): each colliding
    # solution's first contact as ("PIECE / WHAT", count), in the file's key order; and the colliding
    # solution nearest the arm's configuration with its first contact.
    contacts: Tuple[Tuple[str, int], ...] = ()
    nearest: Optional[NearestSolution] = None

    def blocker_totals(self) -> Dict[str, int]:
        """First contacts per blocker kind: shelf, other_arm, self, objects (all objects together)."""
        out: Dict[str, int] = {}
        for name, n in self.collisions:
            kind = "objects" if name.startswith("object ") else name
            out[kind] = out.get(kind, 0) + n
        return out


@dataclass(frozen=True)
class ArmTiming:
    """One moving arm of an executed step of a coordinated scene: its own timed motion (lifts and
    lowerings included, the gripper not) and its start's delay from the step's start."""

    robot: int
    duration_s: float
    delay_s: float

    @property
    def end_s(self) -> float:
        return self.delay_s + self.duration_s


@dataclass(frozen=True)
class StepArms:
    """`step_arms[i]`: the moving arms of executed step i in robot order, and whether the sequential
    schedule was used (no shorter delay kept the arms apart)."""

    arms: Tuple[ArmTiming, ...]
    sequential: bool

    @property
    def motion_s(self) -> float:
        """The step's motion: max over its arms of delay + duration."""
        return max(a.end_s for a in self.arms)


@dataclass(frozen=True)
class Run:
    """One run record (one method on one instance), reduced to what the tables need."""

    objects: int
    instance: str
    method: str
    success: bool
    failure: Optional[str]
    relocated: int
    switches: int
    switching_rate: Optional[float]  # a fraction, None for fewer than two tasks
    replans: int
    tamp_time_s: float
    tamp_time_per_task_s: Optional[float]
    makespan_s: Optional[float]
    makespan_trapezoid_s: Optional[float]
    breakdown: Optional[Tuple[float, float, float]]  # BREAKDOWN_FIELDS, when all present
    replan_log: Optional[Tuple[ReplanEntry, ...]] = None  # None: the record has none (older files, task level)
    file: str = field(compare=False, default="")
    line: int = field(compare=False, default=0)
    step_durations_s: Optional[Tuple[float, ...]] = None  # None: the record has none (task level, failures)
    step_arms: Optional[Tuple[StepArms, ...]] = None  # None: no step_arms (composite scenes, older files)

    @property
    def key(self) -> Tuple[int, str, str]:
        return (self.objects, self.instance, self.method)


@dataclass
class ResultsFile:
    path: str
    header: Dict[str, Any]
    methods: List[Method]
    motion: str
    runs: List[Run]
    coordination: str = "composite"  # the header scene's "coordination" (absent: composite)

    def header_text(self, key: str) -> str:
        value = self.header.get(key)
        return value if isinstance(value, str) else "unknown"


@dataclass
class Dataset:
    """All runs of all files, with the methods in header order (first file first)."""

    files: List[ResultsFile]
    methods: List[Method]
    runs: List[Run]

    def sizes(self) -> List[int]:
        return sorted({r.objects for r in self.runs})

    def methods_present(self) -> List[Method]:
        used = {r.method for r in self.runs}
        return [m for m in self.methods if m.name in used]

    def label(self, name: str) -> str:
        for m in self.methods:
            if m.name == name:
                return m.label
        return name.upper()

    def group(self, objects: int, method: str) -> List[Run]:
        """The runs of one table cell, sorted by instance so that sums do not depend on file order."""
        return sorted((r for r in self.runs if r.objects == objects and r.method == method),
                      key=lambda r: r.instance)

    def has_makespan(self) -> bool:
        return any(r.makespan_s is not None for r in self.runs)

    def has_breakdown(self) -> bool:
        return bool(self.runs) and all(r.breakdown is not None for r in self.runs)


def record_keys_when(motion: bool, makespan: bool, coordinated: bool) -> set:
    """The record keys a run carries by the schema's rules: with motion or not, successful with a
    makespan or not, in a coordinated scene or not."""
    when = {"always"}
    if motion:
        when.add("motion")
        if makespan:
            when.add("makespan")
            if coordinated:
                when.add("coordinated")
    return {k for k, w in RECORD_KEYS.items() if w in when}


# --- JSON helpers -----------------------------------------------------------------------------


def _escape(key: str) -> str:
    return key.replace("~", "~0").replace("/", "~1")


def _type_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, (int, float)):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list):
        return "array"
    return "object"


def _found(value: Any) -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return json.dumps(value)
    name = _type_name(value)
    if name == "null":
        return "null"
    return ("an " if name[0] in "aeiou" else "a ") + name


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


class _Cursor:
    """A value with its place in the file, in the manner of core/json_io.hpp's JsonCursor."""

    def __init__(self, value: Any, file: str, line: int, pointer: str = ""):
        self.value, self.file, self.line, self.pointer = value, file, line, pointer

    def fail(self, message: str) -> None:
        raise InputError(self.file, message, self.line, self.pointer)

    def has(self, key: str) -> bool:
        return isinstance(self.value, dict) and key in self.value

    def at(self, key: str) -> "_Cursor":
        if not isinstance(self.value, dict):
            self.fail(f"expected an object, found {_found(self.value)}")
        if key not in self.value:
            self.fail(f'missing key "{key}"')
        return _Cursor(self.value[key], self.file, self.line, f"{self.pointer}/{_escape(key)}")

    def items(self) -> List["_Cursor"]:
        if not isinstance(self.value, list):
            self.fail(f"expected an array, found {_found(self.value)}")
        return [_Cursor(v, self.file, self.line, f"{self.pointer}/{i}") for i, v in enumerate(self.value)]

    def string(self) -> str:
        if not isinstance(self.value, str):
            self.fail(f"expected a string, found {_found(self.value)}")
        return self.value

    def boolean(self) -> bool:
        if not isinstance(self.value, bool):
            self.fail(f"expected true or false, found {_found(self.value)}")
        return self.value

    def integer(self, lo: int = 0) -> int:
        if isinstance(self.value, bool) or not isinstance(self.value, int):
            self.fail(f"expected an integer, found {_found(self.value)}")
        if self.value < lo:
            self.fail(f"expected an integer >= {lo}, found {self.value}")
        return self.value

    def number(self, lo: float = 0.0, hi: float = math.inf) -> float:
        if isinstance(self.value, bool) or not isinstance(self.value, (int, float)):
            self.fail(f"expected a number, found {_found(self.value)}")
        v = float(self.value)
        if not (lo <= v <= hi):
            bounds = f">= {lo:g}" if hi == math.inf else f"in [{lo:g}, {hi:g}]"
            self.fail(f"expected a number {bounds}, found {json.dumps(self.value)}")
        return v

    def optional_number(self, key: str, lo: float = 0.0, hi: float = math.inf) -> Optional[float]:
        if not self.has(key) or self.value[key] is None:
            return None
        return self.at(key).number(lo, hi)


# --- results files ----------------------------------------------------------------------------


def _parse_line(text: str, path: str, line_no: int, last_unterminated: bool) -> Any:
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except ValueError as e:  # json.JSONDecodeError is a ValueError
        hint = " (the unfinished last line of a killed sweep? finish it with duet run --resume)" \
            if last_unterminated else ""
        detail = e.msg if isinstance(e, json.JSONDecodeError) else str(e)
        column = f" at column {e.colno}" if isinstance(e, json.JSONDecodeError) else ""
        raise InputError(path, f"not valid JSON ({detail}{column}){hint}", line_no) from None


def _parse_header(record: Any, path: str) -> Tuple[Dict[str, Any], List[Method], str]:
    top = _Cursor(record, path, 1)
    if not isinstance(record, dict):
        top.fail(f"expected the {RESULTS_FORMAT} header object, found {_found(record)}")
    fmt = top.at("format")
    if fmt.value != RESULTS_FORMAT:
        fmt.fail(f"expected \"{RESULTS_FORMAT}\", found {json.dumps(fmt.value)}")
    header = top.at("header")
    if not isinstance(header.value, dict):
        header.fail(f"expected an object, found {_found(header.value)}")
    methods: List[Method] = []
    for m in header.at("methods").items():
        name = m.at("name").string()
        label = m.at("label").string()
        offline = m.at("offline").boolean() if m.has("offline") else None
        if any(x.name == name for x in methods):
            m.at("name").fail(f'method "{name}" listed twice')
        methods.append(Method(name, label, offline))
    if not methods:
        header.at("methods").fail("expected at least one method")
    motion = header.at("parameters").at("motion").string()
    for key in ("commit", "host", "date"):
        if header.has(key):
            header.at(key).string()
    return header.value, methods, motion


@dataclass(frozen=True)
class _SceneTiming:
    """What the run records' step_arms are checked against: the header scene's coordination (None:
    the header has no scene, as in hand-made files) and its gripper times."""

    coordination: Optional[str]
    close_s: float = DEFAULT_GRIPPER_S
    open_s: float = DEFAULT_GRIPPER_S


def _scene_timing(header_value: Dict[str, Any], path: str) -> _SceneTiming:
    header = _Cursor(header_value, path, 1, "/header")
    if not header.has("scene"):
        return _SceneTiming(None)
    scene = header.at("scene")
    if not isinstance(scene.value, dict):
        scene.fail(f"expected an object, found {_found(scene.value)}")
    coordination = "composite"  # absent in scenes before it
    if scene.has("coordination"):
        c = scene.at("coordination")
        coordination = c.string()
        if coordination not in COORDINATIONS:
            c.fail(f'expected one of {", ".join(COORDINATIONS)}, found "{coordination}"')
    close_s = open_s = DEFAULT_GRIPPER_S
    if scene.has("gripper"):
        gripper = scene.at("gripper")
        close_s = gripper.at("close_s").number() if gripper.has("close_s") else close_s
        open_s = gripper.at("open_s").number() if gripper.has("open_s") else open_s
    return _SceneTiming(coordination, close_s, open_s)


def _parse_run(record: Any, path: str, line_no: int, methods: Sequence[Method],
               header_objects: Optional[int], scene: _SceneTiming = _SceneTiming(None)) -> Run:
    c = _Cursor(record, path, line_no)
    if not isinstance(record, dict):
        c.fail(f"expected a run record (an object), found {_found(record)}")
    instance = c.at("instance").string()
    if not instance:
        c.at("instance").fail("expected a non-empty string")
    method = c.at("method").string()
    if all(m.name != method for m in methods):
        known = ", ".join(m.name for m in methods)
        c.at("method").fail(f'"{method}" is not among the header\'s methods ({known})')
    objects = c.at("objects").integer(1)
    if header_objects is not None and objects != header_objects:
        c.at("objects").fail(f"{objects} differs from the header's "
                             f"/header/instances/generator/objects ({header_objects})")
    success = c.at("success").boolean()
    failure_c = c.at("failure")
    if success and failure_c.value is not None:
        failure_c.fail(f"expected null for a successful run, found {_found(failure_c.value)}")
    if not success and not isinstance(failure_c.value, str):
        failure_c.fail(f"expected a string for an unsuccessful run, found {_found(failure_c.value)}")
    if not success and failure_c.value.startswith(INTERNAL_ERROR):
        # duet's own failure (sweep.cpp), not the method's: the run is redone by --resume.
        failure_c.fail("is an internal error of duet; rerun the sweep with --resume to redo it, then analyse")
    relocated = c.at("relocated").integer(0)
    switches = c.at("switches").integer(0)
    rate_c = c.at("switching_rate")
    rate = None if rate_c.value is None else rate_c.number(0.0, 1.0)
    replans = c.at("replans").integer(0)
    tamp = c.at("tamp_time_s").number()
    per_task = c.optional_number("tamp_time_per_task_s")
    makespan = c.optional_number("makespan_s")
    trapezoid = c.optional_number("makespan_trapezoid_s")
    parts = [c.optional_number(k) for k in BREAKDOWN_FIELDS]
    breakdown = tuple(parts) if all(p is not None for p in parts) else None
    replan_log = _parse_replan_log(c, replans) if c.has("replan_log") else None
    durations = None
    if c.has("step_durations_s") and c.value["step_durations_s"] is not None:
        durations = tuple(_finite(d) for d in c.at("step_durations_s").items())
    step_arms = _parse_step_arms(c, durations, scene, makespan is not None)
    return Run(objects, instance, method, success, failure_c.value, relocated, switches, rate,
               replans, tamp, per_task, makespan, trapezoid, breakdown, replan_log, path, line_no,
               step_durations_s=durations, step_arms=step_arms)


def _finite(c: _Cursor, lo: float = 0.0) -> float:
    v = c.number(lo)
    if not math.isfinite(v):
        c.fail(f"expected a finite number, found {json.dumps(c.value)}")
    return v


def _step_gripper(step: _Cursor, scene: _SceneTiming) -> float:
    """A step's gripper actuation (as the executor adds it): the longest of its picks' close_s and
    its places' open_s, 0 without either."""
    gripper = 0.0
    for a in step.items():
        name = a.at("action").string()
        if name == "pick":
            gripper = max(gripper, scene.close_s)
        elif name == "place":
            gripper = max(gripper, scene.open_s)
    return gripper


def _parse_step_arms(c: _Cursor, durations: Optional[Tuple[float, ...]], scene: _SceneTiming,
                     has_makespan: bool) -> Optional[Tuple[StepArms, ...]]:
    """step_arms (coordinated scenes, beside step_durations_s): one entry per step duration, the
    moving arms of each in robot order (those of the step's actions), delays on the 1 ms grid with the
    first-priority arm's 0, and step_durations_s[i] = max(delay_s + duration_s) + the step's gripper
    time. When the header has a scene, its coordination says whether the key must be there."""
    if not c.has("step_arms"):
        if scene.coordination == "coordinated" and has_makespan and durations is not None:
            c.fail('missing key "step_arms" (a successful motion run of a coordinated scene carries it '
                   'beside step_durations_s)')
        return None
    sa = c.at("step_arms")
    if scene.coordination == "composite":
        sa.fail('is written only in coordinated scenes, but the header\'s scene is composite (its '
                '"coordination" is absent or "composite")')
    if durations is None:
        sa.fail('expected beside "step_durations_s" (one entry per step duration), which is missing')
    entries = sa.items()
    if len(entries) != len(durations):
        sa.fail(f"has {len(entries)} entries, but step_durations_s has {len(durations)} (one entry per step)")
    steps = c.at("steps").items() if c.has("steps") else []
    if len(steps) != len(durations):
        (c.at("steps") if c.has("steps") else c).fail(
            f"has {len(steps)} steps, but step_durations_s has {len(durations)}: step_arms' invariant needs "
            f"each step's actions (its gripper time)")
    out: List[StepArms] = []
    for i, e in enumerate(entries):
        if not isinstance(e.value, dict):
            e.fail(f"expected an object, found {_found(e.value)}")
        arms: List[ArmTiming] = []
        arms_c = e.at("arms")
        for a in arms_c.items():
            if not isinstance(a.value, dict):
                a.fail(f"expected an object, found {_found(a.value)}")
            robot = a.at("robot").integer(1)
            if arms and robot <= arms[-1].robot:
                a.at("robot").fail(f"expected the arms in robot order, each once: robot {robot} after robot "
                                   f"{arms[-1].robot}")
            duration = _finite(a.at("duration_s"))
            delay_c = a.at("delay_s")
            delay = _finite(delay_c)
            ticks = delay / DELAY_GRID_S
            if abs(ticks - round(ticks)) * DELAY_GRID_S > 1e-9:
                delay_c.fail(f"expected a multiple of {DELAY_GRID_S:g} s, found {json.dumps(delay_c.value)}")
            arms.append(ArmTiming(robot, duration, delay))
        if not arms:
            arms_c.fail("expected at least one moving arm")
        step_robots = sorted(a.at("robot").integer(1) for a in steps[i].items())
        if [a.robot for a in arms] != step_robots:
            arms_c.fail(f"lists robots {[a.robot for a in arms]}, but step {i}'s actions move {step_robots}")
        if min(a.delay_s for a in arms) != 0.0:
            arms_c.fail("expected delay_s 0 for the first-priority arm, found no arm starting at once")
        entry = StepArms(tuple(arms), e.at("sequential").boolean())
        gripper = _step_gripper(steps[i], scene)
        expected = entry.motion_s + gripper
        if abs(durations[i] - expected) > STEP_ARMS_TOL * max(1.0, abs(durations[i])):
            c.at("step_durations_s").items()[i].fail(
                f"is {durations[i]!r}, but step_arms/{i} gives max(delay_s + duration_s) + gripper = "
                f"{entry.motion_s!r} + {gripper:g} = {expected!r}")
        out.append(entry)
    return tuple(out)


def _parse_replan_log(c: _Cursor, replans: int) -> Tuple[ReplanEntry, ...]:
    """replan_log: one entry per replan, so as many as `replans`; replan_causes (when present) must
    count them by cause. Records without replan_log (older files, task level) keep replan_causes'
    older keys ("ik", "motion") unchecked."""
    log_c = c.at("replan_log")
    entries = []
    for e in log_c.items():
        if not isinstance(e.value, dict):
            e.fail(f"expected a replan entry (an object), found {_found(e.value)}")
        cause_c = e.at("cause")
        cause = cause_c.string()
        if cause not in REPLAN_CAUSES:
            cause_c.fail(f'expected one of {", ".join(REPLAN_CAUSES)}, found "{cause}"')
        solutions = e.at("solutions").integer(0) if e.has("solutions") and e.value["solutions"] is not None else None
        collisions: List[Tuple[str, int]] = []
        if e.has("collisions") and e.value["collisions"] is not None:
            col = e.at("collisions")
            if not isinstance(col.value, dict):
                col.fail(f"expected an object, found {_found(col.value)}")
            for key in ("shelf", "other_arm", "self"):
                if col.has(key):
                    n = col.at(key).integer(0)
                    if n:
                        collisions.append((key, n))
            if col.has("objects"):
                objs = col.at("objects")
                if not isinstance(objs.value, dict):
                    objs.fail(f"expected an object (object id → count), found {_found(objs.value)}")
                for key in sorted(objs.value, key=lambda k: (len(k), k)):
                    if not key.isdigit():
                        objs.at(key).fail(f'expected an object id as the key, found "{key}"')
                    n = objs.at(key).integer(0)
                    if n:
                        collisions.append((f"object {int(key)}", n))
            if cause != "collision" and collisions:
                col.fail(f'counts first contacts, but the cause is "{cause}", not "collision"')
        if cause == "collision" and solutions is not None and sum(n for _, n in collisions) > solutions:
            e.at("collisions").fail(f"counts {sum(n for _, n in collisions)} first contacts, more than the "
                                    f"{solutions} solutions")
        contacts = _parse_contacts(e, cause, solutions)
        nearest = _parse_nearest(e, cause)
        entries.append(ReplanEntry(e.at("step").integer(0), e.at("robot").integer(1), e.at("object").integer(0),
                                   e.at("x").number(-math.inf), e.at("y").number(-math.inf), e.at("r").number(),
                                   cause, solutions, tuple(collisions), contacts, nearest))
    if len(entries) != replans:
        log_c.fail(f"has {len(entries)} entries, but replans is {replans} (one entry per replan)")
    if c.has("replan_causes") and c.value["replan_causes"] is not None:
        causes_c = c.at("replan_causes")
        if not isinstance(causes_c.value, dict):
            causes_c.fail(f"expected an object, found {_found(causes_c.value)}")
        for key in causes_c.value:
            if key not in REPLAN_CAUSES:
                causes_c.at(key).fail(f'expected one of {", ".join(REPLAN_CAUSES)} beside a replan_log, found "{key}"')
        for cause in REPLAN_CAUSES:
            n = causes_c.at(cause).integer(0) if causes_c.has(cause) else 0
            logged = sum(1 for x in entries if x.cause == cause)
            if n != logged:
                (causes_c.at(cause) if causes_c.has(cause) else causes_c).fail(
                    f'counts {n} "{cause}" replans, but replan_log has {logged}')
    return tuple(entries)


def _parse_contacts(e: _Cursor, cause: str, solutions: Optional[int]) -> Tuple[Tuple[str, int], ...]:
    """A replan entry's "contacts" (the failure atlas; absent in older files): "PIECE / WHAT" -> a
    positive count, for a collision replan only, counting at most its solutions."""
    if not e.has("contacts"):
        return ()
    atlas = e.at("contacts")
    if not isinstance(atlas.value, dict):
        atlas.fail(f'expected an object ("PIECE / WHAT" → count), found {_found(atlas.value)}')
    if cause != "collision":
        atlas.fail(f'counts first contacts, but the cause is "{cause}", not "collision"')
    out: List[Tuple[str, int]] = []
    for key in atlas.value:
        if " / " not in key:
            atlas.at(key).fail(f'expected a contact "PIECE / WHAT" as the key, found "{key}"')
        out.append((key, atlas.at(key).integer(1)))
    total = sum(n for _, n in out)
    if solutions is not None and total > solutions:
        atlas.fail(f"counts {total} first contacts, more than the {solutions} solutions")
    return tuple(out)


def _parse_nearest(e: _Cursor, cause: str) -> Optional[NearestSolution]:
    """A replan entry's "nearest" (absent in older files): {"q": 7 joint values, "contact"}, for a
    collision replan only."""
    if not e.has("nearest"):
        return None
    n = e.at("nearest")
    if not isinstance(n.value, dict):
        n.fail(f'expected an object {{"q", "contact"}}, found {_found(n.value)}')
    if cause != "collision":
        n.fail(f'is the nearest colliding solution, but the cause is "{cause}", not "collision"')
    q_c = n.at("q")
    joints = q_c.items()
    if len(joints) != NEAREST_JOINTS:
        q_c.fail(f"expected {NEAREST_JOINTS} joint values, found {len(joints)}")
    q = tuple(_finite(j, -math.inf) for j in joints)
    for j, v in zip(joints, q):
        if abs(v) > NEAREST_Q_MAX:
            j.fail(f"expected a joint value in [{-NEAREST_Q_MAX:g}, {NEAREST_Q_MAX:g}] rad, found {json.dumps(j.value)}")
    contact_c = n.at("contact")
    contact = contact_c.string()
    if contact and " / " not in contact:
        contact_c.fail(f'expected a contact "PIECE / WHAT", found "{contact}"')
    return NearestSolution(q, contact)


def _generator_objects(header: Dict[str, Any]) -> Optional[int]:
    """N of the instance set the file was run on, when the header says (it does for duet run)."""
    instances = header.get("instances")
    generator = instances.get("generator") if isinstance(instances, dict) else None
    n = generator.get("objects") if isinstance(generator, dict) else None
    return n if isinstance(n, int) and not isinstance(n, bool) else None


def _read_bytes(path: str) -> bytes:
    """The whole file; InputError (file, "cannot open the file") if it cannot be read."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise InputError(path, f"cannot open the file ({e.strerror or e})") from None


def read_json(path: str) -> Any:
    """One JSON document (gzipped when the name ends in .gz); InputError if it cannot be read or parsed."""
    data = _read_bytes(path)
    if path.endswith(".gz"):
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError, ValueError) as e:
            raise InputError(path, f"not a gzip file ({e})") from None
    try:
        return json.loads(data.decode("utf-8"), parse_constant=_reject_constant)
    except UnicodeDecodeError:
        raise InputError(path, "not UTF-8 text") from None
    except ValueError as e:
        detail = f"{e.msg} at line {e.lineno} column {e.colno}" if isinstance(e, json.JSONDecodeError) else str(e)
        raise InputError(path, f"not valid JSON ({detail})") from None


def json_object(doc: Any, path: str) -> _Cursor:
    """A cursor on a whole document, which must be a JSON object."""
    c = _Cursor(doc, path, None)  # type: ignore[arg-type]
    if not isinstance(doc, dict):
        c.fail(f"expected an object, found {_found(doc)}")
    return c


def load_results_file(path: str) -> ResultsFile:
    """Reads one results file; raises InputError at the first problem."""
    data = _read_bytes(path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line_no = data[:e.start].count(b"\n") + 1
        raise InputError(path, "not UTF-8 text", line_no) from None
    lines = text.split("\n")
    unterminated = not text.endswith("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines or not lines[0].strip():
        raise InputError(path, f"empty, expected a {RESULTS_FORMAT} header line", 1)
    header, methods, motion = _parse_header(
        _parse_line(lines[0], path, 1, unterminated and len(lines) == 1), path)
    header_objects = _generator_objects(header)
    scene = _scene_timing(header, path)
    runs = []
    for i, text_line in enumerate(lines[1:], start=2):
        if not text_line.strip():
            continue  # blank lines carry nothing
        record = _parse_line(text_line, path, i, unterminated and i == len(lines))
        runs.append(_parse_run(record, path, i, methods, header_objects, scene))
    if not runs:
        raise InputError(path, "no run records after the header", 1)
    return ResultsFile(path, header, methods, motion, runs, scene.coordination or "composite")


def load_results(paths: Sequence[str]) -> Dataset:
    """Reads every file, checks that the methods agree and that no run appears twice."""
    if not paths:
        raise InputError("duet-analysis", "no results files given")
    files = [load_results_file(p) for p in paths]
    methods: List[Method] = []
    first_seen: Dict[str, Tuple[str, str]] = {}
    for f in files:
        for i, m in enumerate(f.methods):
            if m.name in first_seen:
                label, where = first_seen[m.name]
                if label != m.label:
                    raise InputError(f.path, f'label "{m.label}" of method "{m.name}" differs from '
                                             f'"{label}" in {where}', 1, f"/header/methods/{i}/label")
            else:
                first_seen[m.name] = (m.label, f.path)
                methods.append(m)
    seen: Dict[Tuple[int, str, str], Run] = {}
    runs: List[Run] = []
    for f in files:
        for r in f.runs:
            if r.key in seen:
                first = seen[r.key]
                raise InputError(r.file, f"duplicate run (N = {r.objects}, instance {r.instance}, "
                                         f"method {r.method}); first at {first.file}:{first.line}",
                                 r.line, "/instance")
            seen[r.key] = r
            runs.append(r)
    return Dataset(files, methods, runs)


# --- the paper's tables -----------------------------------------------------------------------


@dataclass
class PaperTable:
    """A transcribed table of the paper: cells[N][measure][LABEL] = (mean, sd or None)."""

    path: str
    methods: List[str]
    measures: List[Dict[str, str]]
    cells: Dict[int, Dict[str, Dict[str, Tuple[float, Optional[float]]]]]

    def cell(self, objects: int, measure: str, label: str) -> Optional[Tuple[float, Optional[float]]]:
        return self.cells.get(objects, {}).get(measure, {}).get(label)


def load_paper_table(path: str) -> PaperTable:
    data = _read_bytes(path)
    try:
        doc = json.loads(data.decode("utf-8"), parse_constant=_reject_constant)
    except (UnicodeDecodeError, ValueError) as e:
        line = getattr(e, "lineno", None)
        raise InputError(path, f"not valid JSON ({getattr(e, 'msg', e)})", line) from None
    top = _Cursor(doc, path, None)  # type: ignore[arg-type]
    fmt = top.at("format")
    if fmt.value != PAPER_FORMAT:
        fmt.fail(f"expected \"{PAPER_FORMAT}\", found {json.dumps(fmt.value)}")
    methods = [m.string() for m in top.at("methods").items()]
    measures = []
    for m in top.at("measures").items():
        measures.append({k: m.at(k).string() for k in ("key", "name", "unit")})
    cells_c = top.at("cells")
    if not isinstance(cells_c.value, dict):
        cells_c.fail(f"expected an object, found {_found(cells_c.value)}")
    cells: Dict[int, Dict[str, Dict[str, Tuple[float, Optional[float]]]]] = {}
    for n_key in cells_c.value:
        n_c = cells_c.at(n_key)
        if not n_key.isdigit():
            n_c.fail("expected a number of objects as the key")
        per_n = cells.setdefault(int(n_key), {})
        if not isinstance(n_c.value, dict):
            n_c.fail(f"expected an object, found {_found(n_c.value)}")
        for measure in n_c.value:
            m_c = n_c.at(measure)
            if not isinstance(m_c.value, dict):
                m_c.fail(f"expected an object, found {_found(m_c.value)}")
            for label in m_c.value:
                v = m_c.at(label)
                mean = v.at("mean").number(-math.inf)
                sd = None if v.at("sd").value is None else v.at("sd").number()
                per_n.setdefault(measure, {})[label] = (mean, sd)
    return PaperTable(path, methods, measures, cells)


def load_paper_tables(paper_dir: str) -> Tuple[PaperTable, PaperTable]:
    return (load_paper_table(os.path.join(paper_dir, "paper_table1.json")),
            load_paper_table(os.path.join(paper_dir, "paper_table2.json")))
