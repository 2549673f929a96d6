"""The report of the paper's studies (`rockdrill paper --out DIR`): Markdown with the tables
beside the paper's values and figures like the paper's (the S_R and pre-charge trends, the
chambers' pressures over a cycle, the signal chamber against the displacement, the drill as built
against the improved one)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..calibration.report import _plain as plain_json
from .paper import PAPER_SAYS, PaperStudies


def _f(v, fmt="{:.3g}"):
    return "n/a" if v is None or (isinstance(v, float) and not np.isfinite(v)) else fmt.format(v)


def markdown(st: PaperStudies, figures: dict[str, str] | None = None) -> str:
    figures = figures or {}
    lines = [f"# The paper's studies on `{st.set_name}`", "",
             "Each design stops at its steady state (within 0.5 % of a full 3 s window); made with "
             f"`rockdrill paper {st.set_name}`.", "", "## The S_R study", "", f"The paper: {PAPER_SAYS['sr']}.", "",
             "| S_R (mm) | v paper (m/s) | v model | f paper (Hz) | f model | P paper (kW) | P model | stroke (mm) | supply (MPa) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in st.sr_study:
        if r["status"] != "ok":
            lines.append(f"| {r['S_R_mm']:g} | {r['paper_impact_velocity_m_s']} | failed: {r.get('error', '')[:80]} | | | | | | |")
            continue
        lines.append(f"| {r['S_R_mm']:g} | {r['paper_impact_velocity_m_s']:.3f} | {r['impact_velocity_m_s']:.3f} ({r['velocity_error']:+.1%}) | "
                     f"{r['paper_frequency_Hz']:g} | {r['frequency_Hz']:.2f} ({r['frequency_error_Hz']:+.1f}) | {r['paper_impact_power_kW']:.2f} | "
                     f"{r['impact_power_kW']:.2f} ({r['power_error']:+.1%}) | {r['stroke_mm']:.1f} | {r['mean_supply_pressure_MPa']:.2f} |")
    lines += _figure(figures, "sr_study", "impact velocity, frequency and power against S_R, the paper's points marked")
    lines += ["", "## The pre-charge study", "", f"The paper: {PAPER_SAYS['ph']}.", "",
              "| P_H (MPa) | v (m/s) | energy (J) | f (Hz) | P (kW) | stroke (mm) | supply (MPa) |", "|---|---|---|---|---|---|---|"]
    for r in st.ph_study:
        lines.append(f"| {r['P_H_MPa']:g} | {_f(r['impact_velocity_m_s'], '{:.3f}')} | {_f(r['impact_energy_J'], '{:.1f}')} | "
                     f"{_f(r['frequency_Hz'], '{:.2f}')} | {_f(r['impact_power_kW'], '{:.2f}')} | {_f(r['stroke_mm'], '{:.1f}')} | "
                     f"{_f(r['mean_supply_pressure_MPa'], '{:.2f}')} |")
    lines += _figure(figures, "ph_study", "impact velocity, frequency and power against the HP pre-charge")
    lines += ["", "## As built against improved", "", f"The paper: {PAPER_SAYS['improvement']}.", "",
              "| design | changes | energy (J) | f (Hz) | P (kW) | stroke (mm) | S_max (mm) | casing strikes a blow | strike speed (m/s) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in st.improvement:
        ch = ", ".join(f"{k} {v}" for k, v in r["changes"].items())
        lines.append(f"| {r['design']} | {ch} | {_f(r['impact_energy_J'], '{:.1f}')} | {_f(r['frequency_Hz'], '{:.2f}')} | "
                     f"{_f(r['impact_power_kW'], '{:.2f}')} | {_f(r['stroke_mm'], '{:.1f}')} | {r['max_stroke_mm']:.1f} | "
                     f"{_f(r['casing_strikes_per_blow'], '{:.2f}')} | {_f(r['casing_strike_velocity_m_s'], '{:.2f}')} |")
    lines += _figure(figures, "improvement", "piston displacement over a cycle, as built and improved, with each S_max")
    lines += ["", "## The paper's statements", "", "| statement | the paper | the model | holds |", "|---|---|---|---|"]
    for c in st.checks:
        holds = {True: "yes", False: "**no**", None: "(shown)"}[c["holds"]]
        lines.append(f"| {c['check']} | {c['paper']} | {c['model']} | {holds} |")
    lines += _figure(figures, "chambers", "each chamber's pressure over a cycle, with the piston and spool")
    lines += _figure(figures, "control_chamber", "the signal (control) chamber's pressure against the piston displacement")
    return "\n".join(lines) + "\n"


def _figure(figures: dict, key: str, caption: str) -> list[str]:
    return ["", f"![{caption}]({figures[key]})", "", f"*{caption.capitalize()}.*"] if key in figures else []


TRENDS = [("impact_velocity_m_s", "impact velocity [m/s]"), ("frequency_Hz", "frequency [Hz]"),
          ("impact_power_kW", "impact power [kW]")]


def _trends(rows: list[dict], x: str, xlabel: str, name: str, paper: bool = False):
    """Impact velocity, frequency and power against `x`, the paper's points beside (`paper`)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    ok = [r for r in rows if r["status"] == "ok"]
    for ax, (key, label) in zip(axes, TRENDS):
        if paper:
            ax.plot([r[x] for r in rows], [r[f"paper_{key}"] for r in rows], "ks--", label="paper")
        ax.plot([r[x] for r in ok], [r[key] for r in ok], "o-", label=name)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    return fig


def figure_sr(st: PaperStudies):
    return _trends(st.sr_study, "S_R_mm", "return-signal advance S_R [mm]", st.set_name, paper=True)


def figure_ph(st: PaperStudies):
    return _trends(st.ph_study, "P_H_MPa", "HP accumulator pre-charge P_H [MPa]", st.set_name)


def _last_cycle(r):
    b = r.blows
    t0, t1 = b["time"].values[-2], b["time"].values[-1]
    s = r.series
    return s[(s.time >= t0) & (s.time <= t1)], t0


def figure_improvement(st: PaperStudies):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.8))
    for key, name in (("as_built", "as built"), ("improved", "improved")):
        r = st.runs[key]
        w, t0 = _last_cycle(r)
        line, = ax.plot((w.time - t0) * 1e3, w.piston_position * 1e3, label=name)
        ax.axhline(r.params["max_stroke_m"] * 1e3, color=line.get_color(), ls=":", lw=1)
    ax.set_xlabel("time after the impact [ms]")
    ax.set_ylabel("piston displacement [mm]")
    ax.grid(alpha=0.3)
    ax.legend(title="dotted: S_max")
    fig.tight_layout()
    return fig


def figure_chambers(st: PaperStudies):
    import matplotlib.pyplot as plt

    r = st.runs["cycle"]
    w, t0 = _last_cycle(r)
    t = (w.time - t0) * 1e3
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [1, 2]})
    a.plot(t, w.piston_position * 1e3, label="piston [mm]")
    a.plot(t, w.spool_position * 1e3 * 5, label="spool x5 [mm]")
    a.set_ylabel("displacement [mm]")
    a.legend(loc="upper right")
    a.grid(alpha=0.3)
    for key, label in (("supply_pressure", "supply"), ("front_pressure", "front chamber"), ("rear_pressure", "rear chamber"),
                       ("control_pressure", "signal (control) chamber"), ("return_pressure", "return")):
        b.plot(t, w[key] / 1e6, label=label, lw=1)
    b.set_xlabel("time after the impact [ms]")
    b.set_ylabel("pressure [MPa]")
    b.legend(loc="upper right", fontsize=8)
    b.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def figure_control(st: PaperStudies):
    import matplotlib.pyplot as plt

    from ..plots import plot_control_chamber

    ax = plot_control_chamber(st.runs["cycle"])
    return ax.figure


FIGURES = {"sr_study": figure_sr, "ph_study": figure_ph, "improvement": figure_improvement, "chambers": figure_chambers,
           "control_chamber": figure_control}


def write(st: PaperStudies, out: Path, html: bool = False) -> list[Path]:
    """report.md (or report.html), report.json and the figures (PNG) in `out`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..files import atomic_write, output_dir, write_figure

    out = output_dir(out)
    written, names = [], {}
    for key, make in FIGURES.items():
        fig = make(st)
        written.append(write_figure(fig, out / f"{key}.png"))
        plt.close(fig)
        names[key] = f"{key}.png"
    text = markdown(st, names)
    if html:
        written.append(atomic_write(out / "report.html", _html(text)))
    else:
        written.append(atomic_write(out / "report.md", text))
    written.append(atomic_write(out / "report.json", json.dumps(st.to_dict(), indent=2, default=plain_json) + "\n"))
    return written


def _html(md: str) -> str:
    """The Markdown report as a self-contained HTML page (Python-Markdown with its tables)."""
    import markdown as md_lib

    style = "body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 6px}"
    body = md_lib.markdown(md, extensions=["tables"])
    return f"<!doctype html><html><head><meta charset='utf-8'><title>rockdrill paper</title><style>{style}</style></head><body>{body}</body></html>\n"
