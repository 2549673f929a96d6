"""Run many designs: each a set of changes to a base parameter set, simulated by the executor,
its steady metrics recorded as a row (a failed design is recorded with its error and does not
stop the study), rows written as they finish, a progress bar with the rate."""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ParameterError, SimulationError, StudyError
from ..files import OUTPUT, check_output_file, write_parquet
from ..reading import check_input
from ..params import ParameterSet, convert, load, resolve_name, specs
from ..simulation import simulate
from .executor import SerialExecutor, given_executor, make_executor
from .store import Store, design_key

# time-series columns kept per design for the overlay plots
CURVES = ("time", "piston_position", "piston_velocity", "spool_position", "spool_velocity", "front_pressure",
          "rear_pressure", "control_pressure", "hp_line_flow")


@dataclass(frozen=True)
class Task:
    key: str
    base: ParameterSet
    changes: dict[str, str]
    options: dict = field(default_factory=dict)
    keep_curves: bool = False
    # the study whose converged cycles the design may start from (`warm`); "" for none
    study: str = ""
    # the changes in SI (canonical names), for the order designs are run in
    si: dict = field(default_factory=dict)
    # (CycleState, the design id it is of): start there rather than at the nearest design
    start: tuple | None = None
    # run a second time from the first run's converged cycle: the metrics then no longer depend
    # on where the first run started (the calibration's finite differences need that)
    settle: bool = False
    # the row keeps the design's converged cycle as "_cycle" (a dict), for the caller
    keep_cycle: bool = False


def given_value(name: str, raw: str) -> float | str:
    """The value as a number in the unit its name implies (display unit for symbols, SI else);
    a choice parameter's option by name."""
    from ..assignments import in_bare_unit

    si = convert(name, raw)
    canonical = resolve_name(name)
    if specs()[canonical].options:
        return specs()[canonical].options[int(si)]
    return in_bare_unit(name, si)


# a design's warnings in one table cell (none of the simulator's warnings contains it)
WARNING_SEPARATOR = "; "


def split_warnings(cell: str) -> list[str]:
    """The warnings a table cell joins."""
    return [w for w in cell.split(WARNING_SEPARATOR) if w]


def evaluate(task: Task) -> dict[str, Any]:
    """One design's row (runs in a worker). Never raises for a bad design: it records it."""
    row: dict[str, Any] = {"design_id": task.key}
    try:
        row.update({n: given_value(n, v) for n, v in task.changes.items()})
        params = task.base.replace(task.changes) if task.changes else task.base
        opts = dict(task.options)
        warm_start = opts.pop("warm_start", False) and opts.get("stop_at_steady", False)
        if task.keep_curves:
            opts.setdefault("output_interval", 5e-5)
        else:
            opts["output_interval"] = None
        r, row["started_from"] = _run(params, opts, task, warm_start)
        m = r.metrics()
        row.update({k: v for k, v in m.items() if k not in ("warnings", "parameter_set")})
        row["warnings"] = WARNING_SEPARATOR.join(m["warnings"])
        row["status"], row["error"] = "ok", ""
        if task.keep_curves and r.series is not None:
            from ..plots import window

            t0, t1 = window(r)
            s = r.series
            row["_curves"] = s.loc[(s.time >= t0) & (s.time <= t1), list(CURVES)].assign(time=lambda d: d.time - t0)
        if task.keep_cycle and r.steady and r.cycle is not None:
            row["_cycle"] = r.cycle.as_dict()
    except (ParameterError, SimulationError) as e:
        row["status"], row["error"] = "failed", f"{type(e).__name__}: {e}"
    except Exception as e:  # noqa: BLE001 - a study must not stop for one design; the error is kept
        row["status"], row["error"] = "failed", f"internal error {type(e).__name__}: {e}"
    return row


def _run(params: ParameterSet, opts: dict, task: Task, warm_start: bool):
    """(the design's Result, where it started: the id of the design whose cycle it started from,
    or "rest"). With `warm_start`, from the task's start or else the nearest converged design
    this process ran in its study; a start the design refuses or fails from is retried from
    rest. A steady design's cycle is kept for the study's next designs."""
    from . import warm

    near = (task.start or (warm.nearest(task.study, params.vector()) if task.study else None)) if warm_start else None
    r, source = None, "rest"
    if near is not None:
        try:
            r, source = simulate(params, start=near[0], **opts), near[1]
        except (ParameterError, SimulationError):
            r = None
    if r is None:
        r = simulate(params, **opts)
    if warm_start and task.settle and r.steady and r.cycle is not None:
        try:
            r, source = simulate(params, start=r.cycle, **opts), task.key
        except SimulationError:
            pass  # the first run stands
    if warm_start and task.study and r.steady and r.cycle is not None:
        warm.remember(task.study, params.vector(), r.cycle, task.key)
    return r, source


# how a study runs its designs unless its options say otherwise: each stops at its steady state
# (`simulate(stop_at_steady=True)`: the mean of 8 blows settled to 0.2 %; metrics within 0.5 % of
# the full window's, benchmarks/steady.py), started from the converged cycle of the nearest design
# already run (`warm`; "warm_start": False starts each from rest)
STUDY_DEFAULTS = {"stop_at_steady": True, "warm_start": True}
# the options a study takes beside simulate's arguments
STUDY_OPTIONS = {"warm_start"}


_checked_options: set[str] = set()


def check_options(base: ParameterSet, options: dict) -> None:
    """A study's simulation options, checked before any design runs (a bad one would otherwise
    fail every design): each must be an argument of `simulate` with a valid value, tried on the
    base drill for a moment of simulated time; once per base and options (an optimiser asks
    for its tasks one design at a time)."""
    import inspect

    key = design_key(base.vector(), {}, options)
    if key in _checked_options:
        return

    allowed = set(inspect.signature(simulate).parameters) - {"params", "progress", "output_interval", "start"} | STUDY_OPTIONS
    for name in options:
        if name not in allowed:
            raise ParameterError(f"options[{name!r}]", options[name], f"is not a simulation option; the options are {', '.join(sorted(allowed))}")
    if not isinstance(options.get("warm_start", False), bool):
        raise ParameterError("options['warm_start']", options["warm_start"], "must be True or False")
    sim = {k: v for k, v in options.items() if k not in STUDY_OPTIONS}
    duration = sim.get("duration", 3.0)
    try:
        simulate(base, **{**sim, "duration": min(duration, 1e-4) if isinstance(duration, (int, float)) and duration > 0 else duration,
                          "output_interval": None, "gauge": False})
    except SimulationError:
        pass  # the options are valid; the designs' own runs say what the solver makes of them
    _checked_options.add(key)


def new_study() -> str:
    """A study's id: the designs of one study start from each other's cycles (`warm`)."""
    import uuid

    return uuid.uuid4().hex


def tasks_for(designs: list[dict[str, str]], base: ParameterSet, options: dict, keep_curves: bool = False,
              study: str = "") -> list[Task]:
    """The designs' tasks, of the study `study` (its designs may start from each other's cycles)."""
    options = {**STUDY_DEFAULTS, **options}
    check_options(base, options)
    # how a design is started is not part of its key: its metrics differ within the stop's tolerance
    keyed = {k: v for k, v in options.items() if k not in STUDY_OPTIONS}
    out = []
    for changes in designs:
        try:
            si = {resolve_name(n): convert(n, v) for n, v in changes.items()}
        except ParameterError:
            si = {n: v for n, v in changes.items()}  # recorded as failed by the worker
        out.append(Task(design_key(base.vector(), si, keyed), base, dict(changes), dict(options), keep_curves, study, si))
    return out


def in_path_order(tasks: list) -> list[int]:
    """The indices of `tasks` in an order that runs near designs one after another (`warm.path`)."""
    from . import warm

    names = sorted({n for t in tasks for n, v in t.si.items() if isinstance(v, float)})
    if len(tasks) < 3 or not names:
        return list(range(len(tasks)))
    return warm.path([[float(t.si.get(n, 0.0)) if isinstance(t.si.get(n), float) else 0.0 for n in names] for t in tasks])


def lost_row(task: Task, reason: str) -> dict[str, Any]:
    """The row of a design whose worker died running it: recorded as failed, the study goes on."""
    row: dict[str, Any] = {"design_id": task.key}
    try:
        row.update({n: given_value(n, v) for n, v in task.changes.items()})
    except ParameterError:
        pass
    row["status"], row["error"] = "failed", f"WorkerLost: {reason}"
    return row


CHECKPOINT_S = 2.0  # the shortest time between two rewrites of a study's table while it runs


def run_designs(tasks: list[Task], executor=None, store: Store | None = None, progress: bool = True,
                label: str = "designs", checkpoint=None) -> list[dict]:
    """Rows of `tasks` in their order; finished ones are taken from `store`, new ones written to it.
    `checkpoint(rows)`, if given, gets the finished rows (in task order) every CHECKPOINT_S seconds
    while the study runs and once at its end, also when it stops early."""
    import time

    done = store.done() if store else {}
    rows: dict[str, dict] = {t.key: done[t.key] for t in tasks if t.key in done}
    todo = [t for t in tasks if t.key not in rows]
    todo = [todo[i] for i in in_path_order(todo)]

    def finished() -> list[dict]:
        return [rows[t.key] for t in tasks if t.key in rows]

    if todo:
        ex = executor or SerialExecutor()
        bar = progress_bar(len(tasks), len(rows), progress, label)
        last = time.monotonic()
        try:
            for i, row in ex.as_completed(evaluate, todo, lost=lambda task, why: lost_row(task, why)):
                curves = row.pop("_curves", None)
                if store is not None:
                    if curves is not None:
                        write_parquet(curves, store.series_path(row["design_id"]), index=False)
                    store.put(row["design_id"], row)
                rows[row["design_id"]] = row
                if curves is not None:
                    row["_curves"] = curves
                bar.update(1)
                if checkpoint is not None and time.monotonic() - last >= CHECKPOINT_S:
                    checkpoint(finished())
                    last = time.monotonic()
        except StudyError as e:
            where = f"; the {len(rows)} finished designs are kept in {store.dir}, rerun to continue" if store else \
                f"; {len(rows)} designs had finished (give --out to keep them)"
            raise StudyError(f"{e}{where}") from None
        except ParameterError as e:
            if e.name != OUTPUT or store is None:
                raise
            # the study's files cannot be written (a full disk): what finished is kept
            raise ParameterError(store.option, e.value, f"{e.rule}; the {len(rows)} finished designs are kept in {store.dir} "
                                 "(those written), rerun to continue") from None
        finally:
            bar.close()
            if checkpoint is not None:
                failing = sys.exc_info()[0] is not None
                try:
                    checkpoint(finished())
                except ParameterError:
                    if not failing:  # else the error on its way says more than the table's write
                        raise
    elif checkpoint is not None:
        checkpoint(finished())
    return [rows[t.key] for t in tasks]


def progress_bar(total: int, initial: int, enabled: bool, label: str, unit: str = "design"):
    from tqdm import tqdm

    tqdm.monitor_interval = 0  # no monitor thread: this process may fork workers later

    return tqdm(total=total, initial=initial, disable=not enabled, unit=unit, desc=label, file=sys.stderr,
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

    def __repr__(self) -> str:
        from ..reprs import study_repr

        return study_repr(self)

    def _repr_html_(self) -> str:
        from ..reprs import study_html

        return study_html(self)


def sweep(designs: list[dict[str, str]], base: ParameterSet | str = "reference", options: dict | None = None,
          executor=None, out: str | Path | None = None, progress: bool = True, keep_curves: bool = False) -> Study:
    """Simulates every design, on `executor` (an executor, or its name: serial or pool; by default
    a pool for several designs). With `out` (a Parquet file), finished designs are kept in
    `<out>.d/` as they finish (rerunning the same study skips them) and the table at `out` is
    rewritten (atomically) as rows finish; `<out>.d/` is locked while the study runs."""
    import pandas as pd

    base = base if isinstance(base, ParameterSet) else load(base)
    options = dict(options or {})
    tasks = tasks_for(designs, base, options, keep_curves, new_study())
    executor, own = given_executor(executor)
    own = own or executor is None
    store = None
    try:
        store = _open_store(out, tasks) if out else None
        executor = executor or make_executor("pool" if len(designs) > 1 else "serial")
        checkpoint = (lambda rows: _write_table(rows, Path(out))) if out else None
        rows = run_designs(tasks, executor, store, progress, checkpoint=checkpoint)
    finally:
        if own and executor is not None:
            executor.close()
        if store is not None:
            store.unlock()
    curves = {r["design_id"]: r.pop("_curves", None) for r in rows}
    if store is not None:
        for key, c in curves.items():
            if c is None and store.series_path(key).exists():
                check_input(store.series_path(key), "--out")  # our own file, but never read a FIFO planted there
                curves[key] = pd.read_parquet(store.series_path(key))
    names = list(designs[0]) if designs else []
    return Study(names, pd.DataFrame(rows), curves)


def _open_store(out: str | Path, tasks: list[Task]) -> Store:
    """The study's store beside its table, locked for this run; an unwritable place, or a table
    of another study (no design in common: other values or options), is bad input."""
    out = Path(out)
    if out.is_dir():
        raise ParameterError("--out", str(out), "is a folder: give the Parquet file to write, e.g. study.parquet")
    if out.is_symlink():
        raise ParameterError("--out", str(out), "is a symbolic link; give a file name rockdrill may replace")
    check_output_file(out, "--out")
    parent = out.parent
    if not parent.is_dir():
        raise ParameterError("--out", str(out), f"cannot be written: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise ParameterError("--out", str(out), f"cannot be written: no permission in {parent}")
    if out.exists():
        import pandas as pd

        try:
            before = set(pd.read_parquet(out, columns=["design_id"]).design_id)
        except Exception:  # noqa: BLE001 - not a study table (or none of ours): pyarrow raises several kinds
            before = None
        if before is None or (before and not before & {t.key for t in tasks}):
            what = "is not a study table" if before is None else f"holds another study ({len(before)} designs, none of this one's)"
            raise ParameterError("--out", str(out), f"{what}; choose another --out, or delete it to replace it")
    return Store(f"{out}.d").lock()


def _write_table(rows: list[dict], out: Path) -> None:
    import pandas as pd

    table = pd.DataFrame([{k: v for k, v in r.items() if k != "_curves"} for r in rows]) if rows else \
        pd.DataFrame({"design_id": pd.Series([], dtype=str)})
    write_parquet(table, out, index=False)
