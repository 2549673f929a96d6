"""The command line as a user meets it: metrics table, the JSON contract, files, bad input."""

import json
import math
import os
import subprocess
import sys

import pandas as pd
import pytest

import rockdrill as rd
from rockdrill.params import specs
from rockdrill.result import METRIC_KEYS

RD = [sys.executable, "-m", "rockdrill.cli"]


def run(*args, check_code=0):
    p = subprocess.run(RD + list(args), capture_output=True, text=True, timeout=300)
    assert p.returncode == check_code, (p.returncode, p.stdout, p.stderr)
    return p


def test_simulate_prints_a_metrics_table():
    out = run("simulate", "--duration", "0.5").stdout
    for label in ("impact velocity", "frequency", "impact power", "total stroke", "energy balance error"):
        assert label in out


def test_json_contract():
    m = json.loads(run("simulate", "--json", "--duration", "1").stdout)
    for k in METRIC_KEYS:
        assert k in m, k
        assert isinstance(m[k], (int, float)) and math.isfinite(m[k]), k
    assert isinstance(m["steady_blows"], int) and m["steady_blows"] > 0
    assert 0 < m["efficiency"] < 1 and 0 <= m["energy_balance_error"] < 5e-3
    # the command prints what the library computes (the power itself is checked from the impact
    # table in test_physics)
    api = rd.simulate(rd.load_params("reference"), duration=1.0, output_interval=None).metrics()
    for k in METRIC_KEYS:
        assert m[k] == pytest.approx(api[k], rel=1e-12), k


def test_set_with_aliases_and_units_changes_the_run():
    base = json.loads(run("simulate", "--json", "--duration", "1").stdout)
    more = json.loads(run("simulate", "--json", "--duration", "1", "--set", "S_R=30.5", "--set", "P_H=7 MPa").stdout)
    assert more["parameter_set"] == "reference+S_R=30.5, P_H=7 MPa"
    assert more["stroke_mm"] > base["stroke_mm"], "a larger return-signal advance lengthens the stroke"
    same = json.loads(run("simulate", "--json", "--duration", "1", "--set", "return_signal_position_m=28.5 mm").stdout)
    assert same["impact_velocity_m_s"] == pytest.approx(base["impact_velocity_m_s"], rel=1e-12)


def test_out_writes_tables_with_unit_headers_and_plots(tmp_path):
    run("simulate", "--duration", "0.3", "--out", str(tmp_path / "run"), "--plots", "all")
    d = tmp_path / "run"
    blows = pd.read_csv(d / "blows.csv")
    assert "impact_velocity [m/s]" in blows.columns and "stroke [m]" in blows.columns
    series = pd.read_parquet(d / "series.parquet")
    assert "front_pressure [Pa]" in series.columns and "time [s]" in series.columns
    assert (series["time [s]"].diff().dropna() > 0).all()
    for png in ("piston_displacement", "piston_velocity", "valve_displacement", "valve_velocity", "chamber_pressures", "accumulator_flow", "control_chamber", "overview"):
        assert (d / f"{png}.png").stat().st_size > 5000
    assert json.loads((d / "metrics.json").read_text())["blows"] > 3
    assert not (d / "series.csv").exists(), "the series is Parquet unless CSV is asked for"
    run("simulate", "--duration", "0.05", "--out", str(tmp_path / "csv"), "--series-format", "csv")
    assert pd.read_csv(tmp_path / "csv" / "series.csv").shape[1] == series.shape[1]
    # no figure unless asked for; the ones named, each once
    assert not list((tmp_path / "csv").glob("*.png"))
    run("simulate", "--duration", "0.05", "--out", str(tmp_path / "two"), "--plots", "overview,control_chamber")
    assert sorted(p.name for p in (tmp_path / "two").glob("*.png")) == ["control_chamber.png", "overview.png"]
    assert "--plots = 'bogus': must be all, none" in run("simulate", "--out", str(tmp_path / "x"), "--plots", "bogus", check_code=2).stderr
    assert "applies only with --out" in run("simulate", "--plots", "all", check_code=2).stderr
    assert "--series-format" in run("simulate", "--series-format", "xlsx", "--out", str(tmp_path / "x"), check_code=2).stderr
    assert "applies only with --out" in run("simulate", "--series-format", "csv", check_code=2).stderr
    # a file where the folder should be is named as such
    (tmp_path / "afile").write_text("")
    assert "is not a folder" in run("simulate", "--duration", "0.01", "--out", str(tmp_path / "afile"), check_code=2).stderr
    # the files are as readable as the umask makes any new file (0644 under 022)
    mask = os.umask(0)
    os.umask(mask)
    assert {(p.stat().st_mode & 0o777) for p in d.iterdir() if not p.name.startswith(".")} == {0o666 & ~mask}


def test_until_steady_stops_early_and_says_how_many_blows():
    m = json.loads(run("simulate", "--json", "--duration", "2", "--until-steady").stdout)
    assert m["stopped_at_steady"] and m["simulated_s"] < 1.0 and 8 == m["steady_blows"] < m["blows"] < 40
    loose = json.loads(run("simulate", "--json", "--duration", "2", "--until-steady", "--steady-tol", "0.05").stdout)
    assert loose["blows"] <= m["blows"]
    assert "stopped there" in run("simulate", "--duration", "2", "--until-steady").stdout
    assert "--steady-tol" in run("simulate", "--steady-tol", "0.01", check_code=2).stderr
    # the library's argument is named as the option the user typed
    assert "--steady-tol = 0.5: must be in (0, 0.05]" in run("simulate", "--until-steady", "--steady-tol", "0.5", check_code=2).stderr
    # a stop asked for and not reached is said
    assert "stop's rule was not met" in run("simulate", "--duration", "0.5", "--until-steady").stdout


def test_params_lists_every_parameter_with_provenance():
    out = run("params").stdout
    assert "return_signal_position_m" in out and "(S_R)" in out and "paper" in out and "assumed" in out
    rows = json.loads(run("params", "--json").stdout)
    assert {"name", "symbol", "unit", "value", "provenance", "note"} <= set(rows[0])
    assert len(rows) == len({r["name"] for r in rows}) == len(specs())
    choices = [r for r in rows if specs()[r["name"]].options]
    assert choices and all(r["value"] in specs()[r["name"]].options for r in choices)
    assert all(r["name"] in out for r in choices)


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["simulate", "--set", "S_Q=3"], "S_Q"),
        (["simulate", "--set", "S_R=28 kg"], "return_signal_position_m"),
        (["simulate", "--set", "S_R"], "NAME=VALUE"),
        (["simulate", "--set", "S_R=nan"], "finite"),
        (["simulate", "--set", "S_R=60"], "inside the stroke"),
        (["simulate", "--set", "d1=70"], "front chamber"),
        (["simulate", "--duration", "-1"], "duration"),
        (["simulate", "--duration", "nan"], "duration"),
        (["simulate", "--method", "euler"], "method"),
        (["simulate", "--rtol", "0"], "rtol"),
        (["simulate", "no-such-drill"], "neither a built-in set"),
        (["simulate", "missing.toml"], "does not exist"),
        (["params", "missing.toml"], "does not exist"),
    ],
)
def test_bad_input_exits_2_with_one_clear_line(args, fragment):
    p = run(*args, check_code=2)
    assert fragment in p.stderr
    assert "Traceback" not in p.stderr and "panicked" not in p.stderr
    assert p.stderr.strip().count("\n") == 0, p.stderr


def test_unknown_option_is_a_usage_error():
    p = run("simulate", "--frobnicate", check_code=2)
    assert "frobnicate" in p.stderr


def test_unwritable_out_dir_is_bad_input(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    p = run("simulate", "--duration", "0.2", "--out", str(f / "sub"), check_code=2)
    assert "--out" in p.stderr


def test_start_up_loads_only_what_the_command_needs():
    """`--help` loads neither the core nor NumPy, pandas, pint, pydantic or rich; a simulation
    printing its table loads the core but not pandas, pint, SciPy or matplotlib (timed by
    benchmarks/startup.py, not here)."""
    heavy = ("rockdrill._core", "numpy", "pandas", "pint", "pydantic", "rich", "scipy", "matplotlib", "pyarrow", "dask")
    probe = ("import sys, contextlib, io\nfrom rockdrill.cli import main\n"
             "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n    main({args})\n"
             f"print(sorted(m for m in {heavy!r} if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", probe.format(args=["--help"])], capture_output=True, text=True, check=True).stdout
    assert loaded.strip() == "[]"
    loaded = subprocess.run([sys.executable, "-c", probe.format(args=["simulate", "--duration", "0.05"])],
                            capture_output=True, text=True, check=True).stdout
    assert eval(loaded) == ["rockdrill._core"] or eval(loaded) == ["pydantic", "rockdrill._core"]  # typer validates options with pydantic
