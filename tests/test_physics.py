"""The full model against physics: the paper's regime, energy conservation, convergence with
tolerance, two integrators, the constant-pressure limit, rebound and secondary impacts."""

import numpy as np
import pytest

import rockdrill as rd
from rockdrill import _core
from rockdrill.design import versus

SUMMARY_KEYS = ("impact_velocity_m_s", "frequency_Hz", "impact_energy_J", "impact_power_kW", "stroke_mm")


def power_from_impacts(run, params) -> float:
    """Impact power over the steady blows from the impact table alone: the kinetic energy the
    primary impacts bring, over the time from the impact before the first steady one to the last."""
    b = run.blows[run.blows.steady]
    imp = run.impacts[run.impacts.primary]
    t0, t1 = b.time.iloc[0], b.time.iloc[-1]
    inside = imp[(imp.time >= t0) & (imp.time <= t1)]
    assert len(inside) == len(b)
    before = imp.time[imp.time < t0].iloc[-1]
    return 0.5 * params["piston_mass_kg"] * (inside.velocity ** 2).sum() / (t1 - before)


def test_reference_runs_steadily_within_its_stroke(reference_run, reference):
    # the paper's machine with its valve and passages, uncalibrated: the README compares its
    # figures with the paper's (6.59 against 7.74 m/s); here only what must hold of any run
    m = reference_run.metrics()
    assert reference_run.steady and m["steady_blows"] >= 50
    assert 30 < m["frequency_Hz"] < 50 and m["impact_velocity_m_s"] > 4
    assert 0 < m["stroke_mm"] < reference["S_max"] * 1e3, "the piston stays within its design stroke"
    assert m["impact_power_kW"] == pytest.approx(power_from_impacts(reference_run, reference) / 1e3, rel=1e-9)
    # the paper's switching times are 2.5-2.7 ms; the model's valve is of that order
    assert 1.5 < m["valve_switch_return_ms"] < 4.0 and 1.5 < m["valve_switch_impact_ms"] < 4.0


def test_start_up_transient_is_not_averaged(reference_run):
    b = reference_run.blows
    first = b.index[b.steady][0]
    assert first > 0, "the first blows are start-up"
    tail = b[b.steady]
    assert reference_run.summary["impact_velocity_m_s"] == pytest.approx(tail.impact_velocity.mean(), rel=1e-12)
    # independent of the blow table the detector reads: in the steady window the state's time
    # series repeats from one cycle to the next, and the first cycle does not
    s, t = reference_run.series, b.time.to_numpy()
    phase = np.linspace(0, 1, 400, endpoint=False)

    def cycle(k, column):  # cycle k (impact k-1 to impact k) on a grid of phase
        return np.interp(t[k - 1] + phase * (t[k] - t[k - 1]), s.time, s[column])

    for column in ("piston_position", "spool_position"):
        last = cycle(len(t) - 1, column)
        scale = np.ptp(last)
        assert np.abs(cycle(len(t) - 2, column) - last).max() < 1e-2 * scale, column
        assert np.abs(cycle(1, column) - last).max() > 5e-2 * scale, column


def test_energy_audit_closes(reference_run):
    for audit in (reference_run.audit, reference_run.audit_run):
        assert audit.closure_error < 5e-3
        assert all(v >= -1e-6 * audit.input_J for v in audit.losses.values()), audit.losses
    a = reference_run.audit
    # tool energy is what the impacts delivered inside the window (it runs from just before one
    # primary impact to just before another)
    imp = reference_run.impacts
    inside = imp[(imp.time >= a.start_s) & (imp.time < a.end_s)]
    assert a.tool_J == pytest.approx(inside.delivered_energy.sum(), rel=1e-9)
    # the input the audit integrates with the solver is the time series' input power, integrated
    # by the trapezoid rule over the same window
    s = reference_run.series
    w = s[(s.time >= a.start_s) & (s.time <= a.end_s)]
    assert np.trapezoid(w.input_power, w.time) == pytest.approx(a.input_J, rel=1e-3)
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
    # the reference blow is the waves': each rebound is that of the steel struck at the impact's
    # velocity, less what the oil's forward push takes during the blow (a few tenths of a m/s)
    imp = reference_run.impacts
    last = imp.iloc[-1]
    alone = rd.blow(reference, float(last.velocity)).metrics()
    assert 0.5 * alone["rebound_velocity_m_s"] < last.rebound_velocity < alone["rebound_velocity_m_s"]
    steady = reference_run.blows[reference_run.blows.steady]
    # the piston leaves the shank within the wave's round trips (paper: within 0.7 ms)
    assert (steady["contact_time"] < 0.7e-3).all()
    # the restitution option keeps the closed form
    d = _core.derived(reference.vector())
    assert 0.1 < d["rebound_coefficient"] < 0.4 and d["hold_time_s"] < 0.7e-3


def test_late_valve_reset_gives_secondary_impacts(reference, reference_run):
    assert (reference_run.impacts.primary).all()
    late = rd.simulate(reference.replace(stroke_signal_position_m="0.5 mm"), output_interval=None)
    imp = late.impacts
    assert (~imp.primary).sum() > 10
    assert (imp[~imp.primary].velocity < imp[imp.primary].velocity.min()).all()
    assert late.blows.secondary_impacts.sum() > 0
    # At the default accuracy these blows scatter by about 0.2 %, which an earlier version of
    # this test read as period doubling; at rtol 1e-6 every blow is alike, so no period is asserted.
    assert late.summary["steady"]


def test_ideal_limit_approaches_the_three_stage_model(reference):
    # stiffer oil, larger ports, less friction and leakage, constant supply, ideal valve
    t = versus.ideal_limit(reference)
    assert t.steady.all()
    worst = list(t.worst_error)
    assert all(b < a for a, b in zip(worst, worst[1:])), f"errors must shrink toward the limit: {worst}"
    assert worst[-1] < 5e-3, worst


def test_bounded_cavitation_keeps_pressures_above_vacuum(reference_run):
    s = reference_run.series
    for c in ("front_pressure", "rear_pressure", "control_pressure", "return_pressure", "front_valve_chamber_pressure", "rear_valve_chamber_pressure", "supply_pressure"):
        assert s[c].min() > -101_325.0
