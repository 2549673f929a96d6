"""Study figures: the paper's curves overlaid per design, and each metric against the swept
parameter."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from ..files import write_figure
from ..labels import label
from .sweep import Study

PANELS = [
    ("piston_position", 1e3, "piston displacement [mm]"),
    ("piston_velocity", 1.0, "piston velocity [m/s]"),
    ("front_pressure", 1e-6, "front chamber pressure [MPa]"),
    ("rear_pressure", 1e-6, "rear chamber pressure [MPa]"),
    ("hp_line_flow", 6e4, "HP accumulator line flow [L/min]"),
    ("spool_position", 1e3, "valve displacement [mm]"),
]

METRICS = [
    ("impact_velocity_m_s", "impact velocity [m/s]"),
    ("frequency_Hz", "frequency [Hz]"),
    ("impact_power_kW", "impact power [kW]"),
    ("stroke_mm", "total stroke [mm]"),
    ("peak_hp_line_flow_L_min", "peak HP line flow [L/min]"),
    ("front_peak_time_ms", "time to front pressure peak [ms]"),
    ("rear_peak_time_ms", "time to rear pressure peak [ms]"),
]


def plot_overlays(study: Study, panels=PANELS):
    """One panel per curve, one line per design (the curves of the last blow cycles)."""
    fig, axs = plt.subplots((len(panels) + 1) // 2, 2, figsize=(12, 3 * ((len(panels) + 1) // 2)), squeeze=False)
    for ax, (col, k, label) in zip(axs.flat, panels):
        for _, row in study.table.iterrows():
            c = study.curves.get(row["design_id"])
            if c is not None:
                ax.plot(c["time"] * 1e3, c[col] * k, label=study.label(row), lw=1)
        ax.set_xlabel("time in window [ms]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axs.flat[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def paper_points(name: str) -> dict[str, tuple[list[float], list[float]]]:
    """The paper's S_R table as (x, y) per metric when `name` is S_R (in the unit its bare numbers
    are in), else nothing: the paper gives numbers for the S_R study only."""
    from ..assignments import in_bare_unit
    from ..errors import ParameterError
    from ..params import resolve_name
    from .paper import PAPER_SR

    try:
        if resolve_name(name) != "return_signal_position_m":
            return {}
    except ParameterError:  # a swept name that is no parameter has no paper points
        return {}
    xs = [in_bare_unit(name, sr_mm * 1e-3) for sr_mm in PAPER_SR]
    metrics = ("impact_velocity_m_s", "frequency_Hz", "impact_power_kW")
    return {m: (xs, [row[i] for row in PAPER_SR.values()]) for i, m in enumerate(metrics)}


def plot_metrics(study: Study, name: str | None = None, metrics=METRICS, paper: bool = True):
    """Each metric against swept parameter `name` (the first one by default); with `paper`, the
    paper's points beside the model's where the paper gives them (the S_R study)."""
    name = name or study.names[0]
    ok = study.table[study.table.status == "ok"].sort_values(name)
    points = paper_points(name) if paper else {}
    fig, axs = plt.subplots((len(metrics) + 2) // 3, 3, figsize=(13, 3.2 * ((len(metrics) + 2) // 3)), squeeze=False)
    for ax, (col, ylabel) in zip(axs.flat, metrics):
        ax.plot(ok[name], ok[col], "o-", label="rockdrill")
        if col in points:
            ax.plot(*points[col], "s--", color="0.35", label="paper")
            ax.legend(fontsize=8)
        ax.set_xlabel(label(name))
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    for ax in list(axs.flat)[len(metrics):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def write_study_plots(study: Study, directory: Path) -> list[Path]:
    """overlays.png and metrics.png of a study in `directory` (an existing folder)."""
    written = []
    for name, fig in (("overlays", plot_overlays(study)), ("metrics", plot_metrics(study))):
        written.append(write_figure(fig, Path(directory) / f"{name}.png", dpi=100))
        plt.close(fig)
    return written


def write_pareto_plot(front, x: str, y: str, path: Path) -> Path:
    """The Pareto front of metrics `x` against `y` as a PNG."""
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(front[x], front[y], "o-")
    ax.set_xlabel(label(x))
    ax.set_ylabel(label(y))
    ax.grid(True, alpha=0.3)
    ax.set_title("Pareto front")
    fig.tight_layout()
    path = write_figure(fig, path, dpi=100)
    plt.close(fig)
    return path
