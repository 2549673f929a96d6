"""A study's results on disk: one JSON file per finished design, each written atomically
(`files.atomic_write`), so an interrupted study loses no finished design and a rerun skips them.
A design's key hashes the base parameter values, its changes and the options. The process that
runs a study locks its store (`lock()`), so that two studies cannot write into one."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..errors import ParameterError
from ..files import OutputLock, atomic_write, own_dir
from ..reading import read_text

ROW_LIMIT = 1_000_000  # a design's row is about 2 kB


def design_key(base_vector: list[float], changes_si: dict[str, float], options: dict) -> str:
    blob = json.dumps({"base": base_vector, "changes": sorted(changes_si.items()), "options": sorted(options.items())},
                      sort_keys=True, default=repr)
    return hashlib.sha1(blob.encode()).hexdigest()[:16]


class Store:
    """`<dir>/rows/<key>.json` per design, `<dir>/series/<key>.parquet` when curves are kept."""

    def __init__(self, directory: str | Path, option: str = "--out"):
        self.dir = Path(directory)
        self.option = option
        own_dir(self.dir, option)
        own_dir(self.dir / "rows", option)
        self._lock: OutputLock | None = None

    def lock(self) -> "Store":
        """Takes the store for this process; ParameterError if another run holds it."""
        if self._lock is None:
            self._lock = OutputLock(self.dir, self.option)
        return self

    def unlock(self) -> None:
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def done(self) -> dict[str, dict]:
        rows = {}
        for f in (self.dir / "rows").glob("*.json"):
            row = self.get(f.stem)
            if row is not None:
                rows[f.stem] = row
        return rows

    def get(self, key: str) -> dict | None:
        """The row of `key`, if its file is one of ours: a torn file cannot exist (atomic writes),
        but never trust the disk blindly (a FIFO or a device planted there is not read)."""
        try:
            row = json.loads(read_text(self.dir / "rows" / f"{key}.json", "row", limit=ROW_LIMIT))
        except (ParameterError, ValueError, RecursionError):
            return None
        return row if isinstance(row, dict) else None

    def put(self, key: str, row: dict) -> None:
        atomic_write(self.dir / "rows" / f"{key}.json", json.dumps(row, default=_plain))

    def series_path(self, key: str) -> Path:
        own_dir(self.dir / "series", self.option)
        return self.dir / "series" / f"{key}.parquet"


def _plain(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return str(x)
