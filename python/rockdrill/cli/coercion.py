"""Command-line values turned into the parameters' types without pydantic. typer (0.29) coerces
each value through a pydantic TypeAdapter built per parameter: importing pydantic and building
the adapters is a third of a short command's start-up (docs/speed.md). The CLI's parameters are
plain str, int, float, bool and Path, optional or as lists, or read by a parser of their own
(`options.in_unit`); those are converted here directly (a parser's ValueError becomes the
option's one-line error, as typer makes it; its other errors pass), with a message that names
the value typed; any other annotation (or one with typer's ranges, choices or path checks) is
left to typer."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Callable, Union, get_args, get_origin

import typer.core

try:  # typer's coercion internals, as of typer 0.29.5; without them typer's own coercion stays
    from typer._coercion import RuntimeParam
except ImportError:  # pragma: no cover - another typer
    RuntimeParam = None

_BOOLEANS = {"1": True, "true": True, "yes": True, "y": True, "on": True, "t": True,
             "0": False, "false": False, "no": False, "n": False, "off": False, "f": False}


def _number(kind: type, what: str) -> Callable[[Any], Any]:
    def convert(value: Any) -> Any:
        if isinstance(value, kind) and not isinstance(value, bool):
            return value
        try:
            return kind(str(value).strip())
        except ValueError:
            raise ValueError(f"{value!r} is not {what}") from None
    return convert


def _boolean(value: Any) -> bool:
    if isinstance(value, bool):
        return value
    try:
        return _BOOLEANS[str(value).strip().lower()]
    except KeyError:
        raise ValueError(f"{value!r} is not true or false") from None


_CONVERTERS: dict[Any, Callable[[Any], Any]] = {
    str: lambda v: v if isinstance(v, str) else str(v), int: _number(int, "a whole number"),
    float: _number(float, "a number"), bool: _boolean, Path: lambda v: v if isinstance(v, Path) else Path(v),
}


def _plain(annotation: Any) -> tuple[Callable[[Any], Any], bool] | None:
    """(converter, whether a list) for a plain annotation, its Optional and its list; else None."""
    origin = get_origin(annotation)
    if origin is Annotated:
        return _plain(get_args(annotation)[0])
    if origin is Union:
        rest = [a for a in get_args(annotation) if a is not type(None)]
        return _plain(rest[0]) if len(rest) == 1 else None
    if origin is list:
        (item,) = get_args(annotation) or (str,)
        found = _plain(item)
        return (found[0], True) if found is not None and not found[1] else None
    convert = _CONVERTERS.get(annotation)
    return None if convert is None else (convert, False)


@dataclass(frozen=True)
class PlainRuntimeParam(RuntimeParam or object):
    """typer's runtime coercion for a plain annotation."""

    convert: Callable[[Any], Any]
    many: bool

    def _coerce_value(self, value: Any, param, ctx) -> Any:
        try:
            if self.many:
                return [self.convert(v) for v in (value if isinstance(value, (list, tuple)) else [value])]
            return self.convert(value)
        except ValueError as e:
            raise typer.BadParameter(str(e), ctx=ctx, param=param) from None


_typers_own = getattr(getattr(typer.core, "_TyperParameter", None), "get_runtime_param", None)


def _runtime_param(self):
    if self._runtime_param is None:
        d = self.type_descriptor
        if not hasattr(d, "validation_annotation"):  # an older typer (0.29.1 on Python 3.10): its own coercion
            return _typers_own(self)
        info = d.parameter_info
        checks_path = d.is_path and (info.exists or info.writable or info.resolve_path or not info.file_okay or not info.dir_okay)
        special = d.file_annotation is not None or info.min is not None or info.max is not None \
            or d.is_choice or d.is_datetime or checks_path
        found = None if special else _plain(d.validation_annotation)
        if found is not None and info.parser is not None:  # the option's own parser, as typer calls it
            found = (info.parser, found[1])
        if found is None:
            return _typers_own(self)
        self._runtime_param = PlainRuntimeParam(d.annotation, info, found[0], found[1])
    return self._runtime_param


if RuntimeParam is not None and _typers_own is not None:
    typer.core._TyperParameter.get_runtime_param = _runtime_param
