"""The `rockdrill` command: thin over the Python API. Tables for people, `--json` for machines;
bad input exits with code 2 and one line naming the parameter, its value and the rule."""

from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from .errors import ParameterError, SimulationError, StudyError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, rich_markup_mode=None,
                  help="Simulate and study hydraulic rock-drill impact mechanisms.")


def _show_version(value: bool) -> None:
    if value:
        from . import __version__

        typer.echo(f"rockdrill {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_show_version, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """Simulate and study hydraulic rock-drill impact mechanisms."""

# options several commands share, declared once
BaseSet = Annotated[str, typer.Option("--base", help="Base parameter set: a built-in name or a TOML file.")]
Duration = Annotated[float, typer.Option("--duration", help="Simulated time (s).")]
DesignDuration = Annotated[float, typer.Option("--duration", help="Simulated time per design (s).")]
Seed = Annotated[int, typer.Option("--seed", help="Random seed: the same seed gives the same designs.")]
JsonOutput = Annotated[bool, typer.Option("--json", help="Print JSON on stdout instead of a table.")]
# how a study runs its designs: sweep, optimize, sensitivity and calibrate-paper
ExecutorName = Annotated[str, typer.Option("--executor", help="serial or pool (all cores).")]
PoolWorkers = Annotated[Optional[int], typer.Option("--workers", help="Pool size (default: all cores).")]
SchedulerAddress = Annotated[Optional[str], typer.Option("--scheduler", help="Run on a Dask cluster: tcp://HOST:PORT.")]
NoWorkerTimeout = Annotated[float, typer.Option("--no-worker-timeout", help="With --scheduler: stop (keeping what finished) once the cluster has had no worker this long (s).")]
MemoryBudget = Annotated[Optional[str], typer.Option("--memory-budget", help="Refuse work estimated to need more memory than this, e.g. '2 GB' (default: half the machine's memory).")]
Progress = Annotated[bool, typer.Option("--progress/--no-progress", help="Progress bar on stderr.")]

BAD_INPUT = 2
FAILED = 1


def _fail(e: Exception, code: int) -> None:
    typer.echo(f"error: {e}", err=True)
    raise typer.Exit(code)


@contextmanager
def _writing(option: str, path: Path):
    """Output that cannot be written (a missing disk, no permission) is bad input, exit 2."""
    try:
        yield
    except OSError as e:
        raise ParameterError(option, str(path), f"cannot be written: {e.strerror or e}") from e


def parse_sets(items: List[str]) -> dict[str, str]:
    """NAME=VALUE pairs (NAME a canonical name or a paper symbol; VALUE may carry a unit)."""
    out = {}
    for item in items:
        if "=" not in item:
            raise ParameterError("--set", item, "must be NAME=VALUE, e.g. S_R=28.5 or relief_pressure_Pa='18 MPa'")
        k, v = item.split("=", 1)
        if not k.strip():
            raise ParameterError("--set", item, "needs a parameter name before '='")
        if k.strip() in out:
            raise ParameterError(k.strip(), v.strip(), "given twice (in --set)")
        out[k.strip()] = v.strip()
    return out


def _table(rows: list[tuple[str, str, str]]) -> str:
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    return "\n".join(f"  {a:<{w0}}  {b:>{w1}}  {c}" for a, b, c in rows)


def _progress(duration: float):
    """A one-line progress display on a terminal, for runs long enough to need one."""
    if duration < 5.0 or not sys.stderr.isatty():
        return None

    def show(t: float) -> None:
        sys.stderr.write(f"\rsimulating: {t:7.2f} / {duration:g} s")
        sys.stderr.flush()

    return show


_PEOPLE = [
    ("impact velocity", "impact_velocity_m_s", "m/s", "{:.3f}"),
    ("impact energy", "impact_energy_J", "J", "{:.1f}"),
    ("frequency", "frequency_Hz", "Hz", "{:.2f}"),
    ("impact power", "impact_power_kW", "kW", "{:.2f}"),
    ("total stroke", "stroke_mm", "mm", "{:.2f}"),
    ("rebound velocity", "rebound_velocity_m_s", "m/s", "{:.3f}"),
    ("valve switch, return stroke", "valve_switch_return_ms", "ms", "{:.2f}"),
    ("valve switch, impact stroke", "valve_switch_impact_ms", "ms", "{:.2f}"),
    ("peak front pressure", "peak_front_pressure_MPa", "MPa", "{:.2f}"),
    ("peak rear pressure", "peak_rear_pressure_MPa", "MPa", "{:.2f}"),
    ("peak signal pressure", "peak_signal_pressure_MPa", "MPa", "{:.2f}"),
    ("mean supply pressure", "mean_supply_pressure_MPa", "MPa", "{:.2f}"),
    ("peak HP line flow", "peak_hp_line_flow_L_min", "L/min", "{:.1f}"),
    ("hydraulic input power", "hydraulic_input_power_kW", "kW", "{:.2f}"),
    ("efficiency (impact/input)", "efficiency", "%", "{:.1%}"),
    ("energy balance error", "energy_balance_error", "", "{:.1e}"),
]


def format_metrics(m: dict) -> str:
    rows = []
    for label, key, unit, fmt in _PEOPLE:
        v = m.get(key)
        text = "n/a" if v is None else fmt.format(v)
        rows.append((label, text, "" if unit == "%" else unit))
    if m["steady_state"]:
        state = f"steady state over the last {m['steady_blows']} of {m['blows']} blows" + (" (period doubling: alternating blows)" if m["period"] == 2 else "")
    else:
        state = f"NOT steady after {m['simulated_s']:.2f} s: averages of the last {m['blows'] and min(8, m['blows'])} blows"
    head = f"{m['parameter_set']}: {m['simulated_s']:.2f} s simulated in {m['wall_time_s']:.2f} s; {state}"
    return head + "\n" + _table(rows)


@app.command()
def simulate(
    params: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE: change a parameter (canonical name or paper symbol; the value may carry a unit). Repeatable."),
    duration: Duration = 3.0,
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object of metrics on stdout."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write blow table, time series (CSV and Parquet), audit, metrics and PNG plots here."),
    output_interval: float = typer.Option(1e-4, "--output-interval", help="Time-series sampling for --out (s)."),
    method: str = typer.Option("bdf", "--method", help="Integrator: bdf or esdirk34."),
    rtol: Optional[float] = typer.Option(None, "--rtol", help="Relative tolerance (default: from the convergence study)."),
    atol: Optional[float] = typer.Option(None, "--atol", help="Absolute tolerance on scaled states (mm, m/s, MPa, mL, L/s)."),
    memory_budget: MemoryBudget = None,
) -> None:
    """Simulate a drill and print its steady-state blow metrics."""
    from .files import OutputLock, output_dir
    from .simulation import simulate as run

    _budget(memory_budget)
    p = _load_with(params, set_)
    _positive("--output-interval", output_interval)
    if out is not None:  # the output and its series checked before the run, the folder locked for it
        run(p, duration=min(duration, 1e-4) if duration > 0 else duration, output_interval=None, method=method,
            rtol=rtol, atol=atol)
        from .simulation import check_series_memory

        check_series_memory(duration, output_interval, "--output-interval")
        made = not out.exists()
        lock = OutputLock(output_dir(out))
    written = False
    try:
        r = run(p, duration=duration, output_interval=output_interval if out else None, method=method, rtol=rtol, atol=atol,
                progress=_progress(duration))
        if sys.stderr.isatty() and duration >= 5.0:
            sys.stderr.write("\r" + " " * 40 + "\r")
        m = r.metrics()
        if json_out:
            typer.echo(json.dumps(m))
        else:
            typer.echo(format_metrics(m))
            for w in r.warnings:
                typer.echo(f"warning: {w}", err=True)
        if out is not None:
            with _writing("--out", out):
                files = r.write(out, lock=False)
            written = True
            if not json_out:
                typer.echo(f"wrote {len(files)} files to {out}")
    finally:
        if out is not None:
            lock.release()
            if made and not written:  # a failed or interrupted run leaves no folder it made
                lock.path.unlink(missing_ok=True)
                try:
                    out.rmdir()
                except OSError:
                    pass


def _positive(option: str, value: float) -> float:
    import math

    if not (math.isfinite(value) and value > 0):
        raise ParameterError(option, value, "must be a positive finite number")
    return value


def _budget(text: Optional[str]) -> None:
    from .limits import set_budget

    set_budget(text)  # None: the default (so one command's budget never carries over to the next)


_BLOW_PEOPLE = [
    ("impact velocity", "impact_velocity_m_s", "m/s", "{:.3f}"),
    ("impact energy", "impact_energy_J", "J", "{:.1f}"),
    ("rebound velocity", "rebound_velocity_m_s", "m/s", "{:.3f}"),
    ("energy to rock", "energy_to_rock_J", "J", "{:.1f}"),
    ("transfer efficiency", "transfer_efficiency", "%", "{:.1%}"),
    ("  with rebound recovered", "transfer_efficiency_with_rebound", "%", "{:.1%}"),
    ("penetration", "penetration_mm", "mm", "{:.3f}"),
    ("peak force on rock", "peak_force_kN", "kN", "{:.0f}"),
    ("peak contact force", "peak_contact_force_kN", "kN", "{:.0f}"),
    ("contact time", "contact_time_ms", "ms", "{:.3f}"),
    ("peak shank stress", "peak_shank_stress_MPa", "MPa", "{:.0f}"),
    ("secondary impacts", "secondary_impacts", "", "{}"),
    ("gauge: incident energy", "gauge_incident_energy_J", "J", "{:.1f}"),
    ("gauge: reflected energy", "gauge_reflected_energy_J", "J", "{:.1f}"),
    ("energy balance error", "energy_balance_error", "", "{:.1e}"),
]


@app.command()
def blow(
    params: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE: change a parameter (as for simulate). Repeatable."),
    velocity: float = typer.Option(..., "--velocity", help="Impact velocity of the piston (m/s)."),
    json_out: JsonOutput = False,
    out: Optional[Path] = typer.Option(None, "--out", help="Write the strain-gauge trace (CSV and Parquet), the metrics and a plot of the incident and reflected waves here."),
    classical: bool = typer.Option(False, "--classical", help="The textbook case: a uniform piston of d2 and the piston mass on the shank alone, the shank on the rock."),
) -> None:
    """One blow of the drill steel as 1-D stress waves, no hydraulics: rebound, energy to the rock, penetration."""
    from .wave import blow as strike

    p = _load_with(params, set_)
    b = strike(p, velocity, classical=classical)
    m = b.metrics()
    if json_out:
        typer.echo(json.dumps(m))
    else:
        rows = [(label, "n/a" if m.get(k) is None else fmt.format(m[k]), "" if unit == "%" else unit) for label, k, unit, fmt in _BLOW_PEOPLE]
        kind = "classical: uniform piston on the shank" if classical else "stepped piston on the drill steel"
        end = "the piston left" if m["separated"] else "the window ended before the piston left"
        typer.echo(f"{p.name}, one blow at {velocity:g} m/s ({kind}); {m['duration_ms']:.2f} ms, {end}\n" + _table(rows))
    if out is not None:
        with _writing("--out", out):
            files = b.write(out)
        if not json_out:
            typer.echo(f"wrote {len(files)} files to {out}")


@app.command(name="export-fmu")
def export_fmu(
    params: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE: change a parameter before the export (canonical name or paper symbol; the value may carry a unit). Repeatable."),
    out: Path = typer.Option(..., "--out", help="The FMU file to write, e.g. DRILL.fmu."),
    fmi: int = typer.Option(2, "--fmi", help="FMI version: 2 (FMI 2.0) or 3 (FMI 3.0)."),
) -> None:
    """Export the drill as a co-simulation FMU (Linux x86-64) for a system model of the rig."""
    from .fmu import FmuLibraryMissing, export

    p = _load_with(params, set_)
    try:
        path = export(p, out, fmi)
    except FmuLibraryMissing as e:
        _fail(e, FAILED)
    typer.echo(f"wrote {path}: FMI {fmi}.0 co-simulation FMU of {p.name}")


@app.command()
def params(
    name: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    json_out: bool = typer.Option(False, "--json", help="JSON list instead of a table."),
    markdown: bool = typer.Option(False, "--markdown", help="A Markdown table (as in the README)."),
    toml: bool = typer.Option(False, "--toml", help="The set as a complete, commented TOML file to edit (print it, or write it with --out)."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE changes before listing or writing (as for simulate)."),
    out: Optional[Path] = typer.Option(None, "--out", help="With --toml: write the file here instead of printing it."),
) -> None:
    """List every parameter with unit, paper symbol, value and provenance; or write them as a TOML file."""
    p = _load_with(name, set_)
    if out is not None and not toml:
        raise ParameterError("--out", str(out), "is for --toml (the table goes to stdout)")
    if toml:
        text = p.to_toml() + "\n"
        if out is None:
            typer.echo(text, nl=False)
            return
        from .files import atomic_write

        if out.is_dir():
            raise ParameterError("--out", str(out), "is a folder: give the .toml file to write")
        with _writing("--out", out):
            atomic_write(out, text)
        typer.echo(f"wrote {out} (every parameter of {p.name}; edit it, or keep only what differs beside `base = \"{name}\"`)")
        return
    df = p.table()
    if json_out:
        typer.echo(df.to_json(orient="records"))
        return
    if markdown:
        typer.echo(p.markdown())
        return
    typer.echo(f"{p.name}: {p.title}")
    for _, r in df.iterrows():
        sym = f"({r['symbol']})" if r["symbol"] else ""
        value = r["value"] if isinstance(r["value"], str) else f"{r['value']:.6g}"
        typer.echo(f"  {r['name']:<38} {sym:<10} {value:>12} {r['unit']:<8} {r['provenance']:<11} {r['note']}")


def _executor(executor: str, workers: Optional[int], scheduler: Optional[str], no_worker_timeout: float = 60.0):
    from .studies import make_executor

    ex = make_executor(executor, workers, scheduler, no_worker_timeout)
    if scheduler:  # Dask logs a lost connection with tracebacks; the study reports it in one line
        import logging

        for name in ["distributed"] + [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]:
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    return ex


def _kept(out: Optional[Path], what: str = "evaluated designs") -> str:
    return f"{what} are kept in {out}; rerun the same command to continue" if out else f"{what} are lost (give --out to keep them)"


_SWEEP_COLUMNS = [("impact_velocity_m_s", "v_i m/s", "{:.3f}"), ("frequency_Hz", "f Hz", "{:.2f}"),
                  ("impact_power_kW", "P kW", "{:.2f}"), ("stroke_mm", "stroke mm", "{:.2f}"),
                  ("peak_hp_line_flow_L_min", "HP flow L/min", "{:.1f}"),
                  ("front_peak_time_ms", "front peak ms", "{:.2f}"), ("rear_peak_time_ms", "rear peak ms", "{:.2f}")]


def format_study(table, names: list[str]) -> str:
    head = names + [c[1] for c in _SWEEP_COLUMNS] + ["status"]
    rows = []
    for _, r in table.iterrows():
        cells = [f"{r[n]:g}" if isinstance(r.get(n), float) else str(r.get(n)) for n in names]
        for key, _, fmt in _SWEEP_COLUMNS:
            v = r.get(key)
            cells.append("-" if v is None or v != v else fmt.format(v))
        cells.append(r["status"] if r["status"] == "ok" else f"failed: {r['error'][:60]}")
        rows.append(cells)
    widths = [max(len(h), *(len(c[i]) for c in rows)) for i, h in enumerate(head)]
    line = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths))  # noqa: E731
    return "\n".join([line(head)] + [line(c) for c in rows])



@app.command()
def sweep(
    specs: List[str] = typer.Argument(..., help="NAME=VALUES: a list (26.5,28.5,30.5 or '6,7,8 MPa'), a range LO:HI:N, or with --lhs a range LO:HI. Several give a full grid."),
    base: BaseSet = "reference",
    out: Optional[Path] = typer.Option(None, "--out", help="Parquet file of the rows; finished designs are kept beside it (<out>.d/) and skipped on rerun."),
    lhs: Optional[int] = typer.Option(None, "--lhs", help="Latin hypercube of N designs over the NAME=LO:HI ranges instead of a grid."),
    seed: int = typer.Option(0, "--seed", help="Seed of the Latin hypercube."),
    duration: DesignDuration = 3.0,
    stop_at_steady: bool = typer.Option(False, "--stop-at-steady", help="End each run once its blows stop changing."),
    json_out: bool = typer.Option(False, "--json", help="Print a JSON list, one object per design."),
    plots: Optional[Path] = typer.Option(None, "--plots", help="Write overlay and metric plots (PNG) to this directory."),
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    scheduler: SchedulerAddress = None,
    no_worker_timeout: NoWorkerTimeout = 60.0,
    method: str = typer.Option("bdf", "--method", help="Integrator: bdf or esdirk34."),
    rtol: Optional[float] = typer.Option(None, "--rtol"),
    atol: Optional[float] = typer.Option(None, "--atol"),
    progress: Progress = True,
    memory_budget: MemoryBudget = None,
) -> None:
    """Sweep parameters over lists, ranges, grids or a Latin hypercube; print the steady metrics."""
    from .params import load
    from .studies import grid, latin_hypercube
    from .studies import sweep as run_sweep

    _budget(memory_budget)
    p = load(base)
    designs = latin_hypercube(specs, lhs, seed) if lhs is not None else grid(specs)
    options = {"duration": duration, "stop_at_steady": stop_at_steady, "method": method, "rtol": rtol, "atol": atol}
    _check_options(p, options)
    if plots is not None and plots.exists() and not plots.is_dir():
        raise ParameterError("--plots", str(plots), "is not a folder")
    ex = _executor(executor, workers, scheduler, no_worker_timeout)
    try:
        study = run_sweep(designs, p, options, ex, out, progress and not json_out, keep_curves=plots is not None)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: {_kept(Path(f'{out}.d') if out else None, 'finished designs')}", err=True)
        raise typer.Exit(130)
    finally:
        ex.close()
    table = study.table
    if json_out:
        typer.echo(table.to_json(orient="records"))
    else:
        typer.echo(format_study(table, study.names))
        failed = int((table.status != "ok").sum())
        if failed:
            typer.echo(f"{failed} of {len(table)} designs failed (errors recorded in the table)", err=True)
    if plots is not None:
        _write_study_plots(study, plots)


def _check_options(p, options: dict) -> None:
    """Bad simulation options fail before the study starts, not once per design."""
    from .simulation import simulate

    simulate(p, duration=min(options["duration"], 1e-4) if options["duration"] > 0 else options["duration"],
             output_interval=None, method=options["method"], rtol=options["rtol"], atol=options["atol"])


def _write_study_plots(study, directory: Path) -> None:
    import matplotlib.pyplot as plt

    from .files import output_dir, write_figure
    from .studies.plots import plot_metrics, plot_overlays

    with _writing("--plots", directory):
        output_dir(directory, "--plots")
        for name, fig in (("overlays", plot_overlays(study)), ("metrics", plot_metrics(study))):
            write_figure(fig, directory / f"{name}.png", dpi=100)
            plt.close(fig)


def _variables(specs: List[str]):
    from .studies.optimize import parse_variables

    return parse_variables(list(specs))


@app.command()
def optimize(
    var: List[str] = typer.Option(..., "--var", help="Design variable NAME=LO:HI (the name's unit: mm for S_R, MPa for P_H, SI for canonical names). Repeatable."),
    metric: str = typer.Option("impact_power_kW", "--metric", help="Metric to optimise (a key of simulate --json)."),
    minimize: bool = typer.Option(False, "--minimize", help="Minimise instead of maximise."),
    constraint: List[str] = typer.Option([], "--constraint", help="METRIC<=X, METRIC>=X or METRIC=LO:HI, e.g. stroke_mm<=57, peak_rear_pressure_MPa<=32, frequency_Hz=35:50."),
    pareto_with: Optional[str] = typer.Option(None, "--pareto", help="Multi-objective (NSGA-II): a second metric to minimise against the first, e.g. peak_rear_pressure_MPa."),
    base: BaseSet = "reference",
    popsize: int = typer.Option(8, "--popsize", help="Population per variable (differential evolution) or in all (NSGA-II x 2)."),
    maxiter: int = typer.Option(15, "--maxiter", help="Generations."),
    seed: Seed = 0,
    duration: DesignDuration = 3.0,
    out: Optional[Path] = typer.Option(None, "--out", help="Directory: evaluated designs (kept for reruns), result JSON, Pareto plot."),
    json_out: JsonOutput = False,
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    scheduler: SchedulerAddress = None,
    no_worker_timeout: NoWorkerTimeout = 60.0,
    progress: Progress = True,
    memory_budget: MemoryBudget = None,
) -> None:
    """Optimise a design (differential evolution), or trace a Pareto front (NSGA-II)."""
    _budget(memory_budget)
    from .files import atomic_write, output_dir
    from .params import load
    from .result import check_metric
    from .studies.optimize import Constraint, check_counts, optimize as run_de, pareto

    p = load(base)
    variables = _variables(var)
    check_metric(metric, "--metric")
    if pareto_with:
        check_metric(pareto_with, "--pareto")
    constraints = [Constraint.parse(c) for c in constraint]
    check_counts(popsize=popsize, maxiter=maxiter)
    _check_options(p, {"duration": duration, "stop_at_steady": True, "method": "bdf", "rtol": None, "atol": None})
    if out is not None:
        output_dir(out)
    ex = _executor(executor, workers, scheduler, no_worker_timeout)
    options = {"duration": duration, "stop_at_steady": True}
    shown = progress and not json_out
    try:
        if pareto_with:
            res = pareto(p, variables, [(metric, not minimize), (pareto_with, False)], constraints, ex, options,
                         pop_size=2 * popsize, generations=maxiter, seed=seed, progress=shown)
            result = {"front": res.front.to_dict(orient="records"), "evaluated": len(res.evaluated)}
            if out is not None:
                _pareto_plot(res.front, metric, pareto_with, out / "pareto.png")
        else:
            res = run_de(p, variables, metric, not minimize, constraints, ex, options, popsize=popsize, maxiter=maxiter,
                         seed=seed, store_dir=str(out / "designs") if out else None, progress=shown)
            result = {"best": res.best, "metric": metric, "value": res.best_row.get(metric), "success": res.success,
                      "message": res.message, "best_metrics": {k: v for k, v in res.best_row.items() if k != "design_id"}}
    except KeyboardInterrupt:
        kept = out / "designs" if out is not None and not pareto_with else None
        typer.echo(f"interrupted: {_kept(kept)}", err=True)
        raise typer.Exit(130)
    except StudyError as e:
        kept = out / "designs" if out is not None and not pareto_with else None
        raise StudyError(f"{e}; {_kept(kept)}") from None
    finally:
        ex.close()
    if out is not None:
        atomic_write(out / "result.json", json.dumps(result, default=str, indent=2))
    if json_out:
        typer.echo(json.dumps(result, default=str))
    elif pareto_with:
        typer.echo(f"Pareto front ({len(res.front)} designs, {result['evaluated']} evaluated):")
        typer.echo(res.front.to_string(index=False))
    else:
        typer.echo(f"{'best' if res.success else 'best found (not feasible)'}: " + ", ".join(f"{k}={v:.6g}" for k, v in res.best.items()))
        typer.echo(f"{metric} = {result['value']}" + ("" if res.success else f"  ({res.message})"))


def _pareto_plot(front, x: str, y: str, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(front[x], front[y], "o-")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.grid(True, alpha=0.3)
    ax.set_title("Pareto front")
    fig.tight_layout()
    from .files import write_figure

    write_figure(fig, path, dpi=100)
    plt.close(fig)


@app.command()
def compare(
    base: str = typer.Argument("reference", help="The first design: a parameter set name or TOML file."),
    other: Optional[str] = typer.Argument(None, help="The second design (default: the first with --set changes)."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE changes applied to the second design."),
    duration: Duration = 3.0,
    out: Optional[Path] = typer.Option(None, "--out", help="Write overlay plots (PNG) here."),
    json_out: JsonOutput = False,
) -> None:
    """Compare two designs: change in impact energy, frequency, power and stroke, curves overlaid."""
    from .params import load
    from .simulation import simulate as run

    a = load(base)
    b = _load_with(other or base, set_)
    ra = run(a, duration=duration)
    rb = run(b, duration=duration)
    ma, mb = ra.metrics(), rb.metrics()
    keys = ["impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm", "impact_velocity_m_s",
            "peak_front_pressure_MPa", "peak_rear_pressure_MPa", "mean_supply_pressure_MPa", "efficiency"]
    diff = {k: {"a": ma[k], "b": mb[k], "change": (mb[k] - ma[k]) if ma[k] is not None and mb[k] is not None else None,
                "relative": (mb[k] / ma[k] - 1) if ma[k] and mb[k] is not None else None} for k in keys}
    if json_out:
        typer.echo(json.dumps({"a": a.name, "b": b.name, "metrics": diff}))
    else:
        typer.echo(f"A = {a.name}\nB = {b.name}")
        shown = lambda v: "n/a" if v is None else f"{v:.4g}"  # noqa: E731 - a design without steady blows has no metrics
        rows = [(k, shown(d["a"]), shown(d["b"]), f"{d['relative']:+.1%}" if d["relative"] is not None else "n/a") for k, d in diff.items()]
        w = max(len(r[0]) for r in rows)
        typer.echo(f"  {'metric':<{w}}  {'A':>10}  {'B':>10}  {'B vs A':>8}")
        for r in rows:
            typer.echo(f"  {r[0]:<{w}}  {r[1]:>10}  {r[2]:>10}  {r[3]:>8}")
    if out is not None:
        _compare_plots(ra, rb, out)


def _compare_plots(ra, rb, directory: Path) -> None:
    import matplotlib.pyplot as plt

    from . import plots
    from .files import output_dir, write_figure

    with _writing("--out", directory):
        output_dir(directory)
        fig, axs = plt.subplots(3, 2, figsize=(12, 9))
        for r, label in ((ra, "A"), (rb, "B")):
            plots.plot_displacement(r, "piston", axs[0, 0], label=label)
            plots.plot_velocity(r, "piston", axs[0, 1], label=label)
            plots.plot_pressures(r, axs[1, 0], label=label, chambers=("front",))
            plots.plot_pressures(r, axs[1, 1], label=label, chambers=("rear",))
            plots.plot_accumulator_flow(r, axs[2, 0], label=label)
            plots.plot_displacement(r, "valve", axs[2, 1], label=label)
        fig.tight_layout()
        write_figure(fig, directory / "compare.png", dpi=100)
        plt.close(fig)


@app.command()
def sensitivity(
    var: List[str] = typer.Option(..., "--var", help="Parameter NAME=LO:HI. Repeatable."),
    method: str = typer.Option("morris", "--method", help="morris (screening) or sobol."),
    metric: List[str] = typer.Option(["impact_power_kW"], "--metric", help="Metric(s) to analyse."),
    samples: int = typer.Option(8, "--samples", help="Morris trajectories, or Sobol base samples (a power of 2)."),
    base: BaseSet = "reference",
    duration: DesignDuration = 3.0,
    seed: Seed = 0,
    out: Optional[Path] = typer.Option(None, "--out", help="Directory for the table (CSV) and bar plots (PNG)."),
    json_out: JsonOutput = False,
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    scheduler: SchedulerAddress = None,
    no_worker_timeout: NoWorkerTimeout = 60.0,
    progress: Progress = True,
    memory_budget: MemoryBudget = None,
) -> None:
    """Sensitivity of metrics to parameters: Morris screening or Sobol indices (SALib)."""
    _budget(memory_budget)
    from .files import output_dir, write_csv, write_figure
    from .params import load
    from .studies import sensitivity as sa

    if method not in ("morris", "sobol"):
        raise ParameterError("--method", method, "must be morris or sobol")
    p = load(base)
    variables = _variables(var)
    _check_options(p, {"duration": duration, "stop_at_steady": True, "method": "bdf", "rtol": None, "atol": None})
    store = out / "designs" if out is not None else None
    model = sa.DrillModel(p, variables, list(metric), {"duration": duration, "stop_at_steady": True},
                          str(store) if store else None)
    if out is not None:
        output_dir(out)
    ex = _executor(executor, workers, scheduler, no_worker_timeout)
    try:
        if method == "morris":
            res = sa.morris(model, variables, list(metric), trajectories=samples, executor=ex, seed=seed,
                            progress=progress and not json_out)
        else:
            res = sa.sobol(model, variables, list(metric), base_samples=samples, executor=ex, seed=seed,
                           progress=progress and not json_out)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: {_kept(store)}", err=True)
        raise typer.Exit(130)
    except StudyError as e:
        raise StudyError(f"{e}; {_kept(store)}") from None
    except ParameterError as e:
        if e.name != "ranges":
            raise
        _fail(e, FAILED)
    finally:
        ex.close()
    if json_out:
        typer.echo(res.table.to_json(orient="records"))
    else:
        typer.echo(f"{method}: {res.samples} designs evaluated")
        typer.echo(res.table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if out is not None:
        import matplotlib.pyplot as plt

        write_csv(res.table, out / f"{method}.csv", index=False)
        for m in metric:
            ax = sa.plot(res, m)
            ax.figure.tight_layout()
            write_figure(ax.figure, out / f"{method}_{m}.png", dpi=100)
            plt.close(ax.figure)


@app.command(name="calibrate-paper")
def calibrate_paper(
    free: List[str] = typer.Option([], "--free", help="Free setting NAME=LO:HI (default: the undocumented settings of rockdrill.studies.paper.DEFAULT_FREE)."),
    base: BaseSet = "reference",
    popsize: int = typer.Option(6, "--popsize"),
    maxiter: int = typer.Option(30, "--maxiter"),
    seed: Seed = 1,
    out: Optional[Path] = typer.Option(None, "--out", help="Directory: every evaluated design (kept for reruns) and the fit (JSON)."),
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    scheduler: SchedulerAddress = None,
    no_worker_timeout: NoWorkerTimeout = 60.0,
    progress: Progress = True,
    memory_budget: MemoryBudget = None,
) -> None:
    """Fit undocumented settings so that the paper's three S_R cases match (brief.md's table)."""
    _budget(memory_budget)
    from .files import atomic_write, output_dir
    from .params import load
    from .studies import paper
    from .studies.optimize import check_counts

    p = load(base)
    variables = _variables(free) if free else None
    check_counts(popsize=popsize, maxiter=maxiter)
    store = out / "designs" if out is not None else None
    if out is not None:
        output_dir(out)
    ex = _executor(executor, workers, scheduler, no_worker_timeout)
    try:
        res, rows = paper.calibrate(p, variables, ex, popsize, maxiter, seed, str(store) if store else None, progress=progress)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: {_kept(store)}", err=True)
        raise typer.Exit(130)
    except StudyError as e:
        raise StudyError(f"{e}; {_kept(store)}") from None
    finally:
        ex.close()
    resid = paper.residuals(rows)
    fit = {"free": res.best, "residuals_in_tolerances": resid, "matches": paper.matches(rows),
           "cases": {str(sr): {k: rows[sr][k] for k in ("impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "stroke_mm")}
                     for sr in paper.PAPER_SR}}
    if out is not None:
        atomic_write(out / "fit.json", json.dumps(fit, indent=2))
    typer.echo("S_R [mm]   v_i model/paper [m/s]   f model/paper [Hz]   P model/paper [kW]")
    for sr, (v, f, pw) in paper.PAPER_SR.items():
        r = rows[sr]
        typer.echo(f"  {sr:5.1f}   {r['impact_velocity_m_s']:7.3f} / {v:5.3f}        {r['frequency_Hz']:6.2f} / {f:4.1f}"
                   f"        {r['impact_power_kW']:6.2f} / {pw:6.3f}")
    typer.echo("fitted: " + ", ".join(f"{k}={v:.4g}" for k, v in res.best.items()))
    typer.echo("all three cases within tolerance and power highest at 28.5 mm: " + ("yes" if fit["matches"] else "NO"))


# The options every command reading a recording shares.
MapFile = Annotated[Optional[Path], typer.Option("--map", help="Channel map TOML (which channel is what, units, sign, zero).")]
Channels = Annotated[List[str], typer.Option("--channel", help="NAME=SOURCE:UNIT[:SIGN], e.g. piston_position=Laser:mm:-1. Repeatable.")]
RecordingRate = Annotated[Optional[float], typer.Option("--rate", help="Sample rate [Hz] when the file has no time channel.")]
AntiAlias = Annotated[Optional[float], typer.Option("--anti-alias", help="The rig front end's anti-alias cutoff (Hz), applied to the model's curves.")]
AllowGaps = Annotated[bool, typer.Option("--allow-gaps", help="Interpolate across missing-sample runs and time-base gaps beyond the limit instead of refusing the file.")]


def _read_recording(recording: Path, map_file: Optional[Path], channels: List[str], rate: Optional[float], allow_gaps: bool = False):
    """The recording, through the channel map the options describe."""
    from .design.inputs import checked
    from .rig import read
    from .rig.recording import ChannelMap

    rate = checked("--rate", rate, "Hz", hi=1e8)
    cmap = ChannelMap.load(map_file) if map_file else ChannelMap.default()
    if channels:
        cmap = cmap.with_overrides(channels)
    if rate is not None:
        cmap = ChannelMap(cmap.channels, None, cmap.time_unit, rate)
    return read(recording, cmap, allow_gaps=allow_gaps)


def _warn(warnings) -> None:
    for w in warnings:
        typer.echo(f"warning: {w}", err=True)


def _described(recording: Path, rec) -> str:
    """The recording's name, marked when its data was generated by the simulator."""
    return f"{recording} (GENERATED data)" if rec.label == "generated" else str(recording)


_RIG_COLUMNS = [("impact_velocity_m_s", "{:.3f}"), ("frequency_Hz", "{:.2f}"), ("impact_energy_J", "{:.1f}"),
                ("impact_power_kW", "{:.2f}"), ("stroke_mm", "{:.2f}"), ("rebound_velocity_m_s", "{:.3f}"),
                ("peak_front_pressure_MPa", "{:.2f}"), ("peak_rear_pressure_MPa", "{:.2f}"), ("peak_signal_pressure_MPa", "{:.2f}"),
                ("valve_switch_return_ms", "{:.2f}"), ("valve_switch_impact_ms", "{:.2f}")]


@app.command()
def analyze(
    recording: Path = typer.Argument(..., help="CSV, MAT (v5/v7.3), TDMS, UFF 58/58b or MDF4 file."),
    map_file: MapFile = None,
    channel: Channels = [],
    rate: RecordingRate = None,
    params: str = typer.Option("reference", "--params", help="Parameter set for the piston mass and the stroke signal position."),
    bandwidth: float = typer.Option(2000.0, "--bandwidth", help="Low-pass bandwidth of the velocity curve and the pressure peaks (Hz)."),
    allow_gaps: AllowGaps = False,
    json_out: JsonOutput = False,
    out: Optional[Path] = typer.Option(None, "--out", help="Write the blow table (CSV, Parquet) and the summary (JSON) here."),
) -> None:
    """Analyse a rig recording's blows into the simulator's per-blow fields."""
    from .design.inputs import checked
    from .params import load
    from .result import headed
    from .rig import Settings
    from .rig import analyze as run

    bandwidth = checked("--bandwidth", bandwidth, "Hz", hi=1e7)
    p = load(params)
    rec = _read_recording(recording, map_file, channel, rate, allow_gaps)
    blows, summary = run(rec, p["piston_mass_kg"], Settings(bandwidth=bandwidth, stroke_signal_position=p["stroke_signal_position_m"],
                                                            max_stroke=p["max_stroke_m"]))
    _warn(summary["warnings"])
    if out is not None:
        with _writing("--out", out):
            out.mkdir(parents=True, exist_ok=True)
            headed(blows).to_csv(out / "blows.csv", index=False)
            headed(blows).to_parquet(out / "blows.parquet", index=False)
            (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if json_out:
        typer.echo(json.dumps(summary))
        return
    typer.echo(f"{_described(recording, rec)}: {summary['blows']} blows at {rec.rate:.0f} Hz sampling")
    for key, fmt in _RIG_COLUMNS:
        v, sd = summary.get(key), summary.get(f"{key}_std")
        if v is not None:
            typer.echo(f"  {key:<28} {fmt.format(v):>10}  +- {fmt.format(sd) if sd is not None else '-':>8} (blow to blow)")


@app.command(name="compare-rig")
def compare_rig(
    recording: Path = typer.Argument(...),
    params: str = typer.Argument("reference", help="The model: a parameter set name or TOML file."),
    map_file: MapFile = None,
    channel: Channels = [],
    rate: RecordingRate = None,
    anti_alias: AntiAlias = None,
    allow_gaps: AllowGaps = False,
    out: Optional[Path] = typer.Option(None, "--out", help="Write the overlay plot (PNG) and the table (CSV) here."),
    json_out: JsonOutput = False,
) -> None:
    """Model against recording: metric differences beside the rig's spread, curves overlaid on the impacts."""
    from .design.inputs import checked
    from .params import load
    from .rig.compare import compare, plot_overlays

    anti_alias = checked("--anti-alias", anti_alias, "Hz", hi=1e7)
    p = load(params)
    rec = _read_recording(recording, map_file, channel, rate, allow_gaps)
    table, rig, model, model_rec = compare(rec, p, anti_alias=anti_alias)
    _warn(rig["warnings"])
    if json_out:
        typer.echo(table.to_json(orient="records"))
    else:
        typer.echo(f"{_described(recording, rec)} against {p.name}:")
        typer.echo(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if out is not None:
        import matplotlib.pyplot as plt

        with _writing("--out", out):
            out.mkdir(parents=True, exist_ok=True)
            table.to_csv(out / "compare.csv", index=False)
            fig = plot_overlays(rec, model_rec)
            fig.savefig(out / "overlay.png", dpi=100)
            plt.close(fig)


@app.command()
def calibrate(
    recording: Path = typer.Argument(...),
    free: List[str] = typer.Option(..., "--free", help="Parameter to fit, NAME[=LO:HI] (default bounds: half to twice its value). Repeatable."),
    params: str = typer.Option("reference", "--params", help="The model to start from."),
    map_file: MapFile = None,
    channel: Channels = [],
    rate: RecordingRate = None,
    anti_alias: AntiAlias = None,
    traces: bool = typer.Option(False, "--traces", help="Fit the mean cycles of displacement and pressures too."),
    max_evaluations: int = typer.Option(60, "--max-evaluations", help="Model runs at most."),
    allow_gaps: AllowGaps = False,
    out: Optional[Path] = typer.Option(None, "--out", help="Write the calibrated parameter set (TOML) here (only when the fit succeeded)."),
    json_out: JsonOutput = False,
) -> None:
    """Fit uncertain parameters to a recording (least squares); report values, uncertainty, residuals."""
    from .design.export import write_toml
    from .design.inputs import checked
    from .params import load
    from .rig.calibrate import Free, calibrate as run

    from .simulation import counting_runs
    from .studies.sweep import progress_bar

    anti_alias = checked("--anti-alias", anti_alias, "Hz", hi=1e7)
    if max_evaluations < 1:
        raise ParameterError("--max-evaluations", max_evaluations, "must be at least 1")
    p = load(params)
    rec = _read_recording(recording, map_file, channel, rate, allow_gaps)
    fixed = [Free.parse(f, p) for f in free]
    # least squares runs the model once per evaluation and once per free parameter for its Jacobian
    bar = progress_bar((max_evaluations + 1) * (len(fixed) + 1), 0, not json_out, "model runs (at most)", "run")
    try:
        with counting_runs(lambda: bar.update(1)):
            fit = run(rec, p, fixed, traces, max_evaluations, anti_alias)
    except KeyboardInterrupt:
        typer.echo(f"interrupted after {bar.n} model runs: a fit keeps nothing part-way; --out is written at its end", err=True)
        raise typer.Exit(130)
    finally:
        bar.close()
    result = {"values": fit.values, "uncertainty": fit.uncertainty, "residuals_before": fit.residuals_before,
              "residuals_after": fit.residuals_after, "cost_before": fit.cost_before, "cost_after": fit.cost_after,
              "evaluations": fit.evaluations, "failed_runs": fit.failed_runs, "problems": list(fit.problems)}
    if not fit.ok:
        if json_out:
            typer.echo(json.dumps(result, default=float))
        raise ParameterError("calibrate", str(recording), "the fit cannot be trusted: " + "; ".join(fit.problems)
                             + ("; no parameter set written" if out is not None else ""))
    if out is not None:
        with _writing("--out", out):
            write_toml(fit.params, out, f"{p.title} (calibrated to {recording})")
        result["file"] = str(out)
    if json_out:
        typer.echo(json.dumps(result))
        return
    for k, v in fit.values.items():
        typer.echo(f"  {k:<32} {v:12.5g}  +- {fit.uncertainty[k]:.3g}")
    typer.echo(f"cost (half the sum of squared residuals in rig spreads): {fit.cost_before:.4g} -> {fit.cost_after:.4g} "
               f"after {fit.evaluations} model runs")
    for k in fit.residuals_before:
        typer.echo(f"  residual {k:<28} {fit.residuals_before[k]:+9.3f} -> {fit.residuals_after[k]:+9.3f}")


@app.command(name="generate-recording")
def generate_recording(
    out: Path = typer.Argument(..., help="Output file: .csv, .mat, .tdms, .uff, .mf4 (named *.generated.*)."),
    params: str = typer.Option("reference", "--params"),
    set_: List[str] = typer.Option([], "--set"),
    duration: float = typer.Option(0.6, "--duration", help="Recorded time after the start-up (s)."),
    rate: float = typer.Option(20000.0, "--rate", help="Sample rate [Hz]."),
    seed: Seed = 0,
    mat73: bool = typer.Option(False, "--mat73", help="MATLAB v7.3 (HDF5) instead of v5 for .mat."),
) -> None:
    """A synthetic rig recording from the simulator, degraded like a rig's (labelled generated)."""
    from .design.inputs import checked
    from .rig import generate as g

    duration = checked("--duration", duration, "s", hi=60)
    rate = checked("--rate", rate, "Hz", lo=100, hi=1e6)
    try:
        p = _load_with(params, set_)
        rec = g.degrade(g.clean(p, duration=duration), g.Degradation(rate=rate, anti_alias=0.4 * rate, seed=seed))
        path = g.write_mat73(rec, out) if mat73 else g.write(rec, out)
    except (OSError, ValueError) as e:
        raise ParameterError("out", str(out), str(e)) from e
    typer.echo(f"wrote {path} (generated from {p.name}; units mm and bar)")


def _load_with(params_name: str, set_: List[str]):
    from .params import load

    p = load(params_name)
    changes = parse_sets(set_)
    return p.replace(changes) if changes else p


@app.command()
def design(
    params: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE changes (as for simulate)."),
    pressure: Optional[float] = typer.Option(None, "--pressure", help="Supply pressure (MPa); default: where the ideal consumption meets the pump flow."),
    return_pressure: Optional[float] = typer.Option(None, "--return-pressure", help="Return pressure (MPa); default: the LP pre-charge."),
    switching_time: Optional[float] = typer.Option(None, "--switching-time", help="Valve reversal time (ms): signal to the forces reversing (default 1.25, half the paper's 2.5 ms signal-to-arrival: the ports cross at mid-travel)."),
    k_v: Optional[float] = typer.Option(None, "--kv", help="Valve switching coefficient k_v = t_v / T instead of --switching-time (0.12-0.18)."),
    friction: Optional[float] = typer.Option(None, "--friction", help="Constant friction (N); default: estimated from the fits, seals and clamping."),
    simulate_check: bool = typer.Option(True, "--simulate/--no-simulate", help="Run the simulator on the same set and show its blow beside the linear one."),
    json_out: JsonOutput = False,
) -> None:
    """The classical three-stage (constant-pressure) design calculation of a drill, beside the simulator's run."""
    from .design import calculator as calc
    from .design import sizing
    from .design.inputs import checked

    ps_in = checked("--pressure", pressure, "MPa", hi=100, factor=1e6)
    p0_in = checked("--return-pressure", return_pressure, "MPa", positive=False, lo=0, hi=50, factor=1e6)
    t_v_in = checked("--switching-time", switching_time, "ms", positive=False, lo=0, hi=50, factor=1e-3)
    k_v = checked("--kv", k_v, "", positive=False, lo=0, hi=0.49)
    friction = checked("--friction", friction, "N", positive=False, lo=0)
    p = _load_with(params, set_)
    if switching_time is not None and k_v is not None:
        raise ParameterError("--kv", k_v, "give --switching-time or --kv, not both")
    t_v = None if k_v is not None else (t_v_in if t_v_in is not None else calc.DEFAULT_REVERSAL)
    m = calc.Machine.of(p)
    p0 = p0_in if p0_in is not None else p["lp_precharge_Pa"]
    fr_of = (lambda ps_: friction) if friction is not None else (lambda ps_: calc.estimated_friction(p, ps_, p0, 4.0))
    ps = ps_in if ps_in is not None else calc.matching_pressure(m, p0, t_v or calc.DEFAULT_REVERSAL, fr_of)
    if ps <= p0:
        raise ParameterError("--pressure", f"{ps / 1e6:g} MPa", f"must exceed the return pressure ({p0 / 1e6:g} MPa)")
    fr = fr_of(ps)
    d = calc.forward(m, ps, p0, t_v, k_v=k_v, friction=fr)
    out = d.metrics()
    out["matched_to_pump_flow"] = pressure is None
    out["relief_pressure_MPa"] = p["relief_pressure_Pa"] / 1e6
    rows, warnings = sizing.against_simulator(d, p) if simulate_check else ([], [])
    if not simulate_check and d.supply_pressure > p["relief_pressure_Pa"]:
        warnings = [f"the operating point {d.supply_pressure / 1e6:.2f} MPa exceeds the relief setting {p['relief_pressure_Pa'] / 1e6:.2f} MPa"]
    if json_out:
        typer.echo(json.dumps({**out, "simulated": {r["metric"]: r["simulated"] for r in rows} if rows else None,
                               "warnings": warnings}))
    else:
        typer.echo(f"{p.name}: three-stage design at {ps / 1e6:.2f} MPa supply"
                   + (" (where the ideal consumption meets the pump flow)" if pressure is None else "")
                   + f"; relief set at {p['relief_pressure_Pa'] / 1e6:.2f} MPa")
        sim = {r["metric"]: r for r in rows}
        for k, v in out.items():
            if isinstance(v, float):
                extra = ""
                if k in sim and sim[k]["simulated"] is not None:
                    extra = f"   simulated {sim[k]['simulated']:12.4g}  ({sim[k]['relative']:+.1%})"
                typer.echo(f"  {k:<30} {v:12.4g}{extra}")
    for w in warnings:
        typer.echo(f"warning: {w}", err=True)


@app.command()
def size(
    energy: Optional[float] = typer.Option(None, "--energy", help="Target impact energy (J)."),
    velocity: Optional[float] = typer.Option(None, "--velocity", help="Target impact velocity (m/s), instead of --energy."),
    frequency: float = typer.Option(..., "--frequency", help="Target blow frequency (Hz)."),
    base: str = typer.Option("reference", "--base", help="Parameter set giving piston mass, rods, pump flow, S_max."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE changes of the base (e.g. Q=160)."),
    max_pressure: Optional[float] = typer.Option(None, "--max-pressure", help="Pressure limit (MPa): the relief setting of the designs; default: the base set's relief setting."),
    return_pressure: Optional[float] = typer.Option(None, "--return-pressure", help="Return pressure (MPa); default: the LP pre-charge."),
    switching_time: float = typer.Option(1.25, "--switching-time", help="Valve reversal time (ms), signal to the forces reversing."),
    tolerance: float = typer.Option(5.0, "--tolerance", help="How close (%) the simulated energy and frequency must come to the targets."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write each reachable design as a TOML parameter set here."),
    json_out: JsonOutput = False,
) -> None:
    """Inverse sizing: areas, S_R and stroke signal for a target blow, each design checked (and corrected) by the simulator."""
    from .design import sizing
    from .design.export import write_toml
    from .design.inputs import checked

    energy = checked("--energy", energy, "J")
    velocity = checked("--velocity", velocity, "m/s", hi=30)
    frequency = checked("--frequency", frequency, "Hz", hi=500)
    max_p = checked("--max-pressure", max_pressure, "MPa", hi=100, factor=1e6)
    p_ret = checked("--return-pressure", return_pressure, "MPa", hi=50, factor=1e6)
    t_v = checked("--switching-time", switching_time, "ms", positive=False, lo=0, hi=50, factor=1e-3)
    tol = checked("--tolerance", tolerance, "%", hi=50, factor=1e-2)
    p = _load_with(base, set_)
    designs = sizing.size_checked(p, frequency, energy=energy, velocity=velocity, max_pressure=max_p, return_pressure=p_ret,
                                  switching_time=t_v, tolerance=tol)
    e_t = sizing.target_energy(p, frequency, energy, velocity)
    rows = []
    for i, c in enumerate(designs):
        q, s = c.proposal, c.simulated
        row = {"design": i, "label": c.label, "reachable": c.reachable, "reason": c.reason, "simulated_runs": c.runs,
               "energy_target_J": e_t, "energy_linear_J": q.design.energy if q else None, "energy_simulated_J": s.energy if s else None,
               "frequency_target_Hz": frequency, "frequency_linear_Hz": q.design.frequency if q else None,
               "frequency_simulated_Hz": s.frequency if s else None,
               "supply_pressure_linear_MPa": q.supply_pressure / 1e6 if q else None,
               "supply_pressure_simulated_MPa": s.supply_pressure / 1e6 if s else None}
        if q is not None:
            row.update({"area_ratio": q.area_ratio, "front_area_cm2": q.area_front * 1e4, "rear_area_cm2": q.area_rear * 1e4,
                        "d1_mm": q.front_collar_diameter * 1e3, "d3_mm": q.rear_collar_diameter * 1e3, "S_R_mm": q.return_signal * 1e3,
                        "stroke_signal_mm": q.params["stroke_signal_position_m"] * 1e3, "stroke_linear_mm": q.design.stroke * 1e3,
                        "stroke_simulated_mm": s.stroke * 1e3 if s else None, "ideal_flow_L_min": q.design.ideal_flow * 6e4,
                        "relief_MPa": q.params["relief_pressure_Pa"] / 1e6})
        if out is not None and c.reachable:
            with _writing("--out", out):
                out.mkdir(parents=True, exist_ok=True)
                path = out / f"design_{i}.toml"
                write_toml(q.params, path, f"sized by rockdrill size: {s.energy:.1f} J at {s.frequency:.2f} Hz simulated, design {i}")
            row["file"] = str(path)
        rows.append(row)
    if json_out:
        typer.echo(json.dumps(rows))
    else:
        typer.echo(f"targets {e_t:.1f} J at {frequency:g} Hz; each design simulated and corrected until within {tol:.0%} "
                   "(linear: the linear theory at its own operating point; sim: the simulator):")
        head = ["#", "A_r/A_f", "d1 mm", "d3 mm", "S_R mm", "p lin MPa", "p sim MPa", "E target", "E linear", "E sim",
                "f target", "f linear", "f sim", "runs", "verdict"]
        typer.echo("  ".join(f"{h:>9}" for h in head))

        def num(v, fmt="{:.1f}"):
            return fmt.format(v) if v is not None else "-"

        for r in rows:
            cells = [str(r["design"]), num(r.get("area_ratio"), "{:g}"), num(r.get("d1_mm")), num(r.get("d3_mm")), num(r.get("S_R_mm")), num(r["supply_pressure_linear_MPa"], "{:.2f}"),
                     num(r["supply_pressure_simulated_MPa"], "{:.2f}"), num(r["energy_target_J"]), num(r["energy_linear_J"]),
                     num(r["energy_simulated_J"]), num(r["frequency_target_Hz"], "{:.2f}"), num(r["frequency_linear_Hz"], "{:.2f}"),
                     num(r["frequency_simulated_Hz"], "{:.2f}"), str(r["simulated_runs"]), "ok" if r["reachable"] else "NOT reached"]
            typer.echo("  ".join(f"{c:>9}" for c in cells))
        for r in rows:
            if not r["reachable"]:
                typer.echo(f"  design {r['design']} ({r['label']}) not reachable: {r['reason']}")
        if out is not None:
            written = [r["file"] for r in rows if "file" in r]
            typer.echo(f"wrote {len(written)} reachable design(s) to {out}" + ("" if written else " (none)"))
    if not any(c.reachable for c in designs):
        raise ParameterError("targets", f"{e_t:.4g} J at {frequency:g} Hz", "no design reaches them in the simulator: "
                             + "; ".join(f"{c.label}: {c.reason}" for c in designs))


@app.command()
def accumulator(
    params: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    set_: List[str] = typer.Option([], "--set"),
    pressure: float = typer.Option(18.0, "--pressure", help="Operating (line) pressure (MPa)."),
    flow_amplitude: float = typer.Option(150.0, "--flow-amplitude", help="Line flow amplitude for the linearised turbulent loss (L/min)."),
    ripple: float = typer.Option(1.0, "--ripple", help="Allowed peak-to-peak supply pressure ripple (MPa)."),
    switching_time: float = typer.Option(1.25, "--switching-time", help="Valve reversal time of the design cycle (ms)."),
    simulate_check: bool = typer.Option(True, "--simulate/--no-simulate", help="Also read the supply ripple from the simulator's run of the set."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write Bode plots (PNG) here."),
    json_out: JsonOutput = False,
) -> None:
    """The HP accumulator: natural frequency and damping, Bode plots, and whether the installed volume meets a ripple limit."""
    from .design import accumulator as acc
    from .design import calculator as calc
    from .design.inputs import checked

    ps = checked("--pressure", pressure, "MPa", hi=100, factor=1e6)
    q_amp = checked("--flow-amplitude", flow_amplitude, "L/min", positive=False, lo=0, hi=1e4, factor=1 / 6e4)
    dp = checked("--ripple", ripple, "MPa", hi=100, factor=1e6)
    t_v = checked("--switching-time", switching_time, "ms", positive=False, lo=0, hi=50, factor=1e-3)
    p = _load_with(params, set_)
    dyn = acc.dynamics(p, ps, q_amp)
    m = calc.Machine.of(p)
    d = calc.forward(m, ps, p["lp_precharge_Pa"], t_v, friction=calc.estimated_friction(p, ps, p["lp_precharge_Pa"], 4.0),
                     check_stroke=False)
    excursion = acc.cycle_excursion(d, m.pump_flow)
    need = acc.required_volume(p, ps, excursion, dp)
    installed = p["hp_volume_m3"]
    with_installed = acc.ripple_with(p, ps, excursion)
    meets = need <= installed
    res = {"pressure_MPa": pressure, "gas_volume_mL": dyn.gas_volume * 1e6, "natural_frequency_Hz": dyn.natural_frequency_Hz,
           "damping_ratio": dyn.damping_ratio, "supply_resonance_Hz": float(dyn.supply_resonance_Hz),
           "supply_damping_ratio": float(dyn.supply_damping_ratio), "inertance_kg_m4": dyn.inertance,
           "stored_excursion_mL": excursion * 1e6, "required_volume_mL": need * 1e6,
           "installed_volume_mL": installed * 1e6, "ripple_MPa": ripple, "ripple_with_installed_MPa": with_installed / 1e6,
           "installed_meets_ripple_limit": meets}
    verdict = (f"the installed {installed * 1e6:.0f} mL meets the {ripple:g} MPa ripple limit "
               f"(needs {need * 1e6:.0f} mL; gives {with_installed / 1e6:.2f} MPa over the linear cycle)" if meets else
               f"the installed {installed * 1e6:.0f} mL does NOT meet the {ripple:g} MPa ripple limit: it needs {need * 1e6:.0f} mL "
               f"(pre-charge volume at {p['hp_precharge_Pa'] / 1e6:g} MPa); the installed one gives {with_installed / 1e6:.2f} MPa peak to peak "
               "over the linear cycle")
    if simulate_check:
        sim_ripple, sim_p = acc.simulated_ripple(p)
        res.update(simulated_ripple_MPa=sim_ripple / 1e6, simulated_supply_pressure_MPa=sim_p / 1e6,
                   simulated_meets_ripple_limit=sim_ripple <= dp)
        verdict += (f"; the simulator, at its own {sim_p / 1e6:.2f} MPa, gives {sim_ripple / 1e6:.2f} MPa peak to peak with the "
                    f"installed volume: {'within' if sim_ripple <= dp else 'ABOVE'} the limit")
    res["verdict"] = verdict
    if json_out:
        typer.echo(json.dumps(res))
    else:
        for k, v in res.items():
            if isinstance(v, float):
                typer.echo(f"  {k:<26} {v:12.4g}")
        typer.echo(verdict)
    if out is not None:
        with _writing("--out", out):
            acc.plot_bode(dyn, out)


@app.command(name="linear-vs-nonlinear")
def linear_vs_nonlinear(
    params: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    set_: List[str] = typer.Option([], "--set"),
    duration: Duration = 3.0,
    out: Optional[Path] = typer.Option(None, "--out", help="Write the ideal-limit convergence plot (PNG) here."),
    json_out: JsonOutput = False,
) -> None:
    """The design through the full model and the linear theory, side by side; and the ideal limit."""
    from .design import versus

    p = _load_with(params, set_)
    table, assumptions = versus.side_by_side(p, duration)
    limit = versus.ideal_limit(p) if out is not None or json_out else None
    if json_out:
        typer.echo(json.dumps({"side_by_side": table.to_dict(orient="records"), "assumptions": assumptions,
                               "ideal_limit": limit.to_dict(orient="records") if limit is not None else None}, default=float))
        return
    typer.echo("linear theory at the full model's pressures: " + ", ".join(f"{k} {v:.4g}" for k, v in assumptions.items()))
    typer.echo(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if out is not None:
        import matplotlib.pyplot as plt

        out.mkdir(parents=True, exist_ok=True)
        ax = versus.plot_limit(limit)
        ax.figure.tight_layout()
        ax.figure.savefig(out / "ideal_limit.png", dpi=100)
        plt.close(ax.figure)
        typer.echo("ideal limit (full model with ideal valve vs three-stage model):")
        typer.echo(limit[["level", "bulk_modulus_MPa", "worst_error"]].to_string(index=False))


def _click_exceptions():
    """Click's exceptions as typer raises them (recent typer carries its own copy of click)."""
    try:
        from typer._click import exceptions
    except ImportError:
        from click import exceptions
    return exceptions


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def main(argv: Optional[List[str]] = None) -> None:
    """The entry point: every command's bad input (a bad value, and a usage error such as a missing
    option) ends here as one line and exit code 2, a failed simulation or study as one line and exit
    code 1. An unexpected exception is a bug: one line too, its traceback with ROCKDRILL_TRACEBACK=1."""
    import os

    click = _click_exceptions()
    try:
        code = app(args=argv, prog_name="rockdrill", standalone_mode=False)
    except click.NoArgsIsHelpError as e:
        typer.echo(e.ctx.get_help())
        sys.exit(0)
    except click.UsageError as e:
        command = e.ctx.command_path if e.ctx is not None else "rockdrill"
        typer.echo(f"error: {_one_line(e.format_message())} (see `{command} --help`)", err=True)
        sys.exit(BAD_INPUT)
    except click.ClickException as e:
        typer.echo(f"error: {_one_line(e.format_message())}", err=True)
        sys.exit(e.exit_code)
    except typer.Abort:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except ParameterError as e:
        typer.echo(f"error: {_one_line(e)}", err=True)
        sys.exit(BAD_INPUT)
    except (SimulationError, StudyError) as e:
        typer.echo(f"error: {_one_line(e)}", err=True)
        sys.exit(FAILED)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except BrokenPipeError:  # the reader left (`rockdrill params | head`): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
    except Exception as e:  # noqa: BLE001 - a bug, but the user gets one line and the way to see more
        if os.environ.get("ROCKDRILL_TRACEBACK"):
            raise
        typer.echo(f"error: internal error {type(e).__name__}: {_one_line(e)[:300]} "
                   "(a bug; ROCKDRILL_TRACEBACK=1 shows where)", err=True)
        sys.exit(FAILED)
    if isinstance(code, int) and code:
        sys.exit(code)


if __name__ == "__main__":
    main()
