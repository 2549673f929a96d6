"""Can any undocumented setting give the paper's S_R trend? A one-at-a-time screen.

The paper's S_R table (brief.md) has frequency falling 2 Hz and then 4 Hz per 2 mm of S_R
(curvature f(30.5) - 2 f(28.5) + f(26.5) = -2 Hz) and impact power peaking at 28.5 mm. For each
setting, each factor and each S_R this runs the reference drill with that one change and prints
frequency, velocity, power and stroke at the three S_R with the frequency and power curvatures
beside the paper's. Every design goes through the study executor (process pool by default).

    python investigations/sr_trend_screen.py                      # the undocumented settings, x0.5 and x2
    python investigations/sr_trend_screen.py --names max_stroke_m --factors 0.81,0.83,0.84
"""

from __future__ import annotations

import argparse

import rockdrill as rd
from rockdrill.studies import make_executor, run_designs
from rockdrill.studies.paper import PAPER_SR
from rockdrill.studies.sweep import tasks_for

# every setting of the reference set whose provenance is "assumed", less material constants
# and smoothing widths that do not change the blow
SETTINGS = [
    "relief_pressure_Pa", "relief_override_Pa", "supply_volume_m3", "return_volume_m3", "return_line_drop_Pa",
    "acc_line_minor_loss", "seal_preload_pressure_Pa", "front_dead_volume_m3", "rear_dead_volume_m3",
    "pilot_dead_volume_m3", "spool_stroke_m", "spool_overlap_m", "spool_clearance_m", "valve_port_diameter_m",
    "cushion_length_m", "rock_stiffness_N_m", "shank_length_m", "signal_hole_diameter_m", "signal_overlap_m",
    "entrained_air_fraction", "orifice_critical_reynolds",
]
S_R_MM = sorted(PAPER_SR)


def curvature(values: list[float]) -> float:
    return values[2] - 2 * values[1] + values[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--names", default=",".join(SETTINGS), help="comma-separated canonical names")
    ap.add_argument("--factors", default="0.5,2", help="comma-separated multipliers of the reference value")
    ap.add_argument("--duration", type=float, default=1.5, help="simulated time per design [s]")
    a = ap.parse_args(argv)
    base = rd.load_params()
    cases = [("reference", None, 1.0)] + [(n, n, float(k)) for n in a.names.split(",") for k in a.factors.split(",")]
    designs = []
    for _, name, k in cases:
        for sr in S_R_MM:
            d = {"S_R": f"{sr} mm"}
            if name:
                d[name] = repr(base.get(name) * k)
            designs.append(d)
    ex = make_executor("pool")
    try:
        rows = run_designs(tasks_for(designs, base, {"duration": a.duration}), ex, label="screen")
    finally:
        ex.close()
    paper_f = [PAPER_SR[s][1] for s in S_R_MM]
    paper_p = [PAPER_SR[s][2] for s in S_R_MM]
    print(f"{'case':40s} {'f at S_R 26.5/28.5/30.5 [Hz]':>28s} {'d2f':>6s}  {'v [m/s]':>20s}  {'P [kW]':>18s} {'d2P':>6s}  stroke [mm]")
    print(f"{'paper':40s} {' '.join(f'{x:8.2f}' for x in paper_f):>28s} {curvature(paper_f):+6.2f}  {'':20s}  "
          f"{' '.join(f'{x:5.2f}' for x in paper_p):>18s} {curvature(paper_p):+6.2f}")
    for i, (label, name, k) in enumerate(cases):
        r = rows[3 * i: 3 * i + 3]
        tag = label if name is None else f"{name} x{k:g}"
        if any(x["status"] != "ok" for x in r):
            print(f"{tag:40s} failed: {next(x['error'] for x in r if x['status'] != 'ok')[:70]}")
            continue
        f = [x["frequency_Hz"] for x in r]
        v = [x["impact_velocity_m_s"] for x in r]
        p = [x["impact_power_kW"] for x in r]
        s = [x["stroke_mm"] for x in r]
        print(f"{tag:40s} {' '.join(f'{x:8.2f}' for x in f):>28s} {curvature(f):+6.2f}  {' '.join(f'{x:6.3f}' for x in v):>20s}  "
              f"{' '.join(f'{x:5.2f}' for x in p):>18s} {curvature(p):+6.2f}  {' '.join(f'{x:4.1f}' for x in s)}")


if __name__ == "__main__":
    main()
