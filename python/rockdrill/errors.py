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
        super().__init__(printable(f"{name} = {_short(value)}{where}: {rule}"))  # one line, whatever the user typed


def printable(text: object) -> str:
    """`text` as one line of plain characters: line breaks, tabs, terminal escapes and every
    other control character (C0, DEL, C1) shown as escapes, so that nothing a file holds can
    break a message or drive the terminal."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c == " " else _escape(c) for c in text)


def _escape(c: str) -> str:
    named = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}
    if c in named:
        return named[c]
    n = ord(c)
    return f"\\x{n:02x}" if n < 0x100 else f"\\u{n:04x}" if n < 0x10000 else f"\\U{n:08x}"


def _short(value: object, limit: int = 240) -> str:
    """The value as shown in one line: a long one (a whole file's table, say) is cut, a deeply
    nested one shown to a few levels."""
    try:
        text = repr(value)
    except RecursionError:
        import reprlib

        text = reprlib.repr(value)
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
