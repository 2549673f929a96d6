"""Run many designs: each a set of changes to a base parameter set, simulated by the executor,
its steady metrics recorded as a row (a failed design is recorded with its error and does not
stop the study), rows written as they finish, a progress bar with the rate."""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ParameterError, SimulationError
from ..params import ParameterSet, convert, load, resolve_name, specs
from ..simulation import simulate
from ..units import from_si
from .executor import SerialExecutor, make_executor
from .store import Store, atomic_write_bytes, design_key

# time-series columns kept per design for the overlay plots
CURVES = ("time", "piston_position", "piston_velocity", "spool_position", "spool_velocity", "front_pressure",
          "rear_pressure", "return_signal_pressure", "hp_line_flow")


@dataclass(frozen=True)
class Task:
    key: str
    base: ParameterSet
    changes: dict[str, str]
    options: dict = field(default_factory=dict)
    keep_curves: bool = False


def given_value(name: str, raw: str) -> float | str:
    """The value as a number in the unit its name implies (display unit for symbols, SI else);
    a choice parameter's option by name."""
    si = convert(name, raw)
    canonical = resolve_name(name)
    if specs()[canonical].options:
        return specs()[canonical].options[int(si)]
    if name == canonical:
        return si
    s = specs()[canonical]
    return from_si(si, s.unit, s.display_unit)


def evaluate(task: Task) -> dict[str, Any]:
    """One design's row (runs in a worker). Never raises for a bad design: it records it."""
    row: dict[str, Any] = {"design_id": task.key}
    try:
        row.update({n: given_value(n, v) for n, v in task.changes.items()})
        params = task.base.replace(task.changes) if task.changes else task.base
        opts = dict(task.options)
        if task.keep_curves:
            opts.setdefault("output_interval", 5e-5)
        else:
            opts["output_interval"] = None
        r = simulate(params, **opts)
        m = r.metrics()
        row.update({k: v for k, v in m.items() if k not in ("warnings", "parameter_set")})
        row["warnings"] = "; ".join(m["warnings"])
        row["status"], row["error"] = "ok", ""
        if task.keep_curves and r.series is not None:
            from ..plots import window

            t0, t1 = window(r)
            s = r.series
            row["_curves"] = s.loc[(s.time >= t0) & (s.time <= t1), list(CURVES)].assign(time=lambda d: d.time - t0)
    except (ParameterError, SimulationError) as e:
        row["status"], row["error"] = "failed", f"{type(e).__name__}: {e}"
    except Exception as e:  # noqa: BLE001 - a study must not stop for one design; the error is kept
        row["status"], row["error"] = "failed", f"internal error {type(e).__name__}: {e}"
    return row


def tasks_for(designs: list[dict[str, str]], base: ParameterSet, options: dict, keep_curves: bool = False) -> list[Task]:
    out = []
    for changes in designs:
        try:
            si = {resolve_name(n): convert(n, v) for n, v in changes.items()}
        except ParameterError:
            si = {n: v for n, v in changes.items()}  # recorded as failed by the worker
        out.append(Task(design_key(base.vector(), si, options), base, dict(changes), dict(options), keep_curves))
    return out


def run_designs(tasks: list[Task], executor=None, store: Store | None = None, progress: bool = True,
                label: str = "designs") -> list[dict]:
    """Rows of `tasks` in their order; finished ones are taken from `store`, new ones written to it."""
    done = store.done() if store else {}
    rows: dict[str, dict] = {t.key: done[t.key] for t in tasks if t.key in done}
    todo = [t for t in tasks if t.key not in rows]
    if todo:
        ex = executor or SerialExecutor()
        bar = _bar(len(tasks), len(rows), progress, label)
        try:
            for i, row in ex.as_completed(evaluate, todo):
                curves = row.pop("_curves", None)
                if store is not None:
                    if curves is not None:
                        atomic_write_bytes(store.series_path(row["design_id"]), curves.to_parquet(index=False))
                    store.put(row["design_id"], row)
                rows[row["design_id"]] = row
                if curves is not None:
                    row["_curves"] = curves
                bar.update(1)
        finally:
            bar.close()
    return [rows[t.key] for t in tasks]


def _bar(total: int, initial: int, enabled: bool, label: str):
    from tqdm import tqdm

    tqdm.monitor_interval = 0  # no monitor thread: this process may fork workers later

    return tqdm(total=total, initial=initial, disable=not enabled, unit="design", desc=label, file=sys.stderr,
                dynamic_ncols=True, smoothing=0.1)


@dataclass
class Study:
    """A finished sweep: one row per design (`table`) and, if kept, each design's curves over
    its last blow cycles (`curves`, by design id)."""

    names: list[str]
    table: Any
    curves: dict[str, Any]

    def label(self, row) -> str:
        return ", ".join(f"{n}={row[n]:g}" for n in self.names if isinstance(row.get(n), float))


def sweep(designs: list[dict[str, str]], base: ParameterSet | str = "reference", options: dict | None = None,
          executor=None, out: str | Path | None = None, progress: bool = True, keep_curves: bool = False) -> Study:
    """Simulates every design (Parquet to `out`). With `out`, finished designs are kept in
    `<out>.d/` as they finish: rerunning the same study skips them."""
    import io

    import pandas as pd

    base = base if isinstance(base, ParameterSet) else load(base)
    options = dict(options or {})
    store = Store(f"{out}.d") if out else None
    own = executor is None
    executor = executor or make_executor("pool" if len(designs) > 1 else "serial")
    try:
        rows = run_designs(tasks_for(designs, base, options, keep_curves), executor, store, progress)
    finally:
        if own:
            executor.close()
    curves = {r["design_id"]: r.pop("_curves", None) for r in rows}
    if store is not None:
        for key, c in curves.items():
            if c is None and store.series_path(key).exists():
                curves[key] = pd.read_parquet(store.series_path(key))
    table = pd.DataFrame(rows)
    if out:
        buf = io.BytesIO()
        table.to_parquet(buf, index=False)
        atomic_write_bytes(Path(out), buf.getvalue())
    names = list(designs[0]) if designs else []
    return Study(names, table, curves)
