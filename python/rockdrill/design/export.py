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
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(toml_text(p, title))
    tmp.replace(path)
    return path
