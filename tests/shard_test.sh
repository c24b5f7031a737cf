#!/bin/sh
# bench --shard on this machine with GNU parallel (as docs/CLUSTER.md runs it
# on many), merged with bench merge, against the same grid in one process.
# Usage: shard_test.sh CLI SOURCE_DIR PYTHON
set -eu
cli=$1
source=$2
python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$source"
# Node caps rather than time decide the unsolved runs, so that every run is
# a function of its seed.
grid="problems/pendulum_swing_up.yaml problems/four_bar_lift.yaml --planners atlas-rrt --seeds 1,3,6 --max-nodes 3000 --time-limit 900 --jobs 1"
mkdir "$work/single" "$work/shard1" "$work/shard2"
# shellcheck disable=SC2086
"$cli" bench $grid --save "$work/single" > "$work/single.md"
parallel --will-cite --halt now,fail=1 --jobs 2 \
  "'$cli' bench $grid --shard {}/2 --save '$work/shard{}' > '$work/shard{}.md'" ::: 1 2
"$cli" bench merge "$work/shard1" "$work/shard2" --out "$work/merged.md" --db "$work/all.db" --json "$work/merged.json"
"$python" "$source/tests/compare_shards.py" "$work"
