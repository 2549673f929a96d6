"""Unit parsing: every value a user gives may carry a unit ("28.5 mm", "6 MPa", "140 L/min");
it is converted once to the SI unit of the parameter. The core sees SI floats only."""

from __future__ import annotations

import math
from functools import lru_cache

from .errors import ParameterError


@lru_cache(maxsize=1)
def registry():
    import pint  # imported on first use: it takes a while to build

    return pint.UnitRegistry()


def _dimension_name(unit: str) -> str:
    return {"m": "a length", "Pa": "a pressure", "kg": "a mass", "m^3": "a volume", "m^3/s": "a volume flow",
            "m/s": "a velocity", "s": "a time", "N/m": "a stiffness", "Pa*s": "a dynamic viscosity",
            "kg/m^3": "a density", "deg": "an angle", "s/m": "an inverse velocity"}.get(unit, f"in {unit}")


def to_si(name: str, value: object, si_unit: str, default_unit: str | None = None, source: str | None = None) -> float:
    """Converts `value` (number, "number unit" string or pint quantity) to `si_unit`.

    A bare number is taken in `default_unit` (or `si_unit` if none is given)."""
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
            magnitude, unit = _split(name, text, source)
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


def _split(name: str, text: str, source: str | None) -> tuple[float, str]:
    parts = text.split(None, 1)
    try:
        magnitude = float(parts[0])
    except (ValueError, IndexError):
        raise ParameterError(name, text, "must be a number, optionally followed by a unit, e.g. '28.5 mm'", source) from None
    return magnitude, parts[1].strip() if len(parts) > 1 else ""


def from_si(value: float, si_unit: str, unit: str) -> float:
    """Converts an SI value to `unit` for display."""
    if unit == si_unit or si_unit == "":
        return value
    return float(registry().Quantity(value, si_unit).to(unit).magnitude)
