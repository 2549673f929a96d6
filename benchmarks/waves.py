"""What the wave contact costs (not part of the tests): the reference drill with its blow as
1-D stress waves coupled to the hydraulics (`contact_model = "wave"`) and the same drill with
the restitution shortcut, run interleaved in this process; medians, the ratio and the solver
steps of each. --json prints one object.

    python benchmarks/waves.py [--duration 3] [--repeat 5] [--cells 1,2] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import rockdrill as rd


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    ap.add_argument("--repeat", type=int, default=5, help="runs of each (medians reported)")
    ap.add_argument("--cells", default="1", help="wave cell lengths to try [mm]")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    base = rd.load_params("reference")
    cases = {"restitution": base.replace(contact_model="restitution")}
    for mm in a.cells.split(","):
        cases[f"wave {mm} mm"] = base.replace(wave_cell_length_m=f"{mm} mm")
    times = {k: [] for k in cases}
    last = {}
    for _ in range(a.repeat):
        for name, p in cases.items():  # interleaved: the machine's load hits every case alike
            t0 = time.perf_counter()
            last[name] = rd.simulate(p, duration=a.duration, output_interval=None)
            times[name].append(time.perf_counter() - t0)
    ref = statistics.median(times["restitution"])
    report = {"duration_s": a.duration, "repeat": a.repeat, "cases": {}}
    for name, t in times.items():
        r = last[name]
        m = r.metrics()
        report["cases"][name] = {
            "median_s": statistics.median(t), "min_s": min(t), "max_s": max(t), "ratio_to_restitution": statistics.median(t) / ref,
            "steps": r.stats["steps"], "blows": m["blows"], "impact_velocity_m_s": m["impact_velocity_m_s"],
            "frequency_Hz": m["frequency_Hz"], "impact_power_kW": m["impact_power_kW"],
            "energy_to_rock_J": m["energy_to_rock_J"],
        }
    if a.json:
        print(json.dumps(report, indent=2))
        return
    print(f"reference drill, {a.duration} s simulated, medians of {a.repeat} interleaved runs")
    for name, c in report["cases"].items():
        rock = "-" if c["energy_to_rock_J"] is None else f"{c['energy_to_rock_J']:.1f} J to rock"
        print(f"  {name:14s} {c['median_s']:.3f} s  x{c['ratio_to_restitution']:.2f}  {c['steps']} steps  "
              f"{c['blows']} blows  v {c['impact_velocity_m_s']:.3f} m/s  f {c['frequency_Hz']:.2f} Hz  "
              f"P {c['impact_power_kW']:.2f} kW  {rock}")


if __name__ == "__main__":
    main()
