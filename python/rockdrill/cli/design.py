"""The design calculations: design, size, accumulator, linear-vs-nonlinear."""

import json
from typing import List, Optional

import typer

from ..errors import ParameterError
from .app import app
from .options import Duration, JsonOutput, ParamsArg, Progress, Sets, load_with, named_as_options, out_option, unit_option, writing


@app.command()
def design(
    params: ParamsArg = "reference",
    set_: Sets = [],
    pressure: Optional[float] = unit_option(None, "--pressure", unit="MPa", help="Supply pressure (MPa); default: where the ideal consumption meets the pump flow."),
    return_pressure: Optional[float] = unit_option(None, "--return-pressure", unit="MPa", help="Return pressure (MPa); default: the LP pre-charge."),
    switching_time: Optional[float] = unit_option(None, "--switching-time", unit="ms", help="Valve reversal time (ms): signal to the forces reversing (default 1.25, half the paper's 2.5 ms signal-to-arrival: the ports cross at mid-travel)."),
    k_v: Optional[float] = typer.Option(None, "--kv", help="Valve switching coefficient k_v = t_v / T instead of --switching-time (0.12-0.18)."),
    friction: Optional[float] = unit_option(None, "--friction", unit="N", help="Constant friction (N); default: estimated from the fits, seals and clamping."),
    simulate_check: bool = typer.Option(True, "--simulate/--no-simulate", help="Run the simulator on the same set and show its blow beside the linear one."),
    json_out: JsonOutput = False,
) -> None:
    """The classical three-stage (constant-pressure) design calculation of a drill, beside the simulator's run."""
    from ..design import calculator as calc
    from ..design import sizing
    from ..design.inputs import checked

    ps_in = checked("--pressure", pressure, "MPa", hi=100, factor=1e6)
    p0_in = checked("--return-pressure", return_pressure, "MPa", positive=False, lo=0, hi=50, factor=1e6)
    t_v_in = checked("--switching-time", switching_time, "ms", hi=50, factor=1e-3)
    k_v = checked("--kv", k_v, "", hi=0.49)
    friction = checked("--friction", friction, "N", positive=False, lo=0)
    p = load_with(params, set_)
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
    # the drill is given: a linear stroke beyond S_max is the theory's finding about it, said
    d = calc.forward(m, ps, p0, t_v, k_v=k_v, friction=fr, check_stroke=False)
    out = d.metrics()
    out["matched_to_pump_flow"] = pressure is None
    out["relief_pressure_MPa"] = p["relief_pressure_Pa"] / 1e6
    rows, warnings = sizing.against_simulator(d, p) if simulate_check else ([], [])
    if not simulate_check and d.supply_pressure > p["relief_pressure_Pa"]:
        warnings = [f"the operating point {d.supply_pressure / 1e6:.2f} MPa exceeds the relief setting {p['relief_pressure_Pa'] / 1e6:.2f} MPa"]
    if d.stroke > d.max_stroke:
        warnings.append(f"the linear theory's stroke {d.stroke * 1e3:.2f} mm is beyond S_max = {d.max_stroke * 1e3:.4g} mm: "
                        f"for it to stay within, S_R would be at most {d.max_return_signal * 1e3:.2f} mm at {ps / 1e6:.4g} MPa "
                        "(the theory has no losses and overestimates the stroke; the simulator's is shown beside it)")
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
    energy: Optional[float] = unit_option(None, "--energy", unit="J", help="Target impact energy (J)."),
    velocity: Optional[float] = unit_option(None, "--velocity", unit="m/s", help="Target impact velocity (m/s), instead of --energy."),
    frequency: float = unit_option(..., "--frequency", unit="Hz", help="Target blow frequency (Hz)."),
    base: str = typer.Option("reference", "--base", help="Parameter set giving piston mass, rods, pump flow, S_max."),
    set_: List[str] = typer.Option([], "--set", help="NAME=VALUE changes of the base (e.g. Q=160)."),
    max_pressure: Optional[float] = unit_option(None, "--max-pressure", unit="MPa", help="Pressure limit (MPa): the relief setting of the designs; default: the base set's relief setting."),
    return_pressure: Optional[float] = unit_option(None, "--return-pressure", unit="MPa", help="Return pressure (MPa); default: the LP pre-charge."),
    switching_time: float = unit_option(1.25, "--switching-time", unit="ms", help="Valve reversal time (ms), signal to the forces reversing."),
    tolerance: float = typer.Option(5.0, "--tolerance", help="How close (%) the simulated energy and frequency must come to the targets."),
    out: out_option("Write each reachable design as a TOML parameter set here, as soon as it is done.") = None,
    json_out: JsonOutput = False,
    progress: Progress = True,
) -> None:
    """Inverse sizing: areas, S_R and stroke signal for a target blow, each design checked (and corrected) by the simulator."""
    from ..design import sizing
    from ..design.export import write_toml
    from ..design.inputs import checked
    from ..files import OutputLock, output_dir
    from ..studies.sweep import progress_bar

    energy = checked("--energy", energy, "J")
    velocity = checked("--velocity", velocity, "m/s", hi=30)
    frequency = checked("--frequency", frequency, "Hz", hi=500)
    max_p = checked("--max-pressure", max_pressure, "MPa", hi=100, factor=1e6)
    p_ret = checked("--return-pressure", return_pressure, "MPa", hi=50, factor=1e6)
    t_v = checked("--switching-time", switching_time, "ms", hi=50, factor=1e-3)
    tol = checked("--tolerance", tolerance, "%", hi=50, factor=1e-2)
    p = load_with(base, set_)
    with named_as_options({"target": "--energy/--velocity", "max_pressure": "--max-pressure"}):
        e_t = sizing.target_energy(p, frequency, energy, velocity)
        sizing.check_power(p, frequency, energy, velocity, max_p, p_ret)
    lock = OutputLock(output_dir(out)) if out is not None else None  # refused before any run if in use
    written: dict[int, str] = {}
    ratios = sizing.RATIOS
    bar = progress_bar(len(ratios), 0, progress and not json_out, "designs")

    def keep(i: int, c) -> None:  # each reachable design written as soon as it is done
        if out is not None and c.reachable:
            with writing("--out", out):
                written[i] = str(write_toml(c.proposal.params, out / f"design_{i}.toml", f"sized by rockdrill size: "
                                            f"{c.simulated.energy:.1f} J at {c.simulated.frequency:.2f} Hz simulated, design {i}"))
        bar.update(1)

    try:
        designs = sizing.size_checked(p, frequency, energy=energy, velocity=velocity, max_pressure=max_p, return_pressure=p_ret,
                                      switching_time=t_v, tolerance=tol, ratios=ratios, on_design=keep)
    except KeyboardInterrupt:
        bar.close()
        kept = (f"the {len(written)} reachable design(s) done are written to {out}" if out is not None
                else "the designs done are lost (give --out to keep the reachable ones)")
        typer.echo(f"interrupted after {bar.n} of {len(ratios)} designs: {kept}", err=True)
        raise typer.Exit(130)
    finally:
        bar.close()
        if lock is not None:
            lock.release()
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
        if i in written:
            row["file"] = written[i]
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
    params: ParamsArg = "reference",
    set_: Sets = [],
    pressure: float = unit_option(18.0, "--pressure", unit="MPa", help="Operating (line) pressure (MPa)."),
    flow_amplitude: float = unit_option(150.0, "--flow-amplitude", unit="L/min", help="Line flow amplitude for the linearised turbulent loss (L/min)."),
    ripple: float = unit_option(1.0, "--ripple", unit="MPa", help="Allowed peak-to-peak supply pressure ripple (MPa)."),
    switching_time: float = unit_option(1.25, "--switching-time", unit="ms", help="Valve reversal time of the design cycle (ms)."),
    simulate_check: bool = typer.Option(True, "--simulate/--no-simulate", help="Also read the supply ripple from the simulator's run of the set."),
    out: out_option("Write Bode plots (PNG) here.") = None,
    json_out: JsonOutput = False,
) -> None:
    """The HP accumulator: natural frequency and damping, Bode plots, and whether the installed volume meets a ripple limit."""
    from ..design import accumulator as acc
    from ..design import calculator as calc
    from ..design.inputs import checked

    ps = checked("--pressure", pressure, "MPa", hi=100, factor=1e6)
    q_amp = checked("--flow-amplitude", flow_amplitude, "L/min", positive=False, lo=0, hi=1e4, factor=1 / 6e4)
    dp = checked("--ripple", ripple, "MPa", hi=100, factor=1e6)
    t_v = checked("--switching-time", switching_time, "ms", hi=50, factor=1e-3)
    p = load_with(params, set_)
    if out is not None:
        from ..files import check_writable_dir

        check_writable_dir(out)  # before the runs
    with named_as_options({"pressure": "--pressure"}):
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
        with writing("--out", out):
            acc.plot_bode(dyn, out)


@app.command(name="linear-vs-nonlinear")
def linear_vs_nonlinear(
    params: ParamsArg = "reference",
    set_: Sets = [],
    duration: Duration = 3.0,
    out: out_option("Write the ideal-limit convergence plot (PNG) here.") = None,
    json_out: JsonOutput = False,
) -> None:
    """The design through the full model and the linear theory, side by side; and the ideal limit."""
    from ..design import versus
    from ..files import check_writable_dir, locked_output, write_figure

    p = load_with(params, set_)
    if out is not None:
        check_writable_dir(out)  # an unwritable --out is refused before the runs
    table, assumptions = versus.side_by_side(p, duration)
    limit = versus.ideal_limit(p) if out is not None or json_out else None
    if out is not None:
        import matplotlib.pyplot as plt

        with locked_output(out) as folder:
            ax = versus.plot_limit(limit)
            ax.figure.tight_layout()
            write_figure(ax.figure, folder / "ideal_limit.png", dpi=100)
            plt.close(ax.figure)
    from ..studies.steadiness import not_steady_note

    note = not_steady_note([table.attrs["full_model"]], duration, ["the full model"])
    if json_out:
        typer.echo(json.dumps({"side_by_side": table.to_dict(orient="records"), "assumptions": assumptions,
                               "ideal_limit": limit.to_dict(orient="records") if limit is not None else None,
                               "warnings": [note] if note else []}, default=float))
        return
    typer.echo("linear theory at the full model's pressures: " + ", ".join(f"{k} {v:.4g}" for k, v in assumptions.items()))
    typer.echo(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if note:
        typer.echo(f"warning: {note}", err=True)
    if out is not None:
        typer.echo("ideal limit (full model with ideal valve vs three-stage model):")
        typer.echo(limit[["level", "bulk_modulus_MPa", "worst_error"]].to_string(index=False))
