#!/usr/bin/python3
"""duet view's page in a real browser (ctest Browser.ViewPagePlaysARealRun).

    test_view_page.py DUET FK_PROBE WORK_DIR

Makes a real run with motion, writes its page twice (from the trajectory file,
and by re-running the results file's run: the bytes must agree), loads it in
headless Chromium from file:// with every host unresolvable, and checks:

- the page ran without a JavaScript error and embeds three.js r111;
- its forward kinematics (every frame of every arm, at a dozen times) agrees
  with core/panda's, computed by FK_PROBE on the configurations the page used;
- those configurations are the trajectory's samples, interpolated in time;
- every object the run placed ends upright, its base on its slot's table top;
- screenshots at two times: the page draws (not blank), and the moving arm's
  pixels (flat colours, #mode=flat) move between the two times;
- a failed pick (duet view --replan) of another real run: the page runs
  without an error, shows the replan's caption and contacts, poses the failing
  arm at the entry's nearest colliding solution (forward kinematics against
  core/panda's), highlights the piece and what it touches, and draws (not
  blank, the highlighted piece visible).
Exit status 0 only if every check holds.
"""

import html
import json
import os
import re
import shutil
import subprocess
import sys

import matplotlib.image
import numpy as np

FLAT = {1: (1.0, 0.0, 0.0), 2: (0.0, 0.0, 1.0), 3: (0.0, 1.0, 0.0)}  # #mode=flat arm colours (viewer.js flatRobot)
FLAT_PIECE = (1.0, 128 / 255.0, 0.0)  # #mode=flat: the highlighted piece of a failed pick (viewer.js, `red`)
BACKGROUND = np.array([0xf4, 0xf5, 0xf7]) / 255.0
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        sys.exit("command failed (%d): %s\n%s" % (done.returncode, " ".join(cmd), done.stderr))
    return done.stdout


def chromium(binary, profile, url, *flags):
    cmd = [binary, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--hide-scrollbars", "--no-first-run", "--disable-extensions", "--disable-background-networking",
           "--disable-dev-shm-usage",  # containers often give /dev/shm only 64 MB
           "--user-data-dir=" + profile, "--window-size=1280,800",
           # No network: every host name fails to resolve, so the page must be self-contained.
           "--host-resolver-rules=MAP * ~NOTFOUND", *flags, url]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    if done.returncode != 0:
        print("chromium exited with %d:\n%s" % (done.returncode, "\n".join(done.stderr.splitlines()[-15:])))
    return done.stdout


def interpolate(step, tau, robot):
    """The trajectory's configuration of `robot` at time tau of a step (held after its last sample)."""
    rows = np.array(step["samples"])
    cols = slice(1 + 7 * (robot - 1), 1 + 7 * robot)
    t = rows[:, 0]
    return np.array([np.interp(tau, t, rows[:, c]) for c in range(cols.start, cols.stop)])


def configuration(traj, t, robot):
    start = 0.0
    for k, step in enumerate(traj["steps"]):
        end = start + step["duration_s"]
        if t < end or k == len(traj["steps"]) - 1:
            return interpolate(step, t - start, robot)
        start = end


def colour_mask(png, colour):
    image = matplotlib.image.imread(png)[:, :, :3]
    return np.all(np.abs(image - np.array(colour)) < 1e-3, axis=2)


def arm_mask(png, robot):
    return colour_mask(png, FLAT[robot])


def probe_of(browser, profile, url):
    """What the page computed (#probe), or None."""
    dom = chromium(browser, profile, url, "--dump-dom")
    m = re.search(r'<pre id="duet-probe"[^>]*>(.*?)</pre>', dom, re.S)
    check(m is not None and m.group(1) != "", "the page wrote its probe")
    return json.loads(html.unescape(m.group(1))) if m and m.group(1) else None


def draws(png):
    """The share of pixels that differ from the background, and the number of colours."""
    image = matplotlib.image.imread(png)[:, :, :3]
    drawn = float(np.mean(np.any(np.abs(image - BACKGROUND) > 2 / 255.0, axis=2)))
    return drawn, len(np.unique((image * 255).round().astype(np.int32).reshape(-1, 3), axis=0))


def main(duet, fk_probe, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if not browser:
        sys.exit("chromium not found: scripts/test.sh installs it (apt-get install chromium)")
    inst, res, traj_dir = (os.path.join(work, f) for f in ("instances.json", "results.jsonl", "traj"))
    run([duet, "generate", "--objects", "16", "--count", "3", "--seed", "515", "--out", inst])
    run([duet, "run", "--instances", inst, "--methods", "search", "--workers", "2", "--no-progress",
         "--trajectories", traj_dir, "--out", res])
    # The successful run that relocates the most objects.
    runs = []
    for name in sorted(os.listdir(traj_dir)):
        with open(os.path.join(traj_dir, name)) as f:
            t = json.load(f)
        picks = sum(a["action"] == "pick" for s in t["steps"] for a in s["actions"])
        if t["success"]:
            runs.append((picks, name, t))
    check(bool(runs), "a successful run with motion to view")
    if not runs:
        return
    picks, name, traj = max(runs, key=lambda r: (r[0], r[1]))
    print("viewing %s: %d relocations, %d steps, makespan %.2f s" % (name, picks, len(traj["steps"]), traj["makespan_s"]))
    page, page2 = os.path.join(work, "page.html"), os.path.join(work, "rerun.html")
    run([duet, "view", "--trajectory", os.path.join(traj_dir, name), "--out", page])
    run([duet, "view", "--instances", inst, "--results", res, "--instance", traj["instance"], "--method", "search",
         "--out", page2])
    with open(page, "rb") as a, open(page2, "rb") as b:
        check(a.read() == b.read(), "the page made by re-running the results file's run is the same, byte for byte")
    url = "file://" + os.path.abspath(page)
    profile = os.path.join(work, "profile")

    # The two screenshot times: the start, and when the most moving arm is farthest from where it started.
    best = (0.0, 0.0, 1)
    start = 0.0
    first_row = np.array(traj["steps"][0]["samples"][0])
    for step in traj["steps"]:
        for row in step["samples"]:
            for robot in range(1, len(traj["scene"]["robots"]) + 1):
                cols = slice(1 + 7 * (robot - 1), 1 + 7 * robot)
                d = float(np.abs(np.array(row[cols]) - first_row[cols]).max())
                if d > best[0]:
                    best = (d, start + row[0], robot)
        start += step["duration_s"]
    _, t_far, mover = best

    # --- the probe: what the page computed ---
    dom = chromium(browser, profile, url + "#probe=12&at=%r" % t_far, "--dump-dom")
    m = re.search(r'<pre id="duet-probe"[^>]*>(.*?)</pre>', dom, re.S)
    check(m is not None and m.group(1) != "", "the page wrote its probe")
    if not m or not m.group(1):
        return
    out = json.loads(html.unescape(m.group(1)))
    check(out["ready"] and out["errors"] == [], "no JavaScript error (%s)" % out["errors"])
    check(out.get("revision") == "111", "three.js r111 is embedded (revision %r)" % out.get("revision"))
    probe = out["probe"]
    makespan = sum(s["duration_s"] for s in traj["steps"])
    check(abs(probe["makespan"] - makespan) < 1e-9, "the timeline is the makespan (%.4f s)" % makespan)

    # Forward kinematics: the page's world frames against core/panda's.
    arms = probe["arms"]
    reference = json.loads(run_stdin(fk_probe, json.dumps({"scene": traj["scene"],
                                                            "arms": [{"robot": a["robot"], "q": a["q"]} for a in arms]})))
    worst_p = max(abs(a - b) for arm, ref in zip(arms, reference) for f, g in zip(arm["frames"], ref)
                  for a, b in zip(f["p"], g["p"]))
    worst_r = max(abs(a - b) for arm, ref in zip(arms, reference) for f, g in zip(arm["frames"], ref)
                  for a, b in zip(f["R"], g["R"]))
    check(len(arms) >= 24 and all(len(a["frames"]) == 11 for a in arms),
          "the page posed %d arm configurations, 11 frames each" % len(arms))
    check(worst_p < 1e-9 and worst_r < 1e-9,
          "the page's forward kinematics is core/panda's (largest difference %.1e m, %.1e)" % (worst_p, worst_r))
    worst_q = max(float(np.abs(np.array(a["q"]) - configuration(traj, a["t"], a["robot"])).max()) for a in arms)
    check(worst_q < 2e-6, "the page's configurations are the trajectory's samples in time (largest difference %.1e rad)" % worst_q)

    # Every placed object ends upright with its base on its slot's table top.
    places = {}
    for step in traj["steps"]:
        for a in step["actions"]:
            if a["action"] == "place":
                places[a["object"]] = traj["scene"]["robots"][a["robot"] - 1]["place_slots"][a["slot"]]
    ends = {o["id"]: o for o in probe["objects"]}
    check(set(o for o in ends if ends[o]["placed"]) == set(places), "the page placed the objects the run placed")
    for o, slot in sorted(places.items()):
        pose, h = ends[o]["pose"], traj["objects"][o]["h"]
        tilt = np.degrees(np.arccos(min(1.0, pose["R"][8])))
        base = pose["p"][2] - h / 2
        off = np.hypot(pose["p"][0] - slot[0], pose["p"][1] - slot[1])
        check(tilt < 0.5 and abs(base - slot[2]) < 2e-3 and off < 5e-3,
              "object %d ends upright (%.3f deg) on its slot (base %+.1f mm, %.1f mm off)" %
              (o, tilt, 1e3 * (base - slot[2]), 1e3 * off))

    # --- screenshots ---
    shots = {}
    for key, frag in (("flat0", "#mode=flat&t=0"), ("flat1", "#mode=flat&t=%r" % t_far), ("page", "#t=%r" % t_far)):
        png = os.path.join(work, key + ".png")
        chromium(browser, profile, url + frag, "--screenshot=" + png)
        check(os.path.exists(png), "screenshot %s" % frag)
        shots[key] = png
    if len(shots) < 3 or not all(os.path.exists(p) for p in shots.values()):
        return
    drawn, colours = draws(shots["page"])
    check(drawn > 0.2 and colours > 200, "the page draws (%.0f %% of pixels, %d colours)" % (100 * drawn, colours))
    a, b = arm_mask(shots["flat0"], mover), arm_mask(shots["flat1"], mover)
    moved = float(np.logical_xor(a, b).sum()) / max(1, np.logical_or(a, b).sum())
    check(a.sum() > 500 and b.sum() > 500, "robot %d's arm is drawn (%d and %d pixels)" % (mover, a.sum(), b.sum()))
    check(moved > 0.2, "robot %d's arm pixels move between t = 0 and %.2f s (%.0f %% of them)" % (mover, t_far, 100 * moved))


def failed_pick(duet, fk_probe, work):
    """duet view --replan on the first collision replan with a nearest colliding solution of a real sweep."""
    print("--- a failed pick ---")
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    inst, res = os.path.join(work, "fail-instances.json"), os.path.join(work, "fail-results.jsonl")
    run([duet, "generate", "--objects", "20", "--count", "6", "--seed", "101", "--out", inst])
    run([duet, "run", "--instances", inst, "--methods", "search", "--workers", "2", "--no-progress", "--out", res])
    found = None
    with open(res) as f:
        for line in f.readlines()[1:]:
            record = json.loads(line)
            for k, entry in enumerate(record.get("replan_log", [])):
                if "nearest" in entry and not found:
                    found = (record, k, entry)
    check(found is not None, "a replan with a nearest colliding solution to view")
    if not found:
        return
    record, k, entry = found
    print("viewing %s, replan %d: robot %d, object %d, step %d, %s" % (record["instance"], k, entry["robot"], entry["object"],
                                                                      entry["step"], entry["nearest"]["contact"]))
    page = os.path.join(work, "failed.html")
    run([duet, "view", "--instances", inst, "--results", res, "--instance", record["instance"], "--method", "search",
         "--replan", str(k), "--out", page])
    url = "file://" + os.path.abspath(page)
    profile = os.path.join(work, "profile")
    out = probe_of(browser, profile, url + "#probe=2")
    if not out:
        return
    check(out["ready"] and out["errors"] == [], "no JavaScript error on the failed pick's page (%s)" % out["errors"])
    failure = out["probe"].get("failure")
    check(failure is not None, "the page shows a failed pick")
    if not failure:
        return
    caption = "robot %d cannot pick object %d (step %d): %d IK solution%s; the nearest touches: %s" % (
        entry["robot"], entry["object"], entry["step"], entry["solutions"],
        ", colliding" if entry["solutions"] == 1 else "s, all colliding", entry["nearest"]["contact"])
    check(failure["caption"] == caption, "the caption: %s" % failure["caption"])
    check(failure["rows"] >= 2, "the contacts table has %d rows" % failure["rows"])
    check(out["probe"]["steps"] == entry["step"], "the scene after the %d steps before the replan's" % entry["step"])
    check(failure["q"] == entry["nearest"]["q"], "robot %d's arm is at the nearest colliding solution" % entry["robot"])
    reference = json.loads(run_stdin(fk_probe, json.dumps({"scene": json.loads(open(inst).read())["scene"],
                                                            "arms": [{"robot": failure["robot"], "q": failure["q"]}]})))
    worst = max(abs(a - b) for f, g in zip(failure["frames"], reference[0]) for a, b in zip(f["p"], g["p"]))
    check(worst < 1e-9, "its forward kinematics is core/panda's (largest difference %.1e m)" % worst)
    h = failure["highlight"]
    check(h["piece"] > 0 and h["touches"] > 0, "the piece and what it touches are highlighted (%d and %d meshes, %s)" %
          (h["piece"], h["touches"], h["kind"]))
    shots = {}
    for key, frag in (("fail", ""), ("fail-flat", "#mode=flat")):
        png = os.path.join(work, key + ".png")
        chromium(browser, profile, url + frag, "--screenshot=" + png)
        check(os.path.exists(png), "screenshot of the failed pick %s" % frag)
        shots[key] = png
    if not all(os.path.exists(p) for p in shots.values()):
        return
    drawn, colours = draws(shots["fail"])
    check(drawn > 0.2 and colours > 200, "the failed pick's page draws (%.0f %% of pixels, %d colours)" % (100 * drawn, colours))
    piece = int(colour_mask(shots["fail-flat"], FLAT_PIECE).sum())
    check(piece > 30, "the highlighted piece (%s) is drawn (%d pixels)" % (entry["nearest"]["contact"].split(" / ")[0], piece))


def run_stdin(cmd, text):
    done = subprocess.run([cmd], input=text, capture_output=True, text=True, timeout=60)
    if done.returncode != 0:
        sys.exit("%s failed: %s" % (cmd, done.stderr))
    return done.stdout


if __name__ == "__main__":
    main(*sys.argv[1:4])
    failed_pick(*sys.argv[1:4])
    print("%d failed" % len(failures) if failures else "every check holds")
    sys.exit(1 if failures else 0)
