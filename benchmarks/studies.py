"""Study executor benchmark (not part of the tests): the same sweep (32 designs, each stopped at
its steady state, the studies' default) run serially and on a local process pool (designs in
batches, `executor.batch_size`), pair by pair in one process; prints both times and the speedup.

    python benchmarks/studies.py [--designs 32] [--workers 2] [--duration 3] [--full-window] [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

from rockdrill.studies import PoolExecutor, SerialExecutor, latin_hypercube, sweep
from rockdrill.studies.executor import batch_size


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--designs", type=int, default=32)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--full-window", action="store_true", help="run every design for the whole duration")
    ap.add_argument("--batch", type=int, default=None, help="designs per pool task (default: executor.batch_size; 1: unbatched)")
    ap.add_argument("--repeat", type=int, default=3, help="serial/pool pairs; medians are reported")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    designs = latin_hypercube(["S_R=26:31", "P_H=6:8"], a.designs, seed=1)
    options = {"duration": a.duration, "stop_at_steady": not a.full_window}
    serial_t, pool_t, ratios, same = [], [], [], True
    for _ in range(a.repeat):  # pairs, so that a drift of the machine's speed cancels in the ratio
        t0 = time.perf_counter()
        serial = sweep(designs, "reference", options, SerialExecutor(), progress=False)
        serial_t.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        with PoolExecutor(a.workers, a.batch) as pool:  # start-up of the pool included
            pooled = sweep(designs, "reference", options, pool, progress=False)
        pool_t.append(time.perf_counter() - t0)
        ratios.append(serial_t[-1] / pool_t[-1])
        same &= serial.table.drop(columns="wall_time_s").equals(pooled.table.drop(columns="wall_time_s"))
    report = {"designs": a.designs, "workers": a.workers, "repeat": a.repeat, "stop_at_steady": not a.full_window,
              "batch_size": a.batch or batch_size(designs, a.workers), "serial_median_s": statistics.median(serial_t),
              "pool_median_s": statistics.median(pool_t), "speedup_median": statistics.median(ratios),
              "speedup_min": min(ratios), "speedup_max": max(ratios), "identical_rows": same}
    if a.json:
        print(json.dumps(report))
    else:
        stop = "each stopped at its steady state" if not a.full_window else "full window"
        print(f"{a.designs} designs of {a.duration:g} s ({stop}), batches of {report['batch_size']}, {a.repeat} pairs: serial median {report['serial_median_s']:.2f} s, "
              f"pool of {a.workers} (start-up included) median {report['pool_median_s']:.2f} s: speedup median "
              f"{report['speedup_median']:.2f}x (min {min(ratios):.2f}, max {max(ratios):.2f}); rows identical: {same}")


if __name__ == "__main__":
    main()
