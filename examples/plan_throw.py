#!/usr/bin/env python3
"""Plan the paper's five-bar throw from Python, check it and draw it.

    PYTHONPATH=build/python /usr/bin/python3 examples/plan_throw.py --seed 3 --out-dir out
"""
import argparse
import os
import sys

import numpy as np

import kinoatlas as ka


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="problems/five_bar_throw.yaml")
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=120.0)
    parser.add_argument("--out-dir", default=".")
    args = parser.parse_args()

    problem = ka.load_problem(args.problem)
    result = ka.plan(problem, seed=args.seed, time_limit=args.time_limit)
    if not result.solved:
        print(f"not solved ({result.status}): {result.message}")
        return 1
    t = result.trajectory
    print(f"solved in {result.stats.planning_time_s:.2f} s: {result.stats.nodes} nodes, "
          f"a {t.duration:.2f} s motion in {len(t)} samples")
    print(f"peak |u| = {np.abs(t.u).max(axis=0)} N m, peak |v| = {np.abs(t.v).max():.1f} rad/s, "
          f"least |det(Phi_r)| = {np.min(1 / np.abs(t.b)):.3f}")
    report = ka.check(problem, t)
    print(report.text, end="")
    os.makedirs(args.out_dir, exist_ok=True)
    result.save(os.path.join(args.out_dir, "throw.json"))
    ka.render(problem, t, os.path.join(args.out_dir, "throw.html"))
    print(f"plan and page in {args.out_dir}/throw.json, throw.html")
    return 0 if report.passed else 1


if __name__ == "__main__":
    sys.exit(main())
