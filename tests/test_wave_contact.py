"""The blow as stress waves inside the running drill (`contact_model = "wave"`, the reference):
the per-blow and steady wave metrics, the strain gauge through every blow, the restitution
option kept for comparison."""

import json
import math
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

import rockdrill as rd
from rockdrill import _core

RD = [sys.executable, "-m", "rockdrill.cli"]
WAVE_KEYS = ("energy_to_rock_J", "transfer_efficiency", "transfer_efficiency_with_rebound", "penetration_mm",
             "peak_shank_stress_MPa", "contact_time_ms")


@pytest.fixture(scope="module")
def run():
    return rd.simulate("reference", duration=0.25, output_interval=None, gauge=True)


def test_each_blow_gets_its_waves_and_the_audit_closes(run):
    m = run.metrics()
    for k in WAVE_KEYS:
        assert isinstance(m[k], float) and math.isfinite(m[k]), k
    assert 0 < m["transfer_efficiency"] < m["transfer_efficiency_with_rebound"] < 1
    assert m["energy_balance_error"] < 1e-3
    blows = run.blows
    # the rebound is the waves': the rock's share and the rebound's add up below the impact energy
    rebound_energy = 0.5 * 11.5 * blows["rebound_velocity"] ** 2
    assert (blows["energy_to_rock"] + rebound_energy < blows["impact_energy"]).all()
    assert (blows["penetration"] > 0).all() and (blows["contact_time"] > 0).all()
    # the oil's and the waves' books of the force during contact agree to 0.2 % of the blow
    assert (blows["blow_coupling_error"].abs() < 2e-3 * blows["impact_energy"]).all()


def test_the_gauge_trace_of_every_blow_and_its_wave_energies(run):
    g = run.gauge
    assert set(g.columns) >= {"impact_time", "time", "force", "strain", "incident_force", "reflected_force"}
    assert (g["force"] - g["incident_force"] - g["reflected_force"]).abs().max() < 1e-6 * g["force"].abs().max()
    e = run.gauge_energy()
    assert len(e) == g["impact_time"].nunique()
    blows = run.blows.set_index("time")
    for _, row in e[e["primary"]].iterrows():
        if row["impact_time"] in blows.index:
            # what reached the rock passed the gauge first
            assert row["incident_energy"] > blows.loc[row["impact_time"], "energy_to_rock"]
    assert rd.simulate("reference", duration=0.05, output_interval=None).gauge is None


def test_restitution_is_a_named_option_without_wave_metrics():
    r = rd.simulate(rd.load_params("reference").replace(contact_model="restitution"), duration=0.25, output_interval=None)
    m = r.metrics()
    assert all(m[k] is None for k in WAVE_KEYS)
    e = _core.derived(rd.load_params("reference").vector())["rebound_coefficient"]
    assert (r.blows["rebound_velocity"] / r.blows["impact_velocity"] - e).abs().max() < 1e-9


def test_simulate_json_and_out_carry_the_waves(tmp_path):
    p = subprocess.run(RD + ["simulate", "--duration", "0.2", "--json", "--out", str(tmp_path / "run"), "--plots", "gauge_waves"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    m = json.loads(p.stdout)
    assert all(m[k] is not None for k in WAVE_KEYS)
    for name in ("gauge.parquet", "gauge_waves.png"):
        assert (tmp_path / "run" / name).stat().st_size > 0, name
    assert not (tmp_path / "run" / "gauge.csv").exists(), "the gauge follows --series-format (Parquet by default)"
    head = pq.read_schema(tmp_path / "run" / "gauge.parquet").names
    assert "force [N]" in head and "impact_time [s]" in head
