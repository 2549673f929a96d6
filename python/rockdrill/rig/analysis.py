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
    max_stroke: float | None = None  # m; S_max of the drill, for the plausibility check of the stroke


# Plausibility (refused: the numbers say a unit, sign or time base is wrong, not the drill)
MAX_IMPACT_VELOCITY = 30.0  # m/s: hydraulic drills hit at 5-20 m/s; 30 m/s is far beyond any
MIN_IMPACT_VELOCITY = 0.5  # m/s: below it the "blows" are noise or a time base read in the wrong unit
STROKE_MARGIN = 1.2  # stroke beyond 1.2 S_max: the displacement's unit or zero is wrong
FREQUENCY_RANGE = (1.0, 500.0)  # Hz: percussion runs at 20-150 Hz
MIN_RATE = 2_000.0  # Hz: the impact fit needs 4 samples within the ~2 ms before contact
SWITCHING_RATE = 10_000.0  # Hz: below it a 1-3 ms valve switching time spans fewer than 10-30 samples
MIN_SAMPLES = 100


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
    if len(t) < MIN_SAMPLES:
        raise ParameterError("recording", rec.source, f"has {len(t)} samples: at least {MIN_SAMPLES} are needed for a blow analysis")
    if fs < MIN_RATE:
        raise ParameterError("recording", rec.source, f"is sampled at {fs:.4g} Hz (time read in {rec.meta.get('time_unit', 's')}): "
                             f"the impact fit needs at least {MIN_RATE:.0f} Hz (4 samples within the ~2 ms before contact); "
                             "if the time is in another unit, is the time unit right ([time] unit in the map, or the header)?")
    xf = lowpass(x, fs, s.bandwidth)
    stroke = float(np.percentile(xf, 99.5))
    if stroke < 10 * CONTACT_BAND:
        raise ParameterError("recording", rec.source, f"the piston hardly moves (stroke about {stroke * 1e3:.2f} mm): no blows to analyse")
    # the piston is fastest just before it hits, at the low end of its travel, and lingers at the
    # high end, where it turns; a displacement counted the other way shows both the other way round
    speed = np.abs(np.gradient(xf, t))
    fastest = speed >= np.percentile(speed, 99.5)
    lingers_low = np.mean(xf < 0.1 * stroke) > np.mean(xf > 0.9 * stroke)
    if np.median(xf[fastest]) > 0.5 * stroke and lingers_low:
        raise ParameterError("recording", rec.source, f"the piston is fastest at the high end of its travel "
                             f"({np.median(xf[fastest]) * 1e3:.1f} of {stroke * 1e3:.1f} mm), where it should turn: "
                             "is the displacement's sign flipped (sign = -1 in the map)?")
    if float(np.min(xf)) > 0.1 * stroke:
        raise ParameterError("recording", rec.source, f"the piston never comes near its impact level (lowest {np.min(xf) * 1e3:.2f} mm "
                             "above it): is the map's zero right (zero = \"impact\" finds it)?")
    n_fit = max(4, int(round(s.fit_window * fs)))
    n_rebound = max(3, int(round(s.rebound_window * fs)))
    n_guard = int(round(s.guard * fs))
    out = []
    ups = _crossings(xf, 0.5 * stroke, up=True)
    for i in _crossings(xf, 0.5 * stroke, up=False):
        later = ups[ups > i]
        seg = x[i: later[0] if len(later) else len(x)]  # this descent only, up to the next return
        near = np.nonzero(seg <= CONTACT_BAND)[0]
        if len(near):
            j = i + near[0]  # first raw sample in the contact band
        else:  # coarse sampling: the contact falls between samples; take the lowest one
            k = int(np.argmin(seg))
            if seg[k] > 0.1 * stroke:
                continue
            j = i + k
        end = j - n_guard
        start = end - n_fit
        if start <= i - 1:
            start = max(i, end - n_fit)
        if end - start < 4:
            continue
        t_i, slope = _fit_slope_at_zero(t[start:end], x[start:end], after=False)
        if not (math.isfinite(t_i) and math.isfinite(slope)):
            continue
        # rebound: the first samples after the piston leaves the contact band
        left = np.nonzero(x[j:] > CONTACT_BAND)[0]
        v_b = math.nan
        if len(left):
            k = j + left[0]
            rb = slice(k, min(k + n_rebound, len(x)))
            if rb.stop - rb.start >= 3 and xf[rb].max() < 0.5 * stroke:
                v_b = float(np.polyfit(t[rb], x[rb], 1)[0])
        if out and t_i - out[-1]["time"] < 1e-3:
            continue  # the same contact seen twice
        out.append({"time": t_i, "velocity": -slope, "rebound_velocity": v_b, "contact_index": j})
    return out


def recording_values(rec: Recording) -> int:
    """Samples x channels (the time counted as a channel)."""
    return len(rec.time) * (len(rec.channels) + 1)


def analyze(rec: Recording, mass: float, s: Settings = Settings()):
    """(blows DataFrame in the simulator's fields, summary dict in its metric keys)."""
    import pandas as pd

    from ..limits import check_rig_work
    from ..simulation import layout

    check_rig_work(rec.source, recording_values(rec))

    BLOW_FIELDS = [tuple(f) for f in layout()["blow_fields"]]
    warnings = list(rec.meta.get("warnings", []))
    if s.bandwidth >= 0.45 * rec.rate:
        warnings.append(f"the bandwidth {s.bandwidth:g} Hz is not below the Nyquist frequency of {rec.rate:.0f} Hz sampling "
                        f"({rec.rate / 2:.0f} Hz): the low-pass is left out and anything above {rec.rate / 2:.0f} Hz in the signals is aliased")
    if rec.rate < SWITCHING_RATE:
        warnings.append(f"at {rec.rate:.0f} Hz sampling a valve switching time of 1-3 ms spans only {rec.rate * 1e-3:.0f}-"
                        f"{rec.rate * 3e-3:.0f} samples, and pressure peaks are cut: switching times and peaks are coarse, and "
                        f"the impact velocity reads low (by 4 % at 5 kHz and 9 % at 2 kHz on generated recordings; at least "
                        f"{SWITCHING_RATE:.0f} Hz resolves them)")
    try:
        imps = impacts(rec, s)
        if len(imps) < 3:
            raise ParameterError("recording", rec.source, f"holds {len(imps)} blows: at least 3 are needed for a cycle analysis")
    except ParameterError as e:  # what was already doubtful may be why
        raise ParameterError(e.name, e.value, e.rule + ("; note: " + "; ".join(warnings) if warnings else "")) from None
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
    summary = summarise(blows, rec)
    plausible(rec, blows, summary, s, xf)
    intervals = blows.interval.to_numpy()
    long = intervals > 1.5 * np.median(intervals)
    if long.any():
        warnings.append(f"{int(long.sum())} of {len(intervals)} blow intervals are longer than 1.5 times the median "
                        f"({np.median(intervals) * 1e3:.2f} ms), the longest {intervals.max() * 1e3:.2f} ms at "
                        f"{float(blows.time[np.argmax(intervals)]):.4g} s: a blow missed, or the drill faltered")
    summary["warnings"] = warnings
    return blows, summary


def plausible(rec: Recording, blows, summary: dict, s: Settings, xf: np.ndarray) -> None:
    """Refuses results that say a unit, sign or time base is wrong, with the likely cause."""
    v, f, stroke = summary["impact_velocity_m_s"], summary["frequency_Hz"], summary["stroke_mm"]
    unit = rec.meta.get("time_unit", "s")
    if v is None or not math.isfinite(v):
        raise ParameterError("recording", rec.source, "gives no impact velocity: no blow could be fitted")
    if v > MAX_IMPACT_VELOCITY:
        raise ParameterError("recording", rec.source, f"gives an impact velocity of {v:.4g} m/s, above {MAX_IMPACT_VELOCITY:g} m/s: "
                             "is the piston displacement's unit right (the map's `unit`, else the file's)?")
    if not FREQUENCY_RANGE[0] <= f <= FREQUENCY_RANGE[1]:
        raise ParameterError("recording", rec.source, f"gives a blow frequency of {f:.4g} Hz, outside {FREQUENCY_RANGE[0]:g}-"
                             f"{FREQUENCY_RANGE[1]:g} Hz: is the time unit right (read as {unit})?")
    if v < MIN_IMPACT_VELOCITY:
        raise ParameterError("recording", rec.source, f"gives an impact velocity of {v:.3g} m/s, below {MIN_IMPACT_VELOCITY:g} m/s: "
                             f"is the time unit (read as {unit}) or the displacement's unit right?")
    # the piston hits at the low end of its travel at its highest forward speed; a displacement
    # counted the other way shows a smooth turn-around there instead
    vel = np.gradient(xf, rec.time)
    fastest = float(np.percentile(-vel, 99.5))
    if fastest > 0 and v < 0.3 * fastest:
        raise ParameterError("recording", rec.source, f"the piston meets its low end at {v:.3g} m/s though it moves forward at up to "
                             f"{fastest:.3g} m/s: it turns there rather than hits; is the displacement's sign flipped (sign = -1 in the map)?")
    if s.max_stroke is not None and stroke is not None and stroke * 1e-3 > STROKE_MARGIN * s.max_stroke:
        raise ParameterError("recording", rec.source, f"gives a stroke of {stroke:.4g} mm, beyond S_max = {s.max_stroke * 1e3:.4g} mm "
                             f"by more than {STROKE_MARGIN - 1:.0%}: is the displacement's unit or zero right?")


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


def summary_fields() -> dict[str, tuple[str, float]]:
    """Metric key -> (blow column, factor) of every steady metric that averages a blow field, as
    the core declares them (the rig's summary has the simulator's keys)."""
    from ..outputs import blow_fields, summary_metrics

    columns = {o.name: o.key for o in blow_fields()}
    return {o.key: (columns[o.name], o.factor) for o in summary_metrics() if o.name in columns}


def summarise(blows, rec: Recording) -> dict:
    """Means and blow-to-blow spreads (standard deviations) in the simulator's metric keys."""
    out = {}
    for key, (col, k) in summary_fields().items():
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
