"""Reading input files so that no file can hang, flood or crash a run.

Every input (a drill file and its bases, a channel map, a targets file, a recording, a study's
own rows) is opened without blocking and checked on the open file before anything is read: it
must be a regular file (a FIFO, a device such as /dev/zero, a socket or a folder is refused) and
no larger than its kind may be (`MAX_TEXT_BYTES` for text). Text is UTF-8, with or without a
byte-order mark. A parsed document is checked for its nesting depth without recursion, so that
no later step (the schema, an error message) recurses through thousands of levels."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import ParameterError

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

# a drill file, a channel map or a targets file: the reference drill's complete file is 30 kB
MAX_TEXT_BYTES = 16_000_000
# nested tables or arrays a document may hold: a drill file needs 3 ([parameters.NAME] value)
MAX_DEPTH = 32

_KINDS = ((stat.S_ISDIR, "folder"), (stat.S_ISFIFO, "FIFO (named pipe)"), (stat.S_ISCHR, "character device"),
          (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket"))


def kind(mode: int) -> str:
    """What a file of this mode is, in words ("regular file", "FIFO (named pipe)", ...)."""
    if stat.S_ISREG(mode):
        return "regular file"
    return next((name for test, name in _KINDS if test(mode)), "special file")


def _open(path: Path, what: str) -> tuple[int, os.stat_result]:
    """A descriptor of `path` opened for reading without blocking (a FIFO would wait for a
    writer), and its status, refused unless it is a regular file."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        raise ParameterError(what, str(path), "does not exist") from None
    except IsADirectoryError:
        raise ParameterError(what, str(path), "is a folder, not a file") from None
    except (OSError, ValueError) as e:  # no permission, a loop of links, a NUL byte in the name ...
        raise ParameterError(what, str(path), f"cannot be read: {getattr(e, 'strerror', None) or e}") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        name = kind(st.st_mode)
        rule = "is a folder, not a file" if name == "folder" else f"is a {name}, not a regular file: inputs are read from regular files only"
        raise ParameterError(what, str(path), rule)
    return fd, st


def check_input(path: str | Path, what: str = "file") -> int:
    """The size (bytes) of the input `path`, for a library that opens it itself; ParameterError
    unless it is a regular file."""
    fd, st = _open(Path(path), what)
    os.close(fd)
    return st.st_size


def read_bytes(path: str | Path, what: str = "file", limit: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of the input `path`, at most `limit` (a file larger, or growing past it while read, is refused)."""
    from .limits import size_text

    path = Path(path)
    fd, st = _open(path, what)
    too_big = ParameterError(what, str(path), f"is larger than the {size_text(limit)} such a file may hold")
    try:
        if st.st_size > limit:
            raise too_big
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise too_big
    except OSError as e:
        raise ParameterError(what, str(path), f"cannot be read: {e.strerror or e}") from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def read_text(path: str | Path, what: str = "file", limit: int = MAX_TEXT_BYTES) -> str:
    """The input `path` as UTF-8 text (a leading byte-order mark, as some editors save one, is dropped)."""
    data = read_bytes(path, what, limit)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise ParameterError(what, str(path), f"is not UTF-8 text (byte {e.start} is {data[e.start]:#04x})") from None


def parse_toml(text: str, what: str, source: str) -> dict:
    """A TOML document, checked for its depth; a syntax error or a document nested too deep to
    parse is one ParameterError."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ParameterError(what, source, f"is not valid TOML: {e}") from None
    except RecursionError:  # tomllib parses nested inline tables and arrays recursively
        raise ParameterError(what, source, f"nests its tables or arrays too deeply (at most {MAX_DEPTH} levels)") from None
    check_depth(doc, what, source)
    return doc


def parse_json(text: str, what: str, source: str):
    import json

    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise ParameterError(what, source, f"is not valid JSON: {e}") from None
    except RecursionError:
        raise ParameterError(what, source, f"nests its objects or arrays too deeply (at most {MAX_DEPTH} levels)") from None
    check_depth(doc, what, source)
    return doc


def check_depth(doc: object, what: str, source: str, limit: int = MAX_DEPTH) -> None:
    """ParameterError if `doc` nests dicts or lists deeper than `limit` (walked with a stack, not recursion)."""
    stack = [(doc, 0)]
    while stack:
        item, depth = stack.pop()
        if depth > limit:
            raise ParameterError(what, source, f"nests its tables or arrays more than {limit} levels deep")
        if isinstance(item, dict):
            stack.extend((v, depth + 1) for v in item.values())
        elif isinstance(item, list):
            stack.extend((v, depth + 1) for v in item)
