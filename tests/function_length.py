#!/usr/bin/python3
"""Fails when a C++ function of the project is longer than 70 lines.

A function is found where a line ends with `) {` (after an optional const,
noexcept, override or trailing return type) outside a control statement,
and ends at the brace that closes it; lambdas count towards the function
that holds them. Usage: function_length.py SOURCE_DIR
"""

import glob
import os
import re
import sys

LIMIT = 70
PATTERNS = ("src/**/*.cpp", "src/**/*.hpp", "include/**/*.hpp", "apps/*.cpp", "python/*.cpp", "bench/*.cpp",
            "tests/**/*.cpp")
HEAD = re.compile(r"\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(->\s*[\w:<>]+)?\s*\{\s*$")
CONTROL = re.compile(r"\s*(if|for|while|switch|else|do|catch)\b")


def long_functions(path):
    depth, start = 0, None
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for i, line in enumerate(lines):
        code = re.sub(r'"(\\.|[^"\\])*"', '""', re.sub(r"//.*", "", line))
        opens, closes = code.count("{"), code.count("}")
        if start is None and opens > closes and HEAD.search(code) and not CONTROL.match(code):
            start, base = i, depth
        depth += opens - closes
        if start is not None and depth <= base:
            if i - start + 1 > LIMIT:
                yield start + 1, i - start + 1, lines[start].strip()
            start = None


def main():
    root = sys.argv[1]
    found = 0
    for pattern in PATTERNS:
        for path in sorted(glob.glob(os.path.join(root, pattern), recursive=True)):
            for line, length, head in long_functions(path):
                print(f"{os.path.relpath(path, root)}:{line}: {length} lines (at most {LIMIT}): {head}")
                found += 1
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
