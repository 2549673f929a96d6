"""`NAME=VALUE` as every command and the Python API take it, with one unit rule.

    S_R=28.5                 one value            (--set; a sweep of one)
    S_R=26.5,28.5,30.5       a list               (sweep)
    P_H=6:8:3                LO:HI:N, N evenly spaced values, ends included (sweep)
    S_R=26:31                LO:HI bounds         (optimize --var, sensitivity --var, calibrate --free, sweep --lhs)

The unit rule: a bare number is in NAME's unit, SI for a canonical name (`hp_precharge_Pa=6e6`)
and the display unit for a paper symbol (`P_H=6` is 6 MPa); a unit after the last number applies
to every bare number of the item (`hp_precharge_Pa=6,7,8 MPa`, `S_R=2.6:3.1 cm`); a value may
also carry its own (`P_H=6 MPa,70 bar`). From Python a value may also be a number or a pint
quantity, and bounds a (LO, HI) pair of them."""

from __future__ import annotations

import math
from typing import Iterable

from .errors import ParameterError
from .params import convert, resolve_name, specs
from .units import from_si, number_and_unit


def split(item: object, option: str, form: str = "NAME=VALUE", example: str = "S_R=28.5") -> tuple[str, str]:
    """`NAME=TEXT` -> (NAME, TEXT), both stripped."""
    if not isinstance(item, str) or "=" not in item:
        raise ParameterError(option, item, f"must be {form}, e.g. {example}")
    key, text = (s.strip() for s in item.split("=", 1))
    if not key:
        raise ParameterError(option, item, "needs a parameter name before '='")
    return key, text


def assignments(items: Iterable[str], option: str = "--set") -> dict[str, str]:
    """`NAME=VALUE` items as {NAME: VALUE}; a parameter given twice (by name or by symbol) is refused."""
    out: dict[str, str] = {}
    seen: dict[str, str] = {}
    for item in items:
        key, text = split(item, option, example="S_R=28.5 or relief_pressure_Pa='18 MPa'")
        canonical = resolve_name(key, option, text)
        if canonical in seen:
            also = "" if seen[canonical] == key else f" (also as {seen[canonical]})"
            raise ParameterError(key, text, f"given twice{also} (in {option})")
        seen[canonical] = key
        out[key] = text
    return out


def once(key: str, text: object, seen: dict[str, str], source: str) -> str:
    """The canonical name of `key`, refused if `seen` (canonical -> key as given) already has it."""
    canonical = resolve_name(key, source, text)
    if canonical in seen:
        raise ParameterError(key, text, f"given twice (also as {seen[canonical]})", source)
    seen[canonical] = key
    return canonical


def split_unit(text: str) -> tuple[str, str]:
    """The unit after the last number: '6,7,8 MPa' -> ('6,7,8', 'MPa'); '6:8:3MPa' -> ('6:8:3',
    'MPa'); '26:31:6' -> ('26:31:6', '')."""
    text = text.strip()
    cut = max(text.rfind(","), text.rfind(":")) + 1
    last = number_and_unit(text[cut:])
    if last is not None and last[1]:
        return text[:cut] + last[0], last[1]
    return text, ""


def _bare(value: str) -> float | None:
    """The number of a value without a unit, else None."""
    try:
        return float(value)
    except ValueError:
        return None


def _with_unit(value: str, unit: str) -> str:
    """A bare number takes the trailing unit; a value with its own unit keeps it."""
    value = value.strip()
    return f"{value} {unit}" if unit and _bare(value) is not None else value


def values(key: str, given: object, source: str = "sweep") -> list:
    """The values of one `NAME=VALUES` (a list or LO:HI:N), each as the parameter set accepts it,
    checked before anything runs. A choice parameter's values are its options' names. From Python
    `given` may also be a sequence of numbers, strings or pint quantities."""
    spec = specs()[resolve_name(key, source, given)]
    if not isinstance(given, str):
        items = [_text(v) for v in (given if isinstance(given, (list, tuple)) else [given])]
        if not items:
            raise ParameterError(key, given, "needs at least one value", source)
        for v in items:
            convert(key, v, source)
        return items
    text = given.strip()
    if spec.options:
        out = _items(key, text, text, "option", source)
    else:
        body, unit = split_unit(text)
        if ":" in body:
            out = [_with_unit(v, unit) for v in _range(key, text, body)]
        else:
            out = [_with_unit(v, unit) for v in _items(key, text, body, "value", source)]
    for v in out:
        convert(key, v, source)  # every value must be valid before anything runs
    return out


def _items(key: str, text: str, body: str, what: str, source: str) -> list[str]:
    """The comma-separated items of `body`; an empty one (`26.5,,28.5`, a trailing comma) is
    refused, not dropped: it is a value the user meant to type."""
    items = [v.strip() for v in body.split(",")]
    if not any(items):
        raise ParameterError(key, text, f"needs at least one {what}", source)
    if not all(items):
        k = items.index("")
        raise ParameterError(key, text, f"{what} {k + 1} of {len(items)} is empty (two commas in a row, or one at an end)", source)
    return items


def _text(value: object) -> object:
    """A pint quantity as text the parameter set reads back (designs travel to workers and files
    as plain values); anything else as it is."""
    if hasattr(value, "magnitude") and hasattr(value, "units") and not isinstance(value.magnitude, bool):
        return f"{value.magnitude!r} {value.units}"
    return value


def _range(key: str, text: str, body: str) -> list[str]:
    import numpy as np

    from .limits import check_designs

    parts = body.split(":")
    if len(parts) != 3:
        raise ParameterError(key, text, "a range is LO:HI:N (N evenly spaced values, ends included)")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ParameterError(key, text, "a range is LO:HI:N with numbers LO, HI and a whole N") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ParameterError(key, text, "a range's LO and HI must be finite numbers")
    if n < 1:
        raise ParameterError(key, text, "N must be at least 1")
    check_designs(key, text, n)
    return [repr(float(v)) for v in np.linspace(lo, hi, n)]


def bounds(key: str, given: object, source: str, form: str = "LO:HI") -> tuple[float, float]:
    """`LO:HI` (text, or from Python a (LO, HI) pair of numbers, strings or quantities) as SI
    values, LO < HI, each a valid value of the parameter."""
    spec = specs()[resolve_name(key, source, given)]
    if spec.options:
        raise ParameterError(key, given, f"is a choice parameter (one of {', '.join(spec.options)}): bounds are for "
                             "numbers; sweep its options by name", source)
    if isinstance(given, str):
        body, unit = split_unit(given)
        parts = body.split(":")
        if len(parts) != 2 or not all(p.strip() for p in parts):
            raise ParameterError(key, given, f"bounds are {form} (numbers in the name's unit, or with a unit)", source)
        if any(_bare(part) is not None and not math.isfinite(_bare(part)) for part in parts):
            raise ParameterError(key, given, "needs finite LO < HI", source)
        raw = [_with_unit(p, unit) for p in parts]
    elif isinstance(given, (list, tuple)) and len(given) == 2:
        raw = list(given)
    else:
        raise ParameterError(key, given, f"bounds are {form}, or a (LO, HI) pair", source)
    lo, hi = (convert(key, v, source) for v in raw)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(key, given, "needs finite LO < HI", source)
    return lo, hi


def bare_unit(key: str) -> str:
    """The unit of a bare number under `key`: SI for a canonical name, the display unit for a symbol."""
    spec = specs()[resolve_name(key)]
    return spec.unit if key == spec.name else spec.display_unit


def in_bare_unit(key: str, si_value: float) -> float:
    """An SI value as the bare number `key` reads back."""
    spec = specs()[resolve_name(key)]
    return from_si(si_value, spec.unit, bare_unit(key) or spec.unit)
