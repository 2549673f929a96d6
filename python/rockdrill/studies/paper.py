"""The paper's studies on a parameter set: the S_R study (its table is the shipped targets
`paper-sr`, so that the paper's numbers live in one place), the pre-charge study P_H = 6, 7, 8 MPa,
the drill as built against the improved design, and the paper's qualitative statements about the
cycle checked on the set's own run. `rockdrill paper` runs them and writes the report
(`paper_report`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..calibration import load_targets
from ..params import ParameterSet, convert, load
from .sweep import run_designs, tasks_for


def sr_table() -> dict[float, tuple[float, float, float]]:
    """S_R [mm] -> (impact velocity m/s, frequency Hz, impact power kW), the paper's simulation."""
    out = {}
    for point in load_targets("paper-sr").points:
        v = {t.metric: t.value for t in point.targets}
        sr_mm = round(convert("S_R", point.changes["S_R"]) * 1e3, 6)
        out[sr_mm] = (v["impact_velocity_m_s"], v["frequency_Hz"], v["impact_power_kW"])
    return out


PAPER_SR = sr_table()
PH_MPA = (6.0, 7.0, 8.0)
# What the paper says of its studies where it gives no table (the brief's words)
PAPER_SAYS = {
    "sr": "more advance gives a longer return stroke and a faster blow, but too much starves the flow replenishment, "
          "so power peaks at 28.5 mm",
    "ph": "a higher pre-charge raises impact performance (the paper chooses 8 MPa)",
    "improvement": "the improved design (S_max 57 mm, S_R 28.5 mm, P_H 8 MPa) raises impact energy and impact power "
                   "noticeably while the piston stays within its design stroke; the piston of the drill as built "
                   "overran its design stroke and struck the casing",
}
# the two designs of the improvement: the changes they make to the set the study runs on; the
# as-built drill's maximum stroke follows the rule of AS_BUILT_OVERRUN_M on that set
IMPROVED = {"S_R": "28.5 mm", "P_H": "8 MPa", "S_max": "57 mm"}
METRICS = ("impact_velocity_m_s", "impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm",
           "mean_supply_pressure_MPa", "efficiency", "rebound_velocity_m_s", "secondary_impacts_per_blow",
           "casing_strikes_per_blow", "casing_strike_velocity_m_s", "peak_front_pressure_MPa", "peak_rear_pressure_MPa",
           "front_vacuum_fraction", "rear_vacuum_fraction", "valve_switch_return_ms", "valve_switch_impact_ms",
           "contact_time_ms", "penetration_mm", "steady_state")


# The paper says the as-built drill's piston overran its maximum design stroke and struck the
# casing, not by how much; the shipped `paper-as-built` set takes its S_max this far below the
# stroke the as-built drill makes where nothing stops it (the improved design's 57 mm): an
# overrun a laser displacement record shows plainly. The size of the improvement depends on it
# (docs: The paper's studies).
AS_BUILT_OVERRUN_M = 2e-3
AS_BUILT = {"S_R": "26.5 mm", "P_H": "6 MPa"}


def as_built_max_stroke(base: ParameterSet | str = "paper-calibrated") -> float:
    """The as-built drill's maximum design stroke by the rule of AS_BUILT_OVERRUN_M (m): its free
    stroke on `base` (S_R 26.5 mm, P_H 6 MPa, S_max 57 mm), less the overrun."""
    from ..simulation import simulate

    b = base if isinstance(base, ParameterSet) else load(base)
    free = simulate(b.replace({**AS_BUILT, "S_max": "57 mm"}), stop_at_steady=True, output_interval=None).metrics()
    return free["stroke_mm"] * 1e-3 - AS_BUILT_OVERRUN_M


def as_built_toml(max_stroke_m: float, free_stroke_m: float, base: str = "paper-calibrated") -> str:
    """The shipped `paper-as-built` set: `base` as built, with the maximum stroke of the rule."""
    return f'''# paper-as-built: the paper's drill as built, on the calibrated readings and settings.
# Written by `make paper-calibrated` (rockdrill.studies.paper.write_as_built) from {base}.
name = "paper-as-built"
base = "{base}"
title = "The paper's drill as built: S_R 26.5 mm, P_H 6 MPa, its piston overrunning a shorter design stroke"
description = "The as-built drill of the paper (S_R 26.5 mm, P_H 6 MPa) on {base}; its piston overran its maximum design stroke and struck the casing, so S_max is assumed {AS_BUILT_OVERRUN_M * 1e3:g} mm short of its free stroke"

[parameters.return_signal_position_m]
value = "26.5 mm"
provenance = "paper-text"
note = "the as-built return signal hole opens at 26.5 mm of return travel"

[parameters.hp_precharge_Pa]
value = "6 MPa"
provenance = "paper"
note = "P_H of the as-built drill (the table's)"

[parameters.max_stroke_m]
value = "{max_stroke_m * 1e3:.2f} mm"
provenance = "assumed"
note = "the paper says the as-built piston overran its maximum design stroke and struck the casing on the return, and the improved design (S_max 57 mm) cured it: its S_max lay below the stroke the as-built piston makes when nothing stops it ({free_stroke_m * 1e3:.2f} mm on {base}, with S_max 57 mm); by how much the paper does not say, and {AS_BUILT_OVERRUN_M * 1e3:g} mm is taken, an overrun a laser displacement record shows plainly. The size of the improvement depends on it (docs: The paper's studies)"
'''


def write_as_built(path, base: str = "paper-calibrated") -> float:
    """Writes the `paper-as-built` set for `base` to `path`; returns its maximum stroke (m)."""
    from ..files import atomic_write

    s_max = as_built_max_stroke(base)
    atomic_write(path, as_built_toml(s_max, s_max + AS_BUILT_OVERRUN_M, base))
    return s_max


def as_built_changes(base: ParameterSet | str = "paper-calibrated") -> dict[str, str]:
    """The drill as built on `base`: S_R 26.5 mm, P_H 6 MPa and the maximum stroke of the rule
    (`as_built_max_stroke`; on paper-calibrated, the shipped `paper-as-built` set's)."""
    return {**AS_BUILT, "S_max": f"{as_built_max_stroke(base) * 1e3:.2f} mm"}


@dataclass
class PaperStudies:
    """The rows of each study (display units, the `simulate --json` keys) and the checks."""

    set_name: str
    sr_study: list[dict]
    ph_study: list[dict]
    improvement: list[dict]
    checks: list[dict] = field(default_factory=list)
    runs: dict = field(default_factory=dict)  # "cycle", "as_built", "improved": Results with series, for the figures

    def to_dict(self) -> dict:
        return {"parameter_set": self.set_name, "sr_study": self.sr_study, "ph_study": self.ph_study,
                "improvement": self.improvement, "checks": self.checks, "paper_says": PAPER_SAYS}


def _row(row: dict, keep: tuple[str, ...] = METRICS) -> dict:
    out = {k: row.get(k) for k in keep}
    out["status"] = row.get("status")
    if row.get("status") != "ok":
        out["error"] = row.get("error")
    return out


def run(params: ParameterSet | str = "paper-calibrated", executor=None, options: dict | None = None,
        progress: bool = False) -> PaperStudies:
    """Every study of the paper on `params`; each design through `executor` (default serial),
    stopped at its steady state unless `options` says otherwise."""
    from ..simulation import simulate

    base = params if isinstance(params, ParameterSet) else load(params)
    options = dict(options or {})
    srs = sorted(PAPER_SR)
    built = as_built_changes(base)
    designs = ([{"S_R": f"{s!r} mm"} for s in srs] + [{"P_H": f"{p!r} MPa"} for p in PH_MPA] + [built, dict(IMPROVED)])
    rows = run_designs(tasks_for(designs, base, options), executor, progress=progress, label="paper studies")
    sr_rows, ph_rows, imp_rows = rows[:3], rows[3:6], rows[6:]
    sr_study = []
    for s, row in zip(srs, sr_rows):
        pv, pf, pp = PAPER_SR[s]
        r = {"S_R_mm": s, **_row(row), "paper_impact_velocity_m_s": pv, "paper_frequency_Hz": pf, "paper_impact_power_kW": pp}
        if row.get("status") == "ok":
            r.update(velocity_error=row["impact_velocity_m_s"] / pv - 1, frequency_error_Hz=row["frequency_Hz"] - pf,
                     power_error=row["impact_power_kW"] / pp - 1)
        sr_study.append(r)
    ph_study = [{"P_H_MPa": p, **_row(row)} for p, row in zip(PH_MPA, ph_rows)]
    changes = [built, dict(IMPROVED)]
    improvement = [{"design": name, "changes": ch, "max_stroke_mm": convert("S_max", ch["S_max"]) * 1e3, **_row(row)}
                   for name, ch, row in zip(("as built", "improved"), changes, imp_rows)]
    # the runs the figures and the qualitative checks read: the set itself, and the two designs
    full = {k: v for k, v in options.items() if k != "stop_at_steady"}
    duration = min(float(full.pop("duration", 3.0)), 1.0)
    runs = {"cycle": simulate(base, duration=duration, output_interval=1e-5, **full)}
    for (name, ch) in zip(("as_built", "improved"), changes):
        runs[name] = simulate(base.replace(ch), duration=duration, output_interval=1e-5, **full)
    out = PaperStudies(base.name, sr_study, ph_study, improvement, runs=runs)
    out.checks = checks(out)
    return out


def checks(st: PaperStudies) -> list[dict]:
    """The paper's statements, each against what the set shows: `holds` True/False, or None
    where the statement gives no test (then `shows` says what the model does)."""
    out = []

    def check(name: str, paper: str, shows: str, holds: bool | None):
        out.append({"check": name, "paper": paper, "model": shows, "holds": holds})

    ok = [r for r in st.sr_study if r["status"] == "ok"]
    if len(ok) == 3:
        p = [r["impact_power_kW"] for r in ok]
        v = [r["impact_velocity_m_s"] for r in ok]
        f = [r["frequency_Hz"] for r in ok]
        check("power peaks at S_R 28.5 mm", "13.93, 14.12, 12.63 kW at 26.5, 28.5, 30.5 mm",
              ", ".join(f"{x:.2f}" for x in p) + " kW", p[1] > p[0] and p[1] > p[2])
        check("frequency falls with S_R", "43, 41, 37 Hz", ", ".join(f"{x:.1f}" for x in f) + " Hz", f[0] > f[1] > f[2])
        check("a longer advance gives a faster blow (up to 28.5 mm)", "7.507, 7.740, 7.705 m/s",
              ", ".join(f"{x:.3f}" for x in v) + " m/s", v[1] > v[0])
        within = all(abs(r["velocity_error"]) <= 0.03 and abs(r["frequency_error_Hz"]) <= 2 and abs(r["power_error"]) <= 0.05
                     for r in ok)
        check("the S_R table within 3 % in velocity, 2 Hz and 5 % in power", "(the goal for a calibrated set)",
              "; ".join(f"{r['S_R_mm']:g} mm: {r['velocity_error']:+.1%}, {r['frequency_error_Hz']:+.1f} Hz, {r['power_error']:+.1%}"
                        for r in ok), within)
    ph = [r for r in st.ph_study if r["status"] == "ok"]
    if len(ph) == 3:
        e = [r["impact_energy_J"] for r in ph]
        pw = [r["impact_power_kW"] for r in ph]
        check("a higher pre-charge raises impact performance", PAPER_SAYS["ph"],
              f"energy {e[0]:.1f} -> {e[2]:.1f} J ({e[2] / e[0] - 1:+.1%}), power {pw[0]:.2f} -> {pw[2]:.2f} kW "
              f"({pw[2] / pw[0] - 1:+.1%}) from 6 to 8 MPa", e[2] > e[0] and pw[2] > pw[0])
    imp = {r["design"]: r for r in st.improvement if r["status"] == "ok"}
    if len(imp) == 2:
        a, b = imp["as built"], imp["improved"]
        check("the improved design raises impact energy and power", "noticeably",
              f"energy {a['impact_energy_J']:.1f} -> {b['impact_energy_J']:.1f} J ({b['impact_energy_J'] / a['impact_energy_J'] - 1:+.1%}), "
              f"power {a['impact_power_kW']:.2f} -> {b['impact_power_kW']:.2f} kW ({b['impact_power_kW'] / a['impact_power_kW'] - 1:+.1%})",
              b["impact_energy_J"] > a["impact_energy_J"] and b["impact_power_kW"] > a["impact_power_kW"])
        check("the as-built piston strikes the casing", "it overran its design stroke",
              f"{a['casing_strikes_per_blow']:.2f} strikes a blow at {a['casing_strike_velocity_m_s']:.2f} m/s "
              f"(stroke {a['stroke_mm']:.1f} mm, S_max {a['max_stroke_mm']:.1f} mm)", a["casing_strikes_per_blow"] > 0)
        check("the improved piston stays within its design stroke", "it does",
              f"stroke {b['stroke_mm']:.1f} mm of S_max {b['max_stroke_mm']:.1f} mm, {b['casing_strikes_per_blow']:.2f} strikes a blow",
              b["casing_strikes_per_blow"] == 0)
    out += cycle_checks(st.runs["cycle"])
    return out


def cycle_checks(r) -> list[dict]:
    """The paper's statements about one cycle, on a run with series: rebound, secondary impact,
    return after the impact, the signal chamber fed near impact, trapped, drained, the blow."""
    m = r.metrics()
    p = r.params
    out = []

    def check(name, paper, shows, holds):
        out.append({"check": name, "paper": paper, "model": shows, "holds": holds})

    check("the piston rebounds from the shank", "it rebounds (1-D waves)", f"rebound {m['rebound_velocity_m_s']:.2f} m/s",
          (m["rebound_velocity_m_s"] or 0) > 0)
    check("a secondary impact when the valve has not finished switching", "follows when the valve is late",
          f"{m['secondary_impacts_per_blow']:.2f} secondary impacts a blow; the spool reaches the return position "
          f"{m['valve_switch_impact_ms']:.2f} ms after the stroke signal", None)
    check("the piston returns soon after the impact", "within 0.7 ms", f"contact {m['contact_time_ms']:.2f} ms",
          (m["contact_time_ms"] or np.inf) <= 0.7)
    check("the rock yields a little", "the piston penetrates a little", f"penetration {m['penetration_mm']:.3f} mm a blow",
          (m["penetration_mm"] or 0) > 0)
    check("valve switching times", "2.5 ms (return stroke), 2.7 ms (impact stroke)",
          f"{m['valve_switch_return_ms']:.2f} / {m['valve_switch_impact_ms']:.2f} ms (signal to 95 % of the spool's travel)", None)
    s = r.series
    b = r.blows
    if s is not None and len(b) >= 2:
        t0, t1 = b["time"].values[-2], b["time"].values[-1]
        w = s[(s.time >= t0) & (s.time <= t1)]
        x, pc, ps = w.piston_position.values, w.control_pressure.values, w.supply_pressure.values
        s_r, s_s = p["return_signal_position_m"], p["stroke_signal_position_m"]
        top = int(np.argmax(x))
        trapped = (np.arange(len(x)) < top) & (x > s_s + p["signal_hole_diameter_m"]) & (x < s_r)
        after = (np.arange(len(x)) > top) & (x > s_s + p["signal_hole_diameter_m"]) & (x < s_r)
        if trapped.any() and after.any():
            held = float(np.median(pc[trapped]))
            drained = float(np.median(pc[after]))
            check("the signal chamber is fed near impact, trapped on the return, drained at S_R",
                  "fed by the stroke signal, trapped (falls to 9 MPa after the rebound), drained by the return signal",
                  f"trapped at {held / 1e6:.1f} MPa (median, supply {np.median(ps) / 1e6:.1f} MPa), "
                  f"after the return signal {drained / 1e6:.1f} MPa", held > 2 * max(drained, 1e5))
        for key, label in (("front_pressure", "front"), ("rear_pressure", "rear")):
            i = int(np.argmax(w[key].values))
            check(f"where the {label} chamber's pressure peaks", "(shown in the paper's figures)",
                  f"{w[key].values[i] / 1e6:.1f} MPa at x = {x[i] * 1e3:.1f} mm, {(w.time.values[i] - t0) * 1e3:.2f} ms after the impact, "
                  f"piston {'returning' if w.piston_velocity.values[i] > 0 else 'striking'}", None)
    return out


if __name__ == "__main__":  # make paper-calibrated: python -m rockdrill.studies.paper write-as-built PATH
    import sys

    if sys.argv[1:2] != ["write-as-built"] or len(sys.argv) != 3:
        sys.exit("usage: python -m rockdrill.studies.paper write-as-built PATH")
    print(f"paper-as-built: S_max = {write_as_built(sys.argv[2]) * 1e3:.2f} mm")
