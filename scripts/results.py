#!/usr/bin/python3
"""Regenerates the tables of docs/RESULTS.md from the records in docs/results/.

A generated block in the Markdown is

    <!-- results: KIND NAME... -->
    ...
    <!-- end results -->

where NAME is a record docs/results/NAME.json and KIND says how it is shown:

  summary   `kinoatlas bench summary` of the bench records: a row per problem
            and effort limit, the planners side by side, commands and builds
  growth    the same with `--growth`: how the time per iteration and the heap
            grow with the trees
  kernels   a Google Benchmark record (bench_kernels --benchmark_out):
            median real time per kernel, with the build and the machine
  dimension a Google Benchmark record of the BM_Dimension kernels, then bench
            records: a row per task (the kernels' label), its kernels beside
            the median nodes, charts, time and heap per node of its plans

Everything between the markers is replaced. With --check nothing is written:
the exit status is 1, and the first difference printed, when the document
is not what its records give (a test runs this).

Usage: results.py [--check] [--kinoatlas build/kinoatlas] [--doc docs/RESULTS.md]
"""

import argparse
import difflib
import json
import os
import re
import subprocess
import sys
import tempfile

BLOCK = re.compile(r"(<!-- results: (\w+)((?: [\w.]+)+) -->\n)(.*?)(<!-- end results -->)", re.DOTALL)
UNITS = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}  # to microseconds


def bench_summary(kinoatlas, paths, growth):
    command = [kinoatlas, "bench", "summary", *paths] + (["--growth"] if growth else [])
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        sys.exit(f"results.py: {' '.join(command)} failed: {done.stderr.strip()}")
    return done.stdout


def time_text(microseconds):
    if microseconds >= 1e5:
        return f"{microseconds / 1e3:.0f} ms"
    if microseconds >= 1e3:
        return f"{microseconds / 1e3:.3g} ms"
    return f"{microseconds:.3g} us"


def kernel_table(path):
    """Median real time per benchmark of a Google Benchmark JSON record."""
    with open(path, encoding="utf-8") as f:
        record = json.load(f)
    rows = []
    for b in record["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        name = b.get("run_name", b["name"])
        label = b.get("label", "").replace("|", "/")
        rows.append(f"| `{name}` | {label} | {time_text(b['real_time'] * UNITS[b['time_unit']])} |")
    context = record["context"]
    build = context.get("kinoatlas_build", "build not recorded")
    lines = ["| kernel | label | median time |", "|---|---|---:|", *rows, ""]
    lines.append(f"Build: {build} on {context['host_name']} ({context['num_cpus']} cores). "
                 f"Started {context['date']}.")
    return "\n".join(lines) + "\n"


DIMENSION_KERNELS = ("ForwardDynamics", "ChartStep", "AmbientStep", "Chart")


def median(values):
    values = sorted(values)
    n = len(values)
    return (values[n // 2] + values[(n - 1) // 2]) / 2 if n else float("nan")


def dimension_table(kernel_path, bench_paths):
    """The BM_Dimension kernels per task beside its plans' per-node figures."""
    with open(kernel_path, encoding="utf-8") as f:
        record = json.load(f)
    tasks = {}  # label -> {"dim_X", "loop_equations", kernel -> microseconds}
    for b in record["benchmarks"]:
        if b.get("aggregate_name", "median") != "median" or not b["run_name"].startswith("BM_Dimension"):
            continue
        kernel = b["run_name"].split("/")[0][len("BM_Dimension"):]
        row = tasks.setdefault(b["label"], {"dim_X": b["dim_X"], "loop_equations": b["loop_equations"]})
        row[kernel] = b["real_time"] * UNITS[b["time_unit"]]
    runs = {}  # problem name -> solved runs' stats
    for path in bench_paths:
        with open(path, encoding="utf-8") as f:
            for experiment in json.load(f)["experiments"]:
                name = os.path.splitext(os.path.basename(experiment["problem"]))[0]
                for planner in experiment["planners"]:
                    if planner["planner"] == "atlas-rrt":
                        runs[name] = [r["stats"] for r in planner["runs"] if r["solved"]]
    lines = ["| task | dim X | loop equations | forward dynamics | chart step | ambient step | new chart | "
             "nodes | charts | time per node | heap per node |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for label, row in tasks.items():
        stats = runs.get(label, [])
        per_node = [s["planning_time_s"] * 1e6 / s["nodes"] for s in stats]
        heap = [s["heap_bytes"] / s["nodes"] / 1024 for s in stats]
        cells = [time_text(row[k]) for k in DIMENSION_KERNELS]
        plans = [f"{median([s['nodes'] for s in stats]):.0f}", f"{median([s['charts'] for s in stats]):.0f}",
                 time_text(median(per_node)), f"{median(heap):.2g} kB"] if stats else ["-"] * 4
        lines.append(f"| {label} | {row['dim_X']:.0f} | {row['loop_equations']:.0f} | " + " | ".join(cells + plans) + " |")
    context = record["context"]
    lines += ["", f"Kernels: {context.get('kinoatlas_build', 'build not recorded')} on {context['host_name']}. "
              f"Started {context['date']}. Plans: the records {', '.join(os.path.basename(p) for p in bench_paths)}."]
    return "\n".join(lines) + "\n"


def regenerate(text, kinoatlas, records):
    def block(match):
        kind, names = match.group(2), match.group(3).split()
        paths = [os.path.join(records, name + ".json") for name in names]
        for path in paths:
            if not os.path.isfile(path):
                sys.exit(f"results.py: {path}: no such record (named in a '{kind}' block)")
        if kind in ("summary", "growth"):
            body = bench_summary(kinoatlas, paths, kind == "growth")
        elif kind == "kernels":
            body = "".join(kernel_table(p) for p in paths)
        elif kind == "dimension":
            body = dimension_table(paths[0], paths[1:])
        else:
            sys.exit(f"results.py: unknown kind of block '{kind}'")
        return match.group(1) + "\n" + body + "\n" + match.group(5)

    return BLOCK.sub(block, text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 when the document differs")
    parser.add_argument("--kinoatlas", default="build/kinoatlas", help="the command-line tool")
    parser.add_argument("--doc", default="docs/RESULTS.md")
    parser.add_argument("--records", default=None, help="the records' folder (default: results/ beside the doc)")
    args = parser.parse_args()
    records = args.records or os.path.join(os.path.dirname(args.doc), "results")
    with open(args.doc, encoding="utf-8") as f:
        text = f.read()
    fresh = regenerate(text, args.kinoatlas, records)
    if args.check:
        if fresh != text:
            diff = difflib.unified_diff(text.splitlines(), fresh.splitlines(), args.doc, "regenerated", lineterm="")
            print("\n".join(list(diff)[:40]))
            return 1
        return 0
    if fresh != text:  # atomically: a reader never sees half a document
        handle, temporary = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(args.doc)), suffix=".tmp")
        with os.fdopen(handle, "w", encoding="utf-8") as f:
            f.write(fresh)
        os.chmod(temporary, os.stat(args.doc).st_mode)
        os.replace(temporary, args.doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
