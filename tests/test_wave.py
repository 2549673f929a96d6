"""One blow as 1-D stress waves: the Python API, the `blow` command, the strain gauge and the
independent NumPy implementation of the wave step."""

import json
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import rockdrill as rd
from rockdrill.params import load
from rockdrill.verification import numpy_model

RD = [sys.executable, "-m", "rockdrill.cli"]


def run(*args, check_code=0):
    p = subprocess.run(RD + list(args), capture_output=True, text=True, timeout=300)
    assert p.returncode == check_code, (p.returncode, p.stdout, p.stderr)
    return p


@pytest.fixture(scope="module")
def reference_blow():
    return rd.blow("reference", 7.75)


def test_a_blow_gives_every_metric_and_closes_its_energy(reference_blow):
    m = reference_blow.metrics()
    for k in rd.BLOW_KEYS:
        assert isinstance(m[k], float) and math.isfinite(m[k]), k
    assert m["energy_balance_error"] < 1e-12
    assert 0 < m["transfer_efficiency"] <= m["transfer_efficiency_with_rebound"] < 1
    assert m["impact_energy_J"] == pytest.approx(0.5 * 11.5 * 7.75**2, rel=1e-12)
    assert m["separated"]
    # the head of the pulse at the gauge: the striking end d2 on the shank, Z_p Z_s/(Z_p + Z_s) v_i
    steel = reference_blow.steel
    z_p, z_s = steel["impedance"][steel["piston_cells"] - 1], steel["impedance"][steel["piston_cells"]]
    force = reference_blow.gauge["force"]
    assert force[force > 0].iloc[0] == pytest.approx(z_p * z_s / (z_p + z_s) * 7.75, rel=1e-12)
    # the rock's compressive reflection comes back onto the contact and adds to it
    assert m["peak_contact_force_kN"] * 1e3 > z_p * z_s / (z_p + z_s) * 7.75


def test_numpy_reference_equals_the_core_on_a_blow(reference_blow):
    p = dict(load("reference"))
    ref = numpy_model.blow(p, 7.75)
    raw = reference_blow._raw
    for k in ("rebound_velocity_m_s", "energy_to_rock_J", "transfer_efficiency", "transfer_efficiency_with_rebound",
              "penetration_m", "peak_rock_force_N", "peak_contact_force_N", "contact_time_s", "peak_shank_stress_Pa", "duration_s"):
        assert ref[k] == pytest.approx(raw[k], rel=1e-9, abs=1e-12), k
    assert ref["secondary_impacts"] == raw["secondary_impacts"] and ref["separated"] == raw["separated"]
    scale = np.max(np.abs(raw["gauge_forward"]))
    assert len(ref["gauge_forward"]) == len(raw["gauge_forward"])
    assert np.max(np.abs(ref["gauge_forward"] - raw["gauge_forward"])) < 1e-9 * scale
    assert np.max(np.abs(ref["gauge_backward"] - raw["gauge_backward"])) < 1e-9 * scale


def test_numpy_reference_equals_the_core_with_rod_bit_and_feed():
    p = load("reference").replace(rod_length_m="1.2 m", bit_mass_kg="3 kg", feed_force_N="12 kN", rock_unloading_factor=3)
    core = rd.blow(p, 8.0)._raw
    ref = numpy_model.blow(dict(p), 8.0)
    for k in ("rebound_velocity_m_s", "energy_to_rock_J", "penetration_m", "peak_rock_force_N", "contact_time_s", "duration_s"):
        assert ref[k] == pytest.approx(core[k], rel=1e-9, abs=1e-12), k


def test_the_gauge_separates_incident_and_reflected_waves_as_a_long_test_rod_does():
    # on a 4 m rod the rock's reflection reaches a gauge 1.5 m from the shank face only after
    # the incident wave has passed: time-windowing the strain gives the incident energy
    p = load("reference").replace(rod_length_m="4 m", gauge_position_m="1.5 m")
    b = rd.blow(p, 7.75)
    g = b.gauge
    c = math.sqrt(210e9 / 7850)
    string = 0.55 + 0.2 + 4.0
    arrival = (string + (string - b.metrics()["gauge_position_mm"] / 1e3)) / c
    before = g[g["time"] < arrival - 1e-6]
    assert np.all(before["reflected_force"] == 0.0)
    area = b._raw["gauge_area_m2"]
    dt = g["time"].iloc[1] - g["time"].iloc[0]
    windowed = area * 210e9 * c * float(np.sum(before["strain"] ** 2)) * dt
    z = b.steel["impedance"][b._raw["steel"]["bar_start"][-1] - 1]
    assert windowed == pytest.approx(float(np.sum(before["incident_force"] ** 2)) * dt / z, rel=1e-9)
    # nearly the whole blow passes before the reflection: all but what stays in piston and shank
    m = b.metrics()
    assert 0.95 * m["impact_energy_J"] < windowed < m["impact_energy_J"]
    # the whole record's incident energy also counts the waves the reflection sends forward again
    assert m["gauge_incident_energy_J"] > windowed


def test_classical_blow_is_the_uniform_piston_on_the_shank():
    drill = rd.blow("reference", 7.75).metrics()
    classical = rd.blow("reference", 7.75, classical=True)
    dx = load("reference")["wave_cell_length_m"]
    assert classical.steel["piston_cells"] == round(11.5 / (7850 * math.pi / 4 * 0.078**2) / dx)
    assert len(classical.steel["bar_start"]) == 3
    assert classical.metrics()["energy_balance_error"] < 1e-12
    assert classical.metrics()["rebound_velocity_m_s"] != pytest.approx(drill["rebound_velocity_m_s"], rel=1e-3)


def test_blow_command_json_out_and_plot(tmp_path):
    m = json.loads(run("blow", "--velocity", "7.75", "--json", "--out", str(tmp_path / "b")).stdout)
    for k in rd.BLOW_KEYS:
        assert isinstance(m[k], (int, float)) and math.isfinite(m[k]), k
    csv = pd.read_csv(tmp_path / "b" / "gauge.csv")
    assert {"time [s]", "strain [-]", "force [N]", "incident_force [N]", "reflected_force [N]"} <= set(csv.columns)
    pq = pd.read_parquet(tmp_path / "b" / "gauge.parquet")
    assert np.allclose(pq["strain [-]"], csv["strain [-]"], rtol=1e-12, atol=0)
    assert (tmp_path / "b" / "waves.png").stat().st_size > 5000
    table = run("blow", "--velocity", "7.75", "--classical").stdout
    assert "energy to rock" in table and "classical" in table


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["blow", "--velocity", "-1"], "velocity"),
        (["blow", "--velocity", "nan"], "velocity"),
        (["blow", "--velocity", "8", "--set", "gauge_position_m=2 m"], "gauge_position_m"),
        (["blow", "--velocity", "8", "--set", "rock_unloading_factor=0.5"], "rock_unloading_factor"),
        (["blow", "--velocity", "8", "--set", "wave_cell_length_m=48 mm"], "wave_cell_length_m"),
        (["blow", "--velocity", "8", "--set", "piston_mass_kg=6"], "piston_mass_kg"),
        (["blow", "--velocity", "8", "--classical", "--set", "gauge_position_m=0.6 m", "--set", "rod_length_m=2 m"], "classical"),
        (["blow", "missing.toml", "--velocity", "8"], "does not exist"),
    ],
)
def test_blow_bad_input_exits_2_with_one_clear_line(args, fragment):
    p = run(*args, check_code=2)
    assert fragment in p.stderr
    assert "Traceback" not in p.stderr and "panicked" not in p.stderr
    assert p.stderr.strip().count("\n") == 0, p.stderr


def test_blow_unwritable_out_is_bad_input(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    p = run("blow", "--velocity", "8", "--out", str(f / "sub"), check_code=2)
    assert "--out" in p.stderr and p.stderr.strip().count("\n") == 0


@pytest.mark.parametrize("command", [["blow", "--velocity", "7", "--set", "rod_length_m=40"],
                                     ["simulate", "--duration", "0.1", "--set", "rod_length_m=20"]])
def test_a_long_blow_stops_at_ctrl_c(tmp_path, command):
    # a 20-40 m string in 0.05 mm cells: 400 000-800 000 cells and about 10^6 steps a blow, an
    # hour's work, most of it inside one solver step for simulate
    import signal
    import time

    cmd = [sys.executable, "-m", "rockdrill.cli", *command, "--set", "wave_cell_length_m=0.05 mm"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    time.sleep(4)  # started and inside the waves
    assert p.poll() is None
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        p.kill()
        raise AssertionError("the blow did not stop within 20 s of Ctrl-C") from None
    assert p.returncode == 130 and "Traceback" not in err, err  # as simulate and the studies end at Ctrl-C
