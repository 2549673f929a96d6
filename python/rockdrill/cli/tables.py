"""A table printed as JSON records (`--json` of params, sweep, sensitivity, rig compare)."""

import json
import math


def records_json(table) -> str:
    """The rows as JSON objects. Floats are printed exactly (pandas' `to_json` keeps 10 digits,
    so a value read back would differ from the table's), a missing or infinite value is null,
    and a study row's `warnings` is the list it was joined from."""
    from ..studies.sweep import split_warnings  # the CLI's start-up does not load the studies

    rows = table.to_dict(orient="records")
    for row in rows:
        for key, value in row.items():
            if isinstance(value, float) and not math.isfinite(value):
                row[key] = None
        if isinstance(row.get("warnings"), str):
            row["warnings"] = split_warnings(row["warnings"])
    return json.dumps(rows, default=str)
