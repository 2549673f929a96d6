"""A test-rig recording in the project's terms: one time base and the channels the analysis
knows (SI units, gauge pressures), whatever file and channel names they came from.

The channel map says which source channel is which: from a small TOML file

    [time]
    channel = "Time"          # or: rate = "51200 Hz" when the file has no time channel
    unit = "ms"               # optional: else the file's unit (e.g. a `Time [ms]` header), else s

    [channels.piston_position]
    source = "Laser 1"
    unit = "mm"
    sign = -1                 # the sensor counts toward the shank
    zero = "impact"           # shift so that the impact point is 0 (or a number in `unit`)

    [channels.front_pressure]
    source = "P front"
    unit = "bar"
    absolute = false          # true: the transducer reads absolute pressure

or from CLI options (`--channel piston_position=Laser:mm`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError

P_ATM = 101_325.0

# the channels the analysis uses: name -> SI unit
KNOWN = {"piston_position": "m", "front_pressure": "Pa", "rear_pressure": "Pa", "signal_pressure": "Pa",
         "supply_pressure": "Pa"}
REQUIRED = ("piston_position",)


@dataclass(frozen=True)
class ChannelSpec:
    source: str
    unit: str | None  # None: the unit the file states (else the SI unit)
    sign: float = 1.0
    zero: str | float = 0.0  # "impact", or an offset in `unit` subtracted after the sign
    absolute: bool = False


@dataclass(frozen=True)
class ChannelMap:
    channels: dict[str, ChannelSpec]
    time_channel: str | None = "time"
    time_unit: str | None = None  # None: the unit the file states, else s
    rate: float | None = None  # Hz, when the file has no time channel
    rate_option: str = "time.rate"  # where the rate was given, for its messages (the CLI's --rate)

    @classmethod
    def default(cls) -> "ChannelMap":
        """The names rockdrill writes (`time`, `piston_position`, `front_pressure`, ...), in the
        units the file states, the displacement zeroed at the impact point."""
        chans = {name: ChannelSpec(name, None, 1.0, "impact" if name == "piston_position" else 0.0) for name in KNOWN}
        return cls(chans, "time", None)

    @classmethod
    def load(cls, path: str | Path) -> "ChannelMap":
        from ..reading import parse_toml, read_text

        p = Path(path)
        return cls.from_dict(parse_toml(read_text(p, "map"), "map", str(p)), str(p))

    @classmethod
    def from_dict(cls, raw: dict, source: str = "channel map") -> "ChannelMap":
        unknown = set(raw) - {"time", "channels"}
        if unknown:
            raise ParameterError(sorted(unknown)[0], None, "unknown section: a channel map has [time] and [channels.NAME]", source)
        t = raw.get("time", {})
        rate = t.get("rate")
        if rate is not None:
            from ..units import to_si

            rate = to_si("time.rate", rate, "1/s", "Hz", source)
        chans = {}
        for name, spec in raw.get("channels", {}).items():
            if name not in KNOWN:
                raise ParameterError(f"channels.{name}", None, f"unknown channel: one of {', '.join(KNOWN)}", source)
            extra = set(spec) - {"source", "unit", "sign", "zero", "absolute"}
            if extra or "source" not in spec:
                raise ParameterError(f"channels.{name}", spec, "needs a source (optional: unit, sign, zero, absolute)", source)
            if spec.get("sign", 1) not in (1, -1):
                raise ParameterError(f"channels.{name}.sign", spec["sign"], "must be 1 or -1", source)
            zero = spec.get("zero", 0.0)
            if not (zero == "impact" or isinstance(zero, (int, float))):
                raise ParameterError(f"channels.{name}.zero", zero, "must be \"impact\" or a number", source)
            unit = spec.get("unit")
            chans[name] = ChannelSpec(str(spec["source"]), None if unit is None else str(unit), float(spec.get("sign", 1)), zero,
                                      bool(spec.get("absolute", False)))
        for req in REQUIRED:
            if req not in chans:
                raise ParameterError(f"channels.{req}", None, "is required", source)
        extra = set(t) - {"channel", "unit", "rate"}
        if extra:
            raise ParameterError(f"time.{sorted(extra)[0]}", t[sorted(extra)[0]], "unknown key: [time] has channel, unit or rate", source)
        return cls(chans, t.get("channel", None if rate else "time"), t.get("unit"), rate)

    def with_overrides(self, specs: list[str]) -> "ChannelMap":
        """CLI form NAME=SOURCE:UNIT[:SIGN] replacing or adding channels. SOURCE may hold ':'
        itself (UFF ids such as `Point1:+X`): the unit and sign are read from the right."""
        chans = dict(self.channels)
        for s in specs:
            if "=" not in s or ":" not in s.split("=", 1)[1]:
                raise ParameterError("--channel", s, "must be NAME=SOURCE:UNIT[:SIGN], e.g. piston_position=Laser:mm:-1")
            name, rest = s.split("=", 1)
            name = name.strip()
            if name not in KNOWN:
                raise ParameterError("--channel", name, f"unknown channel: one of {', '.join(KNOWN)}")
            head, _, last = rest.rpartition(":")
            sign = 1.0
            if last.strip() in ("1", "+1", "-1") and ":" in head:
                sign = float(last)
                head, _, last = head.rpartition(":")
            if not head or not last.strip():
                raise ParameterError("--channel", s, "must be NAME=SOURCE:UNIT[:SIGN] with a source and a unit")
            chans[name] = ChannelSpec(head, last.strip(), sign, "impact" if name == "piston_position" else 0.0)
        return ChannelMap(chans, self.time_channel, self.time_unit, self.rate, self.rate_option)


@dataclass
class Recording:
    """Time [s] and channels [SI, gauge] of one recording."""

    time: np.ndarray
    channels: dict[str, np.ndarray]
    source: str = ""
    format: str = ""
    label: str = ""  # e.g. "generated": synthetic data says so wherever it appears
    meta: dict = field(default_factory=dict)

    @property
    def rate(self) -> float:
        return float((len(self.time) - 1) / (self.time[-1] - self.time[0]))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]


def factor(name: str, unit: str, si: str, source: str) -> float:
    """Multiplier from `unit` to `si`; a clear error for an unknown or wrong unit."""
    from ..units import to_si

    try:
        return to_si(name, f"1 {unit}" if unit else 1.0, si, source=source)
    except ParameterError:
        raise
    except Exception:  # noqa: BLE001 - pint's parser fails in several ways on a malformed unit
        raise ParameterError(name, unit, f"is not a unit (expected one convertible to {si})", source) from None


def assemble(source: str, fmt: str, time: np.ndarray | None, raw: dict[str, tuple[np.ndarray, str | None]],
             cmap: ChannelMap, label: str = "", meta: dict | None = None, time_unit: str | None = None,
             skipped: dict[str, str] | None = None, allow_gaps: bool = False) -> Recording:
    """Checks and converts raw channels (array, unit found in the file or None) into a Recording.
    `time_unit` is the unit the file gives its time in (the map's wins); `skipped` the source
    channels the reader could not use, with the reason. Missing samples and gaps in the time
    base are reported (Recording.meta["warnings"]) and refused above `GAP_LIMIT` unless
    `allow_gaps`."""
    skipped = skipped or {}
    n = None
    chans = {}
    for name, spec in cmap.channels.items():
        if spec.source not in raw:
            if spec.source in skipped:
                raise ParameterError("file", source, f"channel '{spec.source}' (for {name}) {skipped[spec.source]}")
            if name in REQUIRED:
                names = sorted(raw)
                near = ", ".join(f"'{k}'" for k in names[:12]) + (f" ... ({len(names)} in all)" if len(names) > 12 else "")
                raise ParameterError("file", source, f"has no channel '{spec.source}' (for {name}); it has: {near}")
            continue
        values, file_unit = raw[spec.source]
        values = np.asarray(values, dtype=float).ravel()
        if n is None:
            n = len(values)
        elif len(values) != n:
            raise ParameterError("file", source, f"channel '{spec.source}' has {len(values)} samples, others {n}: mismatched lengths")
        unit = spec.unit or file_unit or KNOWN[name]  # the map's unit wins over the file's
        k = factor(f"{name} ({spec.source})", unit, KNOWN[name], source)
        x = values * spec.sign
        if isinstance(spec.zero, (int, float)) and not isinstance(spec.zero, bool):
            x = x - spec.zero * spec.sign
        x = x * k
        if KNOWN[name] == "Pa" and spec.absolute:
            x = x - P_ATM
        chans[name] = x
    if n is None:
        raise ParameterError("file", source, "contains none of the mapped channels")
    if time is None:
        if not cmap.rate:
            raise ParameterError("file", source, "has no time channel and the map gives no sample rate ([time] rate = ...)")
        time = np.arange(n) / cmap.rate
        t_unit = "s"
    else:
        t_unit = cmap.time_unit or time_unit or "s"
    time = np.asarray(time, dtype=float).ravel() * factor("time", t_unit, "s", source)
    if len(time) != n:
        raise ParameterError("file", source, f"time has {len(time)} samples, the channels {n}: mismatched lengths")
    if n < 10:
        raise ParameterError("file", source, f"has only {n} samples: truncated?")
    warnings = []
    time, chans = _gaps(source, time, chans, allow_gaps, warnings)
    if "piston_position" in chans and cmap.channels["piston_position"].zero == "impact":
        chans["piston_position"] = chans["piston_position"] - impact_level(chans["piston_position"])
    return Recording(time, chans, source, fmt, label, {**(meta or {}), "warnings": warnings, "time_unit": t_unit})


# What the analysis tolerates without --allow-gaps: isolated missing samples (a dropped ADC
# word), filled by linear interpolation. A longer run of missing samples, or a gap in the time
# base, hides part of a blow: the frequency and impact instants read across it are wrong.
GAP_LIMIT = {"longest_run": 3, "fraction": 0.01}


def _runs(bad: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of each run of True."""
    d = np.diff(np.concatenate([[0], bad.astype(int), [0]]))
    starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]
    return list(zip(starts.tolist(), (ends - starts).tolist()))


def _gaps(source, time, chans, allow_gaps, warnings):
    """Non-finite times and values, runs of missing samples and holes in the time base: each
    reported with its extent; refused above GAP_LIMIT unless `allow_gaps` (then interpolated and
    resampled onto a uniform time base)."""
    bad_t = ~np.isfinite(time)
    if bad_t.any():
        raise ParameterError("file", source, f"time has {int(bad_t.sum())} non-finite samples (first at sample {int(np.argmax(bad_t))})")
    steps = np.diff(time)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        raise ParameterError("file", source, f"time is not increasing at sample {i + 1} ({time[i]:.6g} s then {time[i + 1]:.6g} s)")
    dt = float(np.median(steps))
    problems = []
    holes = np.nonzero(steps > 1.5 * dt)[0]
    if len(holes):
        widest = int(holes[np.argmax(steps[holes])])
        problems.append(f"the time base has {len(holes)} gap(s), the widest {steps[widest] * 1e3:.3g} ms at {time[widest]:.6g} s "
                        f"(sampling step {dt * 1e3:.3g} ms)")
    n = len(time)
    for name, x in chans.items():
        bad = ~np.isfinite(x)
        if not bad.any():
            continue
        if bad.all():
            raise ParameterError("file", source, f"channel {name} holds no finite values")
        runs = _runs(bad)
        start, length = max(runs, key=lambda r: r[1])
        text = (f"channel {name} misses {int(bad.sum())} of {n} samples in {len(runs)} run(s), the longest {length} samples "
                f"({length * dt * 1e3:.3g} ms) from {time[start]:.6g} s")
        if length > GAP_LIMIT["longest_run"] or bad.sum() > GAP_LIMIT["fraction"] * n:
            problems.append(text)
        else:
            warnings.append(text + ": filled by linear interpolation")
        ok = ~bad
        chans[name] = np.interp(time, time[ok], x[ok])
    if problems and not allow_gaps:
        raise ParameterError("file", source, "; ".join(problems) + f" (more than {GAP_LIMIT['longest_run']} samples in a row or "
                             f"{GAP_LIMIT['fraction']:.0%} missing, or a hole in the time base): refused; --allow-gaps interpolates across")
    warnings.extend(p + ": interpolated across (--allow-gaps)" for p in problems)
    if len(holes) and allow_gaps:
        uniform = np.arange(time[0], time[-1] + 0.5 * dt, dt)
        chans = {k: np.interp(uniform, time, v) for k, v in chans.items()}
        time = uniform
    return time, chans


def impact_level(x: np.ndarray) -> float:
    """The displacement at the impact point: a low percentile, robust to noise and spikes."""
    return float(np.percentile(x, 0.5))

