#!/usr/bin/env bash
# The rendered figures in a real browser: render a short motion of the
# five-bar throw, open the page in headless Chromium, check that its script
# ran without errors and that the animation advances when played, and take
# screenshots of the page and of the SVG figures that must not be blank.
# Usage: browser_test.sh KINOATLAS_CLI SOURCE_DIR
set -euo pipefail
cli=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "browser test: $*" >&2; exit 1; }

command -v chromium > /dev/null || fail "chromium is not installed (make deps installs it)"
/usr/bin/python3 -c "import PIL" 2> /dev/null || fail "python3-pil is not installed (make deps installs it)"

# A 1.5 s push from the throw's start state (shared/reference/five_bar_throw.md).
"$cli" simulate "$src/models/five_bar.yaml" \
  --q 1.4883902277104415,0.4671745577216398,2.3653051746204135,0.3390449936962651,1.6232703534308268 \
  --u 4,-3 --duration 1.5 --out "$work/motion.json" 2> /dev/null
problem="$src/problems/five_bar_throw.yaml"
"$cli" render "$problem" "$work/motion.json" --out "$work/page.html" --samples 40000 \
  --plot torques --plot singularity > /dev/null
"$cli" render "$problem" "$work/motion.json" --out "$work/strip.svg" --frames 4 --samples 40000 > /dev/null
"$cli" workspace "$src/models/five_bar.yaml" --out "$work/workspace.svg" --samples 40000 > /dev/null

# The page must fetch nothing: no URL of any kind in it.
if grep -q -i "http" "$work/page.html"; then fail "the page names a URL"; fi

profile=0
browser() {
  profile=$((profile + 1))
  timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
    --no-first-run --user-data-dir="$work/profile-$profile" "$@" 2>> "$work/chromium.log"
}
browser --virtual-time-budget=3000 --dump-dom "file://$work/page.html#play" > "$work/played.html" ||
  fail "chromium could not load the page: $(tail -3 "$work/chromium.log")"
browser --virtual-time-budget=1000 --dump-dom "file://$work/page.html" > "$work/idle.html" ||
  fail "chromium could not load the page"
browser --window-size=1240,900 --screenshot="$work/page.png" "file://$work/page.html" > /dev/null
browser --window-size=1100,330 --screenshot="$work/strip.png" "file://$work/strip.svg" > /dev/null
browser --window-size=560,146 --screenshot="$work/torques.png" "file://$work/torques.svg" > /dev/null
browser --window-size=840,520 --screenshot="$work/workspace.png" "file://$work/workspace.svg" > /dev/null

/usr/bin/python3 "$src/tests/browser_check.py" "$work"
