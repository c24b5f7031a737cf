#!/usr/bin/env python3
"""Writes a long trajectory file for the fuzzers: the samples of a seed file
repeated end to end, each copy later than the last, until there are N.
Usage: long_trajectory.py SEED OUT N"""
import json
import sys

seed, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
with open(seed) as f:
    doc = json.load(f)
samples = doc["samples"]
span = samples[-1]["t"] - samples[0]["t"] + 0.01
doc["samples"] = [dict(samples[i % len(samples)], t=samples[i % len(samples)]["t"] + span * (i // len(samples)))
                  for i in range(n)]
doc.pop("junction", None)
with open(out, "w") as f:
    json.dump(doc, f)
