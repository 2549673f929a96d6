"""Engine benchmark (not part of the tests): the reference drill on one core with the Rust core,
and the same equations with scipy's solve_ivp (BDF, Radau, LSODA) over the same window and
tolerance, run side by side in this process. Prints both times, the ratios and the metric
agreement; --json prints one object.

    python benchmarks/engine.py [--duration 3] [--repeat 5] [--methods BDF,Radau,LSODA] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))

import rockdrill as rd  # noqa: E402
import scipy_engine  # noqa: E402


def rust_runs(params, duration, repeat):
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = rd.simulate(params, duration=duration, output_interval=None)
        times.append(time.perf_counter() - t0)
    return times, result


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    ap.add_argument("--repeat", type=int, default=5, help="Rust runs (the median is reported)")
    ap.add_argument("--methods", default="BDF,Radau,LSODA")
    ap.add_argument("--tail", type=int, default=20, help="blows compared at the end of the window")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    params = rd.load_params("reference")
    rtol, atol = rd.default_tolerances()

    times, r = rust_runs(params, a.duration, a.repeat)
    rust_t = statistics.median(times)
    prim = r.impacts[r.impacts.primary]
    rust_m = scipy_engine.tail_metrics(prim.time, prim.velocity, a.tail)
    report = {"duration_s": a.duration, "rtol": rtol, "atol": atol,
              "rust": {"median_s": rust_t, "min_s": min(times), "max_s": max(times), "runs": len(times),
                       "steps": r.stats["steps"], "rhs_evaluations": r.stats["rhs_evaluations"], **rust_m},
              "scipy": {}}
    for method in a.methods.split(","):
        s = scipy_engine.run(params, a.duration, method, rtol, atol)
        imp = [i for i in s["impacts"] if i[2]]
        m = scipy_engine.tail_metrics([i[0] for i in imp], [i[1] for i in imp], a.tail)
        report["scipy"][method] = {
            "wall_s": s["wall_s"], "steps": s["steps"], "rhs_evaluations": s["nfev"], "finished": s["finished"], **m,
            "ratio_to_rust": s["wall_s"] / rust_t,
            "impact_velocity_diff": m["impact_velocity_m_s"] / rust_m["impact_velocity_m_s"] - 1,
            "frequency_diff": m["frequency_Hz"] / rust_m["frequency_Hz"] - 1,
        }
    best = min(report["scipy"], key=lambda k: report["scipy"][k]["wall_s"])
    report["best_scipy"] = best
    report["speedup_vs_best_scipy"] = report["scipy"][best]["wall_s"] / rust_t
    if a.json:
        print(json.dumps(report))
        return
    print(f"{a.duration:g} s of the reference drill, rtol {rtol:g}, atol {atol:g}")
    print(f"  rust core (diffsol BDF): median {rust_t:.3f} s over {len(times)} runs (min {min(times):.3f}, max {max(times):.3f}); "
          f"{r.stats['steps']} steps; v_i {rust_m['impact_velocity_m_s']:.4f} m/s, f {rust_m['frequency_Hz']:.3f} Hz (last {rust_m['blows']} blows)")
    for k, v in report["scipy"].items():
        print(f"  scipy {k:6s}: {v['wall_s']:8.2f} s  ({v['ratio_to_rust']:7.1f} x rust); {v['steps']} steps; "
              f"v_i {v['impact_velocity_diff']:+.2e}, f {v['frequency_diff']:+.2e} relative to rust")
    print(f"  speedup vs best scipy ({best}): {report['speedup_vs_best_scipy']:.0f} x")


if __name__ == "__main__":
    main()
