#!/usr/bin/env bash
# The main job, run by `make demo`: plan the paper's five-bar throw with a
# seed that solves quickly, check the plan independently, draw it.
set -euo pipefail
build=${1:-build}
mkdir -p out
"$build/kinoatlas" plan problems/five_bar_throw.yaml --seed "${DEMO_SEED:-1}" --out out/five_bar_throw.json
"$build/kinoatlas" check problems/five_bar_throw.yaml out/five_bar_throw.json
"$build/kinoatlas" render problems/five_bar_throw.yaml out/five_bar_throw.json --out out/five_bar_throw.html
"$build/kinoatlas" render problems/five_bar_throw.yaml out/five_bar_throw.json --out out/five_bar_throw_strip.svg \
  --frames 6 --plot torques --plot singularity
echo "trajectory written to out/five_bar_throw.json"
echo "open out/five_bar_throw.html in a browser to watch it (out/five_bar_throw_strip.svg: the snapshots)"
