"""Rig recordings on honest data: the simulator's curves degraded like a rig's (sample rate,
anti-alias filter, noise, quantisation, offset, jitter, missing samples), written in every format
by the format's library, read back and analysed against the known truth; bad files; calibration
recovering perturbed parameters. Everything here is generated data and labelled so."""

import subprocess
import sys

import numpy as np
import pytest

import rockdrill as rd
from rockdrill.errors import ParameterError
from rockdrill.rig import ChannelMap, Settings, analyze, generate, read, velocity
from rockdrill.rig.calibrate import Free, calibrate
from rockdrill.rig.compare import compare
from rockdrill.rig.recording import Recording

SETTLE, DURATION = 0.5, 0.6


@pytest.fixture(scope="module")
def truth(reference):
    r = rd.simulate(reference, duration=SETTLE + DURATION, output_interval=None)
    imp = r.impacts[(r.impacts.time > SETTLE) & r.impacts.primary]
    return {"v": imp.velocity.iloc[1:].mean(), "f": 1 / np.diff(imp.time).mean()}


@pytest.fixture(scope="module")
def degraded(reference):
    return generate.degrade(generate.clean(reference, DURATION, SETTLE), generate.Degradation(seed=5))


@pytest.mark.parametrize("suffix", [".csv", ".mat", "v73.mat", ".tdms", ".uff", ".mf4"])
def test_every_format_recovers_velocity_and_frequency(tmp_path, degraded, truth, reference, suffix):
    path = tmp_path / f"rig{suffix}"
    written = generate.write_mat73(degraded, path) if suffix == "v73.mat" else generate.write(degraded, path)
    assert written == path  # where it was asked for; the file itself says it is generated
    rec = read(written)
    assert rec.label == "generated"
    assert rec.rate == pytest.approx(20_000, rel=1e-3)
    blows, s = analyze(rec, reference["piston_mass_kg"], Settings(stroke_signal_position=reference["stroke_signal_position_m"]))
    assert s["blows"] >= 20
    assert s["impact_velocity_m_s"] == pytest.approx(truth["v"], rel=0.01)
    assert s["frequency_Hz"] == pytest.approx(truth["f"], rel=0.005)
    assert list(blows.columns) == [f for f, _ in rd.simulation.layout()["blow_fields"]]


def test_velocity_method_has_its_stated_bandwidth():
    # a 200 Hz sine sampled at 20 kHz: the 2 kHz low-pass plus central differences keeps the
    # velocity amplitude (error < 0.5 %); a 6 kHz component is removed
    t = np.arange(0, 0.1, 1 / 20_000)
    x = 0.01 * np.sin(2 * np.pi * 200 * t) + 1e-5 * np.sin(2 * np.pi * 6000 * t)
    rec = Recording(t, {"piston_position": x})
    v = velocity(rec, 2_000)[200:-200]
    assert np.ptp(v) / 2 == pytest.approx(0.01 * 2 * np.pi * 200, rel=5e-3)


def test_channel_map_sign_zero_absolute_and_rate(tmp_path, degraded):
    import pandas as pd

    # a rig file with its own names, the laser counting the other way, absolute pressure, no time
    df = pd.DataFrame({"Laser": -degraded["piston_position"] * 1e3 + 12.0,
                       "P1": (degraded["front_pressure"] + 101_325.0) * 1e-5})
    f = tmp_path / "rig.generated.csv"
    df.to_csv(f, index=False)
    m = tmp_path / "map.toml"
    m.write_text('[time]\nrate = "20 kHz"\n\n[channels.piston_position]\nsource = "Laser"\nunit = "mm"\nsign = -1\nzero = "impact"\n\n'
                 '[channels.front_pressure]\nsource = "P1"\nunit = "bar"\nabsolute = true\n')
    rec = read(f, ChannelMap.load(m))
    x = degraded["piston_position"]
    ok = np.isfinite(x)
    assert np.allclose(rec["piston_position"][ok] + np.percentile(x[ok], 0.5), x[ok], atol=2e-6)
    p = degraded["front_pressure"]
    ok = np.isfinite(p)
    assert np.allclose(rec["front_pressure"][ok], p[ok], atol=2.0)


@pytest.mark.parametrize("suffix, own", [(".csv", "time channel 'time', 20000 Hz"), (".mf4", "time base of channel")])
def test_a_rate_for_a_file_with_its_own_time_is_refused(capsys, tmp_path, degraded, suffix, own):
    from cli_helpers import cli

    f = generate.write(degraded, tmp_path / f"rig{suffix}")
    code, out, err = cli(capsys, "analyze", f, "--rate", "10000")  # it once halved every time the file gave
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("error: --rate = '10000 Hz': is for a file without a time channel") and own in err, err
    assert err.strip().endswith("leave out --rate"), err
    with pytest.raises(ParameterError, match=r"time.rate = '10000 Hz': is for a file without a time channel"):
        read(f, ChannelMap.from_dict({"time": {"rate": "10 kHz"}, "channels": {"piston_position": {"source": "piston_position"}}}))
    # a file without time takes the rate
    import pandas as pd

    bare = tmp_path / "bare.generated.csv"
    pd.DataFrame({"piston_position [mm]": degraded["piston_position"] * 1e3}).to_csv(bare, index=False)
    code, out, err = cli(capsys, "analyze", bare, "--rate", "20000", "--json")
    assert code == 0, err


def _write_csv(path, text):
    path.write_text(text)
    return path


def _write_bytes(path, data):
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("make, fragment", [
    (lambda d: _write_csv(d / "a.csv", "time [s],front_pressure [bar]\n" + "\n".join(f"{i * 1e-4},{i}" for i in range(50))), "no channel 'piston_position'"),
    (lambda d: _write_csv(d / "b.csv", "time [s],piston_position [mm]\n" + "\n".join(f"{(i % 20) * 1e-4},{i}" for i in range(50))), "not increasing"),
    (lambda d: _write_csv(d / "c.csv", "time [s],piston_position [furlongs per fortnight squared]\n" + "\n".join(f"{i * 1e-4},{i}" for i in range(50))), "piston_position"),
    (lambda d: _write_csv(d / "d.csv", "time [s],piston_position [kPa]\n" + "\n".join(f"{i * 1e-4},{i}" for i in range(50))), "not a length"),
    (lambda d: _write_csv(d / "e.csv", "time [s],piston_position [mm]\n0,1\n1e-4,2\n"), "truncated"),
    (lambda d: _write_bytes(d / "f.tdms", b"TDSm\x00\x01garbage"), "TDMS"),
    (lambda d: _write_bytes(d / "g.mf4", b"MDF     4.10garbage" * 3), "cannot be read as MDF"),
    (lambda d: _write_bytes(d / "h.mat", b"MATLAB 5.0 MAT-file" + b"\x00" * 40), "cannot be read as MAT"),
    (lambda d: _write_bytes(d / "i.wav", b"RIFF"), "unknown format"),
    (lambda d: d / "missing.csv", "does not exist"),
])
def test_bad_files_get_one_clear_error(tmp_path, make, fragment):
    path = make(tmp_path)
    with pytest.raises(ParameterError) as e:
        read(path)
    assert fragment in str(e.value) and str(path) in str(e.value)


def test_mismatched_lengths_and_truncated_binary_files(tmp_path, degraded):
    from scipy.io import savemat

    f = tmp_path / "m.mat"
    savemat(f, {"time": degraded.time, "piston_position": degraded["piston_position"][:-7] * 1e3, "units": {"piston_position": "mm"}})
    with pytest.raises(ParameterError, match="mismatched lengths"):
        read(f)
    good = generate.write(degraded, tmp_path / "t.tdms")
    cut = tmp_path / "cut.generated.tdms"
    cut.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 3])
    with pytest.raises(ParameterError) as e:
        read(cut)
    assert str(cut) in str(e.value)
    # a truncated MDF4: one line, and no traceback from asammdf's half-made object when it is collected
    good = generate.write(degraded, tmp_path / "t.mf4")
    cut = tmp_path / "cut.generated.mf4"
    cut.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    p = subprocess.run([sys.executable, "-m", "rockdrill.cli", "analyze", str(cut)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and p.stderr.startswith("error: file = ") and p.stderr.strip().count("\n") == 0, p.stderr


def test_compare_with_the_model_that_made_the_recording(tmp_path, degraded, reference):
    rec = read(generate.write(degraded, tmp_path / "c.csv"))
    table, rig, model, _ = compare(rec, reference, anti_alias=8000)
    t = table.set_index("metric")
    for k in ("impact_velocity_m_s", "frequency_Hz", "stroke_mm", "impact_power_kW"):
        assert abs(t.loc[k, "in_spreads"]) < 3, (k, t.loc[k].to_dict())
    assert {"rig", "rig_spread", "model", "difference"} <= set(table.columns)


def test_calibration_recovers_perturbed_parameters(tmp_path, reference):
    # on the restitution contact, whose rebound is a smooth function of the rock stiffness: with
    # the wave contact it acts through the cells of the wave model and the cost has kinks there
    # (the calibration of issue 13 found one), which a derivative-based fit cannot pass
    reference = reference.replace(contact_model="restitution")
    truth = reference.replace(rock_stiffness_N_m="2.2 GN/m", discharge_coefficient=0.66)
    rec = read(generate.write(generate.degrade(generate.clean(truth, 0.6, 0.4)), tmp_path / "cal.csv"))
    fit = calibrate(rec, reference, [Free("rock_stiffness_N_m", 0.8e9, 3e9, 1.5e9), Free("discharge_coefficient", 0.5, 0.8, 0.6)],
                    anti_alias=8000)
    assert fit.values["rock_stiffness_N_m"] == pytest.approx(2.2e9, rel=0.03)
    assert fit.values["discharge_coefficient"] == pytest.approx(0.66, rel=0.01)
    assert fit.cost_after < 0.05 * fit.cost_before
    assert fit.params.entries["discharge_coefficient"].provenance == "calibrated"
    assert all(u > 0 for u in fit.uncertainty.values())
    assert fit.ok, fit.problems


def test_rig_cli(tmp_path, degraded):
    path = generate.write(degraded, tmp_path / "cli.csv")
    p = subprocess.run([sys.executable, "-m", "rockdrill.cli", "analyze", str(path)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and "GENERATED" in p.stdout, p.stderr
    bad = subprocess.run([sys.executable, "-m", "rockdrill.cli", "analyze", str(tmp_path / "nope.tdms")], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "does not exist" in bad.stderr and "Traceback" not in bad.stderr
    blocked = tmp_path / "a_file"
    blocked.write_text("")
    out = subprocess.run([sys.executable, "-m", "rockdrill.cli", "compare-rig", str(path), "--out", str(blocked / "sub")],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "--out" in out.stderr and "cannot be written" in out.stderr and "Traceback" not in out.stderr
