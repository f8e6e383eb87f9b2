"""Loading and validation of results files: what is accepted, and one precise line for what is not."""

import json

import pytest

from conftest import MOTION, TASK, header, read_records, run, write_jsonl
from duet_analysis.results import InputError, load_results


def test_fixtures_load_with_every_record_and_header_methods_in_order():
    data = load_results(MOTION)
    expected = sum(len(read_records(p)) - 1 for p in MOTION)
    assert len(data.runs) == expected
    assert [m.label for m in data.methods] == ["SEARCH", "GREEDY", "DISTANCE", "RANDOM"]
    assert data.sizes() == [12, 16, 20]
    assert data.has_makespan()
    assert {f.motion for f in data.files} == {"rrtconnect"}


def test_task_level_fixtures_have_no_makespan():
    data = load_results(TASK)
    assert not data.has_makespan()
    assert {f.motion for f in data.files} == {"none"}


def test_extra_fields_and_breakdown_are_accepted(tmp_path):
    p = write_jsonl(tmp_path / "r.jsonl", [header(), run(future_field={"x": 1}, task_planning_time_s=0.1,
                                                           motion_planning_time_s=0.3, timing_time_s=0.05)])
    data = load_results([p])
    assert data.runs[0].breakdown == (0.1, 0.3, 0.05)
    assert data.has_breakdown()


def test_partial_breakdown_is_not_a_breakdown(tmp_path):
    p = write_jsonl(tmp_path / "r.jsonl", [header(), run(task_planning_time_s=0.1)])
    assert load_results([p]).runs[0].breakdown is None


def _error(tmp_path, records, name="r.jsonl"):
    p = write_jsonl(tmp_path / name, records)
    with pytest.raises(InputError) as e:
        load_results([p])
    return str(e.value), p


@pytest.mark.parametrize("field,value,message", [
    ("relocated", "3", "expected an integer, found a string"),
    ("relocated", 2.5, "expected an integer, found 2.5"),
    ("relocated", True, "expected an integer, found a boolean"),
    ("relocated", -1, "expected an integer >= 0"),
    ("switches", None, "expected an integer, found null"),
    ("switching_rate", 1.5, "expected a number in [0, 1]"),
    ("success", 1, "expected true or false"),
    ("tamp_time_s", "fast", "expected a number, found a string"),
    ("makespan_s", -2.0, "expected a number >= 0"),
    ("instance", 7, "expected a string"),
])
def test_ill_typed_field_names_line_and_pointer(tmp_path, field, value, message):
    bad = run(instance="b")
    bad[field] = value
    text, p = _error(tmp_path, [header(), run(instance="a"), bad])
    assert text.startswith(f"{p}:3: /{field}: ")
    assert message in text


@pytest.mark.parametrize("field", ["relocated", "switches", "switching_rate", "replans", "tamp_time_s",
                                   "success", "failure", "method", "instance", "objects"])
def test_missing_required_field(tmp_path, field):
    rec = run()
    del rec[field]
    text, p = _error(tmp_path, [header(), rec])
    assert text == f'{p}:2: (document): missing key "{field}"'


def test_not_json_line(tmp_path):
    text, p = _error(tmp_path, [header(), run(), '{"instance": "x",'])
    assert text.startswith(f"{p}:3: (document): not valid JSON")


def test_nan_is_not_json(tmp_path):
    text, p = _error(tmp_path, [header(), json.dumps(run()).replace('"tamp_time_s": 0.5', '"tamp_time_s": NaN')])
    assert text.startswith(f"{p}:2: (document): not valid JSON (NaN is not a JSON number")


def test_wrong_format_string(tmp_path):
    h = header()
    h["format"] = "duet.results/2"
    text, p = _error(tmp_path, [h, run()])
    assert text == f'{p}:1: /format: expected "duet.results/1", found "duet.results/2"'


def test_missing_header_motion(tmp_path):
    h = header()
    del h["header"]["parameters"]["motion"]
    text, p = _error(tmp_path, [h, run()])
    assert text == f'{p}:1: /header/parameters: missing key "motion"'


def test_unknown_method(tmp_path):
    text, p = _error(tmp_path, [header(), run(method="nearest")])
    assert text.startswith(f'{p}:2: /method: "nearest" is not among the header\'s methods')


def test_objects_must_match_the_header(tmp_path):
    text, p = _error(tmp_path, [header(objects=20), run(objects=12)])
    assert text.startswith(f"{p}:2: /objects: 12 differs from the header")


def test_failure_must_agree_with_success(tmp_path):
    text, p = _error(tmp_path, [header(), run(success=False, failure=None)])
    assert text.startswith(f"{p}:2: /failure: expected a string for an unsuccessful run")


def test_duplicate_run_within_and_across_files(tmp_path):
    text, p = _error(tmp_path, [header(), run(), run(method="greedy"), run()])
    assert text.startswith(f"{p}:4: /instance: duplicate run (N = 20, instance i0, method search); first at {p}:2")
    a = write_jsonl(tmp_path / "a.jsonl", [header(), run()])
    b = write_jsonl(tmp_path / "b.jsonl", [header(), run(method="greedy"), run()])
    with pytest.raises(InputError) as e:
        load_results([a, b])
    assert str(e.value).startswith(f"{b}:3: /instance: duplicate run")


def test_same_instance_at_another_n_is_not_a_duplicate(tmp_path):
    a = write_jsonl(tmp_path / "a.jsonl", [header(objects=12), run(objects=12)])
    b = write_jsonl(tmp_path / "b.jsonl", [header(objects=16), run(objects=16)])
    assert len(load_results([a, b]).runs) == 2


def test_header_only_and_empty_files(tmp_path):
    text, p = _error(tmp_path, [header()])
    assert text == f"{p}:1: (document): no run records after the header"
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    with pytest.raises(InputError) as e:
        load_results([str(empty)])
    assert str(e.value).startswith(f"{empty}:1: (document): empty")


def test_missing_file(tmp_path):
    with pytest.raises(InputError) as e:
        load_results([str(tmp_path / "nope.jsonl")])
    assert str(e.value).startswith(f"{tmp_path / 'nope.jsonl'}: (document): cannot open the file")


def test_unfinished_last_line_gets_a_hint(tmp_path):
    p = tmp_path / "r.jsonl"
    p.write_text(json.dumps(header()) + "\n" + json.dumps(run()) + '\n{"instance": "i1", "meth')
    with pytest.raises(InputError) as e:
        load_results([str(p)])
    assert ":3: (document): not valid JSON" in str(e.value) and "--resume" in str(e.value)


def test_labels_must_agree_across_files(tmp_path):
    other = [dict(m) for m in header()["header"]["methods"]]
    other[1]["label"] = "GREEDY-2"
    a = write_jsonl(tmp_path / "a.jsonl", [header(objects=12), run(objects=12)])
    b = write_jsonl(tmp_path / "b.jsonl", [header(objects=16, methods=other), run(objects=16)])
    with pytest.raises(InputError) as e:
        load_results([a, b])
    assert str(e.value).startswith(f"{b}:1: /header/methods/1/label: ")


def test_internal_error_runs_are_bad_input(tmp_path):
    # An exception inside duet (sweep.cpp's "internal error: ..."), not a failure of the method.
    bad = run(instance="b", success=False, failure="internal error: std::bad_alloc")
    text, p = _error(tmp_path, [header(), run(instance="a"), bad])
    assert text == (f"{p}:3: /failure: is an internal error of duet; rerun the sweep with --resume to redo "
                    f"it, then analyse")
    # Only the prefix counts, as in sweep.cpp; other failures stay method failures.
    ok = write_jsonl(tmp_path / "ok.jsonl", [header(), run(instance="a", success=False, failure="no plan"),
                                             run(instance="b", success=False, failure="no internal error here")])
    assert [r.failure for r in load_results([ok]).runs] == ["no plan", "no internal error here"]


# --- step_arms: coordinated scenes -------------------------------------------------------------

# Two arms' own durations and delays from a real coordinated run (duet run on the paper preset,
# n16-s5-0001, SEARCH and GREEDY, steps 2 and 3).
COORDINATED_STEPS = [
    [{"action": "pick", "object": 3, "robot": 1}],
    [{"action": "place", "object": 3, "robot": 1}, {"action": "pick", "object": 1, "robot": 2}],
    [{"action": "standby", "carrying": False, "object": 3, "robot": 1},
     {"action": "standby", "carrying": True, "object": 1, "robot": 2}],
]
COORDINATED_ARMS = [
    {"arms": [{"robot": 1, "duration_s": 0.8054853613160669, "delay_s": 0.0}], "sequential": False},
    {"arms": [{"robot": 1, "duration_s": 1.1104926037953444, "delay_s": 0.0},
              {"robot": 2, "duration_s": 0.9158579610698911, "delay_s": 0.02}], "sequential": False},
    {"arms": [{"robot": 1, "duration_s": 0.9663980641621122, "delay_s": 0.04},
              {"robot": 2, "duration_s": 1.03032615123138, "delay_s": 0.0}], "sequential": True},
]


def coordinated_header(gripper=(0.5, 0.5), coordination="coordinated"):
    h = header()
    h["header"]["scene"] = {"name": "paper", "gripper": {"close_s": gripper[0], "open_s": gripper[1]}}
    if coordination is not None:
        h["header"]["scene"]["coordination"] = coordination
    return h


def coordinated_run(gripper=(0.5, 0.5), **extra):
    """A successful motion run of a coordinated scene whose step_arms hold their invariant."""
    arms = json.loads(json.dumps(COORDINATED_ARMS))
    durations = []
    for step, entry in zip(COORDINATED_STEPS, arms):
        grip = max([gripper[0] if a["action"] == "pick" else gripper[1] if a["action"] == "place" else 0.0
                    for a in step])
        durations.append(max(a["delay_s"] + a["duration_s"] for a in entry["arms"]) + grip)
    rec = run(makespan=sum(durations), steps=json.loads(json.dumps(COORDINATED_STEPS)), step_durations_s=durations,
              step_arms=arms)
    rec.update(extra)
    return rec


def test_step_arms_are_read_with_their_invariant(tmp_path):
    from duet_analysis.results import ArmTiming
    p = write_jsonl(tmp_path / "r.jsonl", [coordinated_header(), coordinated_run()])
    data = load_results([p])
    assert data.files[0].coordination == "coordinated"
    (r,) = data.runs
    assert len(r.step_arms) == len(r.step_durations_s) == 3
    assert r.step_arms[1].arms == (ArmTiming(1, 1.1104926037953444, 0.0), ArmTiming(2, 0.9158579610698911, 0.02))
    assert r.step_arms[1].motion_s == 1.1104926037953444
    assert r.step_arms[2].motion_s == 1.03032615123138 and r.step_arms[2].sequential
    assert r.step_durations_s[0] == pytest.approx(0.8054853613160669 + 0.5)
    # the header's gripper times, not 0.5 s
    p = write_jsonl(tmp_path / "g.jsonl", [coordinated_header((0.7, 0.3)), coordinated_run((0.7, 0.3))])
    assert load_results([p]).runs[0].step_durations_s[1] == pytest.approx(1.1104926037953444 + 0.7)
    # a header without a scene (hand-made): the presets' 0.5 s
    p = write_jsonl(tmp_path / "h.jsonl", [header(), coordinated_run()])
    assert load_results([p]).runs[0].step_arms is not None


def test_files_without_step_arms_load_as_before(tmp_path):
    p = write_jsonl(tmp_path / "r.jsonl", [coordinated_header(coordination=None), run(step_durations_s=[4.0, 6.0])])
    data = load_results([p])
    assert data.files[0].coordination == "composite"
    assert data.runs[0].step_arms is None and data.runs[0].step_durations_s == (4.0, 6.0)
    assert all(r.step_arms is None for r in load_results(MOTION).runs)


def _set(path, value):
    def edit(rec):
        *head, last = path
        target = rec
        for k in head:
            target = target[k]
        target[last] = value(target[last]) if callable(value) else value
    return edit


@pytest.mark.parametrize("edit,pointer,message", [
    # the invariant: step_durations_s[i] = max(delay_s + duration_s) + gripper
    (_set(["step_durations_s", 1], lambda d: d + 0.01), "/step_durations_s/1", "max(delay_s + duration_s) + gripper"),
    (_set(["step_arms", 1, "arms", 1, "delay_s"], 0.25), "/step_durations_s/1", "= 1.1658579610698911 + 0.5"),
    (_set(["step_arms", 0, "arms", 0, "duration_s"], lambda d: d + 2e-9), "/step_durations_s/0", "+ 0.5 ="),
    (_set(["step_durations_s", 2], lambda d: d + 0.5), "/step_durations_s/2", "+ 0 ="),  # standbys: no gripper
    # the shape
    (_set(["step_arms"], lambda s: s[:2]), "/step_arms", "has 2 entries, but step_durations_s has 3"),
    (_set(["step_arms", 1, "arms", 0, "robot"], 0), "/step_arms/1/arms/0/robot", "expected an integer >= 1"),
    (_set(["step_arms", 1, "arms", 0, "robot"], 1.0), "/step_arms/1/arms/0/robot", "expected an integer"),
    (_set(["step_arms", 1, "arms", 1, "robot"], 1), "/step_arms/1/arms/1/robot", "in robot order, each once"),
    (_set(["step_arms", 1, "arms", 1, "robot"], 3), "/step_arms/1/arms", "but step 1's actions move [1, 2]"),
    (_set(["step_arms", 1, "arms", 1, "duration_s"], -0.1), "/step_arms/1/arms/1/duration_s", "expected a number >= 0"),
    (_set(["step_arms", 1, "arms", 1, "delay_s"], "0"), "/step_arms/1/arms/1/delay_s", "expected a number"),
    (_set(["step_arms", 1, "arms", 1, "delay_s"], 0.0205), "/step_arms/1/arms/1/delay_s", "a multiple of 0.001 s"),
    (_set(["step_arms", 2, "arms", 1, "delay_s"], 0.01), "/step_arms/2/arms", "expected delay_s 0"),
    (_set(["step_arms", 0, "arms"], []), "/step_arms/0/arms", "at least one moving arm"),
    (_set(["step_arms", 0, "sequential"], "no"), "/step_arms/0/sequential", "expected true or false"),
    (_set(["step_arms", 0], lambda e: {"arms": e["arms"]}), "/step_arms/0", 'missing key "sequential"'),
    (_set(["steps"], lambda s: s[:2]), "/steps", "has 2 steps, but step_durations_s has 3"),
])
def test_bad_step_arms_are_refused(tmp_path, edit, pointer, message):
    rec = coordinated_run()
    edit(rec)
    text, p = _error(tmp_path, [coordinated_header(), coordinated_run(instance="a"), rec])
    assert text.startswith(f"{p}:3: {pointer}: "), text
    assert message in text, text


def test_a_broken_invariant_within_rounding_is_accepted_beyond_it_refused(tmp_path):
    rec = coordinated_run()
    rec["step_durations_s"][1] += 5e-10  # rounding
    load_results([write_jsonl(tmp_path / "ok.jsonl", [coordinated_header(), rec])])
    rec["step_durations_s"][1] += 2e-9
    text, _ = _error(tmp_path, [coordinated_header(), rec])
    assert "/step_durations_s/1: is " in text


def test_gripper_times_come_from_the_header_scene(tmp_path):
    text, _ = _error(tmp_path, [coordinated_header((0.7, 0.3)), coordinated_run()])
    assert "/step_durations_s/0" in text and "+ 0.7 =" in text


def test_step_arms_follow_the_header_scenes_coordination(tmp_path):
    text, p = _error(tmp_path, [coordinated_header(coordination="composite"), coordinated_run()])
    assert text.startswith(f"{p}:2: /step_arms: ") and "the header's scene is composite" in text
    text, p = _error(tmp_path, [coordinated_header(coordination=None), coordinated_run()])
    assert text.startswith(f"{p}:2: /step_arms: ")
    bare = coordinated_run()
    del bare["step_arms"]
    text, p = _error(tmp_path, [coordinated_header(), bare])
    assert text == f'{p}:2: (document): missing key "step_arms" (a successful motion run of a coordinated scene ' \
                   f'carries it beside step_durations_s)'
    # failed runs and task-level runs of a coordinated scene have none
    load_results([write_jsonl(tmp_path / "f.jsonl", [coordinated_header(), run(success=False)])])
    text, p = _error(tmp_path, [coordinated_header(coordination="parallel"), coordinated_run()])
    assert text.startswith(f"{p}:1: /header/scene/coordination: ") and "composite, coordinated" in text
