"""The drill as the calibration's model: each trial point of the free settings runs every
operating point of the targets through the study executor (serial, pool or Dask), each run
stopping at the steady state, and each finished run is kept in a store so that an interrupted fit
rerun with the same command replays what was done."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ParameterError
from ..params import ParameterSet, _shown, convert, resolve_name, specs
from ..result import CycleState
from ..studies.executor import SerialExecutor
from ..studies.store import Store
from ..studies.sweep import evaluate, in_path_order, lost_row, new_study, tasks_for
from .fit import Parameter
from .targets import Targets

# each model run ends once its blows have settled (the sweeps' --stop-at-steady): a fit takes minutes
DEFAULT_OPTIONS = {"duration": 3.0, "stop_at_steady": True}
# a trial point within this of a batch's first one (relative, in every free setting) is its
# finite-difference neighbour (fit.DIFF_STEP): it starts from the first one's cycle
NEIGHBOUR = 0.05


def _unique(tasks: list) -> list:
    return list({t.key: t for t in tasks}.values())


def parse_free(spec: str, base: ParameterSet, targets: Targets | None = None) -> Parameter:
    """`NAME=LO:HI` (bounds in the name's unit: the display unit for a paper symbol, SI for a
    canonical name; either may carry a unit, e.g. relief_pressure_Pa=16 MPa:26 MPa). The base value
    is the start and must lie within the bounds; a setting a target point changes cannot be free."""
    if not isinstance(spec, str) or "=" not in spec:
        raise ParameterError("--free", spec, "must be NAME=LO:HI, e.g. relief_pressure_Pa=16 MPa:26 MPa")
    name, rng = (s.strip() for s in spec.split("=", 1))
    canonical = resolve_name(name, "--free")
    if specs()[canonical].options:
        raise ParameterError("--free", spec, f"{canonical} is a choice parameter; only numbers can be fitted")
    lo_s, sep, hi_s = rng.partition(":")
    if not sep or not lo_s.strip() or not hi_s.strip():
        raise ParameterError("--free", spec, "bounds are NAME=LO:HI (in the name's unit)")
    lo, hi = convert(name, lo_s.strip(), "--free"), convert(name, hi_s.strip(), "--free")
    if not lo < hi:
        raise ParameterError("--free", spec, "needs LO < HI")
    start = base[canonical]
    if not lo <= start <= hi:
        raise ParameterError("--free", spec, f"the bounds exclude the base value {_shown(base.entries[canonical].value, specs()[canonical])} (the fit starts there)")
    if targets is not None:
        for p in targets.points:
            if canonical in {resolve_name(k) for k in p.changes}:
                raise ParameterError("--free", spec, f"point {p.name!r} sets {canonical}; a setting cannot be both set and fitted")
    return Parameter(canonical, lo, hi, start)


def parse_free_list(items: list, base: ParameterSet, targets: Targets | None = None) -> list[Parameter]:
    """Each item NAME=LO:HI text (checked by `parse_free`) or a Parameter already parsed."""
    out: list[Parameter] = []
    for item in items:
        p = item if isinstance(item, Parameter) else parse_free(item, base, targets)
        if p.name in {q.name for q in out}:
            raise ParameterError("--free", item, f"{p.name} is given twice")
        out.append(p)
    return out


@dataclass
class DrillModel:
    """`model(X)`: the targets' metrics for each row of free settings X (SI), NaN where a run
    failed or lacks the metric. `rows` keeps every run's row (metrics, status, error) by key."""

    base: ParameterSet
    targets: Targets
    free: list[Parameter]
    executor: object = None
    store: Store | None = None
    options: dict | None = None
    progress: object = None  # a tqdm bar (or anything with update(n))
    study: str = ""  # its runs start from each other's converged cycles (`studies.warm`); "" for a new one

    def __post_init__(self):
        self.options = dict(DEFAULT_OPTIONS if self.options is None else self.options)
        self.study = self.study or new_study()
        self.rows: dict[str, dict] = {}
        self.runs = 0  # model runs made (not replayed from the store)

    def tasks(self, x) -> list:
        fixed = {p.name: repr(float(v)) for p, v in zip(self.free, x)}
        return tasks_for([{**point.changes, **fixed} for point in self.targets.points], self.base, self.options, study=self.study)

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, float))
        per = len(self.targets.points)
        tasks = [t for x in X for t in self.tasks(x)]
        todo = []
        for t in tasks:
            if t.key in self.rows:
                continue
            kept = self.store.get(t.key) if self.store is not None else None
            if kept is not None:
                self.rows[t.key] = kept
                self._tick()
            else:
                todo.append(t)
        # a batch's first point runs first, settled (again from its own converged cycle); its
        # finite-difference neighbours then start from that cycle, so that their differences are
        # the model's, not those of where each run started
        lead = {t.key for t in tasks[:per]}
        first = [replace(t, settle=True, keep_cycle=True) for t in _unique(todo) if t.key in lead]
        self._run(first)
        rest, waiting = [], {t.key for t in todo}
        for i, t in enumerate(tasks[per:], per):
            if t.key in lead or t.key not in waiting:
                continue
            leader = self.rows.get(tasks[i % per].key, {})
            near = "_cycle" in leader and np.all(np.abs(X[i // per] - X[0]) <= NEIGHBOUR * np.abs(X[0]))
            rest.append(replace(t, start=(CycleState.from_dict(leader["_cycle"]), leader["design_id"]), keep_cycle=True) if near else
                        replace(t, keep_cycle=True))
        rest = _unique(rest)
        self._run([rest[i] for i in in_path_order(rest)])
        out = np.full((len(X), len(self.targets.all())), np.nan)
        for i in range(len(X)):
            out[i] = self.values([self.rows[t.key] for t in tasks[i * per:(i + 1) * per]])
        return out

    def _run(self, tasks: list) -> None:
        ex = self.executor or SerialExecutor()
        for _, row in ex.as_completed(evaluate, tasks, lost=lambda task, why: lost_row(task, why)):
            if self.store is not None:
                self.store.put(row["design_id"], row)
            self.rows[row["design_id"]] = row
            self.runs += 1
            self._tick()

    def values(self, rows: list[dict]) -> np.ndarray:
        """The targets' model values from one trial point's rows (one per operating point)."""
        out = []
        for point, row in zip(self.targets.points, rows):
            ok = row.get("status") == "ok"
            for t in point.targets:
                v = row.get(t.metric) if ok else None
                out.append(float(v) if isinstance(v, (int, float)) and math.isfinite(v) else np.nan)
        return np.array(out)

    def rows_at(self, x) -> list[dict]:
        """The rows of the operating points at free settings x (runs them if needed)."""
        self(np.asarray(x, float)[None])
        return [self.rows[t.key] for t in self.tasks(x)]

    def _tick(self):
        if self.progress is not None:
            self.progress.update(1)
