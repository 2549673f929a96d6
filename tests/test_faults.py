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
from rockdrill.errors import ParameterError, StudyError
from rockdrill.files import OutputLock, atomic_write
from rockdrill.studies import DaskExecutor, PoolExecutor, SerialExecutor, grid, sweep
from rockdrill.studies.store import Store
from rockdrill.studies.sweep import evaluate as real_evaluate
from cli_helpers import cli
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


@pytest.mark.parametrize("guard", [
    pytest.param("signal", marks=pytest.mark.skipif(not sys.platform.startswith("linux"), reason="parent-death signal is Linux's")),
    "watchdog",  # the portable guard alone, with the workers inside a simulation
])
def test_pool_workers_die_with_a_killed_parent(guard):
    task = ("import time\ndef task(s):\n    time.sleep(s)\n" if guard == "signal" else
            "import rockdrill\ndef task(s):\n    rockdrill.simulate('reference', duration=s, output_interval=None)\n")
    script = (task + "import rockdrill.studies.executor as executor\n"
              f"executor.PARENT_DEATH_SIGNAL = {guard == 'signal'}\nex = executor.PoolExecutor(2)\n"
              "print('ready', flush=True)\nfor _ in ex.as_completed(task, [120, 120]):\n    pass\n")
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    workers = []
    try:
        assert parent.stdout.readline().strip() == "ready"
        deadline = time.time() + 60
        while len(_children(parent.pid)) < 2 and time.time() < deadline:
            time.sleep(0.1)
        workers = _children(parent.pid)
        assert len(workers) >= 2
        time.sleep(1.0)  # the tasks are running
        parent.kill()
        parent.wait(10)
        deadline = time.time() + 15
        while any(_alive(w) for w in workers) and time.time() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), "workers outlived their killed parent"
    finally:
        parent.kill()
        for w in workers:  # a failed test leaves no worker behind
            if _alive(w):
                os.kill(w, signal.SIGKILL)


def test_a_task_that_kills_its_pool_worker_is_handed_to_lost_and_the_rest_finish():
    with PoolExecutor(2) as ex:
        got = ex.map(die_on, ["a", "b", "die", "c", "d", "e"], lost=lambda x, why: f"lost {x}: {why[:20]}")
        assert got[:2] == ["a", "b"] and got[3:] == ["c", "d", "e"]
        assert got[2].startswith("lost die: its worker process")
        assert ex.map(die_on, ["f", "g"]) == ["f", "g"], "the pool works on after a restart"


def test_a_batched_pool_gives_every_item_once_in_place_and_finds_the_killer_in_its_batch():
    from rockdrill.studies.executor import batch_sizes

    items = [f"x{i}" for i in range(40)]
    items[23] = "die"
    sizes = list(batch_sizes(40, 2))  # a quarter of what is left per task, down to single items
    assert sizes[:3] == [10, 8, 6] and sizes[-4:] == [1, 1, 1, 1] and sum(sizes) == 40  # "die" is in the third
    assert sizes == sorted(sizes, reverse=True)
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
    assert not (tmp_path / "s.parquet.d" / ".rockdrill.lock").exists(), "a released lock removes its file"
    study = sweep(grid(["S_R=28.5"]), "reference", FAST, SerialExecutor(), out, progress=False)
    assert len(study.table) == 1, "free again once the other run ends"


def test_a_lock_file_left_by_a_killed_run_is_taken_and_removed(tmp_path):
    # a killed run leaves its file but not its lock (the kernel drops a dead process's locks)
    (tmp_path / ".rockdrill.lock").write_text("99999999")
    lock = OutputLock(tmp_path)
    assert (tmp_path / ".rockdrill.lock").read_text() == str(os.getpid())
    with pytest.raises(ParameterError, match=r"in use by another rockdrill run \(pid %d\)" % os.getpid()):
        OutputLock(tmp_path)
    lock.release()
    assert os.listdir(tmp_path) == []
    OutputLock(tmp_path).release()  # and taken again


def test_writes_never_follow_planted_symbolic_links(tmp_path, capsys):
    victims = tmp_path / "victims"
    victims.mkdir()
    run = tmp_path / "run"
    run.mkdir()
    for name in ("metrics.json", "overview.png", "blows.csv", "blows.csv.tmp", "series.parquet"):
        (victims / name).write_text("precious")
        (run / name).symlink_to(victims / name)
    code, _, err = cli(capsys, "simulate", "--duration", "0.2", "--out", run, "--plots", "overview")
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


def test_design_and_rig_outputs_never_follow_planted_links(tmp_path, reference):
    from rockdrill import fmu
    from rockdrill.design import accumulator as acc
    from rockdrill.design.export import write_toml
    from rockdrill.rig import generate, read
    from rockdrill.rig.recording import impact_level

    dyn = acc.dynamics(reference, 18e6)
    recordings = ["r.generated.csv", "r.generated.mat", "r.generated.tdms", "r.generated.uff", "r.generated.mf4"]
    names = ["set.toml", "drill.fmu", "r73.generated.mat", *recordings, *(f"{n}.png" for n in dyn.bode_curves([10.0]))]
    victims, out = tmp_path / "victims", tmp_path / "out"
    victims.mkdir()
    out.mkdir()
    for name in names:
        (victims / name).write_text("precious")
        (out / name).symlink_to(victims / name)
    write_toml(reference, out / "set.toml")
    assert rd.load_params(out / "set.toml").vector() == reference.vector()
    rec = generate.clean(reference, duration=0.05, settle=0.05, rate=20_000)
    for name in recordings:
        assert generate.write(rec, out / name) == out / name
        # the reader zeroes the displacement at the impact (its lowest positions)
        x = rec["piston_position"]
        assert read(out / name, allow_gaps=True)["piston_position"] == pytest.approx(x - impact_level(x), abs=1e-5)
    generate.write_mat73(rec, out / "r73.generated.mat")
    assert len(read(out / "r73.generated.mat").time) == len(rec.time)
    assert len(acc.plot_bode(dyn, out)) == len(dyn.bode_curves([10.0]))
    fmu.export(reference, out / "drill.fmu")
    assert all((victims / n).read_text() == "precious" for n in names), "a write went through a planted link"
    assert not any((out / n).is_symlink() for n in names)
    assert sorted(os.listdir(out)) == sorted(names), "no temporary file left, and the lock's file removed"
    with OutputLock(out), pytest.raises(ParameterError, match="in use by another rockdrill run"):
        acc.plot_bode(dyn, out)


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
    (["calibrate-metrics", "paper-sr"], "rockdrill.calibration.calibrate_metrics"),
])
def test_ctrl_c_keeps_what_is_done_and_says_where(capsys, monkeypatch, tmp_path, command, target):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(target, interrupted)
    code, _, err = cli(capsys, *command, "--out", tmp_path / "o", "--executor", "serial", "--duration", "0.1")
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


def test_an_interrupted_calibration_keeps_its_model_runs_and_a_rerun_goes_on(tmp_path, reference):
    from rockdrill.rig import generate, read
    from rockdrill.rig.calibrate import Free, calibrate
    from rockdrill.simulation import counting_runs

    truth = reference.replace(rock_stiffness_N_m="2.2 GN/m")
    rec = read(generate.write(generate.degrade(generate.clean(truth, 0.3, 0.4)), tmp_path / "cal.generated.csv"))
    free = [Free("rock_stiffness_N_m", 0.8e9, 3e9, 1.5e9)]
    runs = []

    def counted(interrupt_at=None):
        def observe():
            runs.append(1)
            if len(runs) == interrupt_at:
                raise KeyboardInterrupt
        return counting_runs(observe)

    with counted():
        whole = calibrate(rec, reference, free, max_evaluations=3)
    whole_runs, runs[:] = len(runs), []
    folder = tmp_path / "fit.toml.d"
    with pytest.raises(KeyboardInterrupt), counted(interrupt_at=3):
        calibrate(rec, reference, free, max_evaluations=3, runs_dir=folder)
    assert len(list((folder / "rows").glob("*.json"))) == 2, "the third run was interrupted before it finished"
    runs[:] = []
    with counted():  # the folder's lock was released: the rerun takes it
        again = calibrate(rec, reference, free, max_evaluations=3, runs_dir=folder)
    assert again.replayed_runs == 2 and len(runs) == whole_runs - 2
    assert again.values == whole.values and again.cost_after == whole.cost_after
    assert whole_runs > 3 and whole.replayed_runs == 0


@pytest.fixture(scope="module")
def small_recording(tmp_path_factory):
    from rockdrill.rig import generate

    rec = generate.degrade(generate.clean(rd.load_params(), 0.3, 0.4), generate.Degradation(missing=0))
    return generate.write(rec, tmp_path_factory.mktemp("rec") / "r.csv")


def test_ctrl_c_in_calibrate_and_size_keeps_what_is_done_and_says_where(capsys, monkeypatch, tmp_path, small_recording):
    import rockdrill.rig.calibrate as rig_calibrate
    from rockdrill.design import sizing

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(rig_calibrate, "calibrate", interrupted)
    out = tmp_path / "fitted.toml"
    code, _, err = cli(capsys, "calibrate", small_recording, "--free", "rock_stiffness_N_m", "--out", out)
    assert code == 130 and f"model runs are kept in {out}.d; rerun" in err and not out.exists()
    code, _, err = cli(capsys, "calibrate", small_recording, "--free", "rock_stiffness_N_m")
    assert code == 130 and "give --out to keep them" in err
    # size: the first design is done (and written, when reachable), the second interrupted
    real, calls = sizing._check, []

    def second_interrupted(*a, **k):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(sizing, "_check", second_interrupted)
    monkeypatch.setattr(sizing, "RATIOS", (1.2, 1.35))
    designs = tmp_path / "designs"
    code, _, err = cli(capsys, "size", "--energy", "200", "--frequency", "40", "--out", designs)
    written = sorted(f.name for f in designs.glob("*.toml"))
    assert code == 130 and "designs:" in err and "1/2" in err, err  # the progress bar
    assert f"interrupted after 1 of 2 designs: the {len(written)} reachable design(s) done are written to {designs}" in err
    assert written in ([], ["design_0.toml"])


def test_rig_and_design_commands_write_through_files(capsys, tmp_path, small_recording):
    victims, out = tmp_path / "victims", tmp_path / "out"
    victims.mkdir()
    out.mkdir()
    names = ["blows.csv", "blows.parquet", "summary.json", "compare.csv", "overlay.png"]
    for name in names:
        (victims / name).write_text("precious")
        (out / name).symlink_to(victims / name)
    code, _, err = cli(capsys, "analyze", small_recording, "--out", out)
    assert code == 0, err
    code, _, err = cli(capsys, "compare-rig", small_recording, "--out", out)
    assert code == 0, err
    assert all((victims / n).read_text() == "precious" for n in names)
    assert sorted(os.listdir(out)) == sorted(names) and not any((out / n).is_symlink() for n in names)
    assert json.loads((out / "summary.json").read_text())["blows"] >= 8
    with OutputLock(out):
        code, _, err = cli(capsys, "analyze", small_recording, "--out", out)
        assert code == 2 and "in use by another rockdrill run" in err
    blocked = tmp_path / "a_file"
    blocked.write_text("")
    for command in (["analyze", small_recording], ["compare-rig", small_recording], ["linear-vs-nonlinear"], ["accumulator"]):
        code, _, err = cli(capsys, *command, "--out", blocked / "sub")
        assert code == 2 and "--out" in err and err.count("\n") == 1, (command, err)
    code, _, err = cli(capsys, "calibrate", small_recording, "--free", "rock_stiffness_N_m", "--out", blocked / "f.toml")
    assert code == 2 and "--out" in err and err.count("\n") == 1, err


def test_a_lock_whose_holder_removes_it_meanwhile_is_taken_on_the_new_file(tmp_path, monkeypatch):
    import fcntl

    holder = OutputLock(tmp_path)
    real, calls = fcntl.flock, []

    def flock(fd, op):
        if not calls:
            holder.release()  # the holder ends between this run's open and its lock
        calls.append(fd)
        return real(fd, op)

    monkeypatch.setattr(fcntl, "flock", flock)
    lock = OutputLock(tmp_path)
    assert len(calls) == 2, "the first lock was on the removed file: taken again on a new one"
    assert (tmp_path / ".rockdrill.lock").read_text() == str(os.getpid())
    lock.release()


def _square(x):
    return x * x


@pytest.mark.parametrize("interrupted", [False, True])
def test_a_closed_pool_leaves_no_thread_for_the_exit_to_race(interrupted):
    # the pool's manager thread, left running after close, raced the interpreter's exit hook for
    # its wake-up pipe: "Exception ignored ... OSError: [Errno 9] Bad file descriptor", now and then
    ex = PoolExecutor(workers=2)
    results = ex.as_completed(_square, list(range(8)))
    got = [next(results)[1]]
    manager = ex._pool._executor_manager_thread  # started with the first work
    if not interrupted:  # else a study stopped with work in flight, as by Ctrl-C
        got += [r for _, r in results]
        assert sorted(got) == [x * x for x in range(8)]
    ex.close()
    assert manager is not None and not manager.is_alive()


def test_a_sensitivity_study_with_failed_designs_says_why(capsys):
    # S_R up to 80 mm: the return signal hole then opens beyond the stroke
    code, _, err = cli(capsys, "sensitivity", "--var", "S_R=26:80", "--metric", "impact_power_kW", "--samples", "2",
                       "--duration", "0.2", "--executor", "serial", "--no-progress")
    assert code == 1 and err.count("\n") == 1, err
    assert "sampled designs failed" in err and "the first: ParameterError: return_signal_position_m" in err and "narrow the --var ranges" in err
