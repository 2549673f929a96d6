"""Axis labels for people: a metric key or a parameter name with what it is and its unit, read
from the declarations (`impact_power_kW` -> "impact power [kW]", `S_R` -> "S_R [mm]")."""

from __future__ import annotations


def metric_label(key: str) -> str:
    """A steady metric's label with its display unit; an unknown key as it stands."""
    from .outputs import by_key, summary_metrics

    o = by_key(summary_metrics()).get(key)
    if o is None:
        return key
    return f"{o.label} [{o.display_unit}]" if o.display_unit else o.label


def parameter_label(name: str) -> str:
    """A parameter name (canonical or symbol) with the unit its bare numbers are in."""
    from .assignments import bare_unit
    from .params import aliases, specs

    if name not in specs() and name not in aliases():
        return name
    unit = bare_unit(name)
    return f"{name} [{unit}]" if unit else name


def label(key: str) -> str:
    """A metric's label, else a parameter's, else the key itself."""
    shown = metric_label(key)
    return shown if shown != key else parameter_label(key)
