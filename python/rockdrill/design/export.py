"""Writing a parameter set as a TOML file the simulator reads back (values in SI, provenance
kept; changed values marked as such)."""

from __future__ import annotations

import json
from pathlib import Path

from ..params import ParameterSet, option_name, specs


def toml_text(p: ParameterSet, title: str = "") -> str:
    lines = [f"name = {json.dumps(p.name)}", f"title = {json.dumps(title or p.title)}", ""]
    for name in specs():
        e = p.entries[name]
        provenance = e.provenance if e.provenance != "user" else "derived"
        option = option_name(name, e.value)
        value = json.dumps(option) if option is not None else repr(e.value)
        lines += [f"[parameters.{name}]", f"value = {value}", f"provenance = {json.dumps(provenance)}",
                  f"note = {json.dumps(e.note)}", ""]
    return "\n".join(lines)


def write_toml(p: ParameterSet, path: str | Path, title: str = "") -> Path:
    """Whole or not at all, never through a link planted at `path` (`files.atomic_write`)."""
    from ..files import atomic_write

    return atomic_write(path, toml_text(p, title))
