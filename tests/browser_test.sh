#!/usr/bin/env bash
# The rendered figures in a real browser: render a short motion of the
# five-bar throw and one of the Delta (the 3-D page, three.js on software
# WebGL), open the pages in headless Chromium, check that their scripts ran
# without errors, loaded nothing and that the animation advances when
# played, and take screenshots of the pages and of the SVG figures that must
# not be blank.
# Usage: browser_test.sh KINOATLAS_CLI SOURCE_DIR
set -euo pipefail
cli=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "browser test: $*" >&2; exit 1; }

command -v chromium > /dev/null || fail "chromium is not installed (make deps installs it)"
/usr/bin/python3 -c "import PIL" 2> /dev/null || fail "python3-pil is not installed (make deps installs it)"

# A 1.5 s push from the throw's start state (docs/REFERENCE_TASKS.md, "The five-bar throw").
"$cli" simulate "$src/models/five_bar.yaml" \
  --q 1.4883902277104415,0.4671745577216398,2.3653051746204135,0.3390449936962651,1.6232703534308268 \
  --u 4,-3 --duration 1.5 --out "$work/motion.json" 2> /dev/null
problem="$src/problems/five_bar_throw.yaml"
"$cli" render "$problem" "$work/motion.json" --out "$work/page.html" --samples 40000 \
  --plot torques --plot singularity > /dev/null
"$cli" render "$problem" "$work/motion.json" --out "$work/strip.svg" --frames 4 --samples 40000 > /dev/null
"$cli" workspace "$src/models/five_bar.yaml" --out "$work/workspace.svg" --samples 40000 > /dev/null

# The planar page must fetch nothing: no URL of any kind in it. (The 3-D
# page inlines three.js, whose text names URLs; the browser counts what it loads.)
if grep -q -i "http" "$work/page.html"; then fail "the page names a URL"; fi

# A 0.3 s push of the Delta from its start state (the problem's task-space
# start, as `kinoatlas problem --print-states` solves it).
delta="$src/problems/delta_pick_place.yaml"
states=$("$cli" problem "$delta" --print-states)
state() { echo "$states" | awk -v key="$1:" -v row="$2" '$1 == key { getline; if (row == "v") getline; print }' |
          sed 's/.*\[//; s/\].*//; s/ //g'; }
"$cli" simulate "$src/models/delta.yaml" --q "$(state start q)" --v "$(state start v)" --u 2,-1,1 \
  --duration 0.15 --step 0.002 --out "$work/delta_motion.json" 2> /dev/null
"$cli" render "$delta" "$work/delta_motion.json" --out "$work/page3d.html" > /dev/null
"$cli" render "$delta" "$work/delta_motion.json" --out "$work/strip3d.svg" --frames 4 > /dev/null

profile=0
browser() {
  profile=$((profile + 1))
  timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
    --no-first-run --user-data-dir="$work/profile-$profile" "$@" 2>> "$work/chromium.log"
}
# The players step by performance.now(), which a loaded machine advances
# slowly in virtual time: 10 s of it leave room for a few ticks.
browser --virtual-time-budget=10000 --dump-dom "file://$work/page.html#play" > "$work/played.html" ||
  fail "chromium could not load the page: $(tail -3 "$work/chromium.log")"
browser --virtual-time-budget=1000 --dump-dom "file://$work/page.html" > "$work/idle.html" ||
  fail "chromium could not load the page"
browser --window-size=1240,900 --screenshot="$work/page.png" "file://$work/page.html" > /dev/null
# WebGL in software: SwiftShader through ANGLE.
webgl=(--use-angle=swiftshader --enable-unsafe-swiftshader)
browser "${webgl[@]}" --virtual-time-budget=10000 --dump-dom "file://$work/page3d.html#play" > "$work/played3d.html" ||
  fail "chromium could not load the 3-D page: $(tail -3 "$work/chromium.log")"
browser "${webgl[@]}" --virtual-time-budget=1000 --dump-dom "file://$work/page3d.html" > "$work/idle3d.html" ||
  fail "chromium could not load the 3-D page"
browser "${webgl[@]}" --window-size=1240,900 --screenshot="$work/page3d.png" "file://$work/page3d.html" > /dev/null
browser --window-size=1100,330 --screenshot="$work/strip3d.png" "file://$work/strip3d.svg" > /dev/null
browser --window-size=1100,330 --screenshot="$work/strip.png" "file://$work/strip.svg" > /dev/null
browser --window-size=560,146 --screenshot="$work/torques.png" "file://$work/torques.svg" > /dev/null
browser --window-size=840,520 --screenshot="$work/workspace.png" "file://$work/workspace.svg" > /dev/null

/usr/bin/python3 "$src/tests/browser_check.py" "$work"
