#!/usr/bin/env bash
# The project's own trajectory invariants: run every method with
# motion on a few instances of each N (seeds disjoint from the protocol's),
# and of the three-arm scene,
# export the trajectories, and replay them through analysis/replay.py — an
# independent kinematic and collision model — which checks upright places at
# slots, every sample inside the position, velocity and acceleration limits,
# continuity between steps, the TCP at the grasp at the end of each pick, no
# collision, and the makespan as the sum of step durations.  Exit 0 only if
# every check holds.
set -euo pipefail
duet=$1 source=$2 work=$3
python=${DUET_PYTHON:-/usr/bin/python3}
[ -x "$python" ] || python=python3
rm -rf "$work" && mkdir -p "$work"
results=()
for n in 12 16 20; do
  "$duet" generate --objects "$n" --count 2 --seed 909 --out "$work/instances-n$n.json" 2>/dev/null
  "$duet" run --instances "$work/instances-n$n.json" --workers 2 --no-progress \
      --trajectories "$work/traj" --out "$work/results-n$n.jsonl"
  results+=("$work/results-n$n.jsonl")
done
# Three arms (the three-arm preset, M = 3), N = 12 (another seed: ids name the files).
"$duet" generate --scene three --objects 12 --count 2 --seed 910 --out "$work/instances-three.json" 2>/dev/null
"$duet" run --instances "$work/instances-three.json" --workers 2 --no-progress \
    --trajectories "$work/traj" --out "$work/results-three.jsonl"
results+=("$work/results-three.jsonl")
count=$(ls "$work/traj" | wc -l)
[ "$count" -eq 32 ] || { echo "expected 32 trajectory files, found $count"; exit 1; }
"$python" "$source/analysis/replay.py" "$work/traj" --results "${results[@]}" --json "$work/replay.json"
