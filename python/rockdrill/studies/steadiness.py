"""Which designs of a study did not reach a periodic steady state within their duration, and the
one line every study prints about them: their metrics average the last blows (as `simulate`
says, "NOT steady"), which may still be changing."""

from __future__ import annotations

from typing import Iterable, Mapping

NOT_STEADY = "NOT steady"  # the marker of such a design in a study's table (simulate's wording)


def has_metrics(row: Mapping) -> bool:
    """A design that ran: a study row with status ok, or a run's metrics (no status)."""
    return row.get("status", "ok") == "ok"


def is_steady(row: Mapping) -> bool:
    v = row.get("steady_state")
    return v is not None and v == True  # noqa: E712 - a table's cell may be numpy's bool or NaN


def count_not_steady(rows: Iterable[Mapping]) -> int:
    """How many of the designs that ran did not reach a steady state."""
    return sum(1 for r in rows if has_metrics(r) and not is_steady(r))


def not_steady_note(rows: Iterable[Mapping], duration: float, labels: list[str] | None = None) -> str | None:
    """One line on the designs that ran without reaching a steady state within `duration` (s), or
    None if every one did. With `labels` (one per row), the line names them."""
    rows = list(rows)
    bad = [i for i, r in enumerate(rows) if has_metrics(r) and not is_steady(r)]
    if labels is None:
        ran = sum(1 for r in rows if has_metrics(r))
        return count_note(len(bad), ran, duration, ran < len(rows))
    if not bad:
        return None
    its = "their" if len(bad) > 1 else "its"
    return _sentence(", ".join(labels[i] for i in bad), its, duration)


def count_note(not_steady: int, ran: int, duration: float, some_failed: bool = False) -> str | None:
    """The line for `not_steady` of `ran` designs (`some_failed`: others did not run), or None."""
    if not not_steady:
        return None
    return _sentence(f"{not_steady} of {ran} designs" + (" that ran" if some_failed else ""), "their", duration)


def _sentence(subject: str, its: str, duration: float) -> str:
    return (f"{subject} did not reach a steady state within --duration {duration:g} s ({NOT_STEADY}): {its} metrics "
            f"average the last blows and may still be changing; give a longer --duration")


# how the core's summary words the same fact among a run's warnings (crates/rockdrill-core/src/simulate/summary.rs)
_CORE_NOT_STEADY = "no periodic steady state"


def other_warnings(m: Mapping) -> list[str]:
    """A run's warnings but the one `not_steady_note` says already."""
    return [w for w in m.get("warnings", []) if not w.startswith(_CORE_NOT_STEADY)]
