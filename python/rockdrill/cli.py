"""The `rockdrill` command: thin over the Python API. Tables for people, `--json` for machines;
bad input exits with code 2 and one line naming the parameter, its value and the rule."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import List, Optional

import typer

from .errors import ParameterError, SimulationError

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Simulate and study hydraulic rock-drill impact mechanisms.")

BAD_INPUT = 2
FAILED = 1


def _fail(e: Exception, code: int) -> None:
    typer.echo(f"error: {e}", err=True)
    raise typer.Exit(code)


def parse_sets(items: List[str]) -> dict[str, str]:
    """NAME=VALUE pairs (NAME a canonical name or a paper symbol; VALUE may carry a unit)."""
    out = {}
    for item in items:
        if "=" not in item:
            raise ParameterError("--set", item, "must be NAME=VALUE, e.g. S_R=28.5 or relief_pressure_Pa='18 MPa'")
        k, v = item.split("=", 1)
        if not k.strip():
            raise ParameterError("--set", item, "needs a parameter name before '='")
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
    duration: float = typer.Option(3.0, "--duration", help="Simulated time [s]."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object of metrics on stdout."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write blow table, time series (CSV and Parquet), audit, metrics and PNG plots here."),
    output_interval: float = typer.Option(1e-4, "--output-interval", help="Time-series sampling for --out [s]."),
    method: str = typer.Option("bdf", "--method", help="Integrator: bdf or esdirk34."),
    rtol: Optional[float] = typer.Option(None, "--rtol", help="Relative tolerance (default: from the convergence study)."),
    atol: Optional[float] = typer.Option(None, "--atol", help="Absolute tolerance on scaled states (mm, m/s, MPa, mL, L/s)."),
) -> None:
    """Simulate a drill and print its steady-state blow metrics."""
    from .params import load
    from .simulation import simulate as run

    try:
        p = load(params)
        changes = parse_sets(set_)
        if changes:
            p = p.replace(changes)
        r = run(p, duration=duration, output_interval=output_interval if out else None, method=method, rtol=rtol, atol=atol,
                progress=_progress(duration))
    except ParameterError as e:
        _fail(e, BAD_INPUT)
    except SimulationError as e:
        _fail(e, FAILED)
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
        try:
            files = r.write(out)
        except OSError as e:
            _fail(ParameterError("--out", str(out), f"cannot be written: {e.strerror or e}"), BAD_INPUT)
        if not json_out:
            typer.echo(f"wrote {len(files)} files to {out}")


@app.command()
def params(
    name: str = typer.Argument("reference", help="A built-in parameter set name or a TOML file."),
    json_out: bool = typer.Option(False, "--json", help="JSON list instead of a table."),
    markdown: bool = typer.Option(False, "--markdown", help="A Markdown table (as in the README)."),
) -> None:
    """List every parameter with unit, paper symbol, value and provenance."""
    from .params import load

    try:
        p = load(name)
    except ParameterError as e:
        _fail(e, BAD_INPUT)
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
        typer.echo(f"  {r['name']:<38} {sym:<10} {r['value']:>12.6g} {r['unit']:<8} {r['provenance']:<11} {r['note']}")


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
