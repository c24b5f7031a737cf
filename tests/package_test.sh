#!/usr/bin/env bash
# pip installs the package from the source tree, offline, into a fresh
# virtual environment that sees Debian's NumPy; then, outside the source
# tree, the installed package plans, checks and is typed (mypy --strict on
# the examples). Usage: package_test.sh SOURCE_DIR [PYTHON]
set -euo pipefail
source=$(cd "$1" && pwd) python=${2:-/usr/bin/python3}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$python" -m venv --system-site-packages "$scratch/venv"
venv_python="$scratch/venv/bin/python"
"$venv_python" -m pip install --no-build-isolation --no-index -q "$source"
cd "$scratch"
"$venv_python" - "$source" <<'PY'
import os, sys
import kinoatlas as ka
source = sys.argv[1]
assert ka.__file__.startswith(sys.prefix), ka.__file__  # the installed package, not the tree's
with open(os.path.join(source, "CMakeLists.txt")) as f:
    assert f"VERSION {ka.__version__} " in f.read(), ka.__version__
p = ka.load_problem(os.path.join(source, "problems", "four_bar_lift.yaml"))
r = ka.plan(p, seed=2)
assert r.solved and isinstance(r.stats, ka.PlannerStats), r.status
assert ka.check(p, r.trajectory).passed
for typed in ("py.typed", "_core.pyi"):
    assert os.path.isfile(os.path.join(os.path.dirname(ka.__file__), typed)), typed
print(f"installed kinoatlas {ka.__version__}: lift planned in {r.stats.nodes} nodes, check passed")
PY
"$venv_python" -m mypy --strict --no-incremental --cache-dir /dev/null "$source"/examples/*.py
