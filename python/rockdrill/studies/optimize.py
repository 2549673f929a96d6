"""Design optimisation: maximise (or minimise) a steady metric over chosen design variables with
bounds and constraints, by scipy's differential evolution run through the study executor; and
a multi-objective mode (pymoo NSGA-II) that returns a Pareto front.

Constraints are handled by penalty: an infeasible or failed design is always worse than every
feasible one (objective = a large constant plus its total relative violation), so one simulation
per candidate gives both the objective and the constraints. Every evaluated design is kept in
the study store, so a rerun replays finished evaluations from disk."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import assignments as assign
from ..errors import ParameterError
from ..limits import check_designs
from ..params import ParameterSet
from ..result import check_metric
from .executor import given_executor
from .steadiness import count_not_steady
from .store import Store
from .sweep import evaluate, lost_row, new_study, progress_bar, tasks_for

INFEASIBLE = 1e6


@dataclass(frozen=True)
class Variable:
    """A design variable: a parameter name (or paper symbol) and bounds in its default unit."""

    name: str
    lo: float
    hi: float

    @classmethod
    def parse(cls, spec: str) -> "Variable":
        name, rng = assign.split(spec, "--var", "NAME=LO:HI", "S_R=26:31")
        return cls.of(name, rng)

    @classmethod
    def of(cls, name: str, bounds: object) -> "Variable":
        """NAME with bounds `LO:HI` (or a (LO, HI) pair, pint quantities too) by the unit rule of
        `rockdrill.assignments`; kept as bare numbers in NAME's unit."""
        lo, hi = assign.bounds(name, bounds, "--var")
        return cls(name, assign.in_bare_unit(name, lo), assign.in_bare_unit(name, hi))


def parse_variables(items) -> list[Variable]:
    """`NAME=LO:HI` each (or {NAME: (LO, HI)}); a parameter given twice (by name or by symbol) is refused."""
    pairs = list(items.items()) if isinstance(items, dict) else [assign.split(i, "--var", "NAME=LO:HI", "S_R=26:31") for i in items]
    seen: dict[str, str] = {}
    out: list[Variable] = []
    for name, bounds in pairs:
        assign.once(name, bounds, seen, "--var")
        out.append(Variable.of(name, bounds))
    return out


@dataclass(frozen=True)
class Constraint:
    """`lo <= metric <= hi` on a metric of `simulate --json` (either bound may be None)."""

    metric: str
    lo: float | None = None
    hi: float | None = None

    @classmethod
    def parse(cls, spec: str) -> "Constraint":
        for op in ("<=", ">="):
            if op in spec:
                metric, value = (s.strip() for s in spec.split(op, 1))
                try:
                    v = float(value)
                except ValueError:
                    raise ParameterError("--constraint", spec, "the bound must be a number") from None
                if not math.isfinite(v):
                    raise ParameterError("--constraint", spec, "the bound must be a finite number")
                check_metric(metric, "--constraint")
                return cls(metric, None, v) if op == "<=" else cls(metric, v, None)
        if "=" in spec and ":" in spec:
            metric, rng = spec.split("=", 1)
            try:
                lo, hi = (float(v) for v in rng.split(":"))
            except ValueError:
                raise ParameterError("--constraint", spec, "a range is METRIC=LO:HI") from None
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise ParameterError("--constraint", spec, "a range is METRIC=LO:HI with finite LO <= HI")
            check_metric(metric.strip(), "--constraint")
            return cls(metric.strip(), lo, hi)
        raise ParameterError("--constraint", spec, "must be METRIC<=X, METRIC>=X or METRIC=LO:HI (e.g. stroke_mm<=57)")

    def text(self) -> str:
        """The constraint as given on the command line."""
        if self.lo is not None and self.hi is not None:
            return f"{self.metric}={self.lo:g}:{self.hi:g}"
        return f"{self.metric}<={self.hi:g}" if self.hi is not None else f"{self.metric}>={self.lo:g}"

    def check(self, m: dict) -> dict:
        """The design's value against this constraint: {constraint, metric, value, met, by} (`by`: how far
        past the violated bound, in the metric's unit; None if the design has no value)."""
        v = m.get(self.metric)
        if v is None or not math.isfinite(v):
            return {"constraint": self.text(), "metric": self.metric, "value": None, "met": False, "by": None}
        by = max(v - self.hi if self.hi is not None else 0.0, self.lo - v if self.lo is not None else 0.0)
        return {"constraint": self.text(), "metric": self.metric, "value": float(v), "met": by <= 0, "by": float(max(by, 0.0))}

    def violation(self, m: dict) -> float:
        v = m.get(self.metric)
        if v is None or not math.isfinite(v):
            return 1.0
        out = 0.0
        if self.hi is not None and v > self.hi:
            out += (v - self.hi) / max(abs(self.hi), 1e-12)
        if self.lo is not None and v < self.lo:
            out += (self.lo - v) / max(abs(self.lo), 1e-12)
        return out


def check_counts(**counts: object) -> None:
    """Each count (a population, a number of generations or samples) a whole number >= 1."""
    for name, n in counts.items():
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ParameterError(f"--{name}", n, "must be a whole number of at least 1")


SEED_MAX = 2**32 - 1  # numpy's seeds (scipy, SALib and pymoo take theirs from it)


def check_seed(seed: object) -> None:
    """A random seed as numpy takes it: a whole number from 0 to 2**32 - 1."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed <= SEED_MAX:
        raise ParameterError("--seed", seed, f"must be a whole number from 0 to {SEED_MAX}")


def _in_path_order(items: list, run, vectors=None) -> list:
    """`run(items)` with the items handed to it in an order that visits near designs one after
    another (`warm.path`, over `vectors`: the items themselves by default), results in the
    items' order."""
    from . import warm

    if vectors is not None:
        names = sorted({n for v in vectors for n in v})
        vectors = [[float(v.get(n, 0.0)) for n in names] for v in vectors]
    order = warm.path(vectors if vectors is not None else [list(map(float, x)) for x in items])
    got = run([items[i] for i in order])
    out: list = [None] * len(items)
    for i, r in zip(order, got):
        out[i] = r
    return out


def _changes(variables: list[Variable], x) -> dict[str, str]:
    return {v.name: repr(float(xi)) for v, xi in zip(variables, x)}


@dataclass
class DesignObjective:
    """Picklable objective for the executor's workers: one simulation per candidate."""

    base: ParameterSet
    variables: list[Variable]
    metric: str
    maximize: bool
    constraints: list[Constraint] = field(default_factory=list)
    options: dict = field(default_factory=dict)
    store_dir: str | None = None
    study: str = ""  # its designs start from each other's converged cycles (`warm`)

    def row(self, x) -> dict[str, Any]:
        task = tasks_for([_changes(self.variables, x)], self.base, self.options, study=self.study)[0]
        store = Store(self.store_dir) if self.store_dir else None
        if store is not None:
            kept = store.get(task.key)
            if kept is not None:
                return kept
        r = evaluate(task)
        if store is not None:
            store.put(task.key, r)
        return r

    def score(self, row: dict) -> float:
        if row.get("status") != "ok" or row.get(self.metric) is None:
            return INFEASIBLE * 2
        violation = sum(c.violation(row) for c in self.constraints)
        if violation > 0:
            return INFEASIBLE + violation
        value = float(row[self.metric])
        return -value if self.maximize else value

    def __call__(self, x) -> float:
        return self.score(self.row(x))


@dataclass
class OptimizeResult:
    best: dict[str, float]
    best_row: dict[str, Any]
    history: Any  # DataFrame: every evaluation's row, in the order run (a replayed design's too)
    success: bool  # the best design ran and meets every constraint
    converged: bool  # differential evolution met its tolerance within maxiter
    message: str
    evaluated: int = 0  # evaluations this run (replayed from the store or simulated)
    failed: int = 0  # of which the design failed (no metrics)
    not_steady: int = 0  # of which the design ran without reaching a steady state
    checks: list[dict] = field(default_factory=list)  # the best design against each constraint (Constraint.check)


def optimize(base: ParameterSet, variables: list[Variable], metric: str = "impact_power_kW", maximize: bool = True,
             constraints: list[Constraint] | None = None, executor=None, options: dict | None = None,
             popsize: int = 8, maxiter: int = 20, seed: int = 0, tol: float = 1e-3, store_dir: str | None = None,
             objective=None, progress: bool = False) -> OptimizeResult:
    """Differential evolution (scipy) over `variables`; the executor (or its name: serial, pool;
    None: in this process) evaluates each generation.
    With `store_dir`, every evaluated design is kept there (locked while this runs) and a rerun
    replays them; `progress` shows a bar of the evaluations on stderr."""
    import pandas as pd
    from scipy.optimize import differential_evolution

    if not variables:
        raise ParameterError("--var", None, "give at least one design variable NAME=LO:HI")
    check_counts(popsize=popsize, maxiter=maxiter)
    check_seed(seed)
    # scipy's population: popsize per variable, at least 5; the first generation, then up to maxiter more
    evaluations = max(5, popsize * len(variables)) * (maxiter + 1)
    check_designs("--popsize/--maxiter", f"{popsize}/{maxiter}", evaluations)
    if objective is None:
        check_metric(metric, "--metric")
    obj = objective or DesignObjective(base, variables, metric, maximize, list(constraints or []), dict(options or {}), store_dir,
                                       new_study())
    rows: list[dict] = []  # every evaluation's row, in the order run
    by_point: dict[tuple, dict] = {}
    executor, own = given_executor(executor)
    store = None
    bar = progress_bar(evaluations, 0, progress, "evaluations")

    def workers(fn, xs):
        xs = list(xs)
        if isinstance(obj, DesignObjective):  # the rows come back, so the study can say what failed
            lost = lambda x, why: {"status": "failed", "error": f"WorkerLost: {why}"}  # noqa: E731
            got = _in_path_order(xs, lambda ys: executor.map(obj.row, ys, lost=lost) if executor is not None else [obj.row(y) for y in ys])
            rows.extend(got)
            by_point.update((tuple(map(float, x)), r) for x, r in zip(xs, got))
            out = [obj.score(r) for r in got]
        else:
            out = executor.map(fn, xs, lost=lambda x, why: INFEASIBLE * 2) if executor is not None else [fn(x) for x in xs]
        bar.update(len(xs))
        return out

    try:
        store = Store(store_dir).lock() if store_dir else None
        res = differential_evolution(obj, [(v.lo, v.hi) for v in variables], popsize=popsize, maxiter=maxiter, seed=seed,
                                     tol=tol, polish=False, updating="deferred", workers=workers, init="latinhypercube")
    finally:
        bar.close()
        if store is not None:
            store.unlock()
        if own:
            executor.close()
    best = {v.name: float(x) for v, x in zip(variables, res.x)}
    if isinstance(obj, DesignObjective):
        best_row = by_point.get(tuple(map(float, res.x))) or obj.row(res.x)
        checks = [c.check(best_row) for c in obj.constraints] if best_row.get("status") == "ok" else []
    else:
        best_row, checks = {"objective": float(res.fun)}, []
    feasible = bool(res.fun < INFEASIBLE)
    failed = sum(1 for r in rows if r.get("status") != "ok")
    if feasible:
        message = res.message
    elif rows and failed == len(rows):
        message = f"every one of the {len(rows)} evaluated designs failed"
    elif checks:
        message = "no evaluated design meets the constraints; the least-violating one: " + ", ".join(
            f"{c['metric']} = {c['value']:.4g} against {c['constraint']} (off by {c['by']:.4g})"
            if c["value"] is not None else f"no value against {c['constraint']}" for c in checks if not c["met"])
    else:
        message = "no feasible design found"
    return OptimizeResult(best, best_row, pd.DataFrame(rows), feasible, bool(res.success), message, len(rows), failed,
                          count_not_steady(rows), checks)


@dataclass
class ParetoResult:
    front: Any  # DataFrame: variables and objectives of the non-dominated designs
    evaluated: Any  # DataFrame of every evaluated design


def pareto(base: ParameterSet, variables: list[Variable], objectives: list[tuple[str, bool]],
           constraints: list[Constraint] | None = None, executor=None, options: dict | None = None,
           pop_size: int = 16, generations: int = 10, seed: int = 0, progress: bool = False) -> ParetoResult:
    """NSGA-II (pymoo) over `variables` for `objectives` = [(metric, maximize), ...]."""
    import pandas as pd
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    constraints = list(constraints or [])
    options = dict(options or {})
    for m, _ in objectives:
        check_metric(m, "--metric/--pareto")
    check_counts(popsize=pop_size, maxiter=generations)
    check_seed(seed)
    check_designs("--popsize/--maxiter", f"{pop_size}/{generations}", pop_size * generations)
    seen: list[dict] = []
    executor, own = given_executor(executor)
    bar = progress_bar(pop_size * generations, 0, progress, "evaluations")
    study = new_study()

    class DrillProblem(Problem):
        def __init__(self):
            super().__init__(n_var=len(variables), n_obj=len(objectives), n_ieq_constr=max(1, len(constraints)),
                             xl=np.array([v.lo for v in variables]), xu=np.array([v.hi for v in variables]))

        def _evaluate(self, X, out, *args, **kwargs):
            tasks = tasks_for([_changes(variables, x) for x in X], base, options, study=study)
            rows = _in_path_order(tasks, lambda ts: executor.map(evaluate, ts, lost=lost_row) if executor is not None else [evaluate(t) for t in ts],
                                  [t.si for t in tasks])
            bar.update(len(rows))
            F, G = [], []
            for r in rows:
                ok = r.get("status") == "ok"
                F.append([(-float(r[m]) if mx else float(r[m])) if ok and r.get(m) is not None else INFEASIBLE
                          for m, mx in objectives])
                G.append([c.violation(r) if ok else 1.0 for c in constraints] or [0.0 if ok else 1.0])
                seen.append(r)
            out["F"] = np.array(F, dtype=float)
            out["G"] = np.array(G, dtype=float)

    try:
        res = minimize(DrillProblem(), NSGA2(pop_size=pop_size), ("n_gen", generations), seed=seed, verbose=False)
    finally:
        bar.close()
        if own:
            executor.close()
    cols = [v.name for v in variables]
    if res.X is None:
        front = pd.DataFrame(columns=cols + [m for m, _ in objectives])
    else:
        X = np.atleast_2d(res.X)
        F = np.atleast_2d(res.F)
        front = pd.DataFrame(X, columns=cols)
        for j, (m, mx) in enumerate(objectives):
            front[m] = -F[:, j] if mx else F[:, j]
        front = front.sort_values(objectives[0][0]).reset_index(drop=True)
    return ParetoResult(front, pd.DataFrame(seen))
