"""The full model against physics: the paper's regime, energy conservation, convergence with
tolerance, two integrators, the constant-pressure limit, rebound and secondary impacts."""

import numpy as np
import pytest

import rockdrill as rd
from rockdrill import _core
from rockdrill.design.three_stage import forward

SUMMARY_KEYS = ("impact_velocity_m_s", "frequency_Hz", "impact_energy_J", "impact_power_kW", "stroke_mm")


def test_reference_runs_in_the_papers_regime(reference_run, reference):
    m = reference_run.metrics()
    assert reference_run.steady and m["steady_blows"] >= 50
    assert m["impact_velocity_m_s"] == pytest.approx(7.74, rel=0.05)
    assert abs(m["frequency_Hz"] - 41.0) <= 3.0
    assert 0 < m["stroke_mm"] < reference["S_max"] * 1e3, "the piston stays within its design stroke"
    assert m["impact_power_kW"] == pytest.approx(m["impact_energy_J"] * m["frequency_Hz"] / 1e3, rel=1e-9)
    # the paper's switching times are 2.5-2.7 ms; the model's valve is of that order
    assert 1.5 < m["valve_switch_return_ms"] < 4.0 and 1.5 < m["valve_switch_impact_ms"] < 4.0


def test_start_up_transient_is_not_averaged(reference_run):
    b = reference_run.blows
    first = b.index[b.steady][0]
    assert first > 0, "the first blows are start-up"
    tail = b[b.steady]
    assert tail.impact_velocity.std() / tail.impact_velocity.mean() < 5e-3
    assert reference_run.summary["impact_velocity_m_s"] == pytest.approx(tail.impact_velocity.mean(), rel=1e-12)


def test_energy_audit_closes(reference_run):
    for audit in (reference_run.audit, reference_run.audit_run):
        total = audit.tool_J + sum(audit.losses.values()) + sum(audit.storage.values())
        assert abs(audit.input_J - total) == pytest.approx(abs(audit.residual_J), rel=1e-9, abs=1e-9)
        assert audit.closure_error < 5e-3
        assert all(v >= -1e-6 * audit.input_J for v in audit.losses.values()), audit.losses
    a = reference_run.audit
    # tool energy is what the impacts delivered inside the window (it runs from just before one
    # primary impact to just before another)
    imp = reference_run.impacts
    inside = imp[(imp.time >= a.start_s) & (imp.time < a.end_s)]
    assert a.tool_J == pytest.approx(inside.delivered_energy.sum(), rel=1e-9)
    # input power over the window is the mean supply pressure times the pump flow
    m = reference_run.metrics()
    assert m["hydraulic_input_power_kW"] * 1e3 == pytest.approx(a.input_J / (a.end_s - a.start_s), rel=1e-9)


def test_default_accuracy_is_within_0_2_percent_of_100x_tighter(reference_run, reference):
    rtol, atol = rd.default_tolerances()
    tight = rd.simulate(reference, output_interval=None, rtol=rtol / 100, atol=atol / 100)
    a, b = reference_run.metrics(), tight.metrics()
    for k in SUMMARY_KEYS:
        assert a[k] == pytest.approx(b[k], rel=2e-3), k
    assert tight.steady


def test_two_integrators_agree(reference_run, reference):
    esdirk = rd.simulate(reference, output_interval=None, method="esdirk34")
    a, b = reference_run.metrics(), esdirk.metrics()
    for k in SUMMARY_KEYS:
        assert a[k] == pytest.approx(b[k], rel=2e-3), k


def test_rebound_follows_wave_theory(reference_run, reference):
    d = _core.derived(reference.vector())
    imp = reference_run.impacts
    bounced = imp[imp.velocity > reference["min_bounce_velocity_m_s"]]
    np.testing.assert_allclose(bounced.rebound_velocity, d["rebound_coefficient"] * bounced.velocity, rtol=1e-12)
    assert 0.1 < d["rebound_coefficient"] < 0.4
    # the piston leaves the shank after the wave's round trip (paper: within 0.7 ms)
    assert d["hold_time_s"] < 0.7e-3


def test_late_valve_reset_gives_secondary_impacts(reference, reference_run):
    assert (reference_run.impacts.primary).all()
    late = rd.simulate(reference.replace(stroke_signal_position_m="0.5 mm"), output_interval=None)
    imp = late.impacts
    assert (~imp.primary).sum() > 10
    assert (imp[~imp.primary].velocity < imp[imp.primary].velocity.min()).all()
    assert late.blows.secondary_impacts.sum() > 0
    assert late.summary["period"] == 2, "the late reset makes blows alternate (period doubling)"


IDEAL = dict(
    entrained_air_fraction=0, friction_coefficient=0, eccentricity=0,
    pump_flow_m3_s="3000 L/min", relief_pressure_Pa="14 MPa", relief_override_Pa="20 kPa",
    hp_volume_m3="1 L", hp_precharge_Pa="10 MPa",
    return_back_pressure_Pa="1.5 MPa", return_line_drop_Pa="1 kPa", lp_precharge_Pa="1 MPa",
    return_signal_position_m="20 mm", shank_length_m="0.21 m", rock_stiffness_N_m="0.1 GN/m",
    spool_overlap_m=0,
)
# each level stiffer oil, larger ports, less viscous loss and leakage
LEVELS = [
    dict(oil_bulk_modulus_Pa=1e9, valve_port_diameter_m=0.02, spool_large_diameter_m=0.05, spool_small_diameter_m=0.048, oil_viscosity_Pa_s=3.9e-3, clearance=10e-6),
    dict(oil_bulk_modulus_Pa=1e10, valve_port_diameter_m=0.05, spool_large_diameter_m=0.1, spool_small_diameter_m=0.098, oil_viscosity_Pa_s=3.9e-4, clearance=3e-6),
    dict(oil_bulk_modulus_Pa=1e11, valve_port_diameter_m=0.1, spool_large_diameter_m=0.2, spool_small_diameter_m=0.198, oil_viscosity_Pa_s=3.9e-5, clearance=1e-6),
    dict(oil_bulk_modulus_Pa=1e12, valve_port_diameter_m=0.2, spool_large_diameter_m=0.4, spool_small_diameter_m=0.398, oil_viscosity_Pa_s=3.9e-6, clearance=3e-7),
]


def ideal_errors(reference, level):
    level = dict(level)
    h = level.pop("clearance")
    fits = {n: h for n in ("front_collar_clearance_m", "front_rod_clearance_m", "rear_collar_clearance_m", "rear_rod_clearance_m")}
    q = reference.replace({**IDEAL, **level, **fits})
    r = rd.simulate(q, output_interval=None, valve="ideal", stop_at_steady=True)
    m = r.metrics()
    assert r.steady
    d = _core.derived(q.vector())
    m0 = forward(q["piston_mass_kg"], d["front_area_m2"], d["rear_area_m2"], m["mean_supply_pressure_MPa"] * 1e6,
                 q["return_back_pressure_Pa"], q["return_signal_position_m"], contact_time=d["hold_time_s"],
                 area_middle=d["middle_area_m2"])
    return [abs(m["impact_velocity_m_s"] / m0.v_i - 1), abs(m["frequency_Hz"] / m0.frequency - 1),
            abs(m["stroke_mm"] / (m0.stroke * 1e3) - 1)]


def test_ideal_limit_approaches_the_three_stage_model(reference):
    worst = [max(ideal_errors(reference, level)) for level in LEVELS]
    assert all(b < a for a, b in zip(worst, worst[1:])), f"errors must shrink toward the limit: {worst}"
    assert worst[-1] < 5e-3, worst


def test_bounded_cavitation_keeps_pressures_above_vacuum(reference_run):
    s = reference_run.series
    for c in ("front_pressure", "rear_pressure", "return_signal_pressure", "stroke_signal_pressure", "return_pressure", "supply_pressure"):
        assert s[c].min() > -101_325.0
