"""The paper's differential valve over a running cycle: its one control chamber is fed near the
impact, trapped on the return, drained at S_R (docs/model/valve.md); and the two-pilot valve as the
named alternative."""

import numpy as np
import pytest

import rockdrill as rd


def _steady_cycles(run, n=4):
    """Series rows of the last `n` whole blow cycles."""
    t = run.blows["time"].to_numpy()
    s = run.series
    return s[(s.time >= t[-n - 1]) & (s.time < t[-1])]


def test_control_chamber_is_fed_trapped_and_drained(reference_run, reference):
    s = _steady_cycles(reference_run)
    x, v = s.piston_position.to_numpy(), s.piston_velocity.to_numpy()
    pc, ps, pt = s.control_pressure.to_numpy(), s.supply_pressure.to_numpy(), s.return_pressure.to_numpy()
    x_s, s_r = reference["stroke_signal_position_m"], reference["return_signal_position_m"]
    hole = reference["signal_hole_diameter_m"]
    span = ps - pt
    # on the return, between the closed stroke signal and S_R: trapped high (the spool's balance
    # level is (p_s + p_t)/2 with A1 = 2 (A6 - A7))
    trapped = (v > 0.5) & (x > x_s + hole) & (x < s_r - 1e-3)
    assert trapped.sum() > 50
    assert np.all(pc[trapped] > pt[trapped] + 0.3 * span[trapped]), pc[trapped].min()
    # on the impact stroke from S_R down to the stroke signal: drained to the return pressure
    drained = (v < -0.5) & (x > x_s + 0.5e-3) & (x < s_r)
    assert drained.sum() > 50
    assert np.all(np.abs(pc[drained] - pt[drained]) < 0.15 * span[drained]), np.abs(pc[drained] - pt[drained]).max()
    # fed near the impact: the control chamber rises to near the supply before the blow
    near_impact = (v < -0.5) & (x < 0.5 * x_s)
    assert np.median(pc[near_impact] / ps[near_impact]) > 0.6


def test_the_valve_reverses_between_the_holes_as_the_cycle_needs(reference_run, reference):
    s = _steady_cycles(reference_run)
    y, x, v = s.spool_position.to_numpy(), s.piston_position.to_numpy(), s.piston_velocity.to_numpy()
    stroke = reference["spool_stroke_m"]
    # at the top of the stroke (braking then impact acceleration) the spool is in the impact position
    top = x > 0.95 * x.max()
    assert np.all(y[top] > 0.9 * stroke)
    # early in the return it is in the return position (held by the trapped control chamber)
    early = (v > 0.5) & (x > reference["stroke_signal_position_m"] + 2e-3) & (x < 0.5 * reference["return_signal_position_m"])
    assert np.all(y[early] < 0.25 * stroke)


def test_double_pilot_topology_runs_and_balances(reference):
    r = rd.simulate(reference.replace(valve_topology="double_pilot"), duration=0.6)
    m = r.metrics()
    assert m["steady_blows"] >= 5 and 20 < m["frequency_Hz"] < 60
    assert r.audit.closure_error < 5e-3
    # its pilot 2 is a live chamber; in the differential valve that state stays constant
    assert r.blows["peak_stroke_signal_pressure"].max() > 1e6


def test_passages_carry_the_chamber_flows(reference_run, reference):
    s = _steady_cycles(reference_run)
    area = np.pi / 4 * reference["passage_diameter_m"] ** 2
    # the piston's displacement flow passes the 10 mm passages at tens of m/s (docs/model/valve.md)
    u = s.rear_passage_flow.abs().max() / area
    assert 30 < u < 150, u
    assert reference_run.audit.losses["passages"] > 0.05 * reference_run.audit.input_J
