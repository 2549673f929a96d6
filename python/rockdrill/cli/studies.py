"""The studies over many designs: sweep, optimize, compare, sensitivity (calibrate-metrics is in `calibration`)."""

import json
from pathlib import Path
from typing import List, Optional

import typer

from ..errors import ParameterError, StudyError
from .app import app
from .main import FAILED, fail
from .tables import records_json
from .options import (BaseSet, DesignDuration, Duration, ExecutorName, JsonOutput, MemoryBudget, NoWorkerTimeout,
                      PoolWorkers, Progress, SchedulerAddress, Seed, StopAtSteady, budget, check_options, design_variables, where_kept,
                      load_with, open_executor, out_option, writing)


# the metrics a sweep's table shows, with short headers (formats as the core declares them)
_SWEEP_COLUMNS = [("impact_velocity_m_s", "v_i m/s"), ("frequency_Hz", "f Hz"), ("impact_power_kW", "P kW"),
                  ("stroke_mm", "stroke mm"), ("peak_hp_line_flow_L_min", "HP flow L/min"),
                  ("front_peak_time_ms", "front peak ms"), ("rear_peak_time_ms", "rear peak ms")]


def format_study(table, names: list[str]) -> str:
    from ..outputs import by_key, summary_metrics
    from ..studies.steadiness import NOT_STEADY, is_steady

    metrics = by_key(summary_metrics())
    head = names + [c[1] for c in _SWEEP_COLUMNS] + ["status"]
    rows = []
    for _, r in table.iterrows():
        cells = [f"{r[n]:g}" if isinstance(r.get(n), float) else str(r.get(n)) for n in names]
        for key, _ in _SWEEP_COLUMNS:
            v = r.get(key)
            cells.append("-" if v is None or v != v else metrics[key].format.format(v))
        cells.append(f"failed: {r['error'][:60]}" if r["status"] != "ok" else "ok" if is_steady(r) else f"ok, {NOT_STEADY}")
        rows.append(cells)
    widths = [max(len(h), *(len(c[i]) for c in rows)) for i, h in enumerate(head)]
    line = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths))  # noqa: E731
    return "\n".join([line(head)] + [line(c) for c in rows])


def _note_not_steady(rows: list[dict], duration: float, labels: Optional[list[str]] = None) -> Optional[str]:
    """The line on designs that did not reach a steady state, on stderr (also returned, for JSON)."""
    from ..studies.steadiness import not_steady_note

    note = not_steady_note(rows, duration, labels)
    if note:
        typer.echo(f"warning: {note}", err=True)
    return note


@app.command()
def sweep(
    specs: List[str] = typer.Argument(..., help="NAME=VALUES: a list (26.5,28.5,30.5 or '6,7,8 MPa'), a range LO:HI:N, or with --lhs a range LO:HI. Several give a full grid."),
    base: BaseSet = "reference",
    out: out_option("Parquet file of the rows; finished designs are kept beside it (<out>.d/) and skipped on rerun.") = None,
    lhs: Optional[int] = typer.Option(None, "--lhs", help="Latin hypercube of N designs over the NAME=LO:HI ranges instead of a grid."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Seed of the Latin hypercube (default 0)."),
    duration: DesignDuration = 3.0,
    stop_at_steady: StopAtSteady = True,
    json_out: JsonOutput = False,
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
    from ..params import load
    from ..studies import grid, latin_hypercube
    from ..studies import sweep as run_sweep

    budget(memory_budget)
    if seed is not None and lhs is None:
        raise ParameterError("--seed", seed, "seeds the Latin hypercube: it applies only with --lhs")
    if out is not None and not out.is_dir() and out.suffix.lower() != ".parquet":  # a folder is said to be one later
        raise ParameterError("--out", str(out), "is written as a Parquet table: name it .parquet (e.g. study.parquet)")
    p = load(base)
    designs = latin_hypercube(specs, lhs, 0 if seed is None else seed) if lhs is not None else grid(specs)
    options = {"duration": duration, "stop_at_steady": stop_at_steady, "method": method, "rtol": rtol, "atol": atol}
    check_options(p, options)
    if plots is not None and plots.exists() and not plots.is_dir():
        raise ParameterError("--plots", str(plots), "is not a folder")
    ex = open_executor(executor, workers, scheduler, no_worker_timeout)
    try:
        study = run_sweep(designs, p, options, ex, out, progress and not json_out, keep_curves=plots is not None)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: {where_kept(Path(f'{out}.d') if out else None, 'finished designs')}", err=True)
        raise typer.Exit(130)
    finally:
        ex.close()
    table = study.table
    if json_out:
        typer.echo(records_json(table))
    else:
        typer.echo(format_study(table, study.names))
        failed = int((table.status != "ok").sum())
        if failed:
            typer.echo(f"{failed} of {len(table)} designs failed (errors recorded in the table)", err=True)
        _note_not_steady(table.to_dict(orient="records"), duration)
    if plots is not None:
        from ..files import output_dir
        from ..studies.plots import write_study_plots

        with writing("--plots", plots):
            write_study_plots(study, output_dir(plots, "--plots"))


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
    stop_at_steady: StopAtSteady = True,
    out: out_option("Directory: evaluated designs (kept for reruns), result JSON, Pareto plot.") = None,
    json_out: JsonOutput = False,
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    scheduler: SchedulerAddress = None,
    no_worker_timeout: NoWorkerTimeout = 60.0,
    progress: Progress = True,
    memory_budget: MemoryBudget = None,
) -> None:
    """Optimise a design (differential evolution), or trace a Pareto front (NSGA-II)."""
    budget(memory_budget)
    from ..files import atomic_write, output_dir
    from ..params import load
    from ..result import check_metric
    from ..studies.optimize import Constraint, check_counts, optimize as run_de, pareto
    from ..studies.steadiness import count_not_steady, is_steady, not_steady_note

    p = load(base)
    variables = design_variables(var)
    check_metric(metric, "--metric")
    if pareto_with:
        check_metric(pareto_with, "--pareto")
        if pareto_with == metric:
            raise ParameterError("--pareto", pareto_with, f"must be another metric than --metric ({metric}): a front needs two objectives")
    constraints = [Constraint.parse(c) for c in constraint]
    check_counts(popsize=popsize, maxiter=maxiter)
    options = {"duration": duration, "stop_at_steady": stop_at_steady}
    check_options(p, options)
    if out is not None:
        output_dir(out)
    ex = open_executor(executor, workers, scheduler, no_worker_timeout)
    shown = progress and not json_out
    try:
        if pareto_with:
            res = pareto(p, variables, [(metric, not minimize), (pareto_with, False)], constraints, ex, options,
                         pop_size=2 * popsize, generations=maxiter, seed=seed, progress=shown)
            rows = res.evaluated.to_dict(orient="records")
            result = {"front": res.front.to_dict(orient="records"), "evaluated": len(rows)}
            if out is not None:
                from ..studies.plots import write_pareto_plot

                write_pareto_plot(res.front, metric, pareto_with, out / "pareto.png")
        else:
            res = run_de(p, variables, metric, not minimize, constraints, ex, options, popsize=popsize, maxiter=maxiter,
                         seed=seed, store_dir=str(out / "designs") if out else None, progress=shown)
            rows = res.history.to_dict(orient="records")
            result = {"best": res.best, "metric": metric, "value": res.best_row.get(metric), "success": res.success,
                      "message": res.message, "constraints": res.checks, "best_steady": is_steady(res.best_row),
                      "best_metrics": {k: v for k, v in res.best_row.items() if k != "design_id"}, "evaluated": len(rows)}
    except KeyboardInterrupt:
        kept = out / "designs" if out is not None and not pareto_with else None
        typer.echo(f"interrupted: {where_kept(kept)}", err=True)
        raise typer.Exit(130)
    except StudyError as e:
        kept = out / "designs" if out is not None and not pareto_with else None
        raise StudyError(f"{e}; {where_kept(kept)}") from None
    finally:
        ex.close()
    errors = [str(r.get("error", "")) for r in rows if r.get("status") != "ok"]
    failed = len(errors)
    kept = f"; their errors are kept in {out / 'designs'}" if out is not None and not pareto_with else ""
    notes = [f"{failed} of {len(rows)} evaluated designs failed and count as infeasible (the first: {errors[0]}){kept}"] if failed else []
    notes.append(not_steady_note(rows, duration))
    if not pareto_with and res.best_row.get("status") == "ok":
        notes.append(not_steady_note([res.best_row], duration, ["the best design"]))
    notes = [n for n in notes if n]
    result.update({"failed": failed, "not_steady": count_not_steady(rows), "warnings": notes})
    if out is not None:
        atomic_write(out / "result.json", json.dumps(result, default=str, indent=2))
    if json_out:
        typer.echo(json.dumps(result, default=str))
    elif pareto_with:
        typer.echo(f"Pareto front ({len(res.front)} designs, {result['evaluated']} evaluated):")
        typer.echo(res.front.to_string(index=False))
    else:
        typer.echo(f"{'best' if res.success else 'best found (not feasible)'}: " + ", ".join(f"{k}={v:.6g}" for k, v in res.best.items()))
        typer.echo(f"{metric} = {result['value']}")
        for c in res.checks:
            shown = "no value" if c["value"] is None else f"{c['value']:.4g}"
            typer.echo(f"  {c['constraint']}: {shown}, " + ("met" if c["met"] else
                                                          "VIOLATED" + (f" by {c['by']:.4g}" if c["by"] is not None else "")))
        if not res.success:
            typer.echo("no evaluated design meets every constraint: shown is the least-violating one" if res.checks else res.message)
    if not json_out:
        for n in notes:
            typer.echo(f"warning: {n}", err=True)
    if not pareto_with and not res.success:  # the study ran, its result is written, but no design is feasible
        fail(StudyError(f"{res.message}; {result['evaluated']} designs evaluated"), FAILED)


def energy_per_blow(r) -> dict[str, float]:
    """The energy audit of a run's steady blows per cycle (J): input, tool, each loss term."""
    a = r.audit
    f = r.metrics().get("frequency_Hz")
    if a is None or not f or a.end_s <= a.start_s:
        return {}
    cycles = (a.end_s - a.start_s) * f
    t = a.table()
    return {row.term: row.energy / cycles for row in t.itertuples() if row.kind in ("input", "tool", "loss")}


@app.command()
def compare(
    base: str = typer.Argument("reference", help="The first design: a parameter set name or TOML file."),
    other: Optional[str] = typer.Argument(None, help="The second design (default: the first with --set changes)."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE changes applied to the second design."),
    duration: Duration = 3.0,
    out: out_option("Write overlay plots (PNG) here.") = None,
    json_out: JsonOutput = False,
) -> None:
    """Compare two designs: change in impact energy, frequency, power and stroke, curves overlaid."""
    from ..params import load
    from ..simulation import simulate as run

    a = load(base)
    b = load_with(other or base, set_)
    ra = run(a, duration=duration)
    rb = run(b, duration=duration)
    ma, mb = ra.metrics(), rb.metrics()
    keys = ["impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm", "impact_velocity_m_s",
            "peak_front_pressure_MPa", "peak_rear_pressure_MPa", "mean_supply_pressure_MPa", "efficiency",
            "casing_strikes_per_blow", "casing_strike_velocity_m_s"]
    diff = {k: {"a": ma[k], "b": mb[k], "change": (mb[k] - ma[k]) if ma[k] is not None and mb[k] is not None else None,
                "relative": (mb[k] / ma[k] - 1) if ma[k] and mb[k] is not None else None} for k in keys}
    # why: where each design's hydraulic input goes, per blow (the energy audit over its steady blows)
    ea, eb = energy_per_blow(ra), energy_per_blow(rb)
    energy = {t: {"a": ea.get(t), "b": eb.get(t), "change": (eb[t] - ea[t]) if t in ea and t in eb else None}
              for t in dict.fromkeys([*ea, *eb])}
    from ..studies.steadiness import not_steady_note, other_warnings

    note = not_steady_note([ma, mb], duration, [f"A ({a.name})", f"B ({b.name})"])
    warnings = [f"{label}: {w}" for label, m in (("A", ma), ("B", mb)) for w in other_warnings(m)]
    if json_out:
        typer.echo(json.dumps({"a": a.name, "b": b.name, "metrics": diff, "energy_per_blow_J": energy,
                               "warnings": ([note] if note else []) + warnings}))
    else:
        typer.echo(f"A = {a.name}\nB = {b.name}")
        shown = lambda v: "n/a" if v is None else f"{v:.4g}"  # noqa: E731 - a design without steady blows has no metrics
        rows = [(k, shown(d["a"]), shown(d["b"]), f"{d['relative']:+.1%}" if d["relative"] is not None else "n/a") for k, d in diff.items()]
        w = max(len(r[0]) for r in rows)
        typer.echo(f"  {'metric':<{w}}  {'A':>10}  {'B':>10}  {'B vs A':>8}")
        for r in rows:
            typer.echo(f"  {r[0]:<{w}}  {r[1]:>10}  {r[2]:>10}  {r[3]:>8}")
        if energy:
            typer.echo("where a blow's hydraulic input goes (J per cycle; terms above 0.5 % of either input):")
            big = [t for t, d in energy.items() if t in ("hydraulic_input", "delivered_to_tool") or
                   max(abs(d["a"] or 0) / (ea.get("hydraulic_input") or 1), abs(d["b"] or 0) / (eb.get("hydraulic_input") or 1)) > 0.005]
            w2 = max(len(t) for t in big)
            for t in big:
                d = energy[t]
                typer.echo(f"  {t:<{w2}}  {shown(d['a']):>10}  {shown(d['b']):>10}  {shown(d['change']):>8}")
        for line in ([note] if note else []) + warnings:
            typer.echo(f"warning: {line}", err=True)
    if out is not None:
        from ..files import output_dir
        from ..plots import write_compare_plots

        with writing("--out", out):
            write_compare_plots(ra, rb, output_dir(out))


@app.command()
def sensitivity(
    var: List[str] = typer.Option(..., "--var", help="Parameter NAME=LO:HI. Repeatable."),
    method: str = typer.Option("morris", "--method", help="morris (screening) or sobol."),
    metric: List[str] = typer.Option(["impact_power_kW"], "--metric", help="Metric(s) to analyse."),
    samples: int = typer.Option(8, "--samples", help="Morris trajectories, or Sobol base samples (a power of 2)."),
    base: BaseSet = "reference",
    duration: DesignDuration = 3.0,
    stop_at_steady: StopAtSteady = True,
    seed: Seed = 0,
    out: out_option("Directory for the table (CSV) and bar plots (PNG).") = None,
    json_out: JsonOutput = False,
    executor: ExecutorName = "pool",
    workers: PoolWorkers = None,
    scheduler: SchedulerAddress = None,
    no_worker_timeout: NoWorkerTimeout = 60.0,
    progress: Progress = True,
    memory_budget: MemoryBudget = None,
) -> None:
    """Sensitivity of metrics to parameters: Morris screening or Sobol indices (SALib)."""
    budget(memory_budget)
    from ..files import output_dir, write_csv, write_figure
    from ..params import load
    from ..studies import sensitivity as sa

    if method not in ("morris", "sobol"):
        raise ParameterError("--method", method, "must be morris or sobol")
    p = load(base)
    variables = design_variables(var)
    check_options(p, {"duration": duration, "stop_at_steady": stop_at_steady})
    store = out / "designs" if out is not None else None
    model = sa.DrillModel(p, variables, list(metric), {"duration": duration, "stop_at_steady": stop_at_steady},
                          str(store) if store else None)
    if out is not None:
        output_dir(out)
    ex = open_executor(executor, workers, scheduler, no_worker_timeout)
    try:
        if method == "morris":
            res = sa.morris(model, variables, list(metric), trajectories=samples, executor=ex, seed=seed,
                            progress=progress and not json_out)
        else:
            res = sa.sobol(model, variables, list(metric), base_samples=samples, executor=ex, seed=seed,
                           progress=progress and not json_out)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: {where_kept(store)}", err=True)
        raise typer.Exit(130)
    except StudyError as e:
        raise StudyError(f"{e}; {where_kept(store)}") from None
    finally:
        ex.close()
    if json_out:
        typer.echo(records_json(res.table))
    else:
        typer.echo(f"{method}: {res.samples} designs evaluated")
        typer.echo(res.table.drop(columns=["designs", "designs_not_steady"]).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        from ..studies.steadiness import count_note

        note = count_note(res.not_steady, res.samples, duration)
        if note:
            typer.echo(f"warning: {note}", err=True)
    if out is not None:
        import matplotlib.pyplot as plt

        write_csv(res.table, out / f"{method}.csv", index=False)
        for m in metric:
            ax = sa.plot(res, m)
            ax.figure.tight_layout()
            write_figure(ax.figure, out / f"{method}_{m}.png", dpi=100)
            plt.close(ax.figure)
