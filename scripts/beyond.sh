#!/usr/bin/env bash
# Remakes paper_results/beyond (docs/beyond.md): the duration
# model's fit and check, the K = 300 protocol with SEARCH-L and MAKESPAN, the
# regime study's makespan axis with them, and three arms against two.
#
#   scripts/beyond.sh [STAGE...]     stages: fit k300 regimes three report (default: all)
#
# Raw runs go to $DUET_BEYOND_WORK (default build/beyond-work); what is
# committed goes to paper_results/beyond.  Needs the Release build of
# ./scripts/reproduce.sh (build/experiments/duet).  Wall times on this
# 2-core machine on the default preset (991af00): fit 3.4 min, k300 15 min,
# three 8 min, regimes 26 min.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
duet="$root/build/experiments/duet"
out="$root/paper_results/beyond"
work="${DUET_BEYOND_WORK:-$root/build/beyond-work}"
workers="${DUET_WORKERS:-2}"
methods=search,greedy,distance,random,search-l,makespan
py=/usr/bin/python3
[ -x "$duet" ] || { echo "beyond: build the tool first (./scripts/reproduce.sh builds it): $duet" >&2; exit 2; }
mkdir -p "$work" "$out"
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(fit k300 regimes three report)

timed() {  # timed NAME COMMAND...: runs it and appends its wall time to the log
  local t0=$SECONDS
  "${@:2}"
  echo "$1: $((SECONDS - t0)) s" | tee -a "$work/wall-times.txt"
}

stage_fit() {  # timed steps on seed 303, and the least-squares fit
  cd "$work"
  timed fit-runs "$duet" study --plan "$out/fit-plan.json" --out fit --workers "$workers" --resume --no-progress
  "$duet" durations --study fit --out "$out/duration-model.json"
}

stage_k300() {  # the K = 300 protocol sets (seed 2022), six methods with motion
  mkdir -p "$work/k300" && cd "$work/k300"
  for n in 12 16 20; do
    [ -f instances-n$n.json ] || "$duet" generate --objects $n --count 300 --seed 2022 --out instances-n$n.json
    timed k300-n$n "$duet" run --instances instances-n$n.json --methods $methods --workers "$workers" \
      --resume --no-progress --out results-n$n.jsonl
  done
  mkdir -p "$out/k300" && cp results-n12.jsonl results-n16.jsonl results-n20.jsonl "$out/k300/"
  # The model against the protocol's timed steps (not fitted on them); a copy
  # beside the runs, so that the check names it without this machine's path.
  cp "$out/duration-model.json" duration-model.json
  "$duet" durations --model duration-model.json --results results-n12.jsonl --instances instances-n12.json \
    --results results-n16.jsonl --instances instances-n16.json --results results-n20.jsonl --instances instances-n20.json \
    --out "$out/duration-check-k300.json"
}

stage_regimes() {  # node separation x velocity scaling 1.0 / 0.1, 100 per cell
  cd "$work"
  timed regimes "$duet" study --plan "$out/regime-plan.json" --out regimes --workers "$workers" --resume --no-progress
}

stage_three() {  # the three-arm scene and its two-arm twin, on the same instances
  mkdir -p "$work/three" && cd "$work/three"
  # MAKESPAN's model for this scene: the paper scene's fit does not carry over (the middle arm
  # places behind itself, turning 150-160 degrees, far outside the paper scene's geometry), so it is
  # fitted here too, on seed 34 (the sets below are seed 33), and given to both scenes.
  local fit=() n
  for n in 12 16 20; do
    [ -f fit-n$n.json ] || "$duet" generate --scene three --objects $n --count 30 --seed 34 --out fit-n$n.json
    timed three-fit-n$n "$duet" run --instances fit-n$n.json --methods search,greedy,distance,random \
      --workers "$workers" --resume --no-progress --out fit-n$n.jsonl
    fit+=(--results fit-n$n.jsonl --instances fit-n$n.json)
  done
  "$duet" durations "${fit[@]}" --out "$out/duration-model-three.json"
  local params=()
  mapfile -t params < <("$py" -c 'import json, sys
for p in json.load(open(sys.argv[1]))["parameters"]: print("--param"); print(p)' "$out/duration-model-three.json")
  for n in 12 16 20; do
    # Task level on 1000 instances per N, with motion on the first 100 (the sampler's sets are prefixes of each other).
    for k in 1000 100; do
      [ -f three-n$n-k$k.json ] || "$duet" generate --scene three --objects $n --count $k --seed 33 --out three-n$n-k$k.json
      [ -f two-n$n-k$k.json ] || "$py" "$root/scripts/beyond-two-arms.py" three-n$n-k$k.json two-n$n-k$k.json
    done
    for arms in three two; do
      timed task-$arms-n$n "$duet" run --instances $arms-n$n-k1000.json --methods $methods --motion none \
        "${params[@]}" --workers "$workers" --resume --no-progress --out task-$arms-n$n.jsonl
      timed motion-$arms-n$n "$duet" run --instances $arms-n$n-k100.json --methods $methods "${params[@]}" \
        --workers "$workers" --resume --no-progress --out motion-$arms-n$n.jsonl
    done
  done
  mkdir -p "$out/three" && cp motion-*.jsonl "$out/three/"  # the task-level files (27 MB) take seconds to remake
}

stage_report() {  # beyond.md, beyond.json and the figures; the regime study's own report and index
  cd "$work"
  "$py" "$root/analysis/beyond.py" --out "$out" --model "$out/duration-model.json" \
    --check "$out/duration-check-k300.json" --model-three "$out/duration-model-three.json" \
    --k300 k300 --regimes regimes --three three
  mkdir -p "$out/regimes"
  cp regimes/study.json regimes/run-info.json "$out/regimes/"
  rm -rf "$out/regimes/report" && cp -r regimes/report "$out/regimes/report"
}

for s in "${stages[@]}"; do
  case "$s" in
    fit|k300|regimes|three|report) "stage_$s" ;;
    *) echo "beyond: unknown stage \"$s\" (fit, k300, regimes, three, report)" >&2; exit 2 ;;
  esac
done
