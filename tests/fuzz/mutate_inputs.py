#!/usr/bin/env python3
"""Mutation fuzzer of kinoatlas's inputs, run by ctest (test `input_fuzz`).

Mutates the shipped models and problems, a planned trajectory and the
command lines of every command, runs the program on each mutant in a scratch
directory and asserts the input contract of docs/CLI.md:

- the exit code is 0, 1 or 2 (3 is an internal error, a signal a crash),
  and no sanitizer reports (the sanitizer build);
- on exit 2 stderr is one line `kinoatlas: error: ...` naming the mutated
  file (or `command line` for an option);
- the run ends within its bound (the time limits given plus a slack);
- no output (stdout, written files) holds a non-finite number;
- a run that exits 2 leaves no file behind, and no run changes an input.

The same seed gives the same cases. Standard library only.
Usage: mutate_inputs.py --cli KINOATLAS --source DIR [--cases N] [--seed S]
       [--jobs J] [--bound SECONDS] [--keep DIR]
"""

import argparse
import concurrent.futures
import hashlib
import json
import math
import os
import random
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

# Values a hostile user puts where a number belongs (YAML spellings, JSON
# turns the ones it cannot parse into syntax errors).
HOSTILE_NUMBERS = ["0", "-1", "-0", "1e308", "-1e308", "1e400", "nan", ".nan", "inf", "-.inf",
                   "1e-300", "1e-16", "4.9e-324", "18446744073709551616", "2147483648",
                   "9223372036854775808", "1000000000", "0x10", "abc", '""', "[]", "{}", "~",
                   "true", "[1, 2]", "{a: 1}"]
HOSTILE_OPTIONS = ["0", "-1", "-5", "1e308", "1e-300", "1e-9", "nan", "inf", "-inf", "abc", "",
                   "18446744073709551616", "9223372036854775808", "1000000000", "1e6", "3,4",
                   "1-", "-", "\xff"]
NON_FINITE = re.compile(rb"(?<![A-Za-z0-9_])[-+]?(nan|inf|infinity)(?![A-Za-z0-9_])", re.IGNORECASE)
# Library code a page embeds (the 3-D page: Debian's three.js), whose own
# words "NaN" and "Infinity" are no output of ours.
EMBEDDED = [p for p in ("/usr/share/javascript/three/three.min.js",
                        "/usr/share/javascript/three/examples/js/controls/OrbitControls.js") if os.path.exists(p)]
NUMBER = re.compile(rb"(?<![\w.])-?\d+(\.\d+)?([eE][-+]?\d+)?(?![\w.])")

# Every shipped task and its model: planar and spatial, one with an
# obstacle, one whose states are given in task space (the Delta's).
TASKS = {"pendulum_swing_up": "pendulum", "four_bar_lift": "four_bar", "five_bar_throw": "five_bar",
         "five_bar_throw_obstacle": "five_bar", "three_rrr_move": "three_rrr", "delta_pick_place": "delta"}
# The tasks whose trajectory is a plan (a junction, statistics), with its
# seed; the others' is a short motion from the start state, which a slow
# build (the sanitizers) makes quickly too.
PLANNED = {"pendulum_swing_up": "1", "four_bar_lift": "2"}
PLAN_LIMIT = "0.5"
SIGNALS = [signal.SIGINT, signal.SIGTERM]


@dataclass
class Case:
    name: str
    argv: list
    files: dict                      # relative path -> bytes, written into the case directory
    mutated: list                    # the files (or "command line") an error may name
    detail: str = ""
    signal: tuple = ()               # (signal, seconds after the start) sent to the run


# ---- text mutations (YAML and JSON alike) -----------------------------------

def lines_of(text):
    return text.split(b"\n")


def mutate_text(text, rng):
    """One mutation of a text file; returns (new text, description)."""
    lines = lines_of(text)
    content = [i for i, l in enumerate(lines) if l.strip() and not l.strip().startswith(b"#")]
    kind = rng.choice(["delete", "duplicate", "number", "number", "number", "structure", "key_seq",
                       "utf8", "noise", "truncate", "document", "alias", "swap", "indent", "rename",
                       "huge_list", "deep", "many_items"])
    i = rng.choice(content) if content else 0
    if kind == "delete":
        del lines[i]
    elif kind == "duplicate":
        lines.insert(i + 1, lines[i])
    elif kind == "number":
        matches = list(NUMBER.finditer(text))
        if matches:
            m = rng.choice(matches)
            value = rng.choice(HOSTILE_NUMBERS).encode()
            return text[:m.start()] + value + text[m.end():], f"number {m.group().decode()} -> {value.decode()}"
        kind = "noise"
    elif kind == "structure":
        line = lines[i]
        if b":" in line:
            key = line.split(b":", 1)[0]
            lines[i] = key + b": " + rng.choice([b"[1, 2]", b"{a: 1}", b"[]", b"{}", b"~", b'"text"', b"[[1]]"])
    elif kind == "key_seq":
        line = lines[i]
        if b":" in line:
            indent = line[:len(line) - len(line.lstrip())]
            lines[i] = indent + b"[1, 2]:" + line.split(b":", 1)[1]
    elif kind == "utf8":
        pos = rng.randrange(len(text) + 1)
        return text[:pos] + b"\xff\xfe\xc3(" + text[pos:], f"invalid UTF-8 at {pos}"
    if kind == "noise":
        pos = rng.randrange(len(text) + 1)
        noise = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 64)))
        return text[:pos] + noise + text[pos:], f"binary noise at {pos}"
    if kind == "truncate":
        pos = rng.randrange(len(text) + 1)
        return text[:pos], f"truncated at {pos}"
    if kind == "document":
        return text + b"\n---\n" + text, "second document"
    if kind == "alias":
        line = lines[i]
        if b":" in line and len(content) > 1:
            key, value = line.split(b":", 1)
            if value.strip():
                lines[i] = key + b": &x " + value.strip()
                j = rng.choice(content)
                if j != i and b":" in lines[j]:
                    lines[j] = lines[j].split(b":", 1)[0] + b": *x"
    elif kind == "swap" and len(content) > 1:
        j = rng.choice(content)
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "indent":
        lines[i] = rng.choice([b"  ", b"\t", b" "]) + lines[i]
    elif kind == "rename":
        line = lines[i]
        if b":" in line:
            key, rest = line.split(b":", 1)
            lines[i] = key + b"x:" + rest
    elif kind == "huge_list":
        line = lines[i]
        if b":" in line:
            lines[i] = line.split(b":", 1)[0] + b": [" + b", ".join([b"1"] * 200000) + b"]"
    elif kind == "many_items":
        # A list item (an obstacle, a link, a collision pair) repeated, its
        # name made unique: large work cells and models, and beyond the bounds.
        items = [j for j in content if lines[j].lstrip().startswith(b"- ")] or [i]
        i = rng.choice(items)
        count = rng.choice([2, 300, 3000, 100001])
        lines[i:i + 1] = [re.sub(rb"name: *([A-Za-z0-9_]+)", lambda m: m.group(0) + b"_%d" % j, lines[i])
                          for j in range(count)]
        return b"\n".join(lines), f"line {i + 1} repeated {count} times"
    elif kind == "deep":
        line = lines[i]
        if b":" in line:
            depth = rng.choice([100, 10000, 100000])
            lines[i] = line.split(b":", 1)[0] + b": " + b"[" * depth + b"1" + b"]" * depth
    return b"\n".join(lines), f"{kind} at line {i + 1}"


# ---- structured JSON mutations (trajectory files) ---------------------------

def json_paths(node, path=()):
    yield path
    if isinstance(node, dict):
        for k, v in node.items():
            yield from json_paths(v, path + (k,))
    elif isinstance(node, list):
        for k, v in enumerate(node[:3] + node[-2:] if len(node) > 5 else node):
            yield from json_paths(v, path + ((k if k < 3 or len(node) <= 5 else len(node) - 5 + k),))


def mutate_json(doc, rng):
    """One mutation of a parsed trajectory or bench record; returns (new text, description)."""
    doc = json.loads(json.dumps(doc))
    paths = [p for p in json_paths(doc) if p]
    path = rng.choice(paths)
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    key = path[-1]
    special = ["samples", "junction", "time"] if "samples" in doc else ["shard", "runs", "seeds"]
    kind = rng.choice(["delete", "value", "value", "value", "raw"] + special)
    raw = None
    if kind == "delete":
        del parent[key]
    elif kind == "value":
        parent[key] = rng.choice([0, -1, 1e308, -1e308, 2 ** 64, 2 ** 31, "text", "</td><script>x()</script>",
                                  None, [], {}, [1e308] * 3, True, "\ud800", 1e-300])
    elif kind == "raw":
        raw = rng.choice(["1e400", "NaN", "-Infinity", "1e-400", "18446744073709551616"])
        parent[key] = "@@RAW@@"
    elif kind == "samples" and "samples" in doc and doc["samples"]:
        samples = doc["samples"]
        op = rng.choice(["empty", "one", "reverse", "repeat", "zero_time", "far", "dense"])
        if op == "empty":
            doc["samples"] = []
        elif op == "one":
            doc["samples"] = samples[:1]
        elif op == "reverse":
            samples.reverse()
        elif op == "repeat":
            doc["samples"] = samples + samples
        elif op == "zero_time":
            for s in samples:
                s["t"] = 0.0
        elif op == "far":
            samples[-1]["t"] = rng.choice([4e5, 1e9, 1e300])
        elif op == "dense":  # a long file: 50,000 samples over the same motion
            k = max(1, 50000 // len(samples))
            doc["samples"] = [dict(a, t=a["t"] + (b["t"] - a["t"]) * j / k)
                              for a, b in zip(samples, samples[1:]) for j in range(k)] + samples[-1:]
        kind = "samples " + op
    elif kind == "junction":
        doc["junction"] = rng.choice([{"index": "3"}, {"index": 0}, {"index": -1, "gap": 0},
                                      {"index": 10 ** 12, "gap": 0}, {"gap": 0.1}, [], "x"])
    elif kind == "time":
        doc["samples"][0]["t"] = rng.choice([-1.0, 1e308, -1e308])
    elif kind == "shard":
        doc["shard"] = rng.choice([{"index": 0, "count": 1}, {"index": 2, "count": 1}, {"index": 1, "count": 10 ** 6},
                                   {"index": 1, "count": 2}, "x"])
    elif kind == "runs":
        runs = doc["experiments"][0]["planners"][0]["runs"]
        op = rng.choice(["drop", "repeat", "reverse"])
        doc["experiments"][0]["planners"][0]["runs"] = {"drop": runs[1:], "repeat": runs + runs,
                                                        "reverse": runs[::-1]}[op]
        kind = "runs " + op
    elif kind == "seeds":
        doc["grid"]["seeds"] = rng.choice([[], [-1, 2], [1, 2 ** 64], [1, 1], list(range(10 ** 4))])
    text = json.dumps(doc, indent=1).encode()
    if raw is not None:
        text = text.replace(b'"@@RAW@@"', raw.encode())
    return text, f"{kind} at {'/'.join(map(str, path))}"


# ---- the cases ---------------------------------------------------------------

class Corpus:
    """The shipped inputs, a trajectory and bench records of each task."""

    def __init__(self, cli, source, scratch):
        self.cli = cli
        self.files = {}
        for sub in ("models", "problems"):
            for name in sorted(os.listdir(os.path.join(source, sub))):
                if not os.path.isfile(os.path.join(source, sub, name)):
                    continue  # models/mjcf: MJCF, whose parser is MuJoCo's
                with open(os.path.join(source, sub, name), "rb") as f:
                    self.files[f"{sub}/{name}"] = f.read()
        self.plans, self.starts, self.margins = {}, {}, {}
        for task, model in TASKS.items():
            problem = os.path.join(source, "problems", task + ".yaml")
            states = run_cli(cli, ["problem", problem, "--print-states"]).decode()
            q, v = (re.search(rf"^start:\n  q: \[(.*)\]\n  v: \[(.*)\]", states, re.M).group(g) for g in (1, 2))
            self.starts[task] = q.replace(" ", "")
            margin = re.search(rb"^  margin: *([0-9.e-]+)", self.files[f"problems/{task}.yaml"], re.M)
            self.margins[task] = margin.group(1).decode() if margin else "0.054"  # simulate's default
            out = os.path.join(scratch, f"{task}.json")
            if task in PLANNED:
                run_cli(cli, ["plan", problem, "--quiet", "--out", out, "--seed", PLANNED[task]])
            else:
                run_cli(cli, ["simulate", os.path.join(source, "models", model + ".yaml"), "--q", self.starts[task],
                              "--v", v.replace(" ", ""), "--margin", self.margins[task], "--duration", "0.5",
                              "--out", out])
            with open(out, "rb") as f:
                self.plans[task] = f.read()
            self.files[f"plans/{task}.json"] = self.plans[task]
            # A bench record, what bench merge reads.
            records = os.path.join(scratch, "records_" + task)
            os.makedirs(records, exist_ok=True)
            run_cli(cli, ["bench", problem, "--seeds", "1-2", "--time-limit", "0.3", "--jobs", "1", "--save", records])
            with open(os.path.join(records, "bench.json"), "rb") as f:
                self.files[f"records/{task}/bench.json"] = f.read()


def run_cli(cli, argv):
    """stdout of a run that exits 0, or 1 (a motion stopped at the margin is written too)."""
    proc = subprocess.run([cli] + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=600)
    if proc.returncode not in (0, 1):
        raise RuntimeError(f"kinoatlas {' '.join(argv)}: {proc.stderr.decode(errors='replace')}")
    return proc.stdout


def commands(corpus, task):
    """Every command run on the files of one task; outputs go to out/."""
    model = TASKS[task]
    problem = f"problems/{task}.yaml"
    plan = f"plans/{task}.json"
    return [
        ["problem", problem, "--print-states"],
        ["plan", problem, "--time-limit", PLAN_LIMIT, "--out", "out/plan.json", "--quiet"],
        ["check", problem, plan],
        ["render", problem, plan, "--out", "out/page.html", "--plot", "torques", "--samples", "2000"],
        ["render", problem, plan, "--out", "out/strip.svg", "--frames", "3", "--samples", "2000"],
        ["simulate", f"models/{model}.yaml", "--q", corpus.starts[task], "--margin", corpus.margins[task],
         "--duration", "0.2",
         "--out", "out/sim.json", "--csv", "out/sim.csv"],
        ["workspace", f"models/{model}.yaml", "--samples", "2000", "--out", "out/ws.svg"],
        ["track", problem, plan, "--out", "out/track.json"],
        ["replay", problem, plan, "--out", "out/replay.json"],
        ["bench", problem, "--seeds", "1-2", "--time-limit", "0.3", "--jobs", "1", "--out", "out/bench.json"],
        ["bench", problem, "--seeds", "1-3", "--time-limit", "0.3", "--jobs", "1", "--shard", "2/2",
         "--db", "out/bench.db", "--ompl-log", "out/bench.log"],
        ["bench", "merge", f"records/{task}", "--out", "out/merged.md", "--db", "out/merged.db"],
    ]


def uses(argv, path):
    return (path in argv or any(path.startswith(a + "/") for a in argv)
            or (path.startswith("models/") and any(a.startswith("problems/") for a in argv)))


def file_case(corpus, rng, n):
    task = rng.choice(list(TASKS))
    kind = rng.choice(["models", "problems", "plans", "records"])
    path = {"models": f"models/{TASKS[task]}.yaml", "problems": f"problems/{task}.yaml",
            "plans": f"plans/{task}.json", "records": f"records/{task}/bench.json"}[kind]
    original = corpus.files[path]
    if kind in ("plans", "records") and rng.random() < 0.7:
        text, detail = mutate_json(json.loads(original), rng)
    else:
        text, detail = mutate_text(original, rng)
    argv = rng.choice([c for c in commands(corpus, task) if uses(c, path)])
    files = dict(corpus.files)
    files[path] = text
    # A model's error may also surface in the problem that uses it (a start
    # state that no longer closes the loops).
    named = [path] + ([a for a in argv if a.startswith("problems/")] if kind == "models" else [])
    return Case(f"case{n}", argv, files, named, f"{path}: {detail}")


def option_case(corpus, rng, n):
    task = rng.choice(list(TASKS))
    argv = list(rng.choice(commands(corpus, task)))
    options = [i for i, a in enumerate(argv) if a.startswith("--") and i + 1 < len(argv)
               and not argv[i + 1].startswith("--")]
    kind = rng.choice(["value", "value", "value", "out_is_input", "out_nodir", "drop", "unknown", "extra"])
    named = ["command line"]
    if kind == "value" and options:
        i = rng.choice(options)
        if argv[i] in ("--out", "--csv", "--plot"):
            argv[i + 1] = rng.choice(["", ".", "out", "/dev/full", "out/x.json/y"])
            named.append(argv[i + 1])
        else:
            argv[i + 1] = rng.choice(HOSTILE_OPTIONS)
        detail = f"{argv[i]} {argv[i + 1]!r}"
    elif kind == "out_is_input" and "--out" in argv:
        i = argv.index("--out")
        argv[i + 1] = rng.choice([a for a in argv if a.startswith(("models/", "problems/", "plans/"))] +
                                 [a + "/bench.json" for a in argv if a.startswith("records/")])
        detail = f"--out {argv[i + 1]}"
    elif kind == "out_nodir" and "--out" in argv:
        i = argv.index("--out")
        argv[i + 1] = "nodir/" + os.path.basename(argv[i + 1])
        named.append(argv[i + 1])
        detail = "--out into a missing directory"
    elif kind == "drop":
        i = rng.randrange(1, len(argv))
        detail = f"dropped {argv[i]!r}"
        del argv[i]
    elif kind == "unknown":
        argv.insert(rng.randrange(1, len(argv) + 1), "--bogus")
        detail = "unknown option"
    else:
        extra = rng.choice([["--seed", rng.choice(HOSTILE_OPTIONS)], ["--time-limit", rng.choice(HOSTILE_OPTIONS)],
                            ["--step", rng.choice(HOSTILE_OPTIONS)], ["--samples", rng.choice(HOSTILE_OPTIONS)],
                            ["--frames", rng.choice(HOSTILE_OPTIONS)], ["--jobs", rng.choice(HOSTILE_OPTIONS)],
                            ["--junction-tolerance", rng.choice(HOSTILE_OPTIONS)],
                            ["--sensor-noise", rng.choice(HOSTILE_OPTIONS)],
                            ["--mass-error", rng.choice(HOSTILE_OPTIONS)]])
        argv += extra
        detail = " ".join(map(repr, extra))
    if argv[0] == "bench" and kind in ("drop", "unknown"):
        # bench takes any number of problem files: an option's value left
        # without its option is read as one, and the error names it.
        named += [a for a in argv[1:] if not a.startswith("--")]
    return Case(f"case{n}", argv, dict(corpus.files), named, detail)


def signal_case(corpus, rng, n):
    """A command on unmutated files, interrupted at a random moment: it dies
    by the signal or finishes, and leaves either the file that was there
    before or a whole new one, never a part or a temporary."""
    task = rng.choice(list(TASKS))
    argv = list(rng.choice([c for c in commands(corpus, task) if "--out" in c]))
    if argv[0] == "plan":
        argv[argv.index("--time-limit") + 1] = "3"
    elif argv[0] == "simulate":
        argv[argv.index("--duration") + 1] = "20"
    files = dict(corpus.files)
    for out in outputs(argv):
        if out.endswith(".json"):
            files[out] = OLD_OUTPUT
    sig = rng.choice(SIGNALS)
    delay = round(math.exp(rng.uniform(math.log(0.002), math.log(1.0))), 4)  # as likely early as late
    return Case(f"case{n}", argv, files, ["command line"], f"{signal.Signals(sig).name} after {delay} s",
                (sig, delay))


OLD_OUTPUT = b"{\"old\": true}\n"
OUTPUT_OPTIONS = ("--out", "--csv", "--db", "--ompl-log")


def outputs(argv):
    named = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a in OUTPUT_OPTIONS]
    # render --plot KIND writes KIND.svg beside the page
    return named + [os.path.join(os.path.dirname(argv[argv.index("--out") + 1]), argv[i + 1] + ".svg")
                    for i, a in enumerate(argv[:-1]) if a == "--plot" and "=" not in argv[i + 1]]


def whole(path):
    """Whether an output file is complete (as its writer ends it)."""
    with open(path, "rb") as f:
        data = f.read()
    if path.endswith(".json"):
        try:
            json.loads(data)
            return True
        except ValueError:
            return False
    if path.endswith((".html", ".svg")):
        return data.rstrip().endswith((b"</html>", b"</svg>"))
    if path.endswith(".db"):
        try:
            with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
                return db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        except sqlite3.Error:
            return False
    return data.endswith(b"\n") or not data


# ---- running and judging -----------------------------------------------------

def digest(root):
    out = {}
    for base, _, names in os.walk(root):
        for name in names:
            p = os.path.join(base, name)
            with open(p, "rb") as f:
                out[os.path.relpath(p, root)] = hashlib.sha256(f.read()).hexdigest()
    return out


def run_case(cli, case, scratch, bound, keep):
    root = os.path.join(scratch, case.name)
    os.makedirs(os.path.join(root, "out"))
    for rel, data in case.files.items():
        os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
        with open(os.path.join(root, rel), "wb") as f:
            f.write(data)
    inputs_before = {k: v for k, v in digest(root).items() if not k.startswith("out/")}
    began = time.monotonic()
    proc = subprocess.Popen([cli] + case.argv, cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        if case.signal:
            try:
                proc.wait(timeout=case.signal[1])
            except subprocess.TimeoutExpired:
                proc.send_signal(case.signal[0])
        stdout, stderr = proc.communicate(timeout=bound)
        rc = proc.returncode
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        rc, stdout, stderr = "timeout", b"", b""
    elapsed = time.monotonic() - began
    problems = judge(case, rc, stdout, stderr, root, inputs_before)
    if problems and keep:
        shutil.copytree(root, os.path.join(keep, case.name), dirs_exist_ok=True)
    shutil.rmtree(root, ignore_errors=True)
    return rc, elapsed, problems, stderr


def without_embedded(data):
    for path in EMBEDDED:
        with open(path, "rb") as f:
            data = data.replace(f.read(), b"")
    return data


def judge(case, rc, stdout, stderr, root, inputs_before):
    problems = []
    if rc not in (0, 1, 2) and not (case.signal and rc == -case.signal[0]):
        problems.append(f"exit {rc}")
    if case.signal:
        named = set(outputs(case.argv))
        for base, _, names in os.walk(os.path.join(root, "out")):
            for name in names:
                rel = os.path.relpath(os.path.join(base, name), root)
                if rel not in named:
                    problems.append(f"left {rel} behind")
                elif not whole(os.path.join(root, rel)):
                    problems.append(f"{rel} is not whole")
    if b"Sanitizer" in stderr or b"runtime error:" in stderr:  # the sanitizer build's findings
        problems.append("sanitizer report: " + stderr.decode(errors="replace")[:600])
    if rc == 2:
        lines = stderr.decode(errors="replace").rstrip("\n").split("\n")
        if len(lines) != 1 or not lines[0].startswith("kinoatlas: error: "):
            problems.append(f"exit 2 without a one-line error: {stderr[:300]!r}")
        elif not any(lines[0].startswith(f"kinoatlas: error: {name}") for name in case.mutated):
            problems.append(f"error does not name {' or '.join(case.mutated)}: {lines[0][:300]}")
    if NON_FINITE.search(stdout):
        problems.append(f"non-finite number on stdout: {stdout[:200]!r}")
    left = []
    for base, _, names in os.walk(os.path.join(root, "out")):
        for name in names:
            p = os.path.join(base, name)
            left.append(os.path.relpath(p, root))
            with open(p, "rb") as f:
                if NON_FINITE.search(without_embedded(f.read())):
                    problems.append(f"non-finite number in {os.path.relpath(p, root)}")
    if rc in (2, 3) and left:
        problems.append(f"exit {rc} left {left}")
    after = {k: v for k, v in digest(root).items() if not k.startswith("out/")}
    changed = [k for k in inputs_before if after.get(k) != inputs_before[k]]
    if changed:
        problems.append(f"inputs changed: {changed}")
    stray = sorted(set(after) - set(inputs_before))
    if rc in (2, 3) and stray:
        problems.append(f"exit {rc} left {stray}")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cli", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--cases", type=int, default=300)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--bound", type=float, default=30.0, help="seconds a case may take")
    parser.add_argument("--keep", help="copy the directories of failing cases here")
    args = parser.parse_args()

    scratch = tempfile.mkdtemp(prefix="kinoatlas-fuzz-")
    try:
        corpus = Corpus(os.path.abspath(args.cli), args.source, scratch)
        rng = random.Random(args.seed)
        cases = []
        for n in range(args.cases):
            r = rng.random()
            cases.append(signal_case(corpus, rng, n) if r < 0.1 else option_case(corpus, rng, n) if r < 0.3
                         else file_case(corpus, rng, n))
        counts, failures, slowest = {}, [], (0.0, "")
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futures = {pool.submit(run_case, corpus.cli, c, scratch, args.bound, args.keep): c for c in cases}
            for future in concurrent.futures.as_completed(futures):
                case = futures[future]
                rc, elapsed, problems, stderr = future.result()
                counts[rc] = counts.get(rc, 0) + 1
                slowest = max(slowest, (elapsed, case.name))
                if problems:
                    failures.append((case, problems, stderr))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

    summary = ", ".join(f"exit {k}: {counts[k]}" for k in sorted(counts, key=str))
    print(f"{args.cases} cases (seed {args.seed}): {summary}; slowest {slowest[0]:.1f} s ({slowest[1]})")
    for case, problems, stderr in sorted(failures, key=lambda f: int(f[0].name[4:])):
        print(f"FAIL {case.name}: kinoatlas {' '.join(case.argv)[:200]}\n  mutation: {case.detail[:200]}")
        for p in problems:
            print(f"  {p[:400]}")
        if stderr:
            print(f"  stderr: {stderr.decode(errors='replace').strip()[:300]}")
    print(f"{len(failures)} of {args.cases} cases broke the contract")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
