"""The merged shards against the single process (tests/shard_test.sh):
the same runs (all but the clocks), the same plans, the same table but for
its time columns, and a database with every run. Standard library only."""
import json
import pathlib
import sqlite3
import sys

work = pathlib.Path(sys.argv[1])
CLOCKS = {"planning_time_s", "cpu_time_s", "nearest_time_s", "heap_bytes", "growth", "gap_closing_time_s"}


def without_clocks(run):
    run = {k: v for k, v in run.items() if k not in CLOCKS}
    run["stats"] = {k: v for k, v in run["stats"].items() if k not in CLOCKS}
    return run


def runs(record):
    return [(e["problem"], p["planner"], without_clocks(r))
            for e in record["experiments"] for p in e["planners"] for r in p["runs"]]


def table_without_clocks(path):
    """The tables' rows with the time, cpu and closing columns blanked."""
    rows = []
    for line in path.read_text().splitlines():
        cells = line.split("|")
        if len(cells) > 12 and cells[1].strip().isdigit():
            cells[4] = cells[5] = cells[11] = ""
            rows.append("|".join(cells))
        elif line.startswith("### "):
            rows.append(line)
    return rows


single = json.loads((work / "single" / "bench.json").read_text())
merged = json.loads((work / "merged.json").read_text())
assert merged["grid"] == single["grid"], (merged["grid"], single["grid"])
assert runs(merged) == runs(single), "the merged runs differ from the single process's"
solved = sum(r["solved"] for _, _, r in runs(single))
assert len(runs(single)) == 6 and solved >= 3, runs(single)

plans = sorted((work / "single").glob("*_seed*.json"))
assert len(plans) == solved, plans
for plan in plans:
    shard = [work / d / plan.name for d in ("shard1", "shard2") if (work / d / plan.name).exists()]
    assert len(shard) == 1, plan.name
    a, b = json.loads(plan.read_text()), json.loads(shard[0].read_text())
    assert a["samples"] == b["samples"], plan.name + ": the shard's plan differs"

assert table_without_clocks(work / "merged.md") == table_without_clocks(work / "single.md"), "tables differ"

db = sqlite3.connect(work / "all.db")
rows = db.execute("SELECT experiments.name, plannerConfigs.name, runs.seed, solved FROM runs "
                  "JOIN experiments ON experiments.id = experimentid "
                  "JOIN plannerConfigs ON plannerConfigs.id = plannerid ORDER BY runs.id").fetchall()
expected = [(pathlib.Path(p).stem, k, r["seed"], int(r["solved"])) for p, k, r in runs(single)]
assert rows == expected, (rows, expected)
print(f"shards merged: {len(rows)} runs, {solved} solved, {len(plans)} plans identical to one process")
