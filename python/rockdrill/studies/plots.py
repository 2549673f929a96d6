"""Study figures: the paper's curves overlaid per design, and each metric against the swept
parameter."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from ..files import write_figure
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


def plot_metrics(study: Study, name: str | None = None, metrics=METRICS):
    """Each metric against swept parameter `name` (the first one by default)."""
    name = name or study.names[0]
    ok = study.table[study.table.status == "ok"].sort_values(name)
    fig, axs = plt.subplots((len(metrics) + 2) // 3, 3, figsize=(13, 3.2 * ((len(metrics) + 2) // 3)), squeeze=False)
    for ax, (col, label) in zip(axs.flat, metrics):
        ax.plot(ok[name], ok[col], "o-")
        ax.set_xlabel(name)
        ax.set_ylabel(label)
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
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.grid(True, alpha=0.3)
    ax.set_title("Pareto front")
    fig.tight_layout()
    path = write_figure(fig, path, dpi=100)
    plt.close(fig)
    return path
