"""Blow analysis of a recording, into the simulator's per-blow fields.

Method (documented and tested on generated recordings of known truth):
- **Velocity curve**: the displacement low-pass filtered, zero-phase 4th-order Butterworth at
  `bandwidth` (default 2 kHz), then differentiated by central differences. Used for plots and
  comparisons; the blow metrics come from local fits instead, which keep the full bandwidth
  where it matters.
- **Impact**: each descent of the filtered displacement through half the stroke is followed to
  the contact. The raw displacement over the last `fit_window` (0.8 ms) before it reaches the
  contact band (a guard of 0.1 ms against the filter's smear of the corner left out) is fitted by a quadratic; the
  impact instant is where the fit reaches the contact level (0) and the impact velocity is the
  fit's slope there. A front end's causal filter delays every impact alike and cancels out of
  intervals, and it keeps the slope of a smooth motion.
- **Rebound**: the slope of a straight-line fit over the first `rebound_window` (0.25 ms) after
  the piston leaves the contact band; it reads low where the piston is braked right after its
  release (a mean over that window).
- **Valve switching** (the rig sees no spool): return stroke = width of the signal-chamber
  pressure pulse (it rises when the return signal opens and falls when the valve has reversed
  and drained the front chamber); impact stroke = from the piston passing the stroke signal
  position to the front-chamber pressure rising through mid-level (the valve back in the return
  position).
- **Pressures**: peaks and troughs per cycle of the filtered channels; times of the front and
  rear peaks from the cycle's start (the previous impact)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .recording import Recording

CONTACT_BAND = 3e-4  # m above the contact level: "at the shank"


@dataclass(frozen=True)
class Settings:
    bandwidth: float = 2_000.0
    fit_window: float = 0.8e-3
    rebound_window: float = 0.25e-3
    guard: float = 0.1e-3  # left out before the contact (filter smear of the corner)
    stroke_signal_position: float | None = None  # m; for the impact-stroke switching time
    anti_alias: float | None = None  # Hz; the rig front end's filter, emulated on the model's curves


def lowpass(x: np.ndarray, fs: float, cutoff: float) -> np.ndarray:
    from scipy.signal import butter, sosfiltfilt

    if cutoff >= 0.45 * fs:
        return x.copy()
    return sosfiltfilt(butter(4, cutoff, fs=fs, output="sos"), x)


def velocity(rec: Recording, bandwidth: float = 2_000.0) -> np.ndarray:
    """Piston velocity [m/s] from the displacement: zero-phase low-pass at `bandwidth`, then
    central differences."""
    return np.gradient(lowpass(rec["piston_position"], rec.rate, bandwidth), rec.time)


def _fit_slope_at_zero(t: np.ndarray, x: np.ndarray, after: bool) -> tuple[float, float]:
    """Quadratic fit of x(t); the time where it is 0 (nearest the window's far end if `after` is
    False, its near end if True) and the slope there."""
    t0 = t.mean()
    c = np.polyfit(t - t0, x, 2)
    roots = np.roots(c)
    roots = roots[np.isreal(roots)].real
    if not len(roots):
        return math.nan, math.nan
    if after:
        r = roots[np.argmin(np.abs(roots - (t[0] - t0)))]
    else:
        r = roots[np.argmin(np.abs(roots - (t[-1] - t0)))]
    slope = np.polyval(np.polyder(c), r)
    return float(r + t0), float(slope)


def _crossings(y: np.ndarray, level: float, up: bool) -> np.ndarray:
    return np.nonzero((y[:-1] < level) & (y[1:] >= level))[0] if up else np.nonzero((y[:-1] > level) & (y[1:] <= level))[0]


def impacts(rec: Recording, s: Settings = Settings()) -> list[dict]:
    """Every primary impact: time, velocity and rebound velocity (fits), index of contact."""
    t, x = rec.time, rec["piston_position"]
    fs = rec.rate
    xf = lowpass(x, fs, s.bandwidth)
    stroke = float(np.percentile(xf, 99.5))
    if stroke < 10 * CONTACT_BAND:
        raise ParameterError("recording", rec.source, f"the piston hardly moves (stroke about {stroke * 1e3:.2f} mm): no blows to analyse")
    n_fit = max(4, int(round(s.fit_window * fs)))
    n_rebound = max(3, int(round(s.rebound_window * fs)))
    n_guard = int(round(s.guard * fs))
    out = []
    for i in _crossings(xf, 0.5 * stroke, up=False):
        near = np.nonzero(x[i:] <= CONTACT_BAND)[0]
        if not len(near):
            continue
        j = i + near[0]  # first raw sample in the contact band
        end = j - n_guard
        start = end - n_fit
        if start <= i - 1:
            start = max(i, end - n_fit)
        if end - start < 4:
            continue
        t_i, slope = _fit_slope_at_zero(t[start:end], x[start:end], after=False)
        # rebound: the first samples after the piston leaves the contact band
        left = np.nonzero(x[j:] > CONTACT_BAND)[0]
        v_b = math.nan
        if len(left):
            k = j + left[0]
            seg = slice(k, min(k + n_rebound, len(x)))
            if seg.stop - seg.start >= 3 and xf[seg].max() < 0.5 * stroke:
                v_b = float(np.polyfit(t[seg], x[seg], 1)[0])
        out.append({"time": t_i, "velocity": -slope, "rebound_velocity": v_b, "contact_index": j})
    return out


def analyze(rec: Recording, mass: float, s: Settings = Settings()):
    """(blows DataFrame in the simulator's fields, summary dict in its metric keys)."""
    import pandas as pd

    from ..simulation import layout

    BLOW_FIELDS = [tuple(f) for f in layout()["blow_fields"]]
    imps = impacts(rec, s)
    if len(imps) < 3:
        raise ParameterError("recording", rec.source, f"holds {len(imps)} blows: at least 3 are needed for a cycle analysis")
    t, x = rec.time, rec["piston_position"]
    fs = rec.rate
    xf = lowpass(x, fs, s.bandwidth)
    ch = {k: lowpass(v, fs, s.bandwidth) for k, v in rec.channels.items() if k != "piston_position"}
    rows = []
    for n in range(1, len(imps)):
        a, b = imps[n - 1], imps[n]
        cyc = (t >= a["time"]) & (t < b["time"])
        interval = b["time"] - a["time"]
        v = b["velocity"]
        energy = 0.5 * mass * v * v
        row = {f: math.nan for f, _ in BLOW_FIELDS}
        row.update(index=n - 1, time=b["time"], impact_velocity=v, rebound_velocity=b["rebound_velocity"],
                   impact_energy=energy, interval=interval, frequency=1 / interval, impact_power=energy / interval,
                   stroke=float(xf[cyc].max()), secondary_impacts=0, secondary_energy=0.0)
        for name, field, timefield in (("front_pressure", "peak_front_pressure", "front_peak_time"),
                                       ("rear_pressure", "peak_rear_pressure", "rear_peak_time"),
                                       ("signal_pressure", "peak_return_signal_pressure", None),
                                       ("supply_pressure", "peak_supply_pressure", None)):
            if name in ch:
                y = ch[name][cyc]
                row[field] = float(y.max())
                if timefield:
                    row[timefield] = float(t[cyc][np.argmax(y)] - a["time"])
        if "supply_pressure" in ch:
            row["min_supply_pressure"] = float(ch["supply_pressure"][cyc].min())
        lows = [ch[c][cyc].min() for c in ("front_pressure", "rear_pressure") if c in ch]
        row["min_chamber_pressure"] = float(min(lows)) if lows else math.nan
        row["valve_switch_return"] = _pulse_width(t[cyc], ch.get("signal_pressure", None), cyc)
        row["valve_switch_impact"] = _impact_switch(t, xf, ch.get("front_pressure"), a["time"], b["time"], s)
        rows.append(row)
    blows = pd.DataFrame(rows, columns=[f for f, _ in BLOW_FIELDS])
    blows.attrs["units"] = dict(BLOW_FIELDS)
    return blows, summarise(blows, rec)


def _pulse_width(tc: np.ndarray, y_all, cyc) -> float:
    if y_all is None:
        return math.nan
    y = y_all[cyc]
    mid = 0.5 * (y.max() + y.min())
    up, down = _crossings(y, mid, True), _crossings(y, mid, False)
    if not len(up):
        return math.nan
    later = down[down > up[0]]
    return float(tc[later[0]] - tc[up[0]]) if len(later) else math.nan


def _impact_switch(t, xf, front, t_start, t_end, s: Settings) -> float:
    if front is None or s.stroke_signal_position is None:
        return math.nan
    # the stroke signal opens on the way to this impact; the front pressure rises after it
    window = (t >= t_start) & (t <= t_end + 5e-3)
    tw, xw, fw = t[window], xf[window], front[window]
    top = np.argmax(xw)
    sig = _crossings(xw[top:], s.stroke_signal_position, up=False)
    if not len(sig):
        return math.nan
    k = top + sig[0]
    after = fw[k:]
    mid = 0.5 * (fw.max() + fw.min())
    rise = _crossings(after, mid, up=True)
    return float(tw[k + rise[0]] - tw[k]) if len(rise) else math.nan


SUMMARY_FIELDS = {  # metric key -> (blow column, factor)
    "impact_velocity_m_s": ("impact_velocity", 1.0), "impact_energy_J": ("impact_energy", 1.0),
    "frequency_Hz": ("frequency", 1.0), "impact_power_kW": ("impact_power", 1e-3), "stroke_mm": ("stroke", 1e3),
    "rebound_velocity_m_s": ("rebound_velocity", 1.0), "peak_front_pressure_MPa": ("peak_front_pressure", 1e-6),
    "peak_rear_pressure_MPa": ("peak_rear_pressure", 1e-6), "peak_signal_pressure_MPa": ("peak_return_signal_pressure", 1e-6),
    "valve_switch_impact_ms": ("valve_switch_impact", 1e3), "valve_switch_return_ms": ("valve_switch_return", 1e3),
    "front_peak_time_ms": ("front_peak_time", 1e3), "rear_peak_time_ms": ("rear_peak_time", 1e3),
}


def summarise(blows, rec: Recording) -> dict:
    """Means and blow-to-blow spreads (standard deviations) in the simulator's metric keys."""
    out = {}
    for key, (col, k) in SUMMARY_FIELDS.items():
        vals = blows[col].to_numpy(dtype=float) * k
        vals = vals[np.isfinite(vals)]
        out[key] = float(vals.mean()) if len(vals) else None
        out[f"{key}_std"] = float(vals.std(ddof=1)) if len(vals) > 1 else None
    # frequency and power from the mean interval, as the simulator does
    mean_interval = float(blows.interval.mean())
    out["frequency_Hz"] = 1 / mean_interval
    out["impact_power_kW"] = float(blows.impact_energy.mean()) / mean_interval / 1e3
    if "supply_pressure" in rec.channels:
        out["mean_supply_pressure_MPa"] = float(np.nanmean(rec["supply_pressure"])) / 1e6
    out["blows"] = int(len(blows))
    out["source"] = rec.source
    out["label"] = rec.label
    return out
