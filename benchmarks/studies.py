"""Study executor benchmark (not part of the tests): the same sweep (32 designs, each stopped at
its steady state and started from the converged cycle of the nearest design already run, the
studies' default; `--cold` from rest) run serially and on a local process pool (designs in
batches of decreasing size, `executor.batch_sizes`), and with `--baseline-batch N` also on a pool
of fixed batches of N (the earlier scheduling), round by round in one process; prints the times,
the speedups (median, min, max) and where the pool loses: the share of the time its workers
spend in the core (the rest: start-up, hand-overs, the last designs' imbalance, and each design's
Python work, which serial has too: its own share is printed) and how much longer each design's
core run takes beside another than alone (the machine: shared caches, other users' load).
Speedup = serial time x workers x share in the core / serial core time / side-by-side slowdown.
Also the simulated time per design (mean), and how far the pool's rows are from the serial
ones (warm starts make them differ within the stop's tolerance; from rest they are identical).
`--versus-cold` adds a serial sweep from rest in each round: the warm start's ratio.

    python benchmarks/studies.py [--designs 32] [--workers 2] [--duration 3] [--full-window] [--cold] [--versus-cold]
                                 [--repeat 3] [--batch N] [--baseline-batch 4] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

from rockdrill.studies import PoolExecutor, SerialExecutor, latin_hypercube, sweep
from rockdrill.studies.executor import batch_sizes


def pool_fixed_cost(workers: int) -> float:
    """A pool's start, a trivial item per worker and its close: what a pool costs beyond its work."""
    t0 = time.perf_counter()
    with PoolExecutor(workers) as pool:
        pool.map(abs, range(workers))
    return time.perf_counter() - t0


def timed_sweep(designs, options, executor):
    t0 = time.perf_counter()
    study = sweep(designs, "reference", options, executor, progress=False)
    return time.perf_counter() - t0, study.table


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--designs", type=int, default=32)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--full-window", action="store_true", help="run every design for the whole duration")
    ap.add_argument("--cold", action="store_true", help="start every design from rest")
    ap.add_argument("--versus-cold", action="store_true", help="also a serial sweep from rest in each round")
    ap.add_argument("--batch", type=int, default=None, help="fixed designs per pool task (default: executor.batch_sizes)")
    ap.add_argument("--baseline-batch", type=int, default=None, help="also run a pool of fixed batches of this size")
    ap.add_argument("--repeat", type=int, default=3, help="rounds; medians are reported")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    designs = latin_hypercube(["S_R=26:31", "P_H=6:8"], a.designs, seed=1)
    options = {"duration": a.duration, "stop_at_steady": not a.full_window, "warm_start": not a.cold}
    pools = {f"pool of {a.workers}": a.batch}
    if a.baseline_batch:
        pools[f"pool of {a.workers}, fixed batches of {a.baseline_batch}"] = a.baseline_batch
    sweep(designs[:2], "reference", options, SerialExecutor(), progress=False)  # imports and caches, before any timing
    load = os.getloadavg()[0]
    serial_t, times, busy, slowdown, same = [], {k: [] for k in pools}, {k: [] for k in pools}, {k: [] for k in pools}, True
    fixed, serial_busy, simulated, pool_simulated, apart, cold_t, cold_simulated = [], [], [], [], [], [], []
    for _ in range(a.repeat):  # rounds, so that a drift of the machine's speed cancels in the ratios
        t, serial = timed_sweep(designs, options, SerialExecutor())
        serial_t.append(t)
        serial_busy.append(serial.wall_time_s.sum() / t)
        simulated.append(serial.simulated_s.mean())
        if a.versus_cold:
            t, cold = timed_sweep(designs, {**options, "warm_start": False}, SerialExecutor())
            cold_t.append(t)
            cold_simulated.append(cold.simulated_s.mean())
        for name, batch in pools.items():
            t0 = time.perf_counter()
            with PoolExecutor(a.workers, batch) as pool:  # start-up and close of the pool included
                _, pooled = timed_sweep(designs, options, pool)
            times[name].append(time.perf_counter() - t0)
            busy[name].append(pooled.wall_time_s.sum() / (a.workers * times[name][-1]))
            slowdown[name].append(pooled.wall_time_s.sum() / serial.wall_time_s.sum())
            same &= serial.drop(columns="wall_time_s").equals(pooled.drop(columns="wall_time_s"))
            pool_simulated.append(pooled.simulated_s.mean())
            keys = [k for k in ("impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "stroke_mm", "peak_front_pressure_MPa",
                                "mean_supply_pressure_MPa", "efficiency") if k in serial]
            apart.append(float((pooled[keys] / serial[keys] - 1).abs().max().max()))
        fixed.append(pool_fixed_cost(a.workers))
    report = {"designs": a.designs, "workers": a.workers, "repeat": a.repeat, "stop_at_steady": not a.full_window,
              "load_average_start": load, "load_average_end": os.getloadavg()[0],
              "batch_sizes": [a.batch] if a.batch else list(batch_sizes(a.designs, a.workers)),
              "serial_median_s": statistics.median(serial_t), "serial_busy_share_median": statistics.median(serial_busy),
              "pool_fixed_cost_median_s": statistics.median(fixed),
              "identical_rows": same, "pool_vs_serial_max_deviation": max(apart),
              "simulated_per_design_serial_mean_s": statistics.median(simulated),
              "simulated_per_design_pool_mean_s": statistics.median(pool_simulated), "pools": {}}
    if a.versus_cold:
        report["cold_serial_median_s"] = statistics.median(cold_t)
        report["cold_simulated_per_design_mean_s"] = statistics.median(cold_simulated)
        report["warm_over_cold_serial_median"] = statistics.median(w / c for w, c in zip(serial_t, cold_t))
    for name in pools:
        ratios = [s / p for s, p in zip(serial_t, times[name])]
        report["pools"][name] = {"median_s": statistics.median(times[name]), "speedup_median": statistics.median(ratios),
                                 "speedup_min": min(ratios), "speedup_max": max(ratios),
                                 "busy_share_median": statistics.median(busy[name]),
                                 "side_by_side_slowdown_median": statistics.median(slowdown[name])}
    if a.json:
        print(json.dumps(report))
        return
    stop = ("each stopped at its steady state" + (", from rest" if a.cold else ", warm-started")) if not a.full_window else "full window"
    print(f"{a.designs} designs of {a.duration:g} s ({stop}), {a.repeat} rounds, load average {load:.1f} -> "
          f"{report['load_average_end']:.1f}: serial median {report['serial_median_s']:.2f} s (in the core "
          f"{report['serial_busy_share_median']:.1%} of the time); a pool's fixed cost "
          f"(start, {a.workers} trivial items, close) {report['pool_fixed_cost_median_s'] * 1e3:.0f} ms; rows identical: {same} "
          f"(pool's rows within {report['pool_vs_serial_max_deviation']:.2%} of serial's)\n"
          f"  simulated per design (mean): serial {report['simulated_per_design_serial_mean_s']:.3f} s, pool "
          f"{report['simulated_per_design_pool_mean_s']:.3f} s")
    if a.versus_cold:
        print(f"  serial from rest: median {report['cold_serial_median_s']:.2f} s, {report['cold_simulated_per_design_mean_s']:.3f} s "
              f"simulated per design; warm/rest {report['warm_over_cold_serial_median']:.2f} (median of rounds)")
    for name, r in report["pools"].items():
        sizes = [pools[name]] if pools[name] else report["batch_sizes"]
        print(f"  {name} (batches {sizes}): median {r['median_s']:.2f} s, speedup median "
              f"{r['speedup_median']:.2f}x (min {r['speedup_min']:.2f}, max {r['speedup_max']:.2f}); workers in the core "
              f"{r['busy_share_median']:.1%} of the time, designs {r['side_by_side_slowdown_median']:.2f}x as long as alone")


if __name__ == "__main__":
    main()
