"""The commands on one drill: simulate, blow, params, export-fmu."""

import json
import sys
from pathlib import Path
from typing import Optional

import typer

from ..errors import ParameterError
from .app import app
from .tables import records_json
from .main import FAILED, fail
from .options import (Duration, JsonOutput, MemoryBudget, ParamsArg, Sets, budget, load_with, named_as_options, one_format, out_option,
                      positive, unit_option, writing)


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


def _load_writers(figures: tuple[str, ...]):
    """A thread importing what `Result.write` needs (pandas, pyarrow and, for `figures`,
    matplotlib: about 2 s) while the core runs, which releases the interpreter: on a second core
    the import is done by the time the files are written. Join it before writing (no import runs
    in two threads at once); a failed import is left to the writer to report."""
    import threading

    def load() -> None:
        try:
            import pandas  # noqa: F401
            import pyarrow.parquet  # noqa: F401

            if figures:
                from .. import plots  # noqa: F401
        except Exception:  # noqa: BLE001 - the writer imports them again and says what is wrong
            pass

    thread = threading.Thread(target=load, name="rockdrill-load-writers", daemon=True)
    thread.start()
    return thread


def format_metrics(m: dict, until_steady: bool = False) -> str:
    """The steady metrics as the core declares them (label, display unit, format), then the
    audit's closure. `until_steady`: the run was asked to stop at its steady state."""
    from ..outputs import summary_metrics

    rows = [(o.label, o.shown(m.get(o.key)), o.display_unit) for o in summary_metrics()]
    rows.append(("energy balance error", "n/a" if m.get("energy_balance_error") is None else f"{m['energy_balance_error']:.1e}", ""))
    if m["steady_state"]:
        state = f"steady state over the last {m['steady_blows']} of {m['blows']} blows" + (" (period doubling: alternating blows)" if m["period"] == 2 else "") \
            + (" (stopped there)" if m.get("stopped_at_steady") else
               " (the stop's rule was not met: ran the whole --duration)" if until_steady else "")
    else:
        state = f"NOT steady after {m['simulated_s']:.2f} s: averages of the last {m['blows'] and min(8, m['blows'])} blows"
    head = f"{m['parameter_set']}: {m['simulated_s']:.2f} s simulated in {m['wall_time_s']:.2f} s; {state}"
    return head + "\n" + _table(rows)


@app.command()
def simulate(
    params: ParamsArg = "reference",
    set_: Sets = [],
    duration: Duration = 3.0,
    json_out: JsonOutput = False,
    out: out_option("Write blow table, impacts and audit (CSV and Parquet), the time series and strain-gauge traces (--series-format), metrics and the --plots asked for here.") = None,
    output_interval: float = unit_option(1e-4, "--output-interval", unit="s", help="Time-series sampling for --out (s)."),
    plots: Optional[str] = typer.Option(None, "--plots", help="Figures for --out, drawn once each: none (the default), all, or names: overview (the six panels on one figure), control_chamber, gauge_waves, piston_displacement, piston_velocity, valve_displacement, valve_velocity, chamber_pressures, accumulator_flow."),
    series_format: Optional[str] = typer.Option(None, "--series-format", help="Time series and strain-gauge traces in --out as parquet (the default), csv or both (CSV takes over ten times as long to write)."),
    until_steady: bool = typer.Option(False, "--until-steady", help="Stop once the blows have settled (the mean of the last 8 blows drifts less than --steady-tol), before --duration."),
    steady_tol: Optional[float] = typer.Option(None, "--steady-tol", help="Relative tolerance of the settled blows' remaining drift, at most 0.05 (default 0.002)."),
    method: str = typer.Option("bdf", "--method", help="Integrator: bdf or esdirk34."),
    rtol: Optional[float] = typer.Option(None, "--rtol", help="Relative tolerance (default: from the convergence study)."),
    atol: Optional[float] = typer.Option(None, "--atol", help="Absolute tolerance on scaled states (mm, m/s, MPa, mL, L/s)."),
    memory_budget: MemoryBudget = None,
) -> None:
    """Simulate a drill and print its steady-state blow metrics."""
    from ..files import OutputLock, output_dir
    from ..simulation import simulate as run

    from ..result import SERIES_FORMATS

    budget(memory_budget)
    p = load_with(params, set_)
    positive("--output-interval", output_interval)
    if series_format is not None and out is None:
        raise ParameterError("--series-format", series_format, "applies only with --out")
    if plots is not None and out is None:
        raise ParameterError("--plots", plots, "applies only with --out")
    from ..figures import plot_names

    figures = plot_names("default" if plots is None else plots)
    series_format = series_format or "parquet"
    if series_format not in SERIES_FORMATS:
        raise ParameterError("--series-format", series_format, f"must be one of {', '.join(SERIES_FORMATS)}")
    if steady_tol is not None and not until_steady:
        raise ParameterError("--steady-tol", steady_tol, "applies only with --until-steady")
    steady = {"stop_at_steady": True, "steady_tolerance": steady_tol} if until_steady else {}
    options = {"steady_tolerance": "--steady-tol", "duration": "--duration", "rtol": "--rtol", "atol": "--atol",
               "method": "--method", "output_interval": "--output-interval"}
    if out is not None:  # the output and its series checked before the run, the folder locked for it
        with named_as_options(options):
            run(p, duration=min(duration, 1e-4) if duration > 0 else duration, output_interval=None, method=method,
                rtol=rtol, atol=atol, **steady)
        from ..simulation import check_series_memory

        check_series_memory(duration, output_interval, "--output-interval")
        from ..simulation import check_gauge_memory

        check_gauge_memory(p, duration)
        made = not out.exists()
        lock = OutputLock(output_dir(out))
    written = False
    writers = _load_writers(figures) if out is not None else None
    try:
        with named_as_options(options):
            r = run(p, duration=duration, output_interval=output_interval if out else None, method=method, rtol=rtol, atol=atol,
                    gauge=out is not None, progress=_progress(duration), **steady)
        if sys.stderr.isatty() and duration >= 5.0:
            sys.stderr.write("\r" + " " * 40 + "\r")
        m = r.metrics()
        if json_out:
            typer.echo(json.dumps(m))
        else:
            typer.echo(format_metrics(m, until_steady))
            for w in r.warnings:
                typer.echo(f"warning: {w}", err=True)
        if out is not None:
            writers.join()
            shown = sys.stderr.isatty()  # a long series or the plots take some seconds: say what is going on
            if shown:
                sys.stderr.write(f"writing the tables, series{' and plots' if figures else ''} to {out} ...")
                sys.stderr.flush()
            with writing("--out", out):
                files = r.write(out, plots=figures, lock=False, series_format=series_format)
            if shown:
                sys.stderr.write("\r\033[K")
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
    params: ParamsArg = "reference",
    set_: Sets = [],
    velocity: float = unit_option(..., "--velocity", unit="m/s", help="Impact velocity of the piston (m/s)."),
    json_out: JsonOutput = False,
    out: out_option("Write the strain-gauge trace (CSV and Parquet), the metrics and a plot of the incident and reflected waves here.") = None,
    classical: bool = typer.Option(False, "--classical", help="The textbook case: a uniform piston of d2 and the piston mass on the shank alone, the shank on the rock."),
) -> None:
    """One blow of the drill steel as 1-D stress waves, no hydraulics: rebound, energy to the rock, penetration."""
    from ..wave import blow as strike

    from ..design.inputs import checked

    checked("--velocity", velocity, "m/s", hi=100)  # the option named, before the set is loaded (wave.blow's range)
    p = load_with(params, set_)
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
        with writing("--out", out):
            files = b.write(out)
        if not json_out:
            typer.echo(f"wrote {len(files)} files to {out}")


@app.command(name="export-fmu")
def export_fmu(
    params: ParamsArg = "reference",
    set_: Sets = [],
    out: Path = typer.Option(..., "--out", help="The FMU file to write, e.g. DRILL.fmu."),
    fmi: int = typer.Option(2, "--fmi", help="FMI version: 2 (FMI 2.0) or 3 (FMI 3.0)."),
) -> None:
    """Export the drill as a co-simulation FMU (Linux x86-64) for a system model of the rig."""
    from ..fmu import FmuLibraryMissing, export

    p = load_with(params, set_)
    try:
        path = export(p, out, fmi)
    except FmuLibraryMissing as e:
        fail(e, FAILED)
    typer.echo(f"wrote {path}: FMI {fmi}.0 co-simulation FMU of {p.name}")


@app.command()
def params(
    name: ParamsArg = "reference",
    json_out: JsonOutput = False,
    markdown: bool = typer.Option(False, "--markdown", help="A Markdown table (as in the docs)."),
    toml: bool = typer.Option(False, "--toml", help="The set as a complete, commented TOML file to edit (print it, or write it with --out)."),
    set_: Sets = [],
    out: out_option("With --toml: write the file here instead of printing it.") = None,
) -> None:
    """List every parameter with unit, paper symbol, value and provenance; or write them as a TOML file."""
    one_format(json=json_out, markdown=markdown, toml=toml)
    p = load_with(name, set_)
    if out is not None and not toml:
        raise ParameterError("--out", str(out), "is for --toml (the table goes to stdout)")
    if toml:
        text = p.to_toml() + "\n"
        if out is None:
            typer.echo(text, nl=False)
            return
        from ..files import atomic_write

        if out.is_dir():
            raise ParameterError("--out", str(out), "is a folder: give the .toml file to write")
        with writing("--out", out):
            atomic_write(out, text)
        typer.echo(f"wrote {out} (every parameter of {p.name}; edit it, or keep only what differs beside `base = \"{name}\"`)")
        return
    df = p.table()
    if json_out:
        typer.echo(records_json(df))
        return
    if markdown:
        typer.echo(p.markdown())
        return
    import shutil
    import textwrap

    # each parameter on one line, its note wrapped below it to the terminal's width (at most 100)
    width = min(shutil.get_terminal_size((100, 24)).columns, 100)
    from ..params import specs

    typer.echo(f"{p.name}: {p.title}")
    for _, r in df.iterrows():
        sym = f"({r['symbol']})" if r["symbol"] else ""
        value = r["value"] if isinstance(r["value"], str) else f"{r['value']:.6g}"
        typer.echo(f"  {r['name']:<38} {sym:<10} {value:>12} {r['unit']:<8} {r['provenance']}")
        options = specs()[r["name"]].options
        if options:  # a choice (a reading, a topology): what it could be instead
            typer.echo(f"      options: {' | '.join(options)}")
        if r["note"]:
            typer.echo(textwrap.fill(r["note"], width, initial_indent=" " * 6, subsequent_indent=" " * 6))


@app.command()
def outputs(
    markdown: bool = typer.Option(False, "--markdown", help="A Markdown table (as in the docs)."),
    json_out: JsonOutput = False,
) -> None:
    """List every output: the steady metrics (the keys of simulate --json), blow fields, series columns and energy terms."""
    from .. import outputs as out

    one_format(json=json_out, markdown=markdown)
    if markdown:
        typer.echo(out.markdown())
        return
    declared = {"summary": out.summary_metrics(), "blow": out.blow_fields(), "series": out.series_columns()}
    if json_out:
        from dataclasses import asdict

        typer.echo(json.dumps({**{k: [asdict(o) for o in v] for k, v in declared.items()},
                               "energy": [dict(zip(("name", "kind", "description"), t)) for t in out.energy_terms()]}))
        return
    for kind, outputs_ in declared.items():
        typer.echo(f"{kind}:")
        for o in outputs_:
            unit = o.display_unit if kind == "summary" else o.unit
            typer.echo(f"  {o.key:<34} {unit or '-':<8} {o.description}")
    typer.echo("energy terms:")
    for name, kind, description in out.energy_terms():
        typer.echo(f"  {name:<34} {kind:<8} {description}")
