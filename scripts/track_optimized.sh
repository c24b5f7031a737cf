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
      --out "$WORK/tracked_${kind}_$s.json" > /dev/null || true  # a failed execution is a row of the table
  done
done

/usr/bin/python3 - "$WORK" "$SEEDS" <<'PY'
import json, os, statistics, sys

work, seeds = sys.argv[1], sys.argv[2]
first, _, last = seeds.partition("-")
seeds = range(int(first), int(last or first) + 1)
def tracked(kind, s):
    path = f"{work}/tracked_{kind}_{s}.json"
    t = json.load(open(path))["tracking"] if os.path.exists(path) else None
    return t if t and not t["estimator_failed"] and not t["engine_failed"] else None

def error(t):
    return f"{1e3 * t['max_error']:.2f} mrad, {1e3 * t['max_end_effector_error']:.2f} mm" if t else "failed"

print("| seed | planned | optimized | planned, tracked: actuated, weight | optimized, tracked: actuated, weight |")
print("|---:|---:|---:|---|---|")
for s in seeds:
    planned, optimized = (json.load(open(f"{work}/{k}_{s}.json")) for k in ("planned", "optimized"))
    shorter = f"{optimized['samples'][-1]['t']:.2f} s" if "optimization" in optimized else "not optimized"
    print(f"| {s} | {planned['samples'][-1]['t']:.2f} s | {shorter} | {error(tracked('planned', s))} "
          f"| {error(tracked('optimized', s))} |")
print()
print("| motions (reserve 0.2) | optimized | motion, median | tracked | actuated error, median (range) "
      "| weight's error, median (range) | saturated steps, median |")
print("|---|---|---|---|---|---|---|")
for kind in ("planned", "optimized"):
    plans = [json.load(open(f"{work}/{kind}_{s}.json")) for s in seeds]
    runs = [t for t in (tracked(kind, s) for s in seeds) if t]
    motion = statistics.median(p["samples"][-1]["t"] for p in plans)
    optimized = sum("optimization" in p for p in plans)
    joint = [r["max_error"] * 1e3 for r in runs]
    weight = [r["max_end_effector_error"] * 1e3 for r in runs]
    saturated = statistics.median(r["saturated_fraction"] for r in runs) if runs else float("nan")
    spread = lambda x: f"{statistics.median(x):.2f} ({min(x):.2f}-{max(x):.2f})" if x else "-"
    print(f"| {kind} | {optimized} of {len(plans)} | {motion:.2f} s | {len(runs)} of {len(plans)} "
          f"| {spread(joint)} mrad | {spread(weight)} mm | {100 * saturated:.1f}% |")
PY
