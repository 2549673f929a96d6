"""Steady-state stop study (not part of the tests): how far the metrics of a run stopped at its
steady state (`stop_at_steady=True`, tolerance X) are from the same design's full window, and what
the stop saves. Designs: the reference drill (its wave contact) and a Latin hypercube around it (S_R, P_H, Q).
Prints one Markdown table row per tolerance (the README's table); --json prints the rows.

    python benchmarks/steady.py [--designs 8] [--duration 3] [--tolerances 2e-2,1e-2,5e-3,2e-3] [--min-blows 8,16] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics

import rockdrill as rd
from rockdrill.studies import latin_hypercube

# the metrics compared (relative deviation; the rebound velocity and the energy balance error
# are near zero and compared on no relative scale)
COMPARED = ("impact_velocity_m_s", "impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm",
            "hydraulic_input_power_kW", "efficiency", "peak_front_pressure_MPa", "peak_rear_pressure_MPa",
            "mean_supply_pressure_MPa", "valve_switch_impact_ms", "valve_switch_return_ms",
            # the wave contact's (absent with restitution)
            "energy_to_rock_J", "transfer_efficiency", "penetration_mm", "peak_shank_stress_MPa")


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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=8, help="the reference and designs-1 others")
    ap.add_argument("--duration", type=float, default=3.0, help="the full window (s)")
    ap.add_argument("--tolerances", default="2e-2,1e-2,5e-3,2e-3")
    ap.add_argument("--min-blows", default="8,16,24", help="steady_min_blows values (each with each tolerance)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    base = rd.load_params("reference")
    designs = [{}] + latin_hypercube(["S_R=27:30", "P_H=5.5:7", "Q=125:155"], a.designs - 1, seed=3)
    params = [base.replace(d) if d else base for d in designs]
    full, full_wall = [], []
    for p in params:
        r = rd.simulate(p, duration=a.duration, output_interval=None)
        full.append(r.metrics())
        full_wall.append(r.stats["wall_time_s"])
    rows = []
    cases = [(float(t), int(k)) for k in a.min_blows.split(",") for t in a.tolerances.split(",")]
    for tol, k in cases:
        devs, blows, simulated, walls, unsteady = [], [], [], [], 0
        for p, f in zip(params, full):
            r = rd.simulate(p, duration=a.duration, output_interval=None, stop_at_steady=True, steady_tolerance=tol,
                            steady_min_blows=k)
            m = r.metrics()
            if not m["steady_state"] or not f["steady_state"]:
                unsteady += 1
                continue
            devs.append(deviation(m, f))
            blows.append(m["blows"])
            simulated.append(m["simulated_s"])
            walls.append(r.stats["wall_time_s"])
        worst = max(devs) if devs else (float("nan"), "")
        rows.append({"tolerance": tol, "min_blows": k, "designs": len(devs), "not_steady": unsteady,
                     "max_deviation": worst[0], "worst_metric": worst[1],
                     "median_deviation": statistics.median(d for d, _ in devs) if devs else float("nan"),
                     "median_blows": statistics.median(blows) if blows else None,
                     "median_simulated_s": statistics.median(simulated) if simulated else None,
                     "wall_share_of_full": sum(walls) / sum(full_wall)})
    if a.json:
        print(json.dumps({"duration_s": a.duration, "designs": len(params), "rows": rows}))
        return
    print(f"{len(params)} designs, full window {a.duration:g} s (median {statistics.median(f['blows'] for f in full):.0f} blows)")
    print("| steady tolerance | min. blows | largest deviation (metric) | median deviation | blows used (median) | simulated (median) | wall time vs full window |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['tolerance']:g} | {r['min_blows']} | {r['max_deviation']:.2%} ({r['worst_metric']}) | {r['median_deviation']:.2%} | "
              f"{r['median_blows']:.0f} | {r['median_simulated_s']:.2f} s | {r['wall_share_of_full']:.0%} |"
              + (f" ({r['not_steady']} not steady)" if r["not_steady"] else ""))


if __name__ == "__main__":
    main()
