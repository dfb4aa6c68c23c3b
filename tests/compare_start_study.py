#!/usr/bin/env python3
"""Whether a start study is at least as good as a reference, start by start.

  compare_start_study.py STUDY_CSV REFERENCE_CSV

STUDY_CSV is perch_sweep --study=start's study.csv; REFERENCE_CSV has the columns x0, z0,
status, objective (tests/reference/start_study.csv: the 121-start grid of docs/method.md,
"Start study", as measured when issue 12 closed: no start above that issue's baseline).
Every start the reference lands (status converged or feasible) must land here with an
objective no higher than the reference's (to 1e-6 relative: the same landing reached by
another rounding). Prints each start that is worse and the counts; exit status 1 if one is.
"""
import csv
import sys

LANDED = {"converged", "feasible"}


def read(path):
    with open(path) as f:
        return {(float(r["x0"]), float(r["z0"])): r for r in csv.DictReader(f)}


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    study, reference = read(sys.argv[1]), read(sys.argv[2])
    worse = lower = same = 0
    for key, ref in sorted(reference.items()):
        if ref["status"] not in LANDED:
            continue
        got = study.get(key)
        if got is None or got["status"] not in LANDED:
            print("start %s: landed in the reference (J = %s), %s here" %
                  (key, ref["objective"], "missing" if got is None else got["status"]))
            worse += 1
            continue
        j, j_ref = float(got["objective"]), float(ref["objective"])
        if j > j_ref * (1 + 1e-6):
            print("start %s: J = %.6f, above the reference's %.6f (+%.3f %%)" %
                  (key, j, j_ref, 100 * (j / j_ref - 1)))
            worse += 1
        elif j < j_ref * (1 - 1e-6):
            lower += 1
        else:
            same += 1
    landed = sum(r["status"] in LANDED for r in study.values())
    print("%d starts landed (reference %d): %d as the reference, %d lower, %d higher" %
          (landed, sum(r["status"] in LANDED for r in reference.values()), same, lower, worse))
    return 1 if worse else 0


if __name__ == "__main__":
    sys.exit(main())
