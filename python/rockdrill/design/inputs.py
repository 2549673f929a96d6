"""Command-line numbers of the design and rig commands, checked in the units their help names.

An option given as `--pressure -3` is reported as `--pressure = '-3 MPa'` with its rule, never as
the SI value it would have become, and NaN or infinity never reaches a calculation."""

from __future__ import annotations

import math

from ..errors import ParameterError


def checked(option: str, value: float | None, unit: str, *, positive: bool = True, lo: float | None = None,
            hi: float | None = None, factor: float = 1.0) -> float | None:
    """`value` (as typed, in `unit`) times `factor` (to SI), after checking it is a finite number,
    positive if asked, and within [lo, hi] (in `unit`). None stays None."""
    if value is None:
        return None
    shown = f"{value:g} {unit}".strip()
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(option, shown, "must be a finite number" + (f" in {unit}" if unit else ""))
    if positive and value <= 0:
        raise ParameterError(option, shown, "must be positive" + (f" (in {unit})" if unit else ""))
    if lo is not None and value < lo:
        raise ParameterError(option, shown, f"must be at least {lo:g} {unit}".rstrip())
    if hi is not None and value > hi:
        raise ParameterError(option, shown, f"must be at most {hi:g} {unit}".rstrip())
    return float(value) * factor
