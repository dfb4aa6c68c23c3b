#!/usr/bin/env python3
"""A sharded gusty Monte Carlo on Dask: client.map over the shards, then the merge.

    PYTHONPATH=build/python python3 examples/python/dask_monte_carlo.py \\
        --reference out/generate/reference.csv --runs 400 --shards 8 --out out/dask

Without --scheduler a LocalCluster of --workers processes is started here; with
--scheduler tcp://HOST:8786 the shards go to an existing cluster (every worker needs the
perchland module and the reference file at the same path). The merged directory equals the
one `perch_track --runs=RUNS` writes, wall-clock fields aside.
"""
import argparse
import os

from dask.distributed import Client, LocalCluster

import perchland


def run_shard(index, shards, runs, seed, reference, out):
    """One shard, in a worker process: writes out/shard_<index> and returns that path."""
    aircraft = perchland.load_aircraft()
    scenario = perchland.load_scenario()
    shard_dir = os.path.join(out, f"shard_{index}")
    perchland.monte_carlo(aircraft, scenario, reference, runs=runs, seed=seed, threads=1,
                          shard=(index, shards), out_dir=shard_dir)
    return shard_dir


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", required=True, help="reference.csv of perch_generate")
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--shards", type=int, default=4)
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster processes")
    parser.add_argument("--scheduler", default=None, help="address of an existing scheduler")
    parser.add_argument("--out", default="out/dask")
    args = parser.parse_args()
    reference = os.path.abspath(args.reference)
    out = os.path.abspath(args.out)

    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    with client:
        futures = client.map(run_shard, range(args.shards), shards=args.shards, runs=args.runs,
                             seed=args.seed, reference=reference, out=out, pure=False)
        shard_dirs = client.gather(futures)
    summary = perchland.merge_shards(shard_dirs, os.path.join(out, "merged"))
    print(f"{summary['met_requirements']} of {summary['runs']} runs met the requirements; "
          f"wrote {os.path.join(out, 'merged')}")


if __name__ == "__main__":
    main()
