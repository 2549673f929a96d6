"""Model against recording: both analysed by the same rig method (so that the model is read the
way the rig is), metrics side by side with the rig's blow-to-blow spread, and mean cycles
aligned on the impact instants for the overlays."""

from __future__ import annotations

import numpy as np

from ..params import ParameterSet
from .analysis import Settings, analyze, impacts, recording_values, velocity
from .generate import Degradation, clean, degrade
from .recording import Recording, impact_level

COMPARED = ("impact_velocity_m_s", "frequency_Hz", "impact_energy_J", "impact_power_kW", "stroke_mm", "rebound_velocity_m_s",
            "peak_front_pressure_MPa", "peak_rear_pressure_MPa", "peak_signal_pressure_MPa", "valve_switch_return_ms",
            "valve_switch_impact_ms")


def model_recording(params: ParameterSet, rate: float, duration: float = 0.6, settle: float = 0.4,
                    anti_alias: float | None = None) -> Recording:
    """The model's curves sampled like the rig: through the rig's anti-alias filter if its
    cutoff is given, but without noise (the model's own reading), and the displacement zeroed
    where a recording's is (its lowest positions: with the wave contact the piston goes about
    0.9 mm past the impact plane during a blow)."""
    if anti_alias is None:
        out = clean(params, duration=duration, settle=settle, rate=rate)
    else:
        fine = clean(params, duration=duration, settle=settle, rate=5 * rate)
        quiet = Degradation(rate=rate, anti_alias=anti_alias, position_noise=0.0, pressure_noise=0.0, bits=48,
                            position_offset=0.0, jitter=0.0, missing=0)
        out = degrade(fine, quiet)
        out.label = "model"
    x = out.channels["piston_position"]
    out.channels["piston_position"] = x - impact_level(x)
    return out


def check_memory(rec: Recording, duration: float = 0.6, settle: float = 0.4, anti_alias: float | None = None) -> None:
    """The recording's analysis and the model's run sampled like it (`model_recording`), checked
    against the memory budget before either starts: at 1 MHz the model's curves, not the
    recording, need the memory."""
    from ..limits import check_rig_work
    from ..simulation import layout

    rate = rec.rate * (5 if anti_alias is not None else 1)
    what = (f"the model's run of {settle + duration:g} s at {rate:.6g} Hz"
            + (" (5 times the recording's rate, for its anti-alias filter)" if anti_alias is not None else ""))
    check_rig_work(rec.source, recording_values(rec), (settle + duration) * rate + 1, len(layout()["series"]) + 1, what)


def settings_for(params: ParameterSet, anti_alias: float | None = None) -> Settings:
    return Settings(stroke_signal_position=params["stroke_signal_position_m"], anti_alias=anti_alias, max_stroke=params["max_stroke_m"])


def compare(rec: Recording, params: ParameterSet, duration: float = 0.6, anti_alias: float | None = None):
    """(table, rig summary, model summary, model recording)."""
    import pandas as pd

    check_memory(rec, duration, anti_alias=anti_alias)
    s = settings_for(params, anti_alias)
    _, rig = analyze(rec, params["piston_mass_kg"], s)
    model_rec = model_recording(params, rec.rate, duration, anti_alias=anti_alias)
    _, model = analyze(model_rec, params["piston_mass_kg"], s)
    rows = []
    for k in COMPARED:
        r, m, sd = rig.get(k), model.get(k), rig.get(f"{k}_std")
        if r is None or m is None:
            continue
        rows.append({"metric": k, "rig": r, "rig_spread": sd, "model": m, "difference": m - r,
                     "relative": m / r - 1 if r else np.nan, "in_spreads": (m - r) / sd if sd else np.nan})
    return pd.DataFrame(rows), rig, model, model_rec


def mean_cycle(rec: Recording, channel: str, n: int = 400, bandwidth: float = 2_000.0):
    """Mean and spread of a channel over the blow cycles, on a grid from impact to impact
    (time relative to the impact, the mean interval long)."""
    imps = impacts(rec)
    times = np.array([i["time"] for i in imps])
    if len(times) < 3:
        return None
    y = velocity(rec, bandwidth) if channel == "piston_velocity" else rec[channel]
    T = float(np.diff(times).mean())
    grid = np.linspace(0.0, T, n)
    cycles = np.array([np.interp(t0 + grid, rec.time, y) for t0 in times[:-1]])
    return grid, cycles.mean(axis=0), cycles.std(axis=0)


def plot_overlays(rec: Recording, model_rec: Recording, channels=("piston_position", "piston_velocity", "front_pressure",
                                                                   "rear_pressure", "signal_pressure")):
    import matplotlib.pyplot as plt

    scale = {"piston_position": (1e3, "piston displacement [mm]"), "piston_velocity": (1.0, "piston velocity [m/s]"),
             "front_pressure": (1e-6, "front pressure [MPa]"), "rear_pressure": (1e-6, "rear pressure [MPa]"),
             "signal_pressure": (1e-6, "signal pressure [MPa]")}
    chans = [c for c in channels if c == "piston_velocity" or c in rec.channels]
    fig, axs = plt.subplots(len(chans), 1, figsize=(8, 2.4 * len(chans)), sharex=True, squeeze=False)
    for ax, c in zip(axs[:, 0], chans):
        k, label = scale[c]
        for r, name, style in ((rec, f"rig{' (generated)' if rec.label == 'generated' else ''}", "-"), (model_rec, "model", "--")):
            mc = mean_cycle(r, c)
            if mc is None:
                continue
            g, mean, sd = mc
            ax.plot(g * 1e3, mean * k, style, label=name)
            if r is rec:
                ax.fill_between(g * 1e3, (mean - sd) * k, (mean + sd) * k, alpha=0.25)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axs[0, 0].legend(fontsize=8)
    axs[-1, 0].set_xlabel("time after impact [ms]")
    fig.tight_layout()
    return fig
