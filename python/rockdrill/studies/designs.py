"""Design specifications: `NAME=VALUES` with lists (`26.5,28.5,30.5`, a trailing unit applies
to all: `6,7,8 MPa`), evenly spaced ranges (`LO:HI:N`), full grids over several names, and
Latin hypercube samples over ranges (`NAME=LO:HI`, scipy.stats.qmc)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..errors import ParameterError
from ..limits import check_designs
from ..params import convert, resolve_name, specs as _specs


def _split_unit(text: str) -> tuple[str, str]:
    """'6,7,8 MPa' -> ('6,7,8', 'MPa'); '26:31:6' -> ('26:31:6', '')."""
    parts = text.strip().rsplit(None, 1)
    if len(parts) == 2 and not _is_number_list(parts[1]):
        return parts[0], parts[1]
    return text.strip(), ""


def _is_number_list(s: str) -> bool:
    try:
        [float(x) for x in s.replace(":", ",").split(",") if x]
        return True
    except ValueError:
        return False


def parse_spec(spec: str) -> tuple[str, str]:
    if "=" not in spec:
        raise ParameterError("design", spec, "must be NAME=VALUES, e.g. S_R=26.5,28.5,30.5 or P_H=6:8:3")
    name, values = spec.split("=", 1)
    name = name.strip()
    resolve_name(name, "sweep")
    return name, values.strip()


def parse_values(name: str, text: str) -> list[str]:
    """The values of one `NAME=VALUES` as strings a parameter accepts (with their unit); a choice
    parameter's values are its options' names."""
    if specs_of(name).options:
        values = [v.strip() for v in text.split(",") if v.strip()]
        if not values:
            raise ParameterError(name, text, "needs at least one option")
        for v in values:
            convert(name, v, "sweep")
        return values
    body, unit = _split_unit(text)
    suffix = f" {unit}" if unit else ""
    if ":" in body:
        parts = body.split(":")
        if len(parts) != 3:
            raise ParameterError(name, text, "a range is LO:HI:N (N evenly spaced values, ends included)")
        try:
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise ParameterError(name, text, "a range is LO:HI:N with numbers LO, HI and a whole N") from None
        if n < 1:
            raise ParameterError(name, text, "N must be at least 1")
        check_designs(name, text, n)
        values = [repr(float(v)) for v in np.linspace(lo, hi, n)]
    else:
        values = [v.strip() for v in body.split(",") if v.strip()]
        if not values:
            raise ParameterError(name, text, "needs at least one value")
    out = [v + suffix for v in values]
    for v in out:
        convert(name, v, "sweep")  # every value must be valid before anything runs
    return out


def grid(specs: list[str]) -> list[dict[str, str]]:
    """The full grid over every `NAME=VALUES`."""
    names, columns = [], []
    seen: dict[str, str] = {}
    for spec in specs:
        name, values = parse_spec(spec)
        _once(name, values, seen)
        names.append(name)
        columns.append(parse_values(name, values))
    check_designs("designs", " ".join(specs), math.prod(len(c) for c in columns))
    return [dict(zip(names, combo)) for combo in itertools.product(*columns)]


def _once(name: str, values: str, seen: dict[str, str]) -> None:
    """A parameter given twice, by name or by paper symbol, is refused."""
    canonical = resolve_name(name, "sweep")
    if canonical in seen:
        raise ParameterError(name, values, f"given twice (also as {seen[canonical]})", "sweep")
    seen[canonical] = name


def latin_hypercube(specs: list[str], n: int, seed: int = 0) -> list[dict[str, str]]:
    """`n` Latin hypercube samples over `NAME=LO:HI` ranges (optionally with a unit)."""
    from scipy.stats import qmc

    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError("--lhs", n, "must be a whole number of at least 1")
    check_designs("--lhs", n, n)
    names, bounds, units = [], [], []
    seen: dict[str, str] = {}
    for spec in specs:
        name, values = parse_spec(spec)
        _once(name, values, seen)
        if specs_of(name).options:
            raise ParameterError(name, values, "is a choice parameter: a Latin hypercube samples numbers; sweep its options as a list")
        body, unit = _split_unit(values)
        parts = body.split(":")
        try:
            lo, hi = float(parts[0]), float(parts[1])
        except (ValueError, IndexError):
            raise ParameterError(name, values, "a Latin hypercube range is LO:HI") from None
        if len(parts) != 2 or not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ParameterError(name, values, "a Latin hypercube range is LO:HI with LO < HI")
        for v in (lo, hi):
            convert(name, f"{v} {unit}".strip(), "sweep")
        names.append(name)
        bounds.append((lo, hi))
        units.append(f" {unit}" if unit else "")
    sample = qmc.LatinHypercube(d=len(names), seed=seed).random(n)
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    points = qmc.scale(sample, lo, hi)
    return [{name: repr(float(x)) + u for name, x, u in zip(names, row, units)} for row in points]


def specs_of(name: str):
    return _specs()[resolve_name(name)]
