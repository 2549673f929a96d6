"""The errors rockdrill raises for things a user can fix or must know about."""

from __future__ import annotations


class ParameterError(ValueError):
    """An invalid parameter, option or file: names the thing, its value and the rule."""

    def __init__(self, name: str, value: object, rule: str, source: str | None = None):
        self.name = name
        self.value = value
        self.rule = rule
        self.source = source
        where = f" (in {source})" if source else ""
        text = f"{name} = {_short(value)}{where}: {rule}"
        super().__init__(text.replace("\r", "\\r").replace("\n", "\\n"))  # one line, whatever the user typed


def _short(value: object, limit: int = 240) -> str:
    """The value as shown in one line: a long one (a whole file's table, say) is cut."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit - 40]}... ({len(text)} characters)"


class SimulationError(RuntimeError):
    """The solver could not finish: where it stopped (time, SI state) and why."""

    def __init__(self, message: str, time_s: float, state: dict[str, float]):
        self.time_s = time_s
        self.state = state
        super().__init__(message)


class StudyError(RuntimeError):
    """A study stopped before its end (no workers, a lost scheduler): what happened and where its
    finished designs are kept, so that a rerun continues."""
