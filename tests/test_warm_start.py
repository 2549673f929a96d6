"""Warm starts and the settled-blows stop: a run from another run's cycle state, a study whose
designs start from the nearest converged design, their metrics against the full 3 s window and
against the same study run in another order."""

import json
import pickle
from dataclasses import replace

import numpy as np
import pytest

import rockdrill as rd
from rockdrill.errors import ParameterError
from rockdrill.result import CycleState
from rockdrill.studies import SerialExecutor, grid, sweep

# the metrics a stopped run is judged by against the full window (benchmarks/steady.py's list)
COMPARED = ["impact_velocity_m_s", "impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm",
            "hydraulic_input_power_kW", "efficiency", "peak_front_pressure_MPa", "peak_rear_pressure_MPa",
            "mean_supply_pressure_MPa", "valve_switch_impact_ms", "valve_switch_return_ms", "energy_to_rock_J",
            "transfer_efficiency", "penetration_mm", "peak_shank_stress_MPa"]


def _deviation(a, b) -> float:
    return max(abs(a[k] / b[k] - 1) for k in COMPARED)


def test_a_run_from_another_runs_cycle_state_starts_on_its_limit_cycle(reference):
    first = rd.simulate(reference, duration=2.0, output_interval=None, stop_at_steady=True)
    cycle = first.cycle
    assert isinstance(cycle, CycleState) and cycle.phase == "primary_impact" and cycle.valve == "dynamic"
    assert cycle.names == tuple(rd.simulation.layout()["states"])
    # plain values: it pickles and goes through JSON
    assert pickle.loads(pickle.dumps(cycle)) == cycle
    assert CycleState.from_dict(json.loads(json.dumps(cycle.as_dict()))) == cycle
    warm = rd.simulate(reference, duration=2.0, output_interval=None, stop_at_steady=True, start=cycle)
    m, w = first.metrics(), warm.metrics()
    assert w["stopped_at_steady"] and w["blows"] < m["blows"] / 2, (w["blows"], m["blows"])
    assert _deviation(w, m) < 5e-3
    assert warm.impacts.time.iloc[0] == 0.0 and bool(warm.impacts.primary.iloc[0])


def test_a_bad_start_is_refused_by_name(reference):
    with pytest.raises(ParameterError) as e:
        rd.simulate(reference, duration=0.05, start={"phase": "primary_impact"})
    assert e.value.name == "start" and "CycleState" in str(e.value)
    cycle = rd.simulate(reference, duration=0.3, output_interval=None).cycle
    other = replace(cycle, names=cycle.names[:-1], values=cycle.values[:-1])
    with pytest.raises(ParameterError) as e:
        rd.simulate(reference, duration=0.05, start=other)
    assert e.value.name == "start" and "this model's are" in str(e.value)
    with pytest.raises(ParameterError) as e:
        rd.simulate(reference, duration=0.05, start=replace(cycle, phase="top_of_stroke"))
    assert "phase" in str(e.value)


@pytest.fixture(scope="module")
def designs():
    return grid(["S_R=27,29.5", "P_H=6,7.5"])


@pytest.fixture(scope="module")
def full_window(designs):
    return sweep(designs, "reference", {"duration": 3.0, "stop_at_steady": False}, SerialExecutor(), progress=False).table


def test_a_warm_started_study_is_within_half_a_percent_of_the_full_window(designs, full_window):
    warm = sweep(designs, "reference", {"duration": 3.0}, SerialExecutor(), progress=False).table
    cold = sweep(designs, "reference", {"duration": 3.0, "warm_start": False}, SerialExecutor(), progress=False).table
    assert warm.steady_state.all() and warm.stopped_at_steady.all()
    # the first design from rest, each of the others from one run before it
    assert (warm.started_from == "rest").sum() == 1 and set(warm.started_from) - {"rest"} <= set(warm.design_id)
    assert warm.simulated_s.mean() < 0.6 * cold.simulated_s.mean()
    for i in range(len(designs)):
        assert _deviation(warm.iloc[i], full_window.iloc[i]) < 5e-3, designs[i]
        assert _deviation(cold.iloc[i], full_window.iloc[i]) < 5e-3, designs[i]


def test_a_warm_started_study_does_not_depend_on_the_order_its_designs_ran_in(designs, full_window):
    forward = sweep(designs, "reference", {"duration": 3.0}, SerialExecutor(), progress=False).table
    backward = sweep(designs[::-1], "reference", {"duration": 3.0}, SerialExecutor(), progress=False).table.iloc[::-1]
    # other chains of starts (the reversed study starts from the last design)
    assert list(forward.started_from) != list(backward.started_from)
    for i in range(len(designs)):
        assert _deviation(forward.iloc[i], backward.iloc[i]) < 5e-3, designs[i]
