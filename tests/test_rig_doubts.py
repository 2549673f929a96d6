"""Rig analysis that doubts loudly: implausible results refused with the likely cause (a unit,
a sign, a time base), gaps and missing-sample runs reported with their extent and refused above
the limit unless allowed, sampling too slow for what is asked, and a calibration that failed
never written. On generated recordings (the simulator's curves degraded like a rig's)."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from rockdrill.errors import ParameterError
from rockdrill.rig import ChannelMap, Settings, analyze, generate, read
from rockdrill.rig.calibrate import Free, calibrate

SETTLE, DURATION = 0.4, 0.3


@pytest.fixture(scope="module")
def clean(reference):
    return generate.clean(reference, DURATION, SETTLE)


@pytest.fixture(scope="module")
def degraded(clean):
    return generate.degrade(clean, generate.Degradation(seed=3, missing=0))


def _settings(p):
    return Settings(stroke_signal_position=p["stroke_signal_position_m"], max_stroke=p["max_stroke_m"])


def _csv(path, rec, x_mm=None, time=None, time_header="time [s]"):
    t = rec.time if time is None else time
    df = pd.DataFrame({time_header: t, "piston_position [mm]": rec["piston_position"] * 1e3 if x_mm is None else x_mm,
                       "front_pressure [bar]": rec["front_pressure"][: len(t)] * 1e-5})
    df.to_csv(path, index=False)
    return path


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "rockdrill.cli", *args], capture_output=True, text=True, timeout=600)


def test_the_clean_case_passes_without_doubts(tmp_path, degraded, reference):
    _, s = analyze(read(_csv(tmp_path / "ok.generated.csv", degraded)), reference["piston_mass_kg"], _settings(reference))
    assert s["blows"] >= 8 and s["warnings"] == []


def test_piston_channel_in_the_wrong_unit_is_refused(tmp_path, degraded, reference):
    f = _csv(tmp_path / "unit.csv", degraded)
    cmap = ChannelMap.default().with_overrides(["piston_position=piston_position:m"])  # the file holds mm
    with pytest.raises(ParameterError, match="above 30 m/s.*unit"):
        analyze(read(f, cmap), reference["piston_mass_kg"], _settings(reference))


def test_time_in_the_wrong_unit_is_refused(tmp_path, degraded, reference):
    f = _csv(tmp_path / "ms.csv", degraded, time=degraded.time * 1e3)  # ms values under a [s] header
    with pytest.raises(ParameterError, match="time unit"):
        analyze(read(f), reference["piston_mass_kg"], _settings(reference))


def test_sign_flipped_displacement_is_refused(tmp_path, degraded, reference):
    f = _csv(tmp_path / "flip.csv", degraded, x_mm=-degraded["piston_position"] * 1e3)
    with pytest.raises(ParameterError, match="sign"):
        analyze(read(f), reference["piston_mass_kg"], _settings(reference))


def test_stroke_far_beyond_s_max_or_a_wrong_zero_is_refused(tmp_path, degraded, reference):
    f = _csv(tmp_path / "zero.csv", degraded)
    short = Settings(stroke_signal_position=reference["stroke_signal_position_m"], max_stroke=0.03)  # a drill of S_max 30 mm
    with pytest.raises(ParameterError, match="beyond S_max"):
        analyze(read(f), reference["piston_mass_kg"], short)
    cmap = ChannelMap.from_dict({"channels": {"piston_position": {"source": "piston_position", "zero": -30.0}}})
    with pytest.raises(ParameterError, match="zero"):
        analyze(read(f, cmap), reference["piston_mass_kg"], _settings(reference))


def test_missing_sample_runs_are_reported_and_refused_unless_allowed(tmp_path, degraded, reference):
    x = degraded["piston_position"] * 1e3
    x[1000:1040] = np.nan
    f = _csv(tmp_path / "nan.csv", degraded, x_mm=x)
    with pytest.raises(ParameterError) as e:
        read(f)
    assert "40 samples" in str(e.value) and "--allow-gaps" in str(e.value)
    _, s = analyze(read(f, allow_gaps=True), reference["piston_mass_kg"], _settings(reference))
    assert any("40 samples" in w for w in s["warnings"])
    x = degraded["piston_position"] * 1e3
    x[[500, 2000]] = np.nan  # isolated dropouts: filled, but said
    _, s = analyze(read(_csv(tmp_path / "two.csv", degraded, x_mm=x)), reference["piston_mass_kg"], _settings(reference))
    assert any("misses 2 of" in w for w in s["warnings"])


def test_a_hole_in_the_time_base_is_refused_unless_allowed(tmp_path, degraded, reference):
    keep = np.r_[0:2000, 2300:len(degraded.time)]
    df = pd.DataFrame({"time [s]": degraded.time[keep], "piston_position [mm]": degraded["piston_position"][keep] * 1e3})
    f = tmp_path / "hole.csv"
    df.to_csv(f, index=False)
    with pytest.raises(ParameterError, match="gap"):
        read(f)
    rec = read(f, allow_gaps=True)
    assert np.allclose(np.diff(rec.time), 1 / 20_000, rtol=1e-6)  # resampled onto a uniform base
    assert any("gap" in w for w in rec.meta["warnings"])


def test_too_short_and_too_slow_recordings_are_refused(tmp_path, clean, degraded, reference):
    short = _csv(tmp_path / "short.csv", degraded, x_mm=degraded["piston_position"][:13] * 1e3, time=degraded.time[:13])
    with pytest.raises(ParameterError, match="13 samples"):
        analyze(read(short), reference["piston_mass_kg"], _settings(reference))
    slow = generate.degrade(clean, generate.Degradation(rate=500, anti_alias=200, seed=1, missing=0))
    with pytest.raises(ParameterError, match="500 Hz"):
        analyze(slow, reference["piston_mass_kg"], _settings(reference))


def test_low_sampling_warns_of_nyquist_and_switching_times(clean, reference):
    rec = generate.degrade(clean, generate.Degradation(rate=4_000, anti_alias=1_600, seed=2, missing=0))
    _, s = analyze(rec, reference["piston_mass_kg"], _settings(reference))
    assert any("Nyquist" in w for w in s["warnings"]) and any("switching" in w for w in s["warnings"])


def test_cli_failures_are_one_line_with_exit_code_2(tmp_path, degraded):
    x = degraded["piston_position"] * 1e3
    x[100:200] = np.nan
    f = _csv(tmp_path / "gaps.csv", degraded, x_mm=x)
    p = _cli("analyze", str(f))
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    p = _cli("analyze", str(f), "--allow-gaps", "--json")
    assert p.returncode == 0 and "warning:" in p.stderr
    p = _cli("analyze", str(f), "--rate", "nan")
    assert p.returncode == 2 and "--rate" in p.stderr


def test_calibration_that_failed_is_not_written(tmp_path, degraded, reference, monkeypatch, capsys):
    import rockdrill.rig.calibrate as cal
    from rockdrill import cli
    from rockdrill.errors import SimulationError

    def fails(*args, **kwargs):
        raise SimulationError("step size too small", 0.1, {})

    monkeypatch.setattr(cal, "model_recording", fails)  # every model run fails
    f = _csv(tmp_path / "cal.generated.csv", degraded)
    fit = calibrate(read(f), reference, [Free("rock_stiffness_N_m", 1e9, 2e9, 1.5e9)], max_evaluations=4)
    assert not fit.ok and any("failed" in why for why in fit.problems)
    assert any("undefined" in why for why in fit.problems)
    out = tmp_path / "fitted.toml"
    monkeypatch.setattr(sys, "argv", ["rockdrill", "calibrate", str(f), "--free", "rock_stiffness_N_m", "--max-evaluations", "4",
                                      "--out", str(out)])
    with pytest.raises(SystemExit) as e:
        cli.main()
    err = capsys.readouterr().err
    assert e.value.code == 2 and "no parameter set written" in err and not out.exists()
    # one line of error after the progress bar of the model runs (drawn with carriage returns)
    lines = [line for line in err.replace("\r", "\n").splitlines() if line.strip() and not line.startswith("model runs")]
    assert len(lines) == 1, lines


def test_a_missed_blow_is_reported(tmp_path, degraded, reference):
    from rockdrill.rig import impacts

    rec = read(_csv(tmp_path / "all.generated.csv", degraded))
    t4 = impacts(rec)[4]["time"]
    x = degraded["piston_position"] * 1e3
    near = np.abs(degraded.time - t4) < 6e-3
    x[near] = np.interp(degraded.time[near], degraded.time[~near], x[~near]).max()  # the piston stays up: no blow
    _, s = analyze(read(_csv(tmp_path / "missed.generated.csv", degraded, x_mm=x)), reference["piston_mass_kg"], _settings(reference))
    assert any("a blow missed" in w for w in s["warnings"])
