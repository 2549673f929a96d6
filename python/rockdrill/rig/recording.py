"""A test-rig recording in the project's terms: one time base and the channels the analysis
knows (SI units, gauge pressures), whatever file and channel names they came from.

The channel map says which source channel is which: from a small TOML file

    [time]
    channel = "Time"          # or: rate = "51200 Hz" when the file has no time channel
    unit = "s"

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

import tomllib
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
    time_unit: str = "s"
    rate: float | None = None  # Hz, when the file has no time channel

    @classmethod
    def default(cls) -> "ChannelMap":
        """The names rockdrill writes (`time`, `piston_position`, `front_pressure`, ...), in the
        units the file states, the displacement zeroed at the impact point."""
        chans = {name: ChannelSpec(name, None, 1.0, "impact" if name == "piston_position" else 0.0) for name in KNOWN}
        return cls(chans, "time", "s")

    @classmethod
    def load(cls, path: str | Path) -> "ChannelMap":
        p = Path(path)
        try:
            raw = tomllib.loads(p.read_text())
        except FileNotFoundError:
            raise ParameterError("map", str(p), "does not exist") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
            raise ParameterError("map", str(p), f"is not valid TOML: {e}") from None
        return cls.from_dict(raw, str(p))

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
        return cls(chans, t.get("channel", None if rate else "time"), t.get("unit", "s"), rate)

    def with_overrides(self, specs: list[str]) -> "ChannelMap":
        """CLI form NAME=SOURCE:UNIT[:SIGN] replacing or adding channels."""
        chans = dict(self.channels)
        for s in specs:
            if "=" not in s or ":" not in s.split("=", 1)[1]:
                raise ParameterError("--channel", s, "must be NAME=SOURCE:UNIT[:SIGN], e.g. piston_position=Laser:mm:-1")
            name, rest = s.split("=", 1)
            parts = rest.rsplit(":", 2) if rest.count(":") >= 2 else rest.rsplit(":", 1)
            if name not in KNOWN:
                raise ParameterError("--channel", name, f"unknown channel: one of {', '.join(KNOWN)}")
            sign = float(parts[2]) if len(parts) == 3 else 1.0
            chans[name] = ChannelSpec(parts[0], parts[1], sign, "impact" if name == "piston_position" else 0.0)
        return ChannelMap(chans, self.time_channel, self.time_unit, self.rate)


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

    return to_si(name, f"1 {unit}" if unit else 1.0, si, source=source)


def assemble(source: str, fmt: str, time: np.ndarray | None, raw: dict[str, tuple[np.ndarray, str | None]],
             cmap: ChannelMap, label: str = "", meta: dict | None = None) -> Recording:
    """Checks and converts raw channels (array, unit found in the file or None) into a Recording."""
    n = None
    chans = {}
    for name, spec in cmap.channels.items():
        if spec.source not in raw:
            if name in REQUIRED:
                near = ", ".join(sorted(raw)[:8])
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
    time = np.asarray(time, dtype=float).ravel() * factor("time", cmap.time_unit, "s", source)
    if len(time) != n:
        raise ParameterError("file", source, f"time has {len(time)} samples, the channels {n}: mismatched lengths")
    if n < 10:
        raise ParameterError("file", source, f"has only {n} samples: truncated?")
    bad = ~np.isfinite(time)
    if bad.any():
        raise ParameterError("file", source, f"time has {int(bad.sum())} non-finite samples")
    steps = np.diff(time)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        raise ParameterError("file", source, f"time is not increasing at sample {i + 1} ({time[i]:.6g} s then {time[i + 1]:.6g} s)")
    for name, x in chans.items():
        finite = np.isfinite(x)
        if not finite.all():
            if finite.sum() < 0.9 * n:
                raise ParameterError("file", source, f"channel {name} is mostly missing ({int((~finite).sum())} of {n} samples)")
            # a few missing samples: fill by linear interpolation in time
            chans[name] = np.interp(time, time[finite], x[finite])
    if "piston_position" in chans and cmap.channels["piston_position"].zero == "impact":
        chans["piston_position"] = chans["piston_position"] - impact_level(chans["piston_position"])
    return Recording(time, chans, source, fmt, label, meta or {})


def impact_level(x: np.ndarray) -> float:
    """The displacement at the impact point: a low percentile, robust to noise and spikes."""
    return float(np.percentile(x, 0.5))

