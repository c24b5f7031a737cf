#!/usr/bin/env bash
# Plans of the throw and their optimized motions (both with a 20% effort
# reserve) executed on MuJoCo with 10% more mass by computed-torque
# tracking: the table in docs/OPTIMIZE.md, "Executed". One core, about
# 5 min for seeds 1-10.
#
#   scripts/track_optimized.sh [SEEDS]   # default 1-10, as 1-10 or 3
set -euo pipefail
cd "$(dirname "$0")/.."
KINOATLAS=${KINOATLAS:-build/kinoatlas}
PROBLEM=problems/five_bar_throw.yaml
SEEDS=${1:-1-10}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

for s in $(seq "${SEEDS%-*}" "${SEEDS#*-}"); do
  "$KINOATLAS" plan "$PROBLEM" --seed "$s" --effort-reserve 0.2 --quiet --out "$WORK/planned_$s.json"
  "$KINOATLAS" plan "$PROBLEM" --seed "$s" --effort-reserve 0.2 --optimize time --time-limit 120 --quiet \
    --out "$WORK/optimized_$s.json"
  for kind in planned optimized; do
    "$KINOATLAS" track "$PROBLEM" "$WORK/${kind}_$s.json" --engine mujoco --mass-error 0.1 \
      --out "$WORK/tracked_${kind}_$s.json" > /dev/null
  done
done

/usr/bin/python3 - "$WORK" <<'PY'
import glob, json, statistics, sys

work = sys.argv[1]
print("| plans (reserve 0.2) | optimized | motion, median | actuated error, median (range) | weight's error, median (range) |")
print("|---|---|---|---|---|")
for kind in ("planned", "optimized"):
    runs = []
    for path in sorted(glob.glob(f"{work}/tracked_{kind}_*.json")):
        seed = path.rsplit("_", 1)[1]
        plan = json.load(open(f"{work}/{kind}_{seed}"))
        tracked = json.load(open(path))["tracking"]
        runs.append((plan["samples"][-1]["t"], tracked["max_error"], tracked["max_end_effector_error"],
                     "optimization" in plan))
    motion, joint, weight = ([r[i] for r in runs] for i in range(3))
    optimized = sum(r[3] for r in runs)
    print(f"| {kind} | {optimized} of {len(runs)} | {statistics.median(motion):.2f} s "
          f"| {1e3 * statistics.median(joint):.2f} mrad ({1e3 * min(joint):.2f}-{1e3 * max(joint):.2f}) "
          f"| {1e3 * statistics.median(weight):.2f} mm ({1e3 * min(weight):.2f}-{1e3 * max(weight):.2f}) |")
PY
