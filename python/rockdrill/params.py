"""Parameter sets: named, cited drill descriptions with a unit on every value.

The names, SI units, paper symbols, ranges and meanings are declared once, in the Rust core
(`crates/rockdrill-core/src/params.rs`); this module reads them from there. A parameter set is a
TOML file with one table per parameter:

    [parameters.return_signal_position_m]
    value = "28.5 mm"
    provenance = "paper"
    note = "improved design (as built: 26.5 mm)"

`provenance` is one of PROVENANCE; `note` says where the value comes from or why it was chosen.

A file may name a `base` set (a built-in name, or a TOML file relative to this one) and give only
what differs; an entry may then be a bare value (provenance "user"):

    base = "reference"
    [parameters]
    S_R = "30.5 mm"
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from os import PathLike
from typing import Any, Iterator, Literal, Mapping, get_args

from . import _core
from .errors import ParameterError
from .reading import tomllib  # noqa: F401 - this Python's TOML reader (tomli on 3.10), as the tests read files
from .units import from_si, number_and_unit, to_si

Provenance = Literal["paper", "paper-text", "assumed", "calibrated", "derived", "user"]
PROVENANCE = get_args(Provenance)


@dataclass(frozen=True)
class Spec:
    name: str
    unit: str
    display_unit: str
    symbol: str
    group: str
    min: float
    max: float
    min_exclusive: bool
    rule: str
    description: str
    options: tuple[str, ...] = ()
    """For a choice parameter, its options; the SI value is the option's index."""
    integer: bool = False
    """A count: the value must be a whole number."""


@lru_cache(maxsize=1)
def specs() -> dict[str, Spec]:
    """Every parameter's metadata, in the core's order."""
    return {d["name"]: Spec(**{**d, "options": tuple(d["options"])}) for d in _core.parameter_specs()}


@lru_cache(maxsize=1)
def aliases() -> dict[str, str]:
    """Paper symbol -> canonical name (bare numbers given under a symbol are in its display unit)."""
    return {s.symbol: s.name for s in specs().values() if s.symbol}


@dataclass(frozen=True)
class _Entry:
    value: Any  # checked by `convert`, which names the parameter (a boolean, a date or a list is refused there)
    provenance: Provenance
    note: str = ""


@dataclass(frozen=True)
class _File:
    name: str | None = None
    base: str | None = None
    title: str | None = None
    description: str | None = None
    parameters: dict[str, Any] = field(default_factory=dict)


# the documents' schemas: key -> (accepted type, required); `_schema_error` words what fails
_SCHEMAS = {
    _Entry: {"value": (object, True), "provenance": (str, True), "note": (str, False)},
    _File: {"name": (str, False), "base": (str, False), "title": (str, False), "description": (str, False),
            "parameters": (dict, False)},
}


@dataclass(frozen=True)
class Entry:
    """A parameter's SI value and where it comes from."""

    value: float
    provenance: str
    note: str
    given: str


@dataclass(frozen=True)
class ParameterSet(Mapping[str, float]):
    """An immutable, validated drill description. Maps canonical names to SI values."""

    name: str
    entries: dict[str, Entry]
    title: str = ""
    description: str = ""
    source: str = field(default="", compare=False)

    def __getitem__(self, key: str) -> float:
        return self.entries[resolve_name(key, self.source)].value

    def __iter__(self) -> Iterator[str]:
        return iter(self.entries)

    def __len__(self) -> int:
        return len(self.entries)

    def __repr__(self) -> str:
        from .reprs import parameter_set_repr

        return parameter_set_repr(self)

    def _repr_html_(self) -> str:
        from .reprs import parameter_set_html

        return parameter_set_html(self)

    def vector(self) -> list[float]:
        """SI values in the core's order."""
        return [self.entries[n].value for n in specs()]

    def replace(self, changes: Mapping[str, object] | None = None, /, **kwargs: object) -> "ParameterSet":
        """A new set with some values changed. Keys may be canonical names or paper symbols;
        values may carry units (bare numbers: SI for names, the display unit for symbols)."""
        if changes is not None and not isinstance(changes, Mapping):
            raise ParameterError("replace", changes, "takes a mapping of NAME -> VALUE (or NAME=VALUE keywords)")
        merged = dict(changes or {})
        for key, raw in kwargs.items():
            if key in merged:
                raise ParameterError(key, raw, "given twice", "replace")
            merged[key] = raw
        return self.with_changes(merged, "replace")

    def with_changes(self, changes: Mapping[str, object], given_as: str = "replace") -> "ParameterSet":
        """`replace`, its errors naming the changes as `given_as` took them: "--set" for the
        CLI's (`return_signal_position_m = '100 mm' (in --set S_R=100 on built-in 'reference')`)."""
        entries = dict(self.entries)
        given: dict[str, str] = {}
        for key, raw in changes.items():
            if not isinstance(key, str):
                raise ParameterError(given_as, key, "a parameter name must be a string", given_as)
            name = resolve_name(key, given_as, raw)
            if name in given:
                raise ParameterError(key, raw, f"given twice (also as {given[name]})", given_as)
            given[name] = key
            value = convert(key, raw, given_as)
            entries[name] = Entry(value, "user", f"changed from {self.entries[name].given}", str(raw))
        label = ", ".join(f"{k}={v}" for k, v in changes.items())
        out = ParameterSet(f"{self.name}+" + label if changes else self.name, entries, self.title, self.description, self.source)
        typed = " ".join(f"--set {k}={v}" for k, v in changes.items()) if given_as == "--set" else f"{given_as}({label})"
        out.check(f"{typed} on {self.source or self.name}" if changes else None)
        return out

    def check(self, where: str | None = None) -> None:
        """Ranges and geometry, from the core; raises ParameterError naming `where` (default:
        the set's source)."""
        try:
            _core.validate(self.vector())
        except _core.CoreParameterError as e:
            _, name, value, rule = e.args
            spec = specs().get(name)
            shown = value if spec is None else _shown(value, spec)
            raise ParameterError(name, shown, rule, where or self.source or self.name) from None

    def markdown(self) -> str:
        """The parameter table as Markdown (the README's table is this, for the reference set)."""
        lines = ["| name | symbol | unit | meaning | value | provenance | note |", "|---|---|---|---|---|---|---|"]
        for _, r in self.table().iterrows():
            note = r["note"].replace("|", "/")
            value = r["value"] if isinstance(r["value"], str) else f"{r['value']:.6g}"
            lines.append(f"| `{r['name']}` | {r['symbol']} | {r['unit']} | {r['description']} | {value} | {r['provenance']} | {note} |")
        return "\n".join(lines)

    def to_toml(self) -> str:
        """The set as a complete TOML file `load` reads back: every parameter in its display unit,
        with its symbol, meaning and rule as a comment above it."""
        lines = [f"# {self.title or self.name}", "# Every parameter of the drill, in its display unit (any unit of the same",
                 "# kind may be written, e.g. \"3.05 cm\"). A file may instead name `base = \"reference\"` and",
                 "# give only the parameters that differ.", "",
                 f"name = {_toml_string(self.name)}", f"title = {_toml_string(self.title)}",
                 f"description = {_toml_string(self.description)}"]
        group = None
        for name, spec in specs().items():
            e = self.entries[name]
            if spec.group != group:
                group = spec.group
                lines += ["", f"# {'-' * 64} {group}"]
            symbol = f"{spec.symbol}: " if spec.symbol else ""
            lines += [f"# {symbol}{spec.description}; {spec.rule}", f"[parameters.{name}]",
                      f"value = {_toml_value(e.value, spec)}", f"provenance = {_toml_string(e.provenance)}",
                      f"note = {_toml_string(e.note)}", ""]
        return "\n".join(lines)

    def table(self):
        """Every parameter with symbol, unit, value (display unit), provenance and note."""
        import pandas as pd

        rows = []
        for n, s in specs().items():
            e = self.entries[n]
            rows.append({"name": n, "symbol": s.symbol, "unit": s.display_unit, "value": _display_value(e.value, s),
                         "provenance": e.provenance, "note": e.note, "description": s.description})
        return pd.DataFrame(rows)


def _toml_string(text: str) -> str:
    import json

    return json.dumps(text, ensure_ascii=False)  # a JSON string is a TOML basic string


def _toml_value(si_value: float, spec: Spec) -> str:
    if spec.options:
        return _toml_string(spec.options[int(si_value)])
    shown = _display_value(si_value, spec)
    return _toml_string(f"{shown:.15g} {spec.display_unit}".strip()) if spec.display_unit else repr(float(shown))


def _display_value(si_value: float, spec: Spec) -> float | str:
    if spec.options:
        return spec.options[int(si_value)]
    return from_si(si_value, spec.unit, spec.display_unit) if spec.display_unit else si_value


def _shown(si_value: float, spec: Spec) -> str:
    v = _display_value(si_value, spec)
    if spec.options:
        return str(v)
    unit = f" {spec.display_unit}" if spec.display_unit else ""
    return f"{v:.6g}{unit}"


_NO_VALUE = object()


def resolve_name(key: str, source: str | None = None, value: object = _NO_VALUE) -> str:
    """Canonical name of `key` (a canonical name or a paper symbol); an unknown one is refused
    with the `value` given under it."""
    if key in specs():
        return key
    if key in aliases():
        return aliases()[key]
    close = _suggest(key)
    hint = f"; did you mean {close}?" if close else "; `rockdrill params` lists them"
    raise ParameterError(key, key if value is _NO_VALUE else value, f"unknown parameter{hint}", source)


def _suggest(key: str) -> str:
    import difflib

    names = list(specs()) + list(aliases())
    m = difflib.get_close_matches(key, names, n=1, cutoff=0.6)
    return m[0] if m else ""


def convert(key: str, raw: object, source: str | None = None) -> float:
    """SI value of `raw` given under `key` (canonical name: bare numbers in SI; symbol: in the
    display unit)."""
    name = resolve_name(key, source, raw)
    spec = specs()[name]
    if spec.options:
        return _option_index(name, raw, spec, source)
    default = spec.display_unit if key != name else spec.unit
    value = to_si(name, raw, spec.unit, default, source)
    low_ok = value > spec.min if spec.min_exclusive else value >= spec.min
    if not (low_ok and value <= spec.max):
        raise ParameterError(name, raw, _range_rule(spec, _typed_unit(raw, default)), source)
    return value


def _typed_unit(raw: object, bare_unit: str) -> str:
    """The unit `raw` was given in: its own, else the unit of a bare number."""
    if isinstance(raw, str):
        split = number_and_unit(raw)
        if split is not None and split[1]:
            return split[1]
    elif hasattr(raw, "units") and hasattr(raw, "magnitude"):
        return str(raw.units)
    return bare_unit


def _range_rule(spec: Spec, unit: str) -> str:
    """The range rule in the unit the value was typed in, then in SI as the core words it:
    "must be in (0, 1000] mm (that is (0, 1] m)"."""
    if not spec.unit or unit == spec.unit:
        return spec.rule
    try:
        lo, hi = (from_si(v, spec.unit, unit) for v in (spec.min, spec.max))
    except Exception:  # noqa: BLE001 - a unit pint read one way but not back: the SI rule alone
        return spec.rule
    return f"must be in {'(' if spec.min_exclusive else '['}{lo:.6g}, {hi:.6g}] {unit} (that is {spec.rule.removeprefix('must be in ')})"


def _option_index(name: str, raw: object, spec: Spec, source: str | None) -> float:
    """Index of the option `raw` names (a choice parameter is given by its option's name)."""
    text = raw.strip() if isinstance(raw, str) else None
    if text not in spec.options:
        raise ParameterError(name, raw, spec.rule, source)
    return float(spec.options.index(text))


def option_name(name: str, si_value: float) -> str | None:
    """The option a choice parameter's value stands for (None for a number parameter)."""
    spec = specs()[name]
    return spec.options[int(si_value)] if spec.options else None


def builtin_names() -> list[str]:
    return sorted(p.name[:-5] for p in resources.files("rockdrill.data").iterdir() if p.name.endswith(".toml"))


def load(name_or_path: str | PathLike = "reference") -> ParameterSet:
    """A shipped set by name (`reference`) or a TOML file by path."""
    if isinstance(name_or_path, bool) or not isinstance(name_or_path, (str, PathLike)):
        raise ParameterError("parameter set", name_or_path, "must be a built-in set name or the path of a .toml file")
    # the chain of files, read one after another (not by recursion): the file, its base, the
    # base's base, ... up to a built-in set or a file without a base; then applied from there on
    chain: list[tuple[_File, str, str | PathLike]] = []
    ref: str | PathLike = name_or_path
    while True:
        text, source = _read(ref)
        sources = [c[1] for c in chain]
        if source in sources:
            raise ParameterError("base", str(ref), f"names itself through {' -> '.join(sources + [source])}", sources[-1])
        if len(chain) > MAX_BASES:
            raise ParameterError("base", str(ref), f"makes a chain of more than {MAX_BASES} base files", sources[-1])
        doc = _document(text, source, named_in=sources[-1] if chain else None)
        chain.append((doc, source, ref))
        if doc.base is None:
            break
        ref = doc.base
        if doc.base not in builtin_names() and source not in _builtin_sources():
            ref = str(Path(chain[-1][2]).parent / doc.base)  # a file's base is relative to the file
    base = None
    for doc, source, ref in reversed(chain):
        base = _applied(doc, source, ref, base, foreign=ref is not name_or_path)
    return base


# the longest chain of `base` files a drill file may start
MAX_BASES = 256
# characters a set's text may not hold (its name and title print on one line, its description as text)
_TEXT_FIELDS = {"name": "", "title": "", "description": "\n\t"}


def _document(text: str, source: str, named_in: str | None) -> "_File":
    """The file's top level, checked. A file reached as a `base` that is not a parameter set (any
    TOML file a base may name) is refused without showing what it holds."""
    from .reading import parse_toml

    raw = parse_toml(text, "file", source)
    if named_in is not None and not (isinstance(raw, dict) and set(raw) <= set(_SCHEMAS[_File])):
        raise ParameterError("base", source, "is not a rockdrill parameter set (its top level holds keys other than "
                             f"{', '.join(_SCHEMAS[_File])}; its content is not shown)", named_in)
    doc = _validated(_File, raw, source, "")
    for key, allowed in _TEXT_FIELDS.items():
        value = getattr(doc, key)
        if value is not None and not all(c.isprintable() or c == " " or c in allowed for c in value):
            what = "line breaks, tabs" if not allowed else "control characters other than line breaks and tabs"
            raise ParameterError(key, value, f"must not hold {what} or terminal escapes", source)
    return doc


def _applied(doc: "_File", source: str, name_or_path: str | PathLike, base: "ParameterSet | None", foreign: bool) -> ParameterSet:
    """The set `doc` describes on top of its `base`. In a file reached as a base (`foreign`), an
    unknown parameter is named without the value given under it."""
    entries: dict[str, Entry] = dict(base.entries) if base else {}
    given: dict[str, str] = {}
    for key, item in doc.parameters.items():
        name = resolve_name(key, source) if foreign else resolve_name(key, source, _value_of(item))
        if name in given:
            raise ParameterError(key, _value_of(item), f"given twice (also as {given[name]})", source)
        given[name] = key
        if isinstance(item, dict):
            entry = _validated(_Entry, item, source, f"parameters.{key}.")
            value, provenance, note = entry.value, entry.provenance, entry.note
        else:
            value, provenance, note = item, "user", f"changed from {base.entries[name].given}" if base else ""
        entries[name] = Entry(convert(key, value, source), provenance, note, str(value))
    missing = [n for n in specs() if n not in entries]
    if missing:
        more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
        raise ParameterError(missing[0], None, f"is missing: every parameter must be given{more} ({', '.join(missing[:5])}), "
                             "or name a `base` set and give only what differs", source)
    name = doc.name or (Path(name_or_path).stem if source not in _builtin_sources() else str(name_or_path))
    title = doc.title if doc.title is not None else (f"{base.title} (changed: {', '.join(given)})" if base and given else
                                                     base.title if base else "")
    description = doc.description if doc.description is not None else (base.description if base else "")
    out = ParameterSet(name, entries, title, description, source)
    out.check()
    return out


def _value_of(item: object) -> object:
    return item.get("value") if isinstance(item, dict) else item


def _validated(model, raw: dict, source: str, prefix: str):
    """`raw` as a `model`, or ParameterError naming the key (pydantic words the error: it is
    imported only then, since building its models costs start-up time)."""
    schema = _SCHEMAS[model]
    fits = (isinstance(raw, dict) and set(raw) <= set(schema)
            and all(k in raw for k, (_, required) in schema.items() if required)
            and all(isinstance(raw[k], kind) for k, (kind, _) in schema.items() if k in raw)
            and (model is not _Entry or raw["provenance"] in PROVENANCE)
            and (model is not _File or all(isinstance(k, str) for k in raw.get("parameters", {}))))
    if fits:
        return model(**raw)
    from pydantic import ValidationError

    try:
        checked = _pydantic_models()[model].model_validate(raw)
    except ValidationError as e:
        errors = e.errors()
        err = next((x for x in errors if x["type"] == "extra_forbidden"), errors[0])  # a misspelt key explains a missing one
        where = prefix + ".".join(str(p) for p in err["loc"])
        value = None if err["type"] == "missing" else err.get("input")
        raise ParameterError(where or "file", value, err["msg"], source) from None
    return model(**dict(checked))  # what pydantic accepts beyond the plain check


@lru_cache(maxsize=1)
def _pydantic_models() -> dict:
    """The schemas as pydantic models: they word the error of a document `_validated` refuses."""
    from pydantic import BaseModel, ConfigDict

    class Entry(BaseModel):
        model_config = ConfigDict(extra="forbid")
        value: Any
        provenance: Provenance
        note: str = ""

    class File(BaseModel):
        model_config = ConfigDict(extra="forbid")
        name: str | None = None
        base: str | None = None
        title: str | None = None
        description: str | None = None
        parameters: dict[str, Any] = {}

    return {_Entry: Entry, _File: File}


def _builtin_sources() -> set[str]:
    return {f"built-in '{n}'" for n in builtin_names()}


def _read(name_or_path: str | PathLike) -> tuple[str, str]:
    from .reading import read_text

    p = Path(name_or_path)
    if isinstance(name_or_path, str) and name_or_path in builtin_names():
        res = resources.files("rockdrill.data") / f"{name_or_path}.toml"
        return res.read_text(encoding="utf-8"), f"built-in '{name_or_path}'"
    try:
        exists = os.path.lexists(p)
    except (OSError, ValueError):  # a name with a NUL byte, or too long for the file system
        exists = False
    if p.suffix == ".toml" or exists:
        return read_text(p, "file"), str(p)
    raise ParameterError("parameter set", str(name_or_path),
                         f"is neither a built-in set ({', '.join(builtin_names())}) nor a .toml file")
