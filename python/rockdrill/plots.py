"""The paper's figures: piston and valve displacement and velocity, front/rear/signal chamber
pressures, accumulator line flow. Each function draws on `ax` (a new one if None) and returns
it, so curves of several results overlay on one Axes (pass `label`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from .files import write_figure
from .result import Result


def window(result: Result, cycles: int = 3) -> tuple[float, float]:
    """Time span of the last `cycles` blow cycles (the whole run if it has fewer)."""
    s = result.series
    if s is None:
        raise ValueError("this result has no time series: simulate with output_interval set")
    b = result.blows
    if len(b) < cycles + 1:
        return float(s["time"].iloc[0]), float(s["time"].iloc[-1])
    return float(b["time"].iloc[-cycles - 1]), float(b["time"].iloc[-1]) + 0.002


def _frame(result: Result, span):
    s = result.series
    if s is None:
        raise ValueError("this result has no time series: simulate with output_interval set")
    t0, t1 = span if span is not None else window(result)
    sel = s[(s["time"] >= t0) & (s["time"] <= t1)]
    return sel, (sel["time"] - t0) * 1e3


def _axes(ax, ylabel: str):
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.2))
    ax.set_xlabel("time in window [ms]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return ax


def _suffix(label: str | None) -> str:
    return f" ({label})" if label else ""


def plot_displacement(result: Result, part: str = "piston", ax=None, span=None, label: str | None = None, **kw):
    """Piston (from the impact point, rearward +) or spool (from the return position) travel [mm]."""
    col = {"piston": "piston_position", "valve": "spool_position"}[part]
    ax = _axes(ax, f"{part} displacement [mm]")
    s, t = _frame(result, span)
    ax.plot(t, s[col] * 1e3, label=f"{part}{_suffix(label)}", **kw)
    if part == "piston":
        p = result.params
        ax.axhline(p["return_signal_position_m"] * 1e3, color="0.6", ls=":", lw=0.8)
        ax.axhline(p["max_stroke_m"] * 1e3, color="0.4", ls="--", lw=0.8)
    ax.legend(fontsize=8)
    return ax


def plot_velocity(result: Result, part: str = "piston", ax=None, span=None, label: str | None = None, **kw):
    """Piston or spool velocity [m/s] (rearward / toward the impact position positive)."""
    col = {"piston": "piston_velocity", "valve": "spool_velocity"}[part]
    ax = _axes(ax, f"{part} velocity [m/s]")
    s, t = _frame(result, span)
    ax.plot(t, s[col], label=f"{part}{_suffix(label)}", **kw)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.legend(fontsize=8)
    return ax


def plot_pressures(result: Result, ax=None, span=None, label: str | None = None,
                   chambers=("front", "rear", "control"), **kw):
    """Front, rear and control (signal) chamber pressures [MPa]."""
    ax = _axes(ax, "pressure [MPa]")
    s, t = _frame(result, span)
    for c in chambers:
        ax.plot(t, s[f"{c}_pressure"] * 1e-6, label=f"{c.replace('_', ' ')}{_suffix(label)}", **kw)
    ax.legend(fontsize=8)
    return ax


def plot_accumulator_flow(result: Result, ax=None, span=None, label: str | None = None, which=("hp",), **kw):
    """Flow in the accumulator line(s) [L/min], positive into the accumulator."""
    ax = _axes(ax, "accumulator line flow [L/min]")
    s, t = _frame(result, span)
    for w in which:
        ax.plot(t, s[f"{w}_line_flow"] * 6e4, label=f"{w.upper()} line{_suffix(label)}", **kw)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.legend(fontsize=8)
    return ax


def plot_control_chamber(result: Result, ax=None, cycles: int = 3, label: str | None = None, **kw):
    """Control (signal) chamber pressure against piston displacement over the last cycles, with
    the two signal holes marked: fed from the supply within the stroke signal's reach of the
    impact point, trapped on the return, drained from S_R on (docs/model/valve.md, "The control chamber and its ports")."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    s, _ = _frame(result, window(result, cycles))
    p = result.params
    returning = s["piston_velocity"] >= 0
    for part, name in ((returning, "return stroke"), (~returning, "impact stroke")):
        x = (s["piston_position"] * 1e3).where(part)
        ax.plot(x, s["control_pressure"] * 1e-6, label=f"{name}{_suffix(label)}", lw=0.9, **kw)
    ax.plot(s["piston_position"] * 1e3, s["supply_pressure"] * 1e-6, color="0.7", lw=0.6, label="supply")
    for pos, text in ((p["stroke_signal_position_m"], "stroke signal"), (p["return_signal_position_m"], "return signal S_R")):
        ax.axvline(pos * 1e3, color="0.3", ls="--", lw=0.8)
        ax.annotate(text, (pos * 1e3, 0.5 * sum(ax.get_ylim())), xytext=(3, 0), textcoords="offset points",
                    rotation=90, va="center", ha="left", fontsize=8)
    ax.set_xlabel("piston displacement from the impact point [mm]")
    ax.set_ylabel("control chamber pressure [MPa]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center right")
    return ax


def plot_overview(result: Result, span=None):
    """All six panels on one figure."""
    fig, axs = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    plot_displacement(result, "piston", axs[0, 0], span)
    plot_velocity(result, "piston", axs[0, 1], span)
    plot_displacement(result, "valve", axs[1, 0], span)
    plot_velocity(result, "valve", axs[1, 1], span)
    plot_pressures(result, axs[2, 0], span)
    plot_accumulator_flow(result, axs[2, 1], span)
    fig.suptitle(result.params.name)
    fig.tight_layout()
    return fig


def save_overview(result: Result, out_dir: Path) -> list[Path]:
    """The overview and each panel as PNG files in `out_dir`."""
    paths = []
    panels = {
        "piston_displacement": lambda ax: plot_displacement(result, "piston", ax),
        "piston_velocity": lambda ax: plot_velocity(result, "piston", ax),
        "valve_displacement": lambda ax: plot_displacement(result, "valve", ax),
        "valve_velocity": lambda ax: plot_velocity(result, "valve", ax),
        "chamber_pressures": lambda ax: plot_pressures(result, ax),
        "accumulator_flow": lambda ax: plot_accumulator_flow(result, ax),
        "control_chamber": lambda ax: plot_control_chamber(result, ax),
    }
    if result.gauge is not None and result.gauge["primary"].any():
        panels["gauge_waves"] = lambda ax: plot_run_gauge(result, ax)
    for name, draw in panels.items():
        fig, ax = plt.subplots(figsize=(7, 3.2))
        draw(ax)
        fig.tight_layout()
        paths.append(write_figure(fig, out_dir / f"{name}.png", dpi=110))
        plt.close(fig)
    fig = plot_overview(result)
    paths.append(write_figure(fig, out_dir / "overview.png", dpi=100))
    plt.close(fig)
    return paths


def _gauge_panel(g, position_mm: float, ax, label: str):
    ax = _axes(ax, "force at the gauge [kN]")
    ax.set_xlabel("time from impact [ms]")
    t = g["time"] * 1e3
    sep = f" {label}" if label else ""
    ax.plot(t, g["force"] / 1e3, color="k", lw=1.2, label=f"measured{sep}")
    ax.plot(t, g["incident_force"] / 1e3, lw=1, label=f"incident{sep}")
    ax.plot(t, g["reflected_force"] / 1e3, lw=1, label=f"reflected{sep}")
    ax.legend(fontsize=8)
    return ax


def write_compare_plots(a: Result, b: Result, out_dir: Path) -> Path:
    """compare.png in `out_dir` (an existing folder): the curves of A and B overlaid."""
    fig, axs = plt.subplots(3, 2, figsize=(12, 9))
    for r, label in ((a, "A"), (b, "B")):
        plot_displacement(r, "piston", axs[0, 0], label=label)
        plot_velocity(r, "piston", axs[0, 1], label=label)
        plot_pressures(r, axs[1, 0], label=label, chambers=("front",))
        plot_pressures(r, axs[1, 1], label=label, chambers=("rear",))
        plot_accumulator_flow(r, axs[2, 0], label=label)
        plot_displacement(r, "valve", axs[2, 1], label=label)
    fig.tight_layout()
    path = write_figure(fig, Path(out_dir) / "compare.png", dpi=100)
    plt.close(fig)
    return path


def plot_gauge_waves(blow, ax=None, label: str = ""):
    """The strain gauge of one blow: the measured force and its incident and reflected waves."""
    m = blow.metrics()
    ax = _gauge_panel(blow.gauge, m["gauge_position_mm"], ax, label)
    ax.set_title(f"gauge at {m['gauge_position_mm']:.0f} mm: incident {m['gauge_incident_energy_J']:.0f} J, "
                 f"reflected {m['gauge_reflected_energy_J']:.0f} J", fontsize=9)
    return ax


def plot_run_gauge(result: Result, ax=None, label: str = ""):
    """The strain gauge through the last primary blow of a run (`simulate(gauge=True)`)."""
    g = result.gauge
    last = g[g["primary"]]["impact_time"].max()
    blow = g[g["impact_time"] == last]
    position_mm = g.attrs["gauge_position_m"] * 1e3
    ax = _gauge_panel(blow, position_mm, ax, label)
    ax.set_title(f"gauge at {position_mm:.0f} mm, blow at {last:.3f} s", fontsize=9)
    return ax
