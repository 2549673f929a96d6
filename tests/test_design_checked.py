"""Design answers a designer can trust: sizing verified by the simulator run here, the design
calculation warning when it works above the relief or away from the simulator, inputs checked
in their display units, the supply impedance in its labelled unit against a hand computation,
the accumulator's verdict."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import rockdrill as rd
from rockdrill.design import accumulator as acc
from rockdrill.design import sizing


def rd_cli(*args, code=0):
    p = subprocess.run([sys.executable, "-m", "rockdrill.cli", *args], capture_output=True, text=True, timeout=600)
    assert p.returncode == code, (p.stdout, p.stderr)
    assert "Traceback" not in p.stderr
    return p


@pytest.fixture(scope="module")
def targets(reference):
    """The reference drill's own simulated blow: a target the model can certainly reach (the
    reference's geometry, area ratio 1.16, is one answer), whatever the model's numbers."""
    m = rd.simulate(reference, duration=1.5, output_interval=None, stop_at_steady=True).metrics()
    return round(m["impact_energy_J"]), round(m["frequency_Hz"], 1)


@pytest.fixture(scope="module")
def sized(reference, targets):
    return sizing.size_checked(reference, targets[1], energy=targets[0])


def test_every_reachable_sized_design_meets_the_targets_in_the_simulator(sized, targets):
    energy, frequency = targets
    reachable = [c for c in sized if c.reachable]
    assert reachable, [c.reason for c in sized]
    for c in reachable:
        # an independent run of the design as written, not the sizing's own numbers
        r = rd.simulate(c.proposal.params, duration=1.5, output_interval=None, stop_at_steady=True)
        m = r.metrics()
        assert r.steady
        assert m["impact_energy_J"] == pytest.approx(energy, rel=0.05), c.label
        assert m["frequency_Hz"] == pytest.approx(frequency, rel=0.05), c.label
        assert c.proposal.params["relief_pressure_Pa"] >= c.proposal.supply_pressure
    for c in sized:
        if not c.reachable:
            assert c.reason and not c.reason.isspace()


def test_size_cli_writes_only_reachable_designs_and_shows_target_linear_simulated(tmp_path, targets):
    energy, frequency = targets
    p = rd_cli("size", "--energy", f"{energy}", "--frequency", f"{frequency}", "--out", str(tmp_path))
    lines = p.stdout.splitlines()
    head = next(ln for ln in lines if "E target" in ln)
    for word in ("E target", "E linear", "E sim", "f target", "f linear", "f sim", "verdict"):
        assert word in head
    ok = sorted(f"design_{ln.split()[0]}.toml" for ln in lines if ln.rstrip().endswith(" ok"))
    assert ok and sorted(f.name for f in tmp_path.glob("design_*.toml")) == ok
    for name in ok:  # each written design meets the targets in the simulator
        m = rd.simulate(rd.load_params(tmp_path / name), duration=1.5, output_interval=None, stop_at_steady=True).metrics()
        assert abs(m["impact_energy_J"] / energy - 1) <= 0.05 and abs(m["frequency_Hz"] / frequency - 1) <= 0.05


def test_unreachable_targets_are_one_line_errors():
    # 5000 J at 41 Hz is 205 kW of impact power from a 140 L/min pump at 20 MPa (47 kW): out of reach
    bad = rd_cli("size", "--energy", "5000", "--frequency", "41", "--no-progress", code=2)
    assert bad.stderr.startswith("error: ") and len(bad.stderr.strip().splitlines()) == 1
    bad = rd_cli("size", "--energy", "-345", "--frequency", "41", code=2)
    assert "--energy" in bad.stderr and "-345 J" in bad.stderr


def test_design_warns_above_the_relief_and_against_the_simulator(reference):
    relief = reference["relief_pressure_Pa"] / 1e6
    p = rd_cli("design", "--json", "--pressure", f"{relief + 3:g}")
    out = json.loads(p.stdout)
    assert any("exceeds the relief setting" in w for w in out["warnings"])
    assert f"{relief + 3:.2f} MPa" in p.stderr and f"{relief:.2f} MPa" in p.stderr
    below = json.loads(rd_cli("design", "--json", "--pressure", f"{relief - 4:g}").stdout)
    assert not any("exceeds the relief setting" in w for w in below["warnings"])
    # the simulated column is the simulator's own run of the set
    sim = rd.simulate(reference, duration=1.5, output_interval=None, stop_at_steady=True).metrics()
    assert out["simulated"]["impact_velocity_m_s"] == pytest.approx(sim["impact_velocity_m_s"], rel=1e-9)
    for o in (out, below):
        off = abs(sim["impact_velocity_m_s"] / o["impact_velocity_m_s"] - 1)
        assert (off > 0.10) == any("disagrees with the simulator" in w and "impact_velocity_m_s" in w for w in o["warnings"])


@pytest.mark.parametrize("args, fragment", [
    (["design", "--pressure", "-3"], "--pressure = '-3 MPa'"),
    (["design", "--pressure", "nan"], "--pressure = 'nan MPa'"),
    (["design", "--friction", "-5"], "--friction"),
    (["size", "--energy", "345", "--frequency", "inf"], "--frequency"),
    (["accumulator", "--ripple", "0"], "--ripple = '0 MPa'"),
    (["accumulator", "--pressure", "nan"], "--pressure"),
])
def test_design_inputs_are_checked_in_their_display_units(args, fragment):
    bad = rd_cli(*args, code=2)
    assert fragment in bad.stderr


def test_supply_impedance_in_MPa_per_L_min_against_a_hand_computation(reference):
    d = acc.dynamics(reference, 16e6)
    f = 50.0
    w = 2 * math.pi * f
    # by hand from the parameters: gas compliance, line inertance and laminar resistance
    vg = reference["hp_volume_m3"] * (reference["hp_precharge_Pa"] / 16e6) ** (1 / reference["gas_polytropic_exponent"])
    c = vg / (reference["gas_polytropic_exponent"] * 16e6)
    area = math.pi / 4 * reference["acc_line_diameter_m"] ** 2
    inertance = reference["oil_density_kg_m3"] * reference["acc_line_length_m"] / area
    r = 128 * reference["oil_viscosity_Pa_s"] * reference["acc_line_length_m"] / (math.pi * reference["acc_line_diameter_m"] ** 4)
    cs = reference["supply_volume_m3"] / reference["oil_bulk_modulus_Pa"]
    branch = 1j * w * inertance + r + 1 / (1j * w * c)
    z_si = 1 / (1j * w * cs + 1 / branch)  # Pa per m^3/s
    # a flow amplitude of 1 L/min = 1/60000 m^3/s gives z_si / 60000 Pa = z_si / 6e10 MPa
    _, h = d.bode_curves(np.array([f]))["bode_supply_impedance"]
    assert h[0] == pytest.approx(z_si / 6e10, rel=1e-9)
    # and a physical size: well below resonance the node is the two compliances, 1/(w (C + C_s))
    low = 1.0
    _, h_low = d.bode_curves(np.array([low]))["bode_supply_impedance"]
    assert abs(h_low[0]) == pytest.approx(1 / (2 * math.pi * low * (c + cs)) / 6e10, rel=0.01)


def test_accumulator_verdict_on_the_installed_volume_and_bode_plots(reference, tmp_path):
    dv, pressure = 30e-6, 16e6
    need = acc.required_volume(reference, pressure, dv, 1e6)
    assert acc.ripple_with(reference, pressure, dv, need) == pytest.approx(1e6, rel=1e-12)
    a = json.loads(rd_cli("accumulator", "--json", "--pressure", "18", "--ripple", "1", "--out", str(tmp_path)).stdout)
    assert a["installed_meets_ripple_limit"] == (a["required_volume_mL"] <= a["installed_volume_mL"])
    assert (a["ripple_with_installed_MPa"] <= 1.0) == a["installed_meets_ripple_limit"]
    assert ("does NOT meet" in a["verdict"]) != a["installed_meets_ripple_limit"]
    assert (tmp_path / "bode_supply_impedance.png").stat().st_size > 0
    # the simulated ripple is the simulator's own: peak minus trough of the supply over the steady blows
    r = rd.simulate(reference, duration=1.5, output_interval=None, stop_at_steady=True)
    b = r.blows[r.blows.steady]
    assert a["simulated_ripple_MPa"] == pytest.approx((b.peak_supply_pressure - b.min_supply_pressure).mean() / 1e6, rel=1e-9)
    assert a["simulated_meets_ripple_limit"] == (a["simulated_ripple_MPa"] <= 1.0)


def test_linear_vs_nonlinear_too_short_is_a_clear_answer():
    bad = rd_cli("linear-vs-nonlinear", "--duration", "0.05", code=2)
    assert "duration" in bad.stderr and "too short" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
