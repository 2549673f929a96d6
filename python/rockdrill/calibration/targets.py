"""What a calibration fits to: steady metrics at one or more operating points.

A targets file (TOML) lists the points; each is a set of `--set`-style changes to the base drill
and the metrics it should show there, each with a tolerance (the target's standard deviation: a
residual is (model - target) / tolerance):

    title = "The paper's S_R study"
    [tolerance]                      # defaults per metric: a number in its unit, or "N %"
    impact_velocity_m_s = "1 %"
    frequency_Hz = 1.0

    [[point]]
    name = "S_R 26.5 mm"
    set = { S_R = "26.5 mm" }
    targets = { impact_velocity_m_s = 7.507, frequency_Hz = { value = 43, tolerance = 0.5 } }
    checks = { impact_power_kW = 13.933 }     # shown beside the fit, not fitted

    [[point]]                        # a rig recording's blow metrics (`rockdrill analyze --out`)
    name = "rig"
    analyze = "runs/rig/summary.json"
    metrics = ["impact_velocity_m_s", "frequency_Hz"]

    [free]                           # the settings fitted when no --free is given
    relief_pressure_Pa = { range = "16 MPa:26 MPa", why = "..." }

    [readings]                       # choices compared when no --reading is given
    passage_flow_law = "all"         # or a list of its options

A rig point's targets are the recording's means with their blow-to-blow spread as tolerance (at
least 0.5 % of the value, as for `rockdrill calibrate`), of the metrics the analysis reads as
the simulator computes them (not `RIG_READ_DIFFERENTLY`). Paths are relative to the file."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..errors import ParameterError
from ..params import convert, resolve_name
from ..result import check_metric

RIG_FLOOR = 0.005  # a rig target's tolerance is never below 0.5 % of its value (a clean rig's spread can be tiny)
RIG_METRICS = ("impact_velocity_m_s", "frequency_Hz", "peak_front_pressure_MPa", "peak_rear_pressure_MPa",
               "peak_signal_pressure_MPa")
# A rig point is compared with the simulator's own metrics, so it may not take a metric the
# recording's analysis measures another way: on a recording generated from the reference drill
# itself these miss the model by 1-57 % (chi2/dof 7 at the truth). `rockdrill calibrate` and
# `compare-rig` read the model the way they read the rig, and take them all.
RIG_READ_DIFFERENTLY = {
    "stroke_mm": "the analysis zeroes the displacement at the piston's lowest position, 0.9 mm past the impact plane with the wave contact",
    "rebound_velocity_m_s": "the analysis fits the velocity over 0.25 ms after the piston leaves, while the oil already acts on it",
    "valve_switch_return_ms": "the analysis sees no spool and takes the width of the signal-pressure pulse; the simulator times the spool",
    "valve_switch_impact_ms": "the analysis sees no spool and takes the front pressure's rise; the simulator times the spool",
    "front_peak_time_ms": "the analysis starts the cycle at the impact it fits to the filtered, sampled displacement",
    "rear_peak_time_ms": "the analysis starts the cycle at the impact it fits to the filtered, sampled displacement",
}
_FILE_KEYS = {"title", "source", "base", "tolerance", "point", "free", "readings"}
_POINT_KEYS = {"name", "set", "targets", "checks", "analyze", "metrics"}


@dataclass(frozen=True)
class Target:
    metric: str
    value: float
    tolerance: float  # in the metric's unit, > 0
    fitted: bool = True  # False: a check, reported but not fitted


@dataclass(frozen=True)
class Point:
    name: str
    changes: dict[str, str]  # --set style, NAME -> VALUE text
    targets: tuple[Target, ...]

    @classmethod
    def from_rig(cls, summary: dict, metrics: list[str] | tuple[str, ...] | None = None, changes: dict | None = None,
                 name: str = "rig") -> "Point":
        """The blow metrics of `rockdrill analyze` (its summary) as targets: means, with the
        blow-to-blow spread as tolerance (at least RIG_FLOOR of the value)."""
        where = f"point {name!r}"
        chosen = list(metrics) if metrics is not None else [m for m in RIG_METRICS if summary.get(m) is not None]
        targets = []
        for m in chosen:
            check_metric(m, f"{where}: metrics")
            if m in RIG_READ_DIFFERENTLY:
                raise ParameterError(f"{where}: metrics", m, f"is read from a recording otherwise than the simulator computes it "
                                     f"({RIG_READ_DIFFERENTLY[m]}): fit it with `rockdrill calibrate REC`, which reads the model "
                                     "the way it reads the rig")
            v = summary.get(m)
            if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f"{where}: {m}", v, "the recording's analysis has no value for this metric")
            sd = summary.get(f"{m}_std")
            tol = max(float(sd) if isinstance(sd, (int, float)) and math.isfinite(sd) else 0.0, RIG_FLOOR * abs(v))
            if tol <= 0:
                raise ParameterError(f"{where}: {m}", v, "a target of zero with no spread has no tolerance; leave it out")
            targets.append(Target(m, float(v), tol))
        return cls(name, {str(k): str(v) for k, v in (changes or {}).items()}, tuple(targets))


@dataclass(frozen=True)
class FreeSpec:
    """A free setting as the targets file proposes it: NAME=LO:HI text and the reason."""

    spec: str
    why: str = ""


@dataclass(frozen=True)
class Targets:
    points: tuple[Point, ...]
    title: str = ""
    source: str = ""  # where the targets come from (a paper, a recording)
    base: str | None = None  # the parameter set the file names, if any
    free: tuple[FreeSpec, ...] = field(default=())
    path: str = ""  # the file read, or the built-in name
    readings: dict = field(default_factory=dict)  # choice NAME -> its options to compare ("all" or a list)

    def fitted(self) -> list[tuple[Point, Target]]:
        return [(p, t) for p in self.points for t in p.targets if t.fitted]

    def all(self) -> list[tuple[Point, Target]]:
        return [(p, t) for p in self.points for t in p.targets]

    def metrics(self) -> list[str]:
        return sorted({t.metric for _, t in self.all()})


def builtin_targets() -> list[str]:
    """The targets files shipped in the package (rockdrill/data/targets/NAME.toml)."""
    folder = resources.files("rockdrill.data") / "targets"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")) if folder.is_dir() else []


def load_targets(name_or_path: str | Path) -> Targets:
    """A shipped targets file by name (`paper-sr`) or a TOML file by path; bad content raises
    ParameterError naming the entry, its value and the rule."""
    from ..reading import parse_toml

    text, source, folder = _read(name_or_path)
    return parse_targets(parse_toml(text, "targets", source), source, folder)


def parse_targets(raw: dict, source: str = "targets", folder: Path | None = None) -> Targets:
    extra = sorted(set(raw) - _FILE_KEYS)
    if extra:
        raise ParameterError(extra[0], raw[extra[0]], f"is not a key of a targets file ({', '.join(sorted(_FILE_KEYS))})", source)
    defaults = raw.get("tolerance", {})
    if not isinstance(defaults, dict):
        raise ParameterError("tolerance", defaults, "must be a table METRIC = TOLERANCE", source)
    for m in defaults:
        check_metric(m, f"tolerance.{m} (in {source})")
    points_raw = raw.get("point", [])
    if not isinstance(points_raw, list) or not points_raw:
        raise ParameterError("point", points_raw or None, "a targets file needs at least one [[point]] with targets", source)
    points = []
    names: set[str] = set()
    for i, p in enumerate(points_raw):
        point = _point(p, i, defaults, source, folder)
        if point.name in names:
            raise ParameterError(f"point {point.name!r}", point.name, "two points have this name", source)
        names.add(point.name)
        points.append(point)
    free_raw = raw.get("free", {})
    if not isinstance(free_raw, dict):
        raise ParameterError("free", free_raw, "must be a table NAME = { range = \"LO:HI\", why = \"...\" }", source)
    free = []
    for name, item in free_raw.items():
        if isinstance(item, str):
            free.append(FreeSpec(f"{name}={item}"))
        elif isinstance(item, dict) and isinstance(item.get("range"), str) and set(item) <= {"range", "why"}:
            free.append(FreeSpec(f"{name}={item['range']}", str(item.get("why", ""))))
        else:
            raise ParameterError(f"free.{name}", item, "must be \"LO:HI\" or { range = \"LO:HI\", why = \"...\" }", source)
    base = raw.get("base")
    if base is not None and not isinstance(base, str):
        raise ParameterError("base", base, "must be a parameter set name or file", source)
    readings = raw.get("readings", {})
    if not isinstance(readings, dict):
        raise ParameterError("readings", readings, "must be a table NAME = \"all\" or NAME = [OPTIONS]", source)
    if readings:
        from .readings import parse_readings

        parse_readings(readings, f"readings (in {source})")  # checked now, not after the first fit
    return Targets(tuple(points), str(raw.get("title", "")), str(raw.get("source", "")), base, tuple(free), source, dict(readings))


def _point(p: object, i: int, defaults: dict, source: str, folder: Path | None) -> Point:
    if not isinstance(p, dict):
        raise ParameterError(f"point[{i}]", p, "must be a table", source)
    name = str(p.get("name", f"point {i + 1}"))
    where = f"point {name!r}"
    extra = sorted(set(p) - _POINT_KEYS)
    if extra:
        raise ParameterError(f"{where}: {extra[0]}", p[extra[0]], f"is not a key of a point ({', '.join(sorted(_POINT_KEYS))})", source)
    changes = p.get("set", {})
    if not isinstance(changes, dict):
        raise ParameterError(f"{where}: set", changes, "must be a table NAME = VALUE", source)
    given: dict[str, str] = {}
    for k, v in changes.items():
        convert(k, v, f"{source}, {where}")  # names and values checked now, not in the first run
        canonical = resolve_name(k)
        if canonical in given:
            raise ParameterError(f"{where}: set.{k}", v, f"given twice (also as {given[canonical]})", source)
        given[canonical] = k
    changes = {k: str(v) for k, v in changes.items()}
    if "analyze" in p:
        if "targets" in p:
            raise ParameterError(f"{where}: analyze", p["analyze"], "a point takes its targets from a recording or lists them, not both", source)
        summary = _summary(p["analyze"], where, source, folder)
        metrics = p.get("metrics")
        if metrics is not None and (not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics)):
            raise ParameterError(f"{where}: metrics", metrics, "must be a list of metric names", source)
        point = Point.from_rig(summary, metrics, changes, name)
        checks = ()
    else:
        if "metrics" in p:
            raise ParameterError(f"{where}: metrics", p["metrics"], "goes with `analyze` (a recording's summary)", source)
        point = Point(name, changes, tuple(_targets(p.get("targets", {}), where, "targets", defaults, source, True)))
        checks = tuple(_targets(p.get("checks", {}), where, "checks", defaults, source, False))
    targets = point.targets + checks
    if not any(t.fitted for t in targets):
        raise ParameterError(f"{where}: targets", None, "a point needs at least one target to fit", source)
    return Point(point.name, point.changes, targets)


def _targets(raw: object, where: str, key: str, defaults: dict, source: str, fitted: bool) -> list[Target]:
    if not isinstance(raw, dict):
        raise ParameterError(f"{where}: {key}", raw, "must be a table METRIC = VALUE or METRIC = { value, tolerance }", source)
    out = []
    for metric, item in raw.items():
        label = f"{where}: {key}.{metric}"
        check_metric(metric, f"{label} (in {source})")
        if isinstance(item, dict):
            unknown = sorted(set(item) - {"value", "tolerance"})
            if unknown or "value" not in item:
                raise ParameterError(label, item, "must be { value = X, tolerance = T }", source)
            value, tol = item["value"], item.get("tolerance", defaults.get(metric))
        else:
            value, tol = item, defaults.get(metric)
        value = _number(label, value, source)
        if tol is None:
            raise ParameterError(label, item, f"has no tolerance: give {{ value, tolerance }} or a default under [tolerance]", source)
        out.append(Target(metric, value, _tolerance(label, tol, value, source), fitted))
    return out


def _number(label: str, value: object, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(label, value, "must be a finite number (in the metric's unit)", source)
    return float(value)


def _tolerance(label: str, tol: object, value: float, source: str) -> float:
    """A number in the metric's unit, or "N %" of the target."""
    if isinstance(tol, str) and tol.strip().endswith("%"):
        try:
            share = float(tol.strip()[:-1]) / 100.0
        except ValueError:
            raise ParameterError(f"{label} tolerance", tol, "a share is written \"N %\"", source) from None
        out = share * abs(value)
    elif isinstance(tol, (int, float)) and not isinstance(tol, bool):
        out = float(tol)
    else:
        raise ParameterError(f"{label} tolerance", tol, "must be a positive number (the metric's unit) or \"N %\"", source)
    if not (math.isfinite(out) and out > 0):
        raise ParameterError(f"{label} tolerance", tol, "must be positive (a share of a zero target is zero)", source)
    return out


def _summary(ref: object, where: str, source: str, folder: Path | None) -> dict:
    if not isinstance(ref, str):
        raise ParameterError(f"{where}: analyze", ref, "must be the path of a `rockdrill analyze --out` summary.json", source)
    path = Path(ref)
    if not path.is_absolute() and folder is not None:
        path = folder / path
    if path.is_dir():
        path = path / "summary.json"
    from ..reading import parse_json, read_text

    what = f"{where}: analyze"
    try:
        text = read_text(path, what)
    except ParameterError as e:
        if e.rule != "does not exist":
            raise
        raise ParameterError(what, str(path), "does not exist (write it with `rockdrill analyze REC --out DIR`)", source) from None
    summary = parse_json(text, what, str(path))
    if not isinstance(summary, dict):
        raise ParameterError(f"{where}: analyze", str(path), "is not an analysis summary (a JSON object)", source)
    return summary


def _read(name_or_path: str | Path) -> tuple[str, str, Path | None]:
    if isinstance(name_or_path, bool) or not isinstance(name_or_path, (str, Path)):
        raise ParameterError("targets", name_or_path, "must be a shipped targets name or the path of a .toml file")
    if isinstance(name_or_path, str) and name_or_path in builtin_targets():
        res = resources.files("rockdrill.data") / "targets" / f"{name_or_path}.toml"
        return res.read_text(encoding="utf-8"), f"built-in targets '{name_or_path}'", None
    from ..reading import read_text

    p = Path(name_or_path)
    try:
        return read_text(p, "targets"), str(p), p.parent
    except ParameterError as e:
        if e.rule != "does not exist":
            raise
        shipped = ", ".join(builtin_targets()) or "none"
        raise ParameterError("targets", str(p), f"does not exist (shipped targets: {shipped})") from None
