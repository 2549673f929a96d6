"""Faults that lose nothing and hang nothing: killed studies leave no workers, a design that kills
its worker is recorded as failed, a Dask cluster without workers or without its scheduler ends
the study in one line with its rows kept, outputs are locked, written atomically under unique
names and never through planted symbolic links; progress and Ctrl-C for the long commands."""

import importlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import rockdrill as rd
from rockdrill.cli import main
from rockdrill.errors import ParameterError, StudyError
from rockdrill.files import OutputLock, atomic_write
from rockdrill.studies import DaskExecutor, PoolExecutor, SerialExecutor, grid, sweep
from rockdrill.studies.store import Store
from rockdrill.studies.sweep import evaluate as real_evaluate
from study_helpers import InterruptAfter

sweep_module = importlib.import_module("rockdrill.studies.sweep")  # the module (the package exports its function)
FAST = {"duration": 0.3}
POISON = "27.5"  # the design that kills its worker


def evaluate_or_die(task):
    """`evaluate`, except that one design kills the process running it (as an out-of-memory kill would)."""
    if task.changes.get("S_R") == POISON:
        os.kill(os.getpid(), signal.SIGKILL)
    return real_evaluate(task)


def die_on(x):
    if x == "die":
        os.kill(os.getpid(), signal.SIGKILL)
    return x


def cli(capsys, *args):
    try:
        main([str(a) for a in args])
        code = 0
    except SystemExit as e:
        code = e.code or 0
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------- local pool


def _children(pid):
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has ended; only its entry waits to be reaped


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="parent-death signal is Linux's")
def test_pool_workers_die_with_a_killed_parent():
    script = ("import time\nfrom rockdrill.studies.executor import PoolExecutor\nex = PoolExecutor(2)\n"
              "print('ready', flush=True)\nfor _ in ex.as_completed(time.sleep, [120, 120]):\n    pass\n")
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert parent.stdout.readline().strip() == "ready"
        deadline = time.time() + 60
        while len(_children(parent.pid)) < 2 and time.time() < deadline:
            time.sleep(0.1)
        workers = _children(parent.pid)
        assert len(workers) >= 2
        parent.kill()
        parent.wait(10)
        deadline = time.time() + 15
        while any(_alive(w) for w in workers) and time.time() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), "workers outlived their killed parent"
    finally:
        parent.kill()


def test_a_task_that_kills_its_pool_worker_is_handed_to_lost_and_the_rest_finish():
    with PoolExecutor(2) as ex:
        got = ex.map(die_on, ["a", "b", "die", "c", "d", "e"], lost=lambda x, why: f"lost {x}: {why[:20]}")
        assert got[:2] == ["a", "b"] and got[3:] == ["c", "d", "e"]
        assert got[2].startswith("lost die: its worker process")
        assert ex.map(die_on, ["f", "g"]) == ["f", "g"], "the pool works on after a restart"


def test_a_batched_pool_gives_every_item_once_in_place_and_finds_the_killer_in_its_batch():
    from rockdrill.studies.executor import batch_size

    items = [f"x{i}" for i in range(40)]
    items[23] = "die"
    assert batch_size(items, 2) == 5  # 40 items on 2 workers: five per task
    with PoolExecutor(2) as ex:
        got = ex.map(die_on, items, lost=lambda x, why: f"lost {x}")
        seen = [i for i, _ in ex.as_completed(die_on, [f"y{i}" for i in range(40)])]
    assert got[:23] == items[:23] and got[24:] == items[24:] and got[23] == "lost die"
    assert sorted(seen) == list(range(40))


def test_a_design_that_kills_its_worker_is_recorded_as_failed_and_the_study_goes_on(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_module, "evaluate", evaluate_or_die)
    out = tmp_path / "s.parquet"
    with PoolExecutor(2) as ex:
        study = sweep(grid(["S_R=26.5,27.5,28.5"]), "reference", FAST, ex, out, progress=False)
    t = study.table
    assert list(t.status) == ["ok", "failed", "ok"]
    assert "WorkerLost" in t.error[1] and t.S_R[1] == 27.5
    assert list(pd.read_parquet(out).status) == ["ok", "failed", "ok"]



def test_the_parquet_table_holds_the_finished_rows_of_an_interrupted_study(tmp_path):
    out = tmp_path / "s.parquet"
    with pytest.raises(KeyboardInterrupt):
        sweep(grid(["S_R=26.5,27.5,28.5"]), "reference", FAST, InterruptAfter(2), out, progress=False)
    assert len(pd.read_parquet(out)) == 2
    assert not [p for p in tmp_path.rglob("*.tmp")]


# ---------------------------------------------------------------- outputs


def test_an_output_in_use_by_another_run_is_refused(tmp_path, capsys):
    out = tmp_path / "s.parquet"
    holder = Store(f"{out}.d").lock()
    try:
        with pytest.raises(ParameterError, match="in use by another rockdrill run"):
            sweep(grid(["S_R=28.5"]), "reference", FAST, SerialExecutor(), out, progress=False)
        run_dir = tmp_path / "run"
        with OutputLock(rd.files.output_dir(run_dir)):
            code, _, err = cli(capsys, "simulate", "--duration", "0.1", "--out", run_dir)
            assert code == 2 and "in use" in err and err.count("\n") == 1
    finally:
        holder.unlock()
    assert not out.exists()
    study = sweep(grid(["S_R=28.5"]), "reference", FAST, SerialExecutor(), out, progress=False)
    assert len(study.table) == 1, "free again once the other run ends"


def test_writes_never_follow_planted_symbolic_links(tmp_path, capsys):
    victims = tmp_path / "victims"
    victims.mkdir()
    run = tmp_path / "run"
    run.mkdir()
    for name in ("metrics.json", "overview.png", "blows.csv", "blows.csv.tmp", "series.parquet"):
        (victims / name).write_text("precious")
        (run / name).symlink_to(victims / name)
    code, _, err = cli(capsys, "simulate", "--duration", "0.2", "--out", run)
    assert code == 0, err
    assert all((victims / n).read_text() == "precious" for n in os.listdir(victims))
    assert json.loads((run / "metrics.json").read_text())["blows"] >= 1 and not (run / "metrics.json").is_symlink()
    # a folder rockdrill makes inside an output must not be a planted link
    out = tmp_path / "s.parquet"
    Path(f"{out}.d").mkdir()
    Path(f"{out}.d/rows").symlink_to(victims)
    code, _, err = cli(capsys, "sweep", "S_R=28.5", "--out", out, "--executor", "serial", "--duration", "0.2")
    assert code == 2 and "symbolic link" in err
    assert sorted(os.listdir(victims)) == sorted(["metrics.json", "overview.png", "blows.csv", "blows.csv.tmp", "series.parquet"])


def test_atomic_writes_use_unique_temporary_names(tmp_path):
    target = tmp_path / "x.json"

    def outer(f):
        atomic_write(target, b"inner")  # a second writer of the same file while the first writes
        f.write(b"outer")

    atomic_write(target, outer)
    assert target.read_bytes() == b"outer"
    assert sorted(os.listdir(tmp_path)) == ["x.json"], "no temporary file left"


# ---------------------------------------------------------------- Dask, against a scheduler and worker started here


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask_env():
    tests = str(Path(__file__).parent)  # the workers unpickle this module's functions
    path = os.pathsep.join(p for p in [tests, os.environ.get("PYTHONPATH", "")] if p)
    return {**os.environ, "PYTHONPATH": path, "DASK_DISTRIBUTED__WORKER__DAEMON": "False",
            "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0",  # one death makes KilledWorker
            "DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION": "1.0"}  # only the running task is on a worker


class Cluster:
    def __init__(self, workers=1):
        bindir = os.path.dirname(sys.executable)
        self.dask = shutil.which("dask", path=bindir) or os.path.join(bindir, "dask")
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.procs = {"scheduler": subprocess.Popen([self.dask, "scheduler", "--host", "127.0.0.1", "--port", str(self.port),
                                                     "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                                    env=_dask_env())}
        if workers:
            self.procs["worker"] = subprocess.Popen([self.dask, "worker", self.address, "--nthreads", "1", "--nworkers", "1",
                                                     "--no-dashboard", "--host", "127.0.0.1"],
                                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=_dask_env())

    def executor(self, workers=1, **kw):
        deadline = time.time() + 90
        while time.time() < deadline:
            try:
                ex = DaskExecutor(self.address, **kw)
            except ParameterError:
                time.sleep(0.5)
                continue
            while sum(ex._client.nthreads().values()) < workers and time.time() < deadline:
                time.sleep(0.5)
            return ex
        raise AssertionError("the scheduler did not start")

    def stop(self):
        for p in self.procs.values():
            p.kill()
            p.wait(10)


@pytest.fixture
def cluster():
    c = Cluster(workers=1)
    yield c
    c.stop()


@pytest.fixture
def scheduler_only():
    c = Cluster(workers=0)
    yield c
    c.stop()


def test_dask_a_design_that_kills_its_worker_is_recorded_as_failed(cluster, monkeypatch):
    monkeypatch.setattr(sweep_module, "evaluate", evaluate_or_die)
    ex = cluster.executor()
    try:
        t = sweep(grid(["S_R=26.5,27.5,28.5"]), "reference", FAST, ex, progress=False).table
    finally:
        ex.close()
    assert list(t.status) == ["ok", "failed", "ok"], list(t.error)
    assert "KilledWorker" in t.error[1]


def test_dask_without_workers_stops_after_the_timeout_and_keeps_its_rows(scheduler_only, tmp_path):
    out = tmp_path / "s.parquet"
    designs = grid(["S_R=27.5,28.5"])
    sweep(designs[:1], "reference", FAST, SerialExecutor(), out, progress=False)  # one design finished before
    ex = scheduler_only.executor(workers=0, no_worker_timeout=2)
    start = time.monotonic()
    try:
        with pytest.raises(StudyError) as e:
            sweep(designs, "reference", FAST, ex, out, progress=False)
    finally:
        ex.close()
    assert time.monotonic() - start < 30
    assert "no worker for 2 s" in str(e.value) and f"{out}.d" in str(e.value) and "rerun" in str(e.value)
    assert len(pd.read_parquet(out)) == 1


def test_dask_lost_scheduler_ends_in_one_line_and_the_study_resumes(cluster, tmp_path):
    out = tmp_path / "s.parquet"
    cluster.executor().close()  # wait for the worker to join
    args = [sys.executable, "-m", "rockdrill.cli", "sweep", "S_R=26.5,27,27.5,28,28.5,29", "--duration", "0.5",
            "--scheduler", cluster.address, "--out", str(out), "--no-progress"]
    study = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    rows = Path(f"{out}.d/rows")
    deadline = time.time() + 120
    while time.time() < deadline and not (rows.is_dir() and list(rows.glob("*.json"))):
        time.sleep(0.1)
    assert list(rows.glob("*.json")), "no design finished"
    cluster.procs["scheduler"].kill()
    _, err = study.communicate(timeout=120)
    assert study.returncode == 1, err
    assert err.strip().count("\n") == 0 and "Traceback" not in err, err
    assert "Dask scheduler" in err and "rerun" in err
    kept = len(list(rows.glob("*.json")))
    assert 1 <= kept < 6 and len(pd.read_parquet(out)) == kept
    done = subprocess.run(args[:7] + ["--executor", "serial", "--out", str(out), "--no-progress", "--json"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert len(json.loads(done.stdout)) == 6 and len(pd.read_parquet(out)) == 6


# ---------------------------------------------------------------- progress and Ctrl-C


def test_optimize_and_sensitivity_show_progress(capsys):
    from rockdrill.studies import sensitivity as sa
    from rockdrill.studies.optimize import Variable, optimize

    optimize(None, [Variable("x", 0, 1), Variable("y", -1, 0)], objective=lambda x: (x[0] - 0.3) ** 2 + x[1] ** 2,
             popsize=5, maxiter=2, progress=True)
    assert "evaluations" in capsys.readouterr().err
    sa.morris(lambda x: [x[0] + 2 * x[1]], [Variable("a", 0, 1), Variable("b", 0, 1)], ["y"], trajectories=4, progress=True)
    assert "designs" in capsys.readouterr().err


@pytest.mark.parametrize("command, target", [
    (["optimize", "--var", "S_R=26:30"], "rockdrill.studies.optimize.optimize"),
    (["sensitivity", "--var", "S_R=26:30"], "rockdrill.studies.sensitivity.morris"),
    (["calibrate-paper"], "rockdrill.studies.paper.calibrate"),
])
def test_ctrl_c_keeps_what_is_done_and_says_where(capsys, monkeypatch, tmp_path, command, target):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(target, interrupted)
    code, _, err = cli(capsys, *command, "--out", tmp_path / "o", "--executor", "serial", "--duration", "0.1") \
        if command[0] != "calibrate-paper" else cli(capsys, *command, "--out", tmp_path / "o", "--executor", "serial")
    assert code == 130 and f"kept in {tmp_path / 'o' / 'designs'}" in err and "rerun" in err


def test_a_different_study_into_the_same_out_is_refused(tmp_path):
    out = tmp_path / "s.parquet"
    sweep(grid(["S_R=28.5"]), "reference", FAST, SerialExecutor(), out, progress=False)
    with pytest.raises(ParameterError, match="holds another study"):
        sweep(grid(["S_R=27.5"]), "reference", FAST, SerialExecutor(), out, progress=False)
    assert list(pd.read_parquet(out).S_R) == [28.5]
    # the same study extended by a design is a continuation
    assert len(sweep(grid(["S_R=28.5,27.5"]), "reference", FAST, SerialExecutor(), out, progress=False).table) == 2
    (tmp_path / "other.parquet").write_text("not parquet")
    with pytest.raises(ParameterError, match="not a study table"):
        sweep(grid(["S_R=28.5"]), "reference", FAST, SerialExecutor(), tmp_path / "other.parquet", progress=False)


def test_model_runs_are_counted_for_the_progress_of_fits(reference):
    from rockdrill.simulation import counting_runs

    runs = []
    with counting_runs(lambda: runs.append(1)):
        rd.simulate(reference, duration=0.02, output_interval=None)
        rd.simulate(reference, duration=0.02, output_interval=None)
    rd.simulate(reference, duration=0.02, output_interval=None)
    assert len(runs) == 2


def test_a_failed_simulate_leaves_no_output_folder_it_made(tmp_path, capsys, monkeypatch):
    import rockdrill.simulation as simulation
    from rockdrill.errors import SimulationError

    real = simulation.simulate

    def fails_on_the_long_run(p, **kw):
        if kw.get("duration", 0) > 0.01:
            raise SimulationError("step size too small", 0.1, {})
        return real(p, **kw)

    monkeypatch.setattr(simulation, "simulate", fails_on_the_long_run)
    out = tmp_path / "run"
    code, _, err = cli(capsys, "simulate", "--duration", "0.2", "--out", out)
    assert code == 1 and "step size too small" in err and not out.exists()
