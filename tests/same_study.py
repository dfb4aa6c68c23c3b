#!/usr/bin/env python3
"""Whether two studies hold the same results, wall-clock fields aside.

  same_study.py DIR_A DIR_B               two perch_track study directories: summary.json,
                                          every run_NNN.json and run_NNN.csv
  same_study.py --sweep DIR_A DIR_B TABLE two perch_sweep directories: summary.json and TABLE
                                          (study.csv or levels.csv)
  same_study.py --summary FILE_A FILE_B   two summary.json files

The wall-clock fields are solve_ms, seconds and solve_seconds_total in the JSON, and the
solve_* columns of the CSV files. Prints each difference; exit status 1 if there is one.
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


def read_json(path):
    with open(path) as f:
        return clean(json.load(f))


def read_csv(path):
    with open(path) as f:
        return [{k: v for k, v in row.items() if not k.startswith("solve_")}
                for row in csv.DictReader(f)]


def compare_summaries(a, b, problems, name="summary.json"):
    sa, sb = read_json(a), read_json(b)
    for k in sorted(set(sa) | set(sb)):
        if sa.get(k) != sb.get(k):
            problems.append(f"{name}: {k}: {str(sa.get(k))[:120]} | {str(sb.get(k))[:120]}")


def compare_tracking(a, b, problems):
    compare_summaries(os.path.join(a, "summary.json"), os.path.join(b, "summary.json"), problems)
    runs_a = sorted(os.path.basename(p) for p in glob.glob(os.path.join(a, "run_*")))
    runs_b = sorted(os.path.basename(p) for p in glob.glob(os.path.join(b, "run_*")))
    if runs_a != runs_b:
        problems.append(f"run files differ: {len(runs_a)} against {len(runs_b)}")
    for name in sorted(set(runs_a) & set(runs_b)):
        pa, pb = os.path.join(a, name), os.path.join(b, name)
        read = read_json if name.endswith(".json") else read_csv
        if read(pa) != read(pb):
            problems.append(f"{name} differs")


def main(argv):
    problems = []
    if argv[0] == "--summary":
        compare_summaries(argv[1], argv[2], problems)
    elif argv[0] == "--sweep":
        a, b, table = argv[1:4]
        compare_summaries(os.path.join(a, "summary.json"), os.path.join(b, "summary.json"),
                          problems)
        if read_csv(os.path.join(a, table)) != read_csv(os.path.join(b, table)):
            problems.append(f"{table} differs")
    else:
        compare_tracking(argv[0], argv[1], problems)
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
