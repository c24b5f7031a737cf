#!/usr/bin/env bash
# The runs behind docs/RESULTS.md: each writes one record to docs/results/
# (kinoatlas.bench.v1, stating its command and build), from which
# scripts/results.py regenerates the tables. On a 2-core machine, run the two
# parts at once, one on each core (each run uses one):
#
#   scripts/run_results.sh sweep &   # the throw from 15 to 6 N m, about an hour
#   scripts/run_results.sh rest      # the other tasks and kernels: about 30 min
#   scripts/run_results.sh growth    # the trees grown to 10^6 nodes: about 40 min
#   scripts/run_results.sh stewart   # the Gough-Stewart tilt, three planners: about 40 min
#   scripts/run_results.sh threads   # after both: two threads against one (two cores)
#   scripts/run_results.sh optimize  # plans optimized, two runs at a time: about 25 min
#   /usr/bin/python3 scripts/results.py
set -euo pipefail
cd "$(dirname "$0")/.."
KINOATLAS=${KINOATLAS:-build/kinoatlas}
OUT=docs/results
BASELINE=atlas-rrt,ompl-kpiece-ambient

bench() {  # NAME, then bench's arguments
  local name=$1
  shift
  echo "== $name: bench $*" >&2
  "$KINOATLAS" bench "$@" --jobs 1 --out "$OUT/$name.json" > /dev/null
}

kernels() {  # FILTER, NAME: a Google Benchmark record of bench_kernels
  build/bench/bench_kernels --benchmark_filter="$1" --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true --benchmark_out="$OUT/$2.json" --benchmark_out_format=json > /dev/null
}

sweep() {
  for e in 15 12 10 9 8 7 6; do
    bench "throw_E$e" problems/five_bar_throw.yaml --effort-limit "$e" --seeds 1-20 --planners "$BASELINE" \
      --time-limit 120
  done
}

rest() {
  kernels "-BM_PlanThrow|BM_Dimension" kernels
  kernels BM_Dimension dimension
  bench shipped problems/five_bar_throw.yaml problems/five_bar_throw_obstacle.yaml problems/four_bar_lift.yaml \
    problems/pendulum_swing_up.yaml problems/three_rrr_move.yaml problems/delta_pick_place.yaml \
    problems/gough_stewart_tilt.yaml --seeds 1-10 --planners atlas-rrt --time-limit 120
  for e in 3 1 0.6 0.4 0.25; do
    bench "swing_up_E$e" problems/pendulum_swing_up.yaml --effort-limit "$e" --seeds 1-10 --planners "$BASELINE" \
      --time-limit 30
  done
  for e in 10 4 2 1.5; do
    bench "lift_E$e" problems/four_bar_lift.yaml --effort-limit "$e" --seeds 1-10 --planners "$BASELINE" \
      --time-limit 30
  done
}

growth() {  # one core, about 40 min, 1 GB
  # Both trees that never meet (a goal tolerance of 1e-6), grown to 10^6 nodes.
  bench growth problems/five_bar_throw.yaml --effort-limit 8 --goal-tolerance 1e-6 --seeds 1 --planners atlas-rrt \
    --time-limit 6000 --max-nodes 1000000 --growth
}

stewart() {
  bench gough_stewart_tilt problems/gough_stewart_tilt.yaml --seeds 1-10 \
    --planners atlas-rrt,ompl-kpiece,ompl-kpiece-ambient --time-limit 120
}

optimize() {  # both cores: the objectives side by side, then the tasks among obstacles side by side
  bench optimize_throw_time problems/five_bar_throw.yaml --seeds 1-20 --time-limit 120 --optimize time &
  bench optimize_throw_effort problems/five_bar_throw.yaml --seeds 1-20 --time-limit 120 --optimize effort
  wait
  bench optimize_delta problems/delta_pick_place.yaml --seeds 1-10 --time-limit 120 --optimize time &
  bench optimize_crate problems/five_bar_throw_obstacle.yaml --seeds 1-10 --time-limit 120 --optimize time
  wait
}

threads() {
  for t in 1 2; do
    bench "throw_E8_threads$t" problems/five_bar_throw.yaml --effort-limit 8 --seeds 1-10 --planners atlas-rrt \
      --time-limit 60 --threads "$t"
  done
}

"${1:?usage: run_results.sh sweep|rest|growth|stewart|threads|optimize}"
