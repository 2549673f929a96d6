"""Steady-state stop study (not part of the tests): how far the metrics of a run stopped at its
steady state (`stop_at_steady=True`: the mean of the last `min blows` blows with an estimated
remaining drift below the tolerance) are from the same design's full window, and what the stop
saves; from rest, and warm: started from the converged cycle of the nearest other design (as a
study starts them). Designs: the reference drill (its wave contact) and a Latin hypercube around
it (S_R, P_H, Q). Prints one Markdown table row per case (docs/speed.md's table); --json the rows.
`--contraction` also prints the slow blow-to-blow contraction of each design's approach to its
limit cycle (the steady stop's floor, simulate/settled.rs).

    python benchmarks/steady.py [--designs 8] [--duration 3] [--tolerances 5e-3,2e-3,1e-3] [--min-blows 6,8,12] [--contraction] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics

import numpy as np

import rockdrill as rd
from rockdrill.studies import latin_hypercube
from rockdrill.studies.warm import distance

# the metrics compared (relative deviation; the rebound velocity and the energy balance error
# are near zero and compared on no relative scale)
COMPARED = ("impact_velocity_m_s", "impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm",
            "hydraulic_input_power_kW", "efficiency", "peak_front_pressure_MPa", "peak_rear_pressure_MPa",
            "mean_supply_pressure_MPa", "valve_switch_impact_ms", "valve_switch_return_ms",
            # the wave contact's (absent with restitution)
            "energy_to_rock_J", "transfer_efficiency", "penetration_mm", "peak_shank_stress_MPa")
# what the stop watches, as blow fields (simulate/settled.rs)
WATCHED = ("impact_power", "interval", "stroke", "peak_front_pressure", "peak_rear_pressure", "min_supply_pressure")


def deviation(stopped: dict, full: dict) -> tuple[float, str]:
    """The largest relative deviation over COMPARED, and its metric."""
    worst, which = 0.0, ""
    for k in COMPARED:
        a, b = stopped.get(k), full.get(k)
        if a is None or b is None or b == 0:
            continue
        d = abs(a / b - 1)
        if d > worst:
            worst, which = d, k
    return worst, which


def contraction(blows, steady_first: int) -> float:
    """The slowest blow-to-blow contraction of the watched quantities on their way from 1 % to
    0.2 % off the steady mean: 0.2 ** (1 / blows taken), NaN if none passes both."""
    slowest = math.nan
    for k in WATCHED:
        v = blows[k].to_numpy()
        dev = np.abs(v / v[steady_first:].mean() - 1)
        above = np.flatnonzero(dev >= 1e-2)
        if not len(above):
            continue
        first = above[-1]
        below = np.flatnonzero(dev[first:] <= 2e-3)
        if len(below) and below[0] > 0:
            rho = 0.2 ** (1 / below[0])
            slowest = rho if math.isnan(slowest) else max(slowest, rho)
    return slowest


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=8, help="the reference and designs-1 others")
    ap.add_argument("--duration", type=float, default=3.0, help="the full window (s)")
    ap.add_argument("--tolerances", default="5e-3,2e-3,1e-3")
    ap.add_argument("--min-blows", default="6,8,12", help="steady_min_blows values (each with each tolerance; even)")
    ap.add_argument("--contraction", action="store_true")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    base = rd.load_params("reference")
    designs = [{}] + latin_hypercube(["S_R=27:30", "P_H=5.5:7", "Q=125:155"], a.designs - 1, seed=3)
    params = [base.replace(d) if d else base for d in designs]
    vectors = np.array([p.vector() for p in params])
    full, full_wall, runs = [], [], []
    for p in params:
        r = rd.simulate(p, duration=a.duration, output_interval=None)
        full.append(r.metrics())
        full_wall.append(r.stats["wall_time_s"])
        runs.append(r)
    # each design's warm start: the converged cycle of the nearest other design (its full run's end)
    nearest = []
    for i, v in enumerate(vectors):
        d = distance(v, vectors)
        d[i] = np.inf
        nearest.append(runs[int(np.argmin(d))].cycle)
    rows = []
    cases = [(start, float(t), int(k)) for start in ("rest", "warm") for k in a.min_blows.split(",") for t in a.tolerances.split(",")]
    for start, tol, k in cases:
        devs, blows, simulated, walls, unsteady = [], [], [], [], 0
        for i, (p, f) in enumerate(zip(params, full)):
            r = rd.simulate(p, duration=a.duration, output_interval=None, stop_at_steady=True, steady_tolerance=tol,
                            steady_min_blows=k, start=nearest[i] if start == "warm" else None)
            m = r.metrics()
            if not m["stopped_at_steady"] or not f["steady_state"]:
                unsteady += 1
                continue
            devs.append(deviation(m, f))
            blows.append(m["blows"])
            simulated.append(m["simulated_s"])
            walls.append(r.stats["wall_time_s"])
        worst = max(devs) if devs else (float("nan"), "")
        rows.append({"start": start, "tolerance": tol, "min_blows": k, "designs": len(devs), "not_stopped": unsteady,
                     "max_deviation": worst[0], "worst_metric": worst[1],
                     "median_deviation": statistics.median(d for d, _ in devs) if devs else float("nan"),
                     "mean_blows": statistics.mean(blows) if blows else None,
                     "mean_simulated_s": statistics.mean(simulated) if simulated else None,
                     "wall_share_of_full": sum(walls) / sum(full_wall)})
    report = {"duration_s": a.duration, "designs": len(params), "full_window_blows_median": statistics.median(f["blows"] for f in full),
              "rows": rows}
    if a.contraction:
        report["contraction"] = [contraction(r.blows, r.summary["steady_first_blow"] or 0) for r in runs]
    if a.json:
        print(json.dumps(report))
        return
    print(f"{len(params)} designs, full window {a.duration:g} s (median {report['full_window_blows_median']:.0f} blows)")
    print("| start | tolerance | min. blows | largest deviation (metric) | median deviation | blows run (mean) | simulated (mean) | wall time vs full window |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['start']} | {r['tolerance']:g} | {r['min_blows']} | {r['max_deviation']:.2%} ({r['worst_metric']}) | "
              f"{r['median_deviation']:.2%} | {r['mean_blows']:.1f} | {r['mean_simulated_s']:.2f} s | {r['wall_share_of_full']:.0%} |"
              + (f" ({r['not_stopped']} did not stop)" if r["not_stopped"] else ""))
    if a.contraction:
        c = [x for x in report["contraction"] if not math.isnan(x)]
        print(f"slowest contraction from 1 % to 0.2 % off, per design: {', '.join(f'{x:.2f}' for x in report['contraction'])} "
              f"(median {statistics.median(c):.2f}, max {max(c):.2f})")


if __name__ == "__main__":
    main()
