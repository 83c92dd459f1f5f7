#!/usr/bin/env python3
"""The throughput of nomoto.study on a Dask LocalCluster of 1 and of 2 worker
processes (numbers for notes; tests never depend on them), and what one task
costs: the wall time and the memory of a one-hour run in a worker.

    PYTHONPATH=build/python build/venv/bin/python bench/study_bench.py [RUNS]

RUNS (default 48): 3 laws x 2 seas x RUNS/6 seeds, one hour each, in the
README's seaway with wind and compass noise.
"""
import os
import resource
import sys
import time

import nomoto
from dask.distributed import Client, LocalCluster



def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 48
    here = os.path.dirname(os.path.abspath(__file__))
    ship = nomoto.load_ship(os.path.join(here, "..", "ships", "nomoto_freighter.toml"),
                            wind={"steady_deg": 1, "gust_rms_deg": 1, "gust_tau_s": 30},
                            sensor_noise={"heading_deg": 0.05})
    laws = {"plain": {"law": "deadband", "band": 1, "gain": 1},
            "lowpass": {"law": "deadband", "band": 1, "gain": 1, "lowpass": 10},
            "pid": {"law": "pid", "kp": 1.5, "ki": 0.002, "kd": 30}}
    seas = {"moderate": "rms_deg=5,omega=0.6,zeta=0.1", "short": "rms_deg=3,omega=0.9,zeta=0.15"}
    seeds = range(1, max(1, runs // 6) + 1)
    n = len(laws) * len(seas) * len(seeds)

    # one task here, in this process: its wall time and the memory it adds
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    nomoto.study(ship, {"pid": laws["pid"]}, seas={"moderate": seas["moderate"]}, seeds=[1], duration=3600)
    one = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f"one task (a 1 h PID run in waves, wind and noise): {one:.3f} s, peak memory {after / 1024:.0f} MB "
          f"(+{(after - before) / 1024:.1f} MB for the run)")

    t0 = time.perf_counter()
    nomoto.study(ship, laws, seas=seas, seeds=seeds, duration=3600)
    local = time.perf_counter() - t0
    print(f"client=None (here, one after the other): {n} runs in {local:.2f} s, {n / local:.1f} runs/s")
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                          host="127.0.0.1") as cluster, Client(cluster) as client:
            nomoto.study(ship, {"pid": laws["pid"]}, seas={"moderate": seas["moderate"]}, seeds=[1], duration=120,
                         client=client)  # (the workers import nomoto first)
            t0 = time.perf_counter()
            df = nomoto.study(ship, laws, seas=seas, seeds=seeds, duration=3600, client=client)
            wall = time.perf_counter() - t0
            rss = client.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
            print(f"LocalCluster, {workers} worker process{'es' if workers > 1 else ''}: {len(df)} runs in {wall:.2f} s, "
                  f"{len(df) / wall:.1f} runs/s; worker peak memory {max(rss.values()) / 1024:.0f} MB")


if __name__ == "__main__":  # (the workers are spawned processes: they import this file)
    main()
