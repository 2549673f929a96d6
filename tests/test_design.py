"""The design calculator: forward limits, inverse round trip, the accumulator against the full
model's small-signal response, bad designs."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import fsolve

import rockdrill as rd
from rockdrill import _core
from rockdrill.design import accumulator as acc
from rockdrill.design import calculator as calc
from rockdrill.design import three_stage
from rockdrill.errors import ParameterError
from rockdrill.verification import numpy_model as S  # the state layout


def test_zero_switching_time_no_friction_no_rebound_is_the_three_stage_model(reference):
    m = calc.Machine.of(reference)
    m0 = calc.Machine(**{**m.__dict__, "rebound": 0.0})
    d = calc.forward(m0, 14e6, 1.5e6, 0.0, check_stroke=False)
    ref = three_stage.forward(m.mass, m.area_front, m.area_rear, 14e6, 1.5e6, m.return_signal,
                              contact_time=m.contact_time, area_middle=m.area_middle)
    for a, b in [(d.impact_velocity, ref.v_i), (d.frequency, ref.frequency), (d.stroke, ref.stroke), (d.ideal_flow, ref.flow)]:
        assert a == pytest.approx(b, rel=1e-12)
    assert d.switch_position == pytest.approx(m.return_signal) and d.advance == 0.0


def test_switching_delay_advances_the_reversal_and_rebound_shortens_the_cycle(reference):
    m = calc.Machine.of(reference)
    still = calc.forward(calc.Machine(**{**m.__dict__, "rebound": 0.0}), 16e6, 1.5e6, 1e-3, check_stroke=False)
    bouncing = calc.forward(m, 16e6, 1.5e6, 1e-3, check_stroke=False)
    assert still.advance == pytest.approx(still.signal_velocity * 1e-3 + 0.5 * still.a1 * 1e-6, rel=1e-12)
    assert bouncing.rebound_velocity == pytest.approx(m.rebound * bouncing.impact_velocity, rel=1e-9)
    assert bouncing.frequency > still.frequency
    # the impact signal distance lets the valve reset exactly at impact
    assert still.impact_signal_distance == pytest.approx(still.impact_velocity * 1e-3 - 0.5 * still.a2 * 1e-6)


def test_k_v_is_the_switching_time_over_the_period(reference):
    m = calc.Machine.of(reference)
    d = calc.forward(m, 16e6, 1.5e6, switching_time=None, k_v=0.05, check_stroke=False)
    assert d.switching_time == pytest.approx(0.05 * d.period, rel=1e-9)
    assert d.k_v == pytest.approx(0.05, rel=1e-9)


def test_stroke_limit_and_matching_pressure(reference):
    m = calc.Machine.of(reference)
    d = calc.forward(m, 16e6, 1.5e6, 1e-3, check_stroke=False)
    at_limit = calc.forward(m, 16e6, 1.5e6, 1e-3, return_signal=d.max_return_signal, check_stroke=False)
    assert at_limit.stroke == pytest.approx(m.max_stroke, rel=1e-9)
    p = calc.matching_pressure(m, 1.5e6, 1e-3)
    assert calc.forward(m, p, 1.5e6, 1e-3, check_stroke=False).ideal_flow == pytest.approx(m.pump_flow, rel=1e-8)


def test_no_feasible_stroke_names_the_violated_condition(reference):
    m = calc.Machine.of(reference)
    with pytest.raises(ParameterError) as e:
        calc.forward(m, 16e6, 1.5e6, 1e-3, return_signal=0.045)
    assert e.value.name == "return_signal_position_m" and "beyond S_max" in e.value.rule and "at most" in e.value.rule
    with pytest.raises(ParameterError, match="too low to drive the return stroke"):
        calc.forward(m, 1.6e6, 1.5e6, 1e-3)
    with pytest.raises(ParameterError, match="no feasible design"):
        calc.size(reference, 41.0, energy=3000.0, max_pressure=10e6)


@pytest.mark.parametrize("target", [dict(energy=345.0), dict(velocity=7.0)])
def test_inverse_sizing_round_trips_through_the_forward_model(reference, target):
    proposals = calc.size(reference, 41.0, max_pressure=18e6, return_pressure=1.5e6, switching_time=1.2e-3, **target)
    assert len(proposals) >= 2, "several designs when the answer is not unique"
    v_t = target.get("velocity") or math.sqrt(2 * target["energy"] / reference["piston_mass_kg"])
    for q in proposals:
        d = calc.forward(calc.Machine.of(q.params), q.supply_pressure, 1.5e6, 1.2e-3)
        assert d.impact_velocity == pytest.approx(v_t, rel=1e-6)
        assert d.frequency == pytest.approx(41.0, rel=1e-6)
        assert d.stroke <= reference["S_max"] and d.ideal_flow <= reference["pump_flow_m3_s"] * (1 + 1e-6)
        assert q.supply_pressure <= 18e6 * (1 + 1e-9)
        if q.flow_balanced:
            assert d.ideal_flow == pytest.approx(reference["pump_flow_m3_s"], rel=1e-6)
    assert any(q.flow_balanced for q in proposals) and any(not q.flow_balanced for q in proposals)


def test_sized_design_runs_in_the_simulator(reference, tmp_path):
    from rockdrill.design.export import write_toml

    q = calc.size(reference, 41.0, energy=345.0, max_pressure=18e6, switching_time=1.2e-3)[-1]
    path = write_toml(q.params, tmp_path / "sized.toml")
    again = rd.load_params(path)
    assert again.vector() == pytest.approx(q.params.vector(), rel=1e-15)
    r = rd.simulate(again, duration=0.5, output_interval=None)
    assert len(r.blows) > 5


def test_accumulator_formulas_by_hand(reference):
    d = acc.dynamics(reference, 14e6)
    vg = 208e-6 * (6 / 14) ** (1 / 1.4)  # by hand: 114 mL at 14 MPa
    assert d.gas_volume == pytest.approx(vg, rel=1e-12) and d.gas_volume == pytest.approx(114e-6, abs=0.6e-6)
    inertance = 850 * reference["acc_line_length_m"] / (math.pi / 4 * reference["acc_line_diameter_m"] ** 2)
    assert d.natural_frequency_Hz == pytest.approx(1 / (2 * math.pi * math.sqrt(inertance * vg / (1.4 * 14e6))), rel=1e-12)
    f = np.array([d.natural_frequency_Hz])
    assert abs(d.gas_response(f)[0]) == pytest.approx(1 / (2 * d.damping_ratio), rel=1e-9)
    with pytest.raises(ParameterError, match="pre-charge"):
        acc.dynamics(reference, 5e6)


def test_cycle_excursion_integrates_the_stage_flows(reference):
    m = calc.Machine.of(reference)
    d = calc.forward(m, 16e6, 1.5e6, 1e-3, check_stroke=False)
    # over a whole cycle the stored oil changes by Q T - (A_f + A_r) x_sw; the excursion covers it
    net = m.pump_flow * d.period - d.volume_per_cycle
    assert acc.cycle_excursion(d, m.pump_flow) >= abs(net)
    assert acc.cycle_excursion(d, d.ideal_flow) > 0
    need = acc.required_volume(reference, 16e6, 30e-6, 1e6)
    assert need == pytest.approx(1.4 * 16e6 * 30e-6 / 1e6 * (16 / 6) ** (1 / 1.4), rel=1e-12)


def _rest_equilibrium(p):
    """Piston resting on the shank with the valve in the impact position: the pump's flow leaves
    through the relief valve; solve the pressures and stored volumes for rest."""
    values = p.vector()
    y = np.zeros(S.N_STATES)
    y[S.Y] = p["spool_stroke_m"]
    pressures = [S.PS, S.PF, S.PR, S.PC1, S.PC2, S.PT, S.PA, S.PB]
    free = pressures + [S.VH, S.VL, S.QA, S.QB]
    p_s, p_t = p["relief_pressure_Pa"] + p["relief_override_Pa"], p["return_back_pressure_Pa"]
    stored = lambda v0, p0, pr: v0 * (1 - (p0 / pr) ** (1 / p["gas_polytropic_exponent"]))  # noqa: E731
    guess = np.array([p_s, p_t, p_s, p_s, p_s, p_t, p_t, p_s, stored(p["hp_volume_m3"], p["hp_precharge_Pa"], p_s),
                      stored(p["lp_volume_m3"], p["lp_precharge_Pa"], p_t), 0.0, 0.0])
    scale = np.array([1e6] * 8 + [1e-6, 1e-6, 1e-6, 1e-6])

    def rates(z):
        y[free] = z * scale
        dy, _ = _core.evaluate(values, list(y), "resting")
        dy = np.array(dy)
        return np.concatenate([dy[pressures] / 1e9, dy[[S.QH, S.QL, S.QA, S.QB]] * 1e3])

    z, info, ok, msg = fsolve(rates, guess / scale, full_output=True, xtol=1e-13)
    assert ok == 1, msg
    y[free] = z * scale
    return y


def _jacobian(p, y, mode="resting"):
    values = p.vector()
    n = len(y)
    J = np.zeros((n, n))
    for j in range(n):
        nominal = {S.X: 1e-3, S.V: 1, S.Y: 1e-3, S.W: 1, S.VH: 1e-6, S.QH: 1e-3, S.VL: 1e-6, S.QL: 1e-3, S.QA: 1e-3, S.QB: 1e-3}
        h = 1e-7 * max(abs(y[j]), nominal.get(j, 1e6))
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        J[:, j] = (np.array(_core.evaluate(values, list(yp), mode)[0]) - np.array(_core.evaluate(values, list(ym), mode)[0])) / (2 * h)
    return J


def test_accumulator_resonance_matches_the_full_models_small_signal_response(reference):
    # a return back pressure above the LP pre-charge keeps both accumulators on their gas
    # The accumulator model has one supply node: join the rear chamber to it with a short, wide
    # passage (the paper's 10 x 100 mm one makes the chamber a resonator of its own and moves the
    # supply mode 4 % down)
    p = reference.replace(entrained_air_fraction=0, return_back_pressure_Pa="2 MPa", passage_length_m="1 mm", passage_diameter_m="50 mm")
    y = _rest_equilibrium(p)
    p_s = y[S.PS]
    # the supply node sees the valve chamber P4 and the rear chamber through the open P->P4 port,
    # and the relief valve
    d = _core.derived(p.vector())
    node = p["supply_volume_m3"] + p["valve_chamber_volume_m3"] + p["rear_dead_volume_m3"] + d["rear_area_m2"] * p["max_stroke_m"]
    g_relief = p["pump_flow_m3_s"] / p["relief_override_Pa"]
    pred = acc.dynamics(p, p_s, node_volume=node, node_conductance=g_relief)
    eig = np.linalg.eigvals(_jacobian(p, y))
    osc = eig[np.abs(eig.imag) > 1.0]
    f = np.abs(osc) / (2 * np.pi)
    nearest = f[np.argmin(np.abs(f - pred.supply_resonance_Hz))]
    assert nearest == pytest.approx(pred.supply_resonance_Hz, rel=0.03), (sorted(set(np.round(f, 1))), pred)
    # and the gas/line pair alone has the accumulator's natural frequency
    sub = _jacobian(p, y)[np.ix_([S.VH, S.QH], [S.VH, S.QH])]
    w = np.abs(np.linalg.eigvals(sub))[0]
    assert w / (2 * np.pi) == pytest.approx(acc.dynamics(p, p_s).natural_frequency_Hz, rel=1e-3)


def test_design_cli(tmp_path):
    def rd_cli(*args, code=0):
        p = subprocess.run([sys.executable, "-m", "rockdrill.cli", *args], capture_output=True, text=True, timeout=300)
        assert p.returncode == code, p.stderr
        return p

    done = rd_cli("design", "--json")
    m = json.loads(done.stdout)
    assert m["ideal_flow_L_min"] == pytest.approx(140, rel=1e-6) and m["matched_to_pump_flow"]
    # a linear stroke beyond S_max is the theory's finding about the drill, said with the S_R that would keep it within
    beyond = [w for w in m["warnings"] if "beyond S_max" in w]
    assert bool(beyond) == (m["stroke_mm"] > 57) and all("at most" in w for w in beyond)
    m = json.loads(rd_cli("design", "--json", "--pressure", "16", "--friction", "0", "--switching-time", "0.25").stdout)
    assert m["switch_position_mm"] == pytest.approx(m["return_signal_mm"] + m["advance_mm"]) and m["advance_mm"] > 0
    assert m["switching_time_ms"] == pytest.approx(0.25)  # zero is refused on the CLI (tests/test_inputs.py)
    a = json.loads(rd_cli("accumulator", "--json", "--pressure", "18", "--ripple", "2").stdout)
    assert a["natural_frequency_Hz"] > 0 and a["required_volume_mL"] > 0
    far = rd_cli("design", "--set", "S_R=50")
    assert "beyond S_max" in far.stderr and "S_R would be at most" in far.stderr and "Traceback" not in far.stderr
    bad = rd_cli("accumulator", "--pressure", "3", code=2)
    assert "pre-charge" in bad.stderr
