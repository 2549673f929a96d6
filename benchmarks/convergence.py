"""Convergence study behind the default accuracy: steady metrics of the reference drill at a
ladder of tolerances against a run 1000x tighter than the default. Prints a table (or --json).

    python benchmarks/convergence.py
"""

from __future__ import annotations

import argparse
import json

import rockdrill as rd

KEYS = ("impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "stroke_mm", "valve_switch_return_ms")
LADDER = [(1e-3, 1e-2), (1e-3, 3e-3), (1e-3, 1e-3), (3e-4, 1e-3), (1e-4, 1e-3), (1e-4, 1e-4), (1e-5, 1e-5), (1e-6, 1e-5)]


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    p = rd.load_params()
    d_rtol, d_atol = rd.default_tolerances()
    ref = rd.simulate(p, output_interval=None, rtol=d_rtol / 1000, atol=d_atol / 1000).metrics()
    rows = []
    for rtol, atol in LADDER:
        r = rd.simulate(p, output_interval=None, rtol=rtol, atol=atol)
        m = r.metrics()
        errs = {k: (abs(m[k] / ref[k] - 1) if m[k] and ref[k] else None) for k in KEYS}
        rows.append({"rtol": rtol, "atol": atol, "steps": r.stats["steps"], "wall_s": r.stats["wall_time_s"],
                     "steady": r.steady, "max_error": max(e for e in errs.values() if e is not None), **errs,
                     "default": (rtol, atol) == (d_rtol, d_atol)})
    if a.json:
        print(json.dumps({"reference_tolerance": [d_rtol / 1000, d_atol / 1000], "rows": rows}))
        return
    print(f"relative errors against rtol {d_rtol / 1000:g}, atol {d_atol / 1000:g}")
    print("  rtol    atol    steps    wall[s]  steady  " + "  ".join(f"{k[:14]:>14}" for k in KEYS))
    for r in rows:
        mark = "  <- default" if r["default"] else ""
        errs = "  ".join(f"{r[k]:14.2e}" if r[k] is not None else f"{'n/a':>14}" for k in KEYS)
        print(f"  {r['rtol']:<7g} {r['atol']:<7g} {r['steps']:>7}  {r['wall_s']:7.3f}  {str(r['steady']):>6}  {errs}{mark}")


if __name__ == "__main__":
    main()
