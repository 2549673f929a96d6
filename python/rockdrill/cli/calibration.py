"""Calibration against steady metrics: calibrate-metrics (a paper's table, a rig's blow metrics).
The recording-curve calibration `calibrate` is with the rig commands."""

import json
import sys
from pathlib import Path
from typing import List, Optional

import typer

from ..errors import ParameterError, StudyError
from .app import app
from .main import FAILED, fail
from .options import (ExecutorName, JsonOutput, MemoryBudget, NoWorkerTimeout, PoolWorkers, Progress, SchedulerAddress,
                      Seed, budget, open_executor, out_option, positive, unit_option, where_kept, writing)


@app.command(name="calibrate-metrics")
def calibrate_metrics(
    targets: str = typer.Argument(..., help="Targets TOML file, or a shipped name (paper-sr: the paper's S_R table)."),
    free: List[str] = typer.Option([], "--free", help="Setting to fit, NAME=LO:HI in the name's unit, e.g. 'relief_pressure_Pa=16 MPa:26 MPa'; the base value must lie within. Repeatable; default: the free settings the targets file proposes."),
    base: Optional[str] = typer.Option(None, "--base", help="Base parameter set, a built-in name or a TOML file (default: the one the targets name, else reference)."),
    out: out_option("Directory: fit.json, residuals.csv, parameters.csv, calibrated.toml, and every model run (designs/, replayed on a rerun).") = None,
    write_set: Optional[Path] = typer.Option(None, "--write-set", help="Also write the calibrated parameter set to this TOML file."),
    name: Optional[str] = typer.Option(None, "--name", help="Name of the calibrated set (default: BASE-calibrated)."),
    max_iterations: int = typer.Option(30, "--max-iterations", help="Least-squares steps at most."),
    global_search: bool = typer.Option(False, "--global", help="Start from the best point of a differential evolution over the bounds (many more runs)."),
    popsize: int = typer.Option(5, "--popsize", help="With --global: population per free setting."),
    maxiter: int = typer.Option(8, "--maxiter", help="With --global: generations."),
    seed: Seed = 0,
    duration: float = unit_option(3.0, "--duration", unit="s", help="Longest simulated time per model run (s); each run stops once its blows are steady."),
    json_out: JsonOutput = False,
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    scheduler: SchedulerAddress = None,
    no_worker_timeout: NoWorkerTimeout = 60.0,
    progress: Progress = True,
    memory_budget: MemoryBudget = None,
) -> None:
    """Fit assumed settings to steady metrics at operating points (a paper's table, a rig's blow
    metrics); report residuals, uncertainty, correlations and what the targets cannot pin down."""
    from .. import calibration
    from ..files import OutputLock, atomic_write, output_dir
    from ..studies.optimize import check_counts
    from ..studies.sweep import progress_bar

    budget(memory_budget)
    if max_iterations < 1:
        raise ParameterError("--max-iterations", max_iterations, "must be at least 1")
    check_counts(popsize=popsize, maxiter=maxiter)
    t, p, params = calibration.prepare(targets, base, list(free))
    options = {"duration": positive("--duration", duration), "stop_at_steady": True}
    if out is not None and out.exists() and not out.is_dir():
        raise ParameterError("--out", str(out), "is not a folder")
    if write_set is not None and (write_set.is_dir() or not write_set.parent.is_dir()):
        raise ParameterError("--write-set", str(write_set), "must be a file in an existing folder")
    command = " ".join(["rockdrill", *sys.argv[1:]]) if sys.argv[1:2] == ["calibrate-metrics"] else ""
    runs = len(t.points) * (1 + max_iterations * (len(params) + 1) + 2 * len(params))
    if global_search:
        runs += len(t.points) * popsize * len(params) * (maxiter + 1)
    from ..limits import check_designs

    check_designs("--max-iterations" + ("/--popsize/--maxiter" if global_search else ""),
                  f"{max_iterations}/{popsize}/{maxiter}" if global_search else max_iterations, runs)  # before any run
    bar = progress_bar(runs, 0, progress and not json_out, "model runs (at most)", "run")
    store = out / "designs" if out is not None else None
    ex = open_executor(executor, workers, scheduler, no_worker_timeout)
    try:
        cal = calibration.calibrate_metrics(t, p, params, ex, store, options, max_iterations, global_search, popsize,
                                            maxiter, seed, bar, command)
    except KeyboardInterrupt:
        typer.echo(f"interrupted after {bar.n} model runs: {where_kept(store, 'finished model runs')}", err=True)
        raise typer.Exit(130)
    except StudyError as e:
        raise StudyError(f"{e}; {where_kept(store, 'finished model runs')}") from None
    finally:
        bar.close()
        ex.close()
    if out is not None:
        with writing("--out", out):
            lock = OutputLock(output_dir(out))
            try:
                cal.write(out, name)
            finally:
                lock.release()
    if write_set is not None and cal.trusted:
        with writing("--write-set", write_set):
            atomic_write(write_set, cal.toml(name))
    typer.echo(json.dumps(cal.to_dict(), default=str) if json_out else cal.text())
    if not cal.trusted:
        fail(StudyError("the fit cannot be trusted: " + "; ".join(cal.untrusted) + "; no parameter set written"), FAILED)
