"""What a run reports, declared once in the Rust core as the parameters are (the `outputs!`
declarations beside `Blow`, `Summary` and the time series, and `power_terms!` for the energy
audit): every blow field, steady metric and series column with its SI unit, its key and unit for
people and JSON, how a table shows it and what it means. The metrics, the rig summaries, the CLI
tables and the README's output table are read from here."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from . import _core


@dataclass(frozen=True)
class Output:
    name: str  # SI name (the core's field)
    unit: str  # SI unit
    key: str  # table column or JSON key
    display_unit: str
    factor: float  # display value = SI value * factor
    format: str  # how a table shows the display value
    label: str
    description: str

    def display(self, si_value):
        """The value in the display unit (None for a missing or non-finite one)."""
        if si_value is None or not math.isfinite(si_value):
            return None
        return si_value * self.factor

    def shown(self, display_value) -> str:
        """A display value as a table cell ("n/a" when missing)."""
        return "n/a" if display_value is None else self.format.format(display_value)


@lru_cache(maxsize=1)
def _declared() -> dict:
    d = _core.output_specs()
    return {kind: tuple(Output(**s) for s in d[kind]) for kind in ("blow", "summary", "series")} | {"energy": tuple(
        tuple(t) for t in d["energy"])}


def blow_fields() -> tuple[Output, ...]:
    """The fields of a blow cycle (the columns of `Result.blows` and of a rig's blow table)."""
    return _declared()["blow"]


def summary_metrics() -> tuple[Output, ...]:
    """The steady metrics, in the order of the `simulate` table; `key` is the `--json` key."""
    return _declared()["summary"]


def series_columns() -> tuple[Output, ...]:
    """The derived time-series columns (after the states)."""
    return _declared()["series"]


def energy_terms() -> tuple[tuple[str, str, str], ...]:
    """(name, kind: input, loss or storage, meaning) of every power term the audit integrates."""
    return _declared()["energy"]


def by_key(outputs: tuple[Output, ...]) -> dict[str, Output]:
    return {o.key: o for o in outputs}


def markdown() -> str:
    """The README's output table."""
    lines = ["| kind | key | unit | meaning |", "|---|---|---|---|"]
    # steady metrics are given in their display unit (`simulate --json`), the tables in SI
    for kind, outputs, shown in (("steady metric", summary_metrics(), "display_unit"), ("blow field", blow_fields(), "unit"),
                                 ("series column", series_columns(), "unit")):
        for o in outputs:
            lines.append(f"| {kind} | `{o.key}` | {getattr(o, shown) or '-'} | {o.description} |")
    for name, kind, description in energy_terms():
        lines.append(f"| energy term ({kind}) | `{name}` | J | {description} |")
    return "\n".join(lines)
