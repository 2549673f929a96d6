"""Studies: design specs, sweeps that record failures and resume, executor equivalence (serial,
pool, Dask), the optimiser on a known optimum, Sobol and Morris on analytic functions."""

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pytest

import rockdrill as rd
from rockdrill.errors import ParameterError
from rockdrill.studies import DaskExecutor, PoolExecutor, SerialExecutor, grid, latin_hypercube, parse_values, sweep
from rockdrill.studies import sensitivity as sa
from rockdrill.studies.optimize import Constraint, Variable, optimize, pareto
from study_helpers import InterruptAfter
from rockdrill.studies.store import Store

FAST = {"duration": 1.0, "stop_at_steady": True}


def test_grid_of_lists_ranges_units_and_aliases():
    d = grid(["S_R=26.5,28.5,30.5", "P_H=6:8:2"])
    assert len(d) == 6
    assert d[0] == {"S_R": "26.5", "P_H": "6.0"} and d[-1] == {"S_R": "30.5", "P_H": "8.0"}
    assert parse_values("hp_precharge_Pa", "6,7,8 MPa") == ["6 MPa", "7 MPa", "8 MPa"]
    assert parse_values("S_R", "26:30:5") == ["26.0", "27.0", "28.0", "29.0", "30.0"]


def test_latin_hypercube_is_stratified_within_bounds():
    d = latin_hypercube(["S_R=26:31", "P_H=6:8"], n=10, seed=3)
    sr = np.array([float(x["S_R"]) for x in d])
    ph = np.array([float(x["P_H"]) for x in d])
    assert len(d) == 10 and (26 <= sr).all() and (sr <= 31).all() and (6 <= ph).all() and (ph <= 8).all()
    # one sample per tenth of each range
    assert sorted(np.floor((sr - 26) / 0.5).astype(int)) == list(range(10))
    assert sorted(np.floor((ph - 6) / 0.2).astype(int)) == list(range(10))


@pytest.mark.parametrize("spec, fragment", [
    (["S_R"], "NAME=VALUES"), (["S_Q=1,2"], "unknown parameter"), (["S_R=1:2"], "LO:HI:N"),
    (["S_R=26,abc"], "must be a number"), (["S_R=26,2000"], "must be in"), (["S_R=1,2", "S_R=3"], "given twice"),
])
def test_bad_specs_are_clear(spec, fragment):
    with pytest.raises(ParameterError) as e:
        grid(spec)
    assert fragment in str(e.value)


def test_failing_designs_are_recorded_and_do_not_stop_the_study(tmp_path):
    designs = [{"S_R": "28.5"}, {"S_R": "28.5", "stroke_signal_position_m": "27 mm"}, {"S_R": "27"}]
    study = sweep(designs, "reference", {**FAST, "max_steps": 5_000_000}, SerialExecutor(), tmp_path / "s.parquet", progress=False)
    t = study.table
    assert list(t.status) == ["ok", "failed", "ok"]
    assert "stroke_signal_position_m" in t.error[1] and t.impact_velocity_m_s[1] != t.impact_velocity_m_s[1]
    # a solver failure is recorded the same way
    study = sweep([{"S_R": "28.5"}], "reference", {"duration": 1.0, "max_steps": 50}, SerialExecutor(), progress=False)
    assert study.table.status[0] == "failed" and "SimulationError" in study.table.error[0]


@pytest.mark.parametrize("options, name", [({"steady_tolerance": 0}, "steady_tolerance"), ({"bogus": 1}, "options['bogus']"),
                                           ({"duration": -1.0}, "duration")])
def test_bad_study_options_are_refused_before_any_design_runs(options, name):
    with pytest.raises(ParameterError) as e:
        sweep([{"S_R": "28.5"}, {"S_R": "27"}], "reference", {**FAST, **options}, SerialExecutor(), progress=False)
    assert e.value.name == name



def test_interrupted_study_resumes_without_losing_or_redoing_designs(tmp_path):
    out = tmp_path / "study.parquet"
    designs = grid(["S_R=26.5,27.5,28.5,29.5"])
    with pytest.raises(KeyboardInterrupt):
        sweep(designs, "reference", FAST, InterruptAfter(2), out, progress=False)
    kept = Store(f"{out}.d").done()
    assert len(kept) == 2
    mtimes = {f: f.stat().st_mtime_ns for f in (tmp_path / "study.parquet.d" / "rows").glob("*.json")}
    calls = []

    class Counting(SerialExecutor):
        def as_completed(self, fn, items, lost=None):
            items = list(items)
            calls.append(len(items))
            yield from super().as_completed(fn, items, lost)

    study = sweep(designs, "reference", FAST, Counting(), out, progress=False)
    assert calls == [2], "only the unfinished designs run again"
    assert len(study.table) == 4 and (study.table.status == "ok").all()
    assert all(f.stat().st_mtime_ns == m for f, m in mtimes.items()), "finished rows are not rewritten"
    import pandas as pd

    assert len(pd.read_parquet(out)) == 4
    assert not list((tmp_path / "study.parquet.d" / "rows").glob(".*.tmp"))


def _rows(study):
    t = study.table.drop(columns=["wall_time_s"])
    return t.to_dict(orient="records")


@pytest.fixture(scope="module")
def local_cluster():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_serial_pool_and_dask_give_identical_rows_from_rest_and_alike_rows_warm(local_cluster):
    designs = grid(["S_R=26.5,28.5", "P_H=6,8"])
    cold = {**FAST, "warm_start": False}
    serial = sweep(designs, "reference", cold, SerialExecutor(), progress=False)
    with PoolExecutor(2) as pool:
        pooled = sweep(designs, "reference", cold, pool, progress=False)
        pooled_warm = sweep(designs, "reference", FAST, pool, progress=False)
    dask = sweep(designs, "reference", cold, DaskExecutor(local_cluster), progress=False)
    assert _rows(serial) == _rows(pooled) == _rows(dask)
    assert len(serial.table) == 4 and set(serial.table.started_from) == {"rest"}
    # warm: each worker starts a design from its nearest converged one; where it started
    # moves the metrics within the steady stop's tolerance only
    warm = pooled_warm.table
    assert (warm.started_from != "rest").any() and set(warm.started_from) - {"rest"} <= set(warm.design_id)
    for k in ("impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "peak_front_pressure_MPa"):
        assert np.allclose(warm[k], serial.table[k], rtol=5e-3, atol=0), k


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_separately_started_dask_scheduler_and_worker(tmp_path):
    port = _free_port()
    bindir = os.path.dirname(sys.executable)
    dask = shutil.which("dask", path=bindir) or os.path.join(bindir, "dask")
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    sched = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    worker = subprocess.Popen([dask, "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1", "--nworkers", "1",
                               "--no-dashboard", "--host", "127.0.0.1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    try:
        deadline = time.time() + 60
        ex = None
        while time.time() < deadline:
            try:
                ex = DaskExecutor(f"tcp://127.0.0.1:{port}")
                if ex.workers >= 1:
                    break
            except ParameterError:
                pass
            time.sleep(0.5)
        while ex is not None and not ex._client.nthreads() and time.time() < deadline:
            time.sleep(0.5)
        assert ex is not None and ex._client.nthreads(), "the worker did not join"
        designs = grid(["S_R=27,29"])
        remote = sweep(designs, "reference", FAST, ex, progress=False)
        local = sweep(designs, "reference", FAST, SerialExecutor(), progress=False)
        assert _rows(remote) == _rows(local)
        ex.close()
    finally:
        for proc in (worker, sched):
            proc.terminate()
        for proc in (worker, sched):
            try:
                proc.wait(30)
            except subprocess.TimeoutExpired:  # a loaded machine: do not wait for a graceful end
                proc.kill()
                proc.wait(10)


def test_unreachable_scheduler_is_a_clear_error():
    with pytest.raises(ParameterError, match="no Dask scheduler"):
        DaskExecutor(f"tcp://127.0.0.1:{_free_port()}")


@dataclass
class Bowl:
    """Analytic objective with its minimum at (0.3, -0.7)."""

    def __call__(self, x):
        return (x[0] - 0.3) ** 2 + 2 * (x[1] + 0.7) ** 2 + 1.0


def test_optimiser_finds_a_known_optimum():
    res = optimize(None, [Variable("a", -1, 1), Variable("b", -1, 1)], objective=Bowl(), executor=SerialExecutor(),
                   popsize=10, maxiter=60, seed=2, tol=1e-8)
    assert res.best["a"] == pytest.approx(0.3, abs=1e-3) and res.best["b"] == pytest.approx(-0.7, abs=1e-3)


def test_drill_optimum_at_a_bound_and_constraints_respected(reference):
    # impact power rises with the relief setting over this range: the optimum is the upper bound
    res = optimize(reference, [Variable("relief_pressure_Pa", 17e6, 21e6)], "impact_power_kW",
                   constraints=[Constraint.parse("stroke_mm<=57")], executor=SerialExecutor(), options=FAST,
                   popsize=4, maxiter=3, seed=0)
    assert res.success and res.best["relief_pressure_Pa"] > 20.5e6
    capped = optimize(reference, [Variable("relief_pressure_Pa", 17e6, 21e6)], "impact_power_kW",
                      constraints=[Constraint.parse("impact_power_kW<=13.5")], executor=SerialExecutor(), options=FAST,
                      popsize=4, maxiter=3, seed=0)
    assert capped.success and capped.best_row["impact_power_kW"] <= 13.5


def test_pareto_front_is_non_dominated(reference):
    res = pareto(reference, [Variable("relief_pressure_Pa", 16e6, 22e6), Variable("S_R", 26, 30)],
                 [("impact_power_kW", True), ("peak_rear_pressure_MPa", False)], executor=SerialExecutor(),
                 options=FAST, pop_size=6, generations=2, seed=1)
    f = res.front
    assert len(f) >= 1 and len(res.evaluated) >= 6
    for _, a in f.iterrows():
        dominated = ((f.impact_power_kW >= a.impact_power_kW) & (f.peak_rear_pressure_MPa <= a.peak_rear_pressure_MPa)
                     & ((f.impact_power_kW > a.impact_power_kW) | (f.peak_rear_pressure_MPa < a.peak_rear_pressure_MPa)))
        assert not dominated.any()


@dataclass
class Ishigami:
    def __call__(self, x):
        return [np.sin(x[0]) + 7 * np.sin(x[1]) ** 2 + 0.1 * x[2] ** 4 * np.sin(x[0])]


def test_sobol_indices_of_the_ishigami_function():
    v = [Variable(n, -np.pi, np.pi) for n in ("x1", "x2", "x3")]
    res = sa.sobol(Ishigami(), v, ["y"], base_samples=2048, executor=SerialExecutor(), seed=4)
    t = res.table.set_index("parameter")
    for name, s1, st in (("x1", 0.3139, 0.5576), ("x2", 0.4424, 0.4424), ("x3", 0.0, 0.2437)):
        assert t.loc[name, "S1"] == pytest.approx(s1, abs=0.04)
        assert t.loc[name, "ST"] == pytest.approx(st, abs=0.04)
        assert t.loc[name, "S1_conf"] < 0.1


@dataclass
class Linear:
    def __call__(self, x):
        return [3.0 * x[0] - 1.0 * x[1]]


def test_morris_elementary_effects_of_a_linear_function():
    res = sa.morris(Linear(), [Variable("a", 0, 1), Variable("b", 0, 2)], ["y"], trajectories=20, executor=SerialExecutor())
    t = res.table.set_index("parameter")
    assert t.loc["a", "mu_star"] == pytest.approx(3.0, rel=1e-9)
    # SALib takes the step on the unit cube: mu* = |coefficient| x range
    assert t.loc["b", "mu_star"] == pytest.approx(2.0, rel=1e-9)
    assert t.loc["a", "sigma"] == pytest.approx(0.0, abs=1e-9)


def test_sweep_cli_json_contract_and_bad_input(tmp_path):
    cmd = [sys.executable, "-m", "rockdrill.cli", "sweep", "S_R=26.5,28.5", "--duration", "1", "--stop-at-steady",
           "--json", "--executor", "serial", "--out", str(tmp_path / "s.parquet")]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)
    assert [r["S_R"] for r in rows] == [26.5, 28.5]
    for k in rd.METRIC_KEYS:
        assert all(k in r for r in rows)
    # the JSON holds the table's values exactly (pandas' to_json would keep 10 digits), and each
    # design's warnings as a list
    table = pd.read_parquet(tmp_path / "s.parquet")
    assert [r["impact_velocity_m_s"] for r in rows] == list(table.impact_velocity_m_s)
    assert all(isinstance(r["warnings"], list) for r in rows)
    assert [len(r["warnings"]) for r in rows] == [len([w for w in cell.split("; ") if w]) for cell in table.warnings]
    bad = subprocess.run([sys.executable, "-m", "rockdrill.cli", "sweep", "S_R=1:2"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "LO:HI:N" in bad.stderr and "Traceback" not in bad.stderr


def test_sweep_table_marks_designs_that_are_not_steady(capsys):
    from cli_helpers import cli

    code, out, err = cli(capsys, "sweep", "S_R=26.5,30.5", "--duration", "0.3", "--executor", "serial", "--no-progress")
    assert code == 0, err
    rows = out.splitlines()[1:]
    assert len(rows) == 2 and all(r.endswith("ok, NOT steady") for r in rows)
    assert "2 of 2 designs did not reach a steady state within --duration 0.3 s" in err and "longer --duration" in err
    # a design run to its steady state has neither the marker nor the line
    code, out, err = cli(capsys, "sweep", "S_R=28.5", "--executor", "serial", "--no-progress")
    assert code == 0 and out.splitlines()[1].endswith(" ok") and "steady" not in err


def test_optimize_reports_failed_and_unsteady_designs(capsys, tmp_path):
    from cli_helpers import cli

    code, out, err = cli(capsys, "optimize", "--var", "S_R=26:100", "--popsize", "3", "--maxiter", "1", "--duration", "0.2",
                         "--executor", "serial", "--out", tmp_path / "opt", "--json")
    assert code == 0, err
    result = json.loads(out)
    stored = list(Store(tmp_path / "opt" / "designs").done().values())
    failed = sum(r["status"] != "ok" for r in stored)
    assert failed > 0 and result["failed"] == failed and result["evaluated"] == len(stored)
    assert result["not_steady"] == sum(r["status"] == "ok" and not r["steady_state"] for r in stored) > 0
    assert result["best_steady"] is False
    assert any(f"{failed} of {len(stored)} evaluated designs failed and count as infeasible" in w for w in result["warnings"])
    assert any(w.startswith("the best design did not reach a steady state") for w in result["warnings"])


def test_optimize_without_a_feasible_design_says_which_constraint_failed_by_how_much(capsys):
    from cli_helpers import cli

    args = ["optimize", "--var", "S_R=26:31", "--constraint", "stroke_mm<=57", "--constraint", "peak_rear_pressure_MPa<=35",
            "--popsize", "1", "--maxiter", "1", "--duration", "0.3", "--executor", "serial", "--no-progress"]
    code, out, err = cli(capsys, *args, "--json")
    assert code == 1, err  # the study ran (its result is printed) but found nothing feasible
    assert err.startswith("error: no evaluated design meets the constraints") and err.count("\n") == 1, err
    result = json.loads(out)
    stroke, rear = result["constraints"]
    assert result["success"] is False
    assert stroke["met"] and stroke["value"] == result["best_metrics"]["stroke_mm"] <= 57
    assert not rear["met"] and rear["value"] == result["best_metrics"]["peak_rear_pressure_MPa"] > 35
    assert rear["by"] == pytest.approx(rear["value"] - 35)
    assert f"peak_rear_pressure_MPa = {rear['value']:.4g} against peak_rear_pressure_MPa<=35" in result["message"]
    code, out, err = cli(capsys, *args)
    assert code == 1 and f"peak_rear_pressure_MPa<=35: {rear['value']:.4g}, VIOLATED by {rear['by']:.4g}" in out
    assert "stroke_mm<=57" in out and "least-violating" in out


def test_pareto_against_the_objective_itself_is_refused(capsys):
    from cli_helpers import cli

    code, out, err = cli(capsys, "optimize", "--var", "S_R=26:31", "--pareto", "impact_power_kW", "--executor", "serial")
    assert code == 2 and "--pareto = 'impact_power_kW'" in err and "another metric than --metric" in err


def test_sensitivity_and_compare_say_their_designs_are_not_steady(capsys):
    from cli_helpers import cli

    code, out, err = cli(capsys, "sensitivity", "--var", "S_R=26:30", "--samples", "2", "--duration", "0.3",
                         "--executor", "serial", "--json")
    assert code == 0, err
    rows = json.loads(out)
    assert rows[0]["designs"] == 4 and rows[0]["designs_not_steady"] == 4
    code, out, err = cli(capsys, "compare", "reference", "--set", "S_R=30", "--duration", "0.3", "--json")
    assert code == 0, err
    assert json.loads(out)["warnings"] == [
        "A (reference), B (reference+S_R=30) did not reach a steady state within --duration 0.3 s (NOT steady): their metrics "
        "average the last blows and may still be changing; give a longer --duration"]
    code, out, err = cli(capsys, "linear-vs-nonlinear", "--duration", "0.3")
    assert code == 0 and "warning: the full model did not reach a steady state within --duration 0.3 s" in err


def test_sweep_takes_an_executor_by_name():
    designs = grid(["S_R=26.5,28.5"])
    by_name = sweep(designs, "reference", {"duration": 0.2}, "serial", None, progress=False)
    given = sweep(designs, "reference", {"duration": 0.2}, SerialExecutor(), None, progress=False)
    assert _rows(by_name) == _rows(given) and len(by_name.table) == 2
    with pytest.raises(ParameterError, match="must be serial or pool"):
        sweep(designs, "reference", {"duration": 0.2}, "threads", None, progress=False)
    with pytest.raises(ParameterError, match="must be an executor"):
        sweep(designs, "reference", {"duration": 0.2}, 3, None, progress=False)


@pytest.mark.parametrize("args", [["optimize", "--var", "S_R=26:31"], ["optimize", "--var", "S_R=26:31", "--pareto", "stroke_mm"],
                                  ["sensitivity", "--var", "S_R=26:31"], ["sweep", "S_R=26:31", "--lhs", "2"]])
@pytest.mark.parametrize("seed", ["-1", "4294967296"])
def test_a_seed_numpy_cannot_take_is_refused(capsys, args, seed):
    from cli_helpers import cli

    code, out, err = cli(capsys, *args, "--seed", seed, "--executor", "serial")
    assert code == 2 and f"--seed = {seed}: must be a whole number from 0 to 4294967295" in err


def test_optimize_progress_counts_scipy_s_smallest_population(capsys):
    # differential evolution runs at least 5 designs a generation, whatever popsize x variables
    res = optimize(None, [Variable("a", -1, 1)], objective=Bowl1(), executor=SerialExecutor(), popsize=2, maxiter=1, progress=True)
    assert res.best and "10/10" in capsys.readouterr().err


@dataclass
class Bowl1:
    def __call__(self, x):
        return (x[0] - 0.3) ** 2
