"""Cost of the wave model of one blow (not part of the tests), side by side with a whole
simulation of the reference drill in this process: per cell size the median time of one blow,
and what waves on every blow of a run would add to it (blows in the run x blow time, as a ratio
of the run's own time). --json prints one object.

    python benchmarks/blow.py [--cells 4,2,1] [--repeat 7] [--duration 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import rockdrill as rd


def median_time(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), max(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", default="4,2,1", help="cell lengths [mm]")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--duration", type=float, default=3.0, help="simulated time of the run [s]")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    params = rd.load_params("reference")
    holder = {}

    def run():
        holder["r"] = rd.simulate(params, duration=a.duration, output_interval=None)

    run_t = median_time(run, max(3, a.repeat // 2))
    blows = int(holder["r"].impacts.primary.sum())
    v_i = holder["r"].metrics()["impact_velocity_m_s"]
    report = {"run_median_s": run_t[0], "blows_in_run": blows, "impact_velocity_m_s": v_i, "blow": []}
    for mm in (float(x) for x in a.cells.split(",")):
        p = params.replace(wave_cell_length_m=f"{mm} mm")
        t = median_time(lambda: rd.blow(p, v_i), a.repeat)
        report["blow"].append({"cell_mm": mm, "median_s": t[0], "min_s": t[1], "max_s": t[2],
                               "every_blow_over_run": blows * t[0] / run_t[0]})
    if a.json:
        print(json.dumps(report))
        return
    print(f"reference run of {a.duration:g} s: {run_t[0]:.3f} s median ({blows} blows at {v_i:.2f} m/s)")
    print("cell   one blow (median, min-max)     waves on every blow / run")
    for b in report["blow"]:
        print(f"{b['cell_mm']:>3g} mm  {b['median_s'] * 1e3:8.2f} ms ({b['min_s'] * 1e3:.2f}-{b['max_s'] * 1e3:.2f})   {b['every_blow_over_run']:8.2f}x")


if __name__ == "__main__":
    main()
