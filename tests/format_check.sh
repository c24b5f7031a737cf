#!/usr/bin/env bash
# Every C++ file of the project in the style of .clang-format (Debian's
# clang-format): prints the first differences and fails when a file differs.
set -euo pipefail
cd "$1"
mapfile -t files < <(find apps bench examples include python src tests -name '*.cpp' -o -name '*.hpp' | sort)
(( ${#files[@]} > 100 )) || { echo "format_check: only ${#files[@]} C++ files found in $1" >&2; exit 1; }
clang-format --dry-run --Werror "${files[@]}"
