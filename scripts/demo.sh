#!/usr/bin/env bash
# The main job, run by `make demo`: the five-bar released at the reference
# start state and left to swing under gravity for three seconds.
set -euo pipefail
build=${1:-build}
mkdir -p out
"$build/kinoatlas" simulate models/five_bar.yaml \
  --q 1.4883902277104415,0.4671745577216398,2.3653051746204135,0.3390449936962651,1.6232703534308268 \
  --v 0,0,0,0,0 --u 0,0 --duration 3 --out out/five_bar_swing.json --csv out/five_bar_swing.csv
echo "trajectory written to out/five_bar_swing.json (CSV: out/five_bar_swing.csv)"
