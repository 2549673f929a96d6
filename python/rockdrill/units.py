"""Unit parsing: every value a user gives may carry a unit ("28.5 mm", "6 MPa", "140 L/min");
it is converted once to the SI unit of the parameter. The core sees SI floats only.

The units the shipped parameter sets and the display units use are in `KNOWN` (exact factors to
SI, checked against pint by the tests), so loading a built-in set and showing it never imports
pint, whose registry takes about 0.3 s to build; any other unit string goes to pint."""

from __future__ import annotations

import math
import re
from functools import lru_cache

from .errors import ParameterError


# pint's litre, a cubic decimetre in floating point (0.1 ** 3 = 0.0010000000000000002): the factors
# are pint's to the last bit, so that a set's values do not depend on which path converted them
_LITRE = 0.1 ** 3
# unit as written -> (SI unit, factor to SI): the display units and the usual ways of writing them
KNOWN: dict[str, tuple[str, float]] = {
    "m": ("m", 1.0), "cm": ("m", 1e-2), "mm": ("m", 1e-3), "um": ("m", 1e-6), "µm": ("m", 1e-6),
    "m^2": ("m^2", 1.0), "cm^2": ("m^2", 1e-4), "mm^2": ("m^2", 1e-6),
    "m^3": ("m^3", 1.0), "L": ("m^3", _LITRE), "l": ("m^3", _LITRE), "mL": ("m^3", 1e-3 * _LITRE),
    "ml": ("m^3", 1e-3 * _LITRE), "cm^3": ("m^3", 1e-3 * _LITRE), "cc": ("m^3", 1e-3 * _LITRE),
    "m^3/s": ("m^3/s", 1.0), "L/min": ("m^3/s", _LITRE / 60), "l/min": ("m^3/s", _LITRE / 60), "L/s": ("m^3/s", _LITRE),
    "Pa": ("Pa", 1.0), "kPa": ("Pa", 1e3), "MPa": ("Pa", 1e6), "GPa": ("Pa", 1e9), "bar": ("Pa", 1e5),
    "N": ("N", 1.0), "kN": ("N", 1e3),
    "N/m": ("N/m", 1.0), "kN/m": ("N/m", 1e3), "MN/m": ("N/m", 1e6), "GN/m": ("N/m", 1e9), "N/mm": ("N/m", 1e3),
    "kg": ("kg", 1.0), "g": ("kg", 1e-3),
    "kg/m^3": ("kg/m^3", 1.0),
    "Pa*s": ("Pa*s", 1.0), "mPa*s": ("Pa*s", 1e-3),
    "m/s": ("m/s", 1.0), "s/m": ("s/m", 1.0),
    "s": ("s", 1.0), "ms": ("s", 1e-3),
    "deg": ("deg", 1.0),
}


def _known_factor(unit: str, si_unit: str) -> float | None:
    """The factor from `unit` to `si_unit` if both are in KNOWN and of one kind, else None."""
    known = KNOWN.get(unit)
    return known[1] if known is not None and known[0] == si_unit else None


@lru_cache(maxsize=1)
def registry():
    import pint  # imported on first use: it takes a while to build

    return pint.UnitRegistry()


def _dimension_name(unit: str) -> str:
    return {"m": "a length", "Pa": "a pressure", "kg": "a mass", "m^3": "a volume", "m^3/s": "a volume flow",
            "m/s": "a velocity", "s": "a time", "N/m": "a stiffness", "Pa*s": "a dynamic viscosity",
            "kg/m^3": "a density", "deg": "an angle", "s/m": "an inverse velocity"}.get(unit, f"in {unit}")


def to_si(name: str, value: object, si_unit: str, default_unit: str | None = None, source: str | None = None,
          example: str = "28.5 mm") -> float:
    """Converts `value` (number, "number unit" or "numberunit" string, or pint quantity) to `si_unit`.

    A bare number is taken in `default_unit` (or `si_unit` if none is given); `example` is the
    value shown when text is not a number."""
    bare_unit = default_unit if default_unit is not None else si_unit
    if isinstance(value, bool):
        raise ParameterError(name, value, "must be a number, optionally with a unit (not true/false)", source)
    if isinstance(value, (int, float)):
        magnitude, unit = _float(name, value, source), bare_unit
    elif isinstance(value, str):
        text = value.strip()
        try:
            magnitude, unit = float(text), bare_unit
        except ValueError:
            magnitude, unit = _split(name, text, source, example)
    elif _is_quantity(value):
        magnitude, unit = _quantity(name, value, source)
    else:
        raise ParameterError(name, value, "must be a number, optionally with a unit", source)
    if not math.isfinite(magnitude):
        raise ParameterError(name, value, "must be a finite number", source)
    if si_unit == "":
        if unit not in ("", "1", "dimensionless"):
            if unit == "%":
                return magnitude / 100.0
            raise ParameterError(name, value, "is dimensionless: give a plain number (or %)", source)
        return magnitude
    if unit == si_unit:
        return magnitude
    factor = _known_factor(unit, si_unit)
    if factor is not None:
        return magnitude * factor
    ureg = registry()
    import pint

    try:
        si = float(ureg.Quantity(magnitude, unit).to(si_unit).magnitude)
    except pint.errors.DimensionalityError:
        raise ParameterError(name, value, f"unit '{unit}' is not {_dimension_name(si_unit)} (expected a unit convertible to {si_unit})", source) from None
    except Exception:  # noqa: BLE001 - pint's parser raises many kinds (ZeroDivisionError, AssertionError, ...) on text it cannot read
        raise ParameterError(name, value, f"unknown unit '{unit}' (expected a unit convertible to {si_unit})", source) from None
    if not math.isfinite(si):
        raise ParameterError(name, value, f"is out of range: not a finite number in {si_unit}", source)
    return si


def _float(name: str, value: int | float, source: str | None) -> float:
    try:
        return float(value)
    except OverflowError:  # an integer of hundreds of digits
        raise ParameterError(name, f"{str(value)[:12]}... ({len(str(value))} digits)", "is too large for a number", source) from None


def _is_quantity(value: object) -> bool:
    """A pint quantity (of any registry): it has a magnitude and units."""
    return hasattr(value, "magnitude") and hasattr(value, "units") and hasattr(value, "to")


def _quantity(name: str, value, source: str | None) -> tuple[float, str]:
    magnitude = value.magnitude
    if isinstance(magnitude, bool) or not isinstance(magnitude, (int, float)):
        raise ParameterError(name, value, "must be a single number with a unit", source)
    units = str(value.units)  # the long form ("millimeter"), which this registry reads too
    return _float(name, magnitude, source), "" if units == "dimensionless" else units


# a number as Python writes it, then a unit glued to it ("26mm", "1e-3m", "2GB"): the unit starts
# with a letter or % (not an exponent's e), so that "1e-3m" is 1e-3 m and "28.5.3 mm" or
# "1e-3.5 m" stay refused
_GLUED = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(?![eE][+-]?\d)((?:[^\W\d_]|%).*)", re.DOTALL)


def number_and_unit(text: str) -> tuple[str, str] | None:
    """'28.5 mm' and '28.5mm' -> ('28.5', 'mm'); '28.5' -> ('28.5', ''); None if `text` does not
    start with a number."""
    text = text.strip()
    parts = text.split(None, 1)
    if parts and _is_float(parts[0]):
        return parts[0], parts[1].strip() if len(parts) > 1 else ""
    m = _GLUED.fullmatch(text)
    return (m.group(1), m.group(2).strip()) if m else None


def _is_float(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _split(name: str, text: str, source: str | None, example: str) -> tuple[float, str]:
    split = number_and_unit(text)
    if split is None:
        raise ParameterError(name, text, f"must be a number, optionally followed by a unit, e.g. '{example}'", source)
    return float(split[0]), split[1]


def from_si(value: float, si_unit: str, unit: str) -> float:
    """Converts an SI value to `unit` for display."""
    if unit == si_unit or si_unit == "":
        return value
    factor = _known_factor(unit, si_unit)
    if factor is not None:
        return value / factor
    return float(registry().Quantity(value, si_unit).to(unit).magnitude)
