"""Why the cycle answers S_R as it does: a kinematic and flow balance of one steady cycle at each
S_R of the paper's table.

    python investigations/sr_response.py                    # the reference drill
    python investigations/sr_response.py paper-calibrated

For each S_R: the piston's velocity where the return signal opens and where the valve reverses the
chambers (the spool at mid-travel), that switch position, the stroke, the times of the return and
impact strokes, the supply pressure, and the oil balance: the oil a cycle takes from the pump
(Q_pump / f, less the relief's share) against the piston's displacement between the switches,
(A_f + A_r) x_sw, which is all the ideal drill would take. In the constant-pressure theory the
return velocity at the signal grows as sqrt(2 a S_R); a return that has reached its terminal
velocity (the drive balanced by the velocity-dependent losses) does not, and then the stroke
grows only by the change in S_R itself and the blow hardly faster."""

from __future__ import annotations

import argparse

import numpy as np

import rockdrill as rd
from rockdrill.studies.paper import PAPER_SR


def balance(p, duration: float = 1.0) -> dict:
    r = rd.simulate(p, duration=duration, output_interval=5e-6)
    s, b = r.series, r.blows
    t0, t1 = b["time"].values[-2], b["time"].values[-1]
    w = s[(s.time >= t0) & (s.time <= t1)]
    x, v, y, t = w.piston_position.values, w.piston_velocity.values, w.spool_position.values, w.time.values
    top = int(np.argmax(x))
    s_r = p["return_signal_position_m"]
    i_sig = int(np.flatnonzero((x[:-1] < s_r) & (x[1:] >= s_r))[0])
    half = p["spool_stroke_m"] / 2
    i_sw = int(np.flatnonzero((y[:-1] < half) & (y[1:] >= half))[0])
    m = r.metrics()
    d = rd._core.derived(p.vector())
    f = 1 / (t1 - t0)
    q = w.relief_flow.values
    relief = float(np.sum((q[1:] + q[:-1]) / 2 * np.diff(t)))
    return {
        "S_R_mm": s_r * 1e3, "v_at_signal_m_s": v[i_sig], "v_at_switch_m_s": v[i_sw], "peak_return_velocity_m_s": v[:top].max(),
        "x_switch_mm": x[i_sw] * 1e3, "stroke_mm": x[top] * 1e3, "return_ms": (t[top] - t0) * 1e3, "impact_ms": (t1 - t[top]) * 1e3,
        "frequency_Hz": f, "impact_velocity_m_s": m["impact_velocity_m_s"], "supply_at_signal_MPa": w.supply_pressure.values[i_sig] / 1e6,
        "oil_per_cycle_mL": (p["pump_flow_m3_s"] / f - relief) * 1e6,
        "displacement_mL": (d["front_area_m2"] + d["rear_area_m2"]) * x[i_sw] * 1e6, "relief_per_cycle_mL": relief * 1e6,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("params", nargs="?", default="reference")
    a = ap.parse_args(argv)
    base = rd.load_params(a.params)
    rows = [balance(base.replace(S_R=f"{sr} mm")) for sr in sorted(PAPER_SR)]
    keys = list(rows[0])
    print(" ".join(f"{k:>12.12}" for k in keys))
    for r in rows:
        print(" ".join(f"{r[k]:12.3f}" for k in keys))


if __name__ == "__main__":
    main()
