"""Linear theory against the full model: the same design through both, side by side; and the
sequence of ever more ideal drills (stiff oil, large ports, no friction or leakage, constant
supply, ideal valve) along which the full model converges to the three-stage model."""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..errors import ParameterError
from ..params import ParameterSet
from . import calculator, three_stage

# the constant-pressure limit: constant supply (large pump, stiff relief, big accumulator) and
# return pressure, no friction, no rebound
IDEAL = dict(
    entrained_air_fraction=0, friction_coefficient=0, eccentricity=0,
    pump_flow_m3_s="3000 L/min", relief_pressure_Pa="14 MPa", relief_override_Pa="20 kPa",
    hp_volume_m3="1 L", hp_precharge_Pa="10 MPa",
    return_back_pressure_Pa="1.5 MPa", return_line_drop_Pa="1 kPa", lp_precharge_Pa="1 MPa",
    return_signal_position_m="20 mm", shank_length_m="0.21 m", rock_stiffness_N_m="0.1 GN/m",
    spool_overlap_m=0, passage_model="none",
    # the theory's blow: the piston stops dead at impact (the closed form's e = 0 on this soft rock)
    contact_model="restitution",
    # a long, rough accumulator line damps the supply node's ringing against it
    acc_line_diameter_m="10 mm", acc_line_length_m="100 mm", acc_line_friction_factor=0.1,
)
# each level stiffer oil, larger ports, less viscous loss and leakage
LEVELS = [
    dict(oil_bulk_modulus_Pa=1e9, valve_port_diameter_m=0.02, spool_large_diameter_m=0.05, spool_small_diameter_m=0.048, oil_viscosity_Pa_s=3.9e-3, clearance=10e-6),
    dict(oil_bulk_modulus_Pa=1e10, valve_port_diameter_m=0.05, spool_large_diameter_m=0.1, spool_small_diameter_m=0.098, oil_viscosity_Pa_s=3.9e-4, clearance=3e-6),
    dict(oil_bulk_modulus_Pa=1e11, valve_port_diameter_m=0.1, spool_large_diameter_m=0.2, spool_small_diameter_m=0.198, oil_viscosity_Pa_s=3.9e-5, clearance=1e-6),
]
# (A fourth level, 1e12 Pa oil with 0.2 m ports, no longer starts: the solver's Newton iterations
# fail in the first half millisecond since the paper's valve and passages came in.)
# The stiffest level's Newton iterations fail at most tolerances near the default (5 of 6
# rtols from half to 1.25 times the default, at the default atol 1e-3, on the old and the new
# accumulator law alike); at atol 3e-5 all of 5 rtols from half to twice the default pass.
IDEAL_ATOL = 3e-5
# the piston fits and the spool clearance (its leakage Qu1 joins supply and return)
FITS = ("front_collar_clearance_m", "front_rod_clearance_m", "rear_collar_clearance_m", "rear_rod_clearance_m", "spool_clearance_m")
COMPARED = ("impact_velocity_m_s", "frequency_Hz", "stroke_mm", "impact_energy_J", "impact_power_kW")


def ideal_drill(base: ParameterSet, level: dict) -> ParameterSet:
    level = dict(level)
    h = level.pop("clearance")
    # the enlarged spool keeps the reference's ratio of control area to net land area
    net = lambda d6, d7: np.pi / 4 * (d6 ** 2 - d7 ** 2)  # noqa: E731
    ratio = base["control_area_m2"] / net(base["spool_large_diameter_m"], base["spool_small_diameter_m"])
    area = ratio * net(level["spool_large_diameter_m"], level["spool_small_diameter_m"])
    return base.replace({**IDEAL, **level, **{n: h for n in FITS}, "control_area_m2": area})


def ideal_limit(base: ParameterSet, levels=LEVELS):
    """Per level: the full model (ideal valve) and the three-stage model at the same pressures."""
    import pandas as pd

    from ..simulation import simulate

    rows = []
    for k, level in enumerate(levels):
        q = ideal_drill(base, level)
        r = simulate(q, output_interval=None, valve="ideal", stop_at_steady=True, atol=IDEAL_ATOL)
        m = r.metrics()
        d = _core.derived(q.vector())
        m0 = three_stage.forward(q["piston_mass_kg"], d["front_area_m2"], d["rear_area_m2"], m["mean_supply_pressure_MPa"] * 1e6,
                                 q["return_back_pressure_Pa"], q["return_signal_position_m"], contact_time=d["hold_time_s"],
                                 area_middle=d["middle_area_m2"])
        linear = {"impact_velocity_m_s": m0.v_i, "frequency_Hz": m0.frequency, "stroke_mm": m0.stroke * 1e3,
                  "impact_energy_J": m0.energy, "impact_power_kW": m0.power / 1e3}
        row = {"level": k, "bulk_modulus_MPa": level["oil_bulk_modulus_Pa"] / 1e6, "steady": r.steady}
        for key in COMPARED:
            row[f"{key} full"] = m[key]
            row[f"{key} linear"] = linear[key]
            row[f"{key} error"] = m[key] / linear[key] - 1
        row["worst_error"] = max(abs(row[f"{key} error"]) for key in ("impact_velocity_m_s", "frequency_Hz", "stroke_mm"))
        rows.append(row)
    return pd.DataFrame(rows)


def reversal_delay(result) -> float:
    """Mean time from the return signal opening to the spool crossing mid-stroke (the ports
    cross and the forces reverse), over the steady blows, from the time series."""
    s = result.series
    p = result.params
    x, y, t = s["piston_position"].to_numpy(), s["spool_position"].to_numpy(), s["time"].to_numpy()
    sr, half = p["return_signal_position_m"], p["spool_stroke_m"] / 2
    t_first = float(result.blows.time[result.blows.steady].iloc[0]) if result.steady else t[len(t) // 2]
    delays = []
    opens = np.nonzero((x[:-1] < sr) & (x[1:] >= sr) & (t[:-1] > t_first))[0]
    for i in opens:
        after = np.nonzero((y[i:-1] < half) & (y[i + 1:] >= half))[0]
        if len(after):
            delays.append(t[i + after[0]] - t[i])
    return float(np.mean(delays)) if delays else float("nan")


def side_by_side(params: ParameterSet, duration: float = 3.0):
    """The full model, the linear theory with the valve's reversal delay and friction measured in
    or estimated from the full model, and the classical model (instantaneous valve, no
    friction, no rebound), at the full model's mean supply and return pressures."""
    import pandas as pd

    from ..simulation import simulate

    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", f"{duration:g} s", "must be a positive number of seconds")
    r = simulate(params, duration=duration, output_interval=5e-5)
    m = r.metrics()
    if m.get("impact_velocity_m_s") is None or m["blows"] < 5:
        raise ParameterError("duration", f"{duration:g} s", f"too short: the run holds {m['blows']} blows in {m['simulated_s']:.3g} s; "
                             "the comparison needs a few settled ones (about 1 s at least, 3 s by default)")
    s = r.series
    window = s.time >= (r.audit.start_s if r.audit else 0.0)
    p_s = m["mean_supply_pressure_MPa"] * 1e6
    p_t = float(s.return_pressure[window].mean())
    t_v = reversal_delay(r)
    if not math.isfinite(t_v):
        raise ParameterError("duration", f"{duration:g} s", "too short to measure the valve's reversal delay over settled blows")
    friction = calculator.estimated_friction(params, p_s, p_t, 0.5 * m["impact_velocity_m_s"])
    machine = calculator.Machine.of(params)
    lin = calculator.forward(machine, p_s, p_t, t_v, friction=friction, check_stroke=False)
    cls = calculator.classical(params, p_s, p_t, contact_time=machine.contact_time)
    rows = [
        ("impact velocity [m/s]", m["impact_velocity_m_s"], lin.impact_velocity, cls.v_i),
        ("frequency [Hz]", m["frequency_Hz"], lin.frequency, cls.frequency),
        ("impact energy [J]", m["impact_energy_J"], lin.energy, cls.energy),
        ("impact power [kW]", m["impact_power_kW"], lin.power / 1e3, cls.power / 1e3),
        ("total stroke [mm]", m["stroke_mm"], lin.stroke * 1e3, cls.stroke * 1e3),
        ("rebound velocity [m/s]", m["rebound_velocity_m_s"], lin.rebound_velocity, 0.0),
        ("ideal flow / input flow [L/min]", m["hydraulic_input_power_kW"] * 1e3 / p_s * 6e4, lin.ideal_flow * 6e4, cls.flow * 6e4),
    ]
    table = pd.DataFrame(rows, columns=["metric", "full model", "linear (delay, friction)", "classical"])
    table.attrs["full_model"] = m  # its metrics: the caller says whether they are steady
    assumptions = {"supply_pressure_MPa": p_s / 1e6, "return_pressure_MPa": p_t / 1e6, "reversal_delay_ms": t_v * 1e3,
                   "friction_N": friction}
    return table, assumptions


def plot_limit(table, ax=None):
    """Worst relative error of the full model against the three-stage model, per level."""
    import matplotlib.pyplot as plt

    from ..labels import metric_label

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogy(table.bulk_modulus_MPa, table.worst_error.abs(), "o-", label="worst of v_i, f, stroke")
    for key, style in (("impact_velocity_m_s", "s--"), ("frequency_Hz", "^--"), ("stroke_mm", "v--")):
        ax.semilogy(table.bulk_modulus_MPa, table[f"{key} error"].abs(), style, alpha=0.6, label=metric_label(key, unit=False))
    ax.set_xscale("log")
    ax.set_xlabel("oil bulk modulus of the level [MPa] (ports larger, losses smaller along with it)")
    ax.set_ylabel("|full / linear - 1|")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return ax
