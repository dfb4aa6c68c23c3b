#!/usr/bin/env python3
"""Whether two perch_track study directories hold the same study, wall-clock fields aside.

  same_study.py DIR_A DIR_B

Compares summary.json (without solve_ms, seconds), the same set of run_NNN.json (without
solve_ms) and run_NNN.csv (without the solve_ms column). Prints each difference; exit 1 if any.
"""
import csv
import glob
import json
import os
import sys

WALL_CLOCK = {"solve_ms", "seconds", "solve_seconds_total"}


def clean(x):
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items() if k not in WALL_CLOCK}
    if isinstance(x, list):
        return [clean(v) for v in x]
    return x


def read_csv(path):
    with open(path) as f:
        return [{k: v for k, v in row.items() if k != "solve_ms"} for row in csv.DictReader(f)]


def main(a, b):
    problems = []
    sa, sb = (clean(json.load(open(os.path.join(d, "summary.json")))) for d in (a, b))
    for k in sorted(set(sa) | set(sb)):
        if sa.get(k) != sb.get(k):
            problems.append(f"summary.json: {k}: {str(sa.get(k))[:120]} | {str(sb.get(k))[:120]}")
    runs_a = sorted(os.path.basename(p) for p in glob.glob(os.path.join(a, "run_*")))
    runs_b = sorted(os.path.basename(p) for p in glob.glob(os.path.join(b, "run_*")))
    if runs_a != runs_b:
        problems.append(f"run files differ: {len(runs_a)} against {len(runs_b)}")
    for name in set(runs_a) & set(runs_b):
        pa, pb = os.path.join(a, name), os.path.join(b, name)
        if name.endswith(".json"):
            same = clean(json.load(open(pa))) == clean(json.load(open(pb)))
        else:
            same = read_csv(pa) == read_csv(pb)
        if not same:
            problems.append(f"{name} differs")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
