"""The two errors rockdrill raises for things a user can fix or must know about."""

from __future__ import annotations


class ParameterError(ValueError):
    """An invalid parameter, option or file: names the thing, its value and the rule."""

    def __init__(self, name: str, value: object, rule: str, source: str | None = None):
        self.name = name
        self.value = value
        self.rule = rule
        self.source = source
        where = f" (in {source})" if source else ""
        super().__init__(f"{name} = {value!r}{where}: {rule}")


class SimulationError(RuntimeError):
    """The solver could not finish: where it stopped (time, SI state) and why."""

    def __init__(self, message: str, time_s: float, state: dict[str, float]):
        self.time_s = time_s
        self.state = state
        super().__init__(message)
