#!/usr/bin/env bash
# Installs the built library into a scratch prefix, builds tests/consumer
# against it with find_package(kinoatlas) and runs it on the pendulum.
set -euo pipefail
build=$1 source=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build" --prefix "$scratch/prefix" > /dev/null
cmake -S "$source/tests/consumer" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
      -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$scratch/build" > /dev/null
test -f "$scratch/prefix/include/kinoatlas/kinoatlas.hpp"
test -f "$scratch/prefix/lib/cmake/kinoatlas/kinoatlasConfig.cmake" || test -f "$scratch/prefix/lib"*/cmake/kinoatlas/kinoatlasConfig.cmake
"$scratch/build/consumer" "$source/problems/pendulum_swing_up.yaml"
# The Python package, when built, lands in the prefix's site-packages.
if ls "$build"/python/kinoatlas/_core*.so > /dev/null 2>&1; then
  package=$(dirname "$(find "$scratch/prefix" -name '_core*.so' | head -1)")
  site=$(dirname "$package")
  case "$site" in */site-packages|*/dist-packages) ;; *) echo "package not in a site path: $site"; exit 1;; esac
  for file in __init__.py _core.pyi py.typed; do test -f "$package/$file"; done
  PYTHONPATH="$site" "${PYTHON:-/usr/bin/python3}" -c \
    "import kinoatlas; p = kinoatlas.load_problem('$source/problems/pendulum_swing_up.yaml'); print('python:', kinoatlas.plan(p).status)"
fi
