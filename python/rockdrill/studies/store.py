"""A study's results on disk: one JSON file per finished design, each written atomically
(temporary file, then rename), so an interrupted study loses no finished design and a rerun
skips them. A design's key hashes the base parameter values, its changes and the options."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path


def design_key(base_vector: list[float], changes_si: dict[str, float], options: dict) -> str:
    blob = json.dumps({"base": base_vector, "changes": sorted(changes_si.items()), "options": sorted(options.items())},
                      sort_keys=True, default=repr)
    return hashlib.sha1(blob.encode()).hexdigest()[:16]


def atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class Store:
    """`<dir>/rows/<key>.json` per design, `<dir>/series/<key>.parquet` when curves are kept."""

    def __init__(self, directory: str | Path):
        self.dir = Path(directory)
        (self.dir / "rows").mkdir(parents=True, exist_ok=True)

    def done(self) -> dict[str, dict]:
        rows = {}
        for f in (self.dir / "rows").glob("*.json"):
            try:
                rows[f.stem] = json.loads(f.read_text())
            except (OSError, json.JSONDecodeError):
                continue  # a torn file cannot exist (atomic writes), but never trust the disk blindly
        return rows

    def get(self, key: str) -> dict | None:
        try:
            return json.loads((self.dir / "rows" / f"{key}.json").read_text())
        except (OSError, json.JSONDecodeError):
            return None

    def put(self, key: str, row: dict) -> None:
        atomic_write_bytes(self.dir / "rows" / f"{key}.json", json.dumps(row, default=_plain).encode())

    def series_path(self, key: str) -> Path:
        (self.dir / "series").mkdir(exist_ok=True)
        return self.dir / "series" / f"{key}.parquet"


def _plain(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return str(x)
