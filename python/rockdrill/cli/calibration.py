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
    reading: List[str] = typer.Option([], "--reading", help="A choice to decide on the evidence, NAME=OPT,OPT or NAME (all its options), e.g. 'passage_flow_law=constant,churchill'; the fit runs for every combination and the combinations are ranked by AIC. Repeatable; default: the targets file's [readings]."),
    no_readings: bool = typer.Option(False, "--no-readings", help="One fit with the base's readings, ignoring the targets file's [readings]."),
    base: Optional[str] = typer.Option(None, "--base", help="Base parameter set, a built-in name or a TOML file (default: the one the targets name, else reference)."),
    out: out_option("Directory: fit.json, residuals.csv, parameters.csv, calibrated.toml, and every model run (designs/, replayed on a rerun).") = None,
    write_set: Optional[Path] = typer.Option(None, "--write-set", help="Also write the calibrated parameter set to this TOML file."),
    name: Optional[str] = typer.Option(None, "--name", help="Name of the calibrated set (default: BASE-calibrated)."),
    max_iterations: int = typer.Option(30, "--max-iterations", help="Least-squares steps at most."),
    screen_iterations: Optional[int] = typer.Option(None, "--screen-iterations", help="With readings to compare: fit every combination with this many least-squares steps, then continue the best one's fit to --max-iterations."),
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
    if no_readings and reading:
        raise ParameterError("--no-readings", True, "goes without --reading")
    chosen = {} if no_readings else calibration.prepare_readings(t, list(reading))
    if screen_iterations is not None and not chosen:
        raise ParameterError("--screen-iterations", screen_iterations, "goes with readings to compare (--reading or the file's [readings])")
    if screen_iterations is not None and not 1 <= screen_iterations <= max_iterations:
        raise ParameterError("--screen-iterations", screen_iterations, f"must be from 1 to --max-iterations ({max_iterations})")
    if chosen and global_search:
        raise ParameterError("--global", True, "goes with one fit, not with a comparison of readings (--reading or the file's [readings]; --no-readings for one fit)")
    combos = calibration.combinations(chosen) if chosen else [{}]
    options = {"duration": positive("--duration", duration), "stop_at_steady": True}
    if out is not None and out.exists() and not out.is_dir():
        raise ParameterError("--out", str(out), "is not a folder")
    if write_set is not None and (write_set.is_dir() or not write_set.parent.is_dir()):
        raise ParameterError("--write-set", str(write_set), "must be a file in an existing folder")
    command = " ".join(["rockdrill", *sys.argv[1:]]) if sys.argv[1:2] == ["calibrate-metrics"] else ""
    def per_fit(steps: int) -> int:  # model runs of one fit at most
        return len(t.points) * (1 + steps * (len(params) + 1) + 2 * len(params))

    runs = len(combos) * per_fit(screen_iterations or max_iterations) + (per_fit(max_iterations) if screen_iterations else 0)
    if global_search:
        runs += len(t.points) * popsize * len(params) * (maxiter + 1)
    from ..limits import check_designs

    check_designs("--max-iterations" + ("/--popsize/--maxiter" if global_search else ""),
                  f"{max_iterations}/{popsize}/{maxiter}" if global_search else max_iterations, runs)  # before any run
    bar = progress_bar(runs, 0, progress and not json_out, "model runs (at most)", "run")
    store = out / "designs" if out is not None else None
    ex = open_executor(executor, workers, scheduler, no_worker_timeout)
    try:
        if chosen:
            def said(i, n, c, continued=False):
                what = "the best continued" if continued else f"readings {i + 1}/{n}"
                bar.write(f"{what}: {calibration.readings.label(c.readings)}: chi2 {c.chi2:.4g}, AIC {c.aic:.4g}", file=sys.stderr)

            cal = calibration.compare_readings(t, p, params, chosen, ex, store, options, max_iterations, bar, command, said,
                                               screen_iterations)
        else:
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
    best = cal.best.calibration if chosen else cal
    if write_set is not None and best.trusted:
        with writing("--write-set", write_set):
            atomic_write(write_set, best.toml(name))
    typer.echo(json.dumps(cal.to_dict(), default=str) if json_out else cal.text())
    if not best.trusted:
        fail(StudyError("the fit cannot be trusted: " + "; ".join(best.untrusted) + "; no parameter set written"), FAILED)
