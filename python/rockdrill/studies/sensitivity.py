"""Sensitivity: Morris screening (elementary effects) and Sobol indices (Saltelli sampling),
both from SALib, with confidence intervals; the model runs through the study executor."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..errors import ParameterError, StudyError
from ..params import ParameterSet
from ..limits import check_designs
from ..result import check_metric
from .executor import SerialExecutor, given_executor
from .optimize import Variable, check_seed
from .steadiness import count_not_steady
from .store import Store
from .sweep import evaluate, progress_bar, tasks_for


def _problem(variables: list[Variable]) -> dict:
    if not variables:
        raise ParameterError("--var", None, "give at least one parameter NAME=LO:HI")
    return {"num_vars": len(variables), "names": [v.name for v in variables], "bounds": [[v.lo, v.hi] for v in variables]}


@dataclass
class DrillModel:
    """Picklable: one design's metrics for a parameter point. With `store_dir`, each evaluated
    design is kept there and a rerun replays it."""

    base: ParameterSet
    variables: list[Variable]
    metrics: list[str]
    options: dict
    store_dir: str | None = None

    def __post_init__(self):
        for m in self.metrics:
            check_metric(m, "--metric")

    def row(self, x) -> dict:
        """The design's study row (runs in a worker)."""
        task = tasks_for([{v.name: repr(float(xi)) for v, xi in zip(self.variables, x)}], self.base, self.options)[0]
        store = Store(self.store_dir) if self.store_dir else None
        row = store.get(task.key) if store else None
        if row is None:
            row = evaluate(task)
            if store:
                store.put(task.key, row)
        return row

    def values(self, row: dict) -> list[float]:
        return [float(row[m]) if row.get("status") == "ok" and row.get(m) is not None else np.nan for m in self.metrics]

    def __call__(self, x) -> list[float]:
        return self.values(self.row(x))


@dataclass
class SensitivityResult:
    method: str
    table: Any  # DataFrame: one row per (metric, parameter)
    samples: int
    not_steady: int = 0  # sampled designs that ran without reaching a steady state


def _evaluate_all(model: Callable, X: np.ndarray, metrics: list[str], executor, progress: bool) -> tuple[np.ndarray, int, str | None]:
    """Every sampled design, with a progress bar; a design whose worker died counts as failed.
    Also how many of the drill's designs did not reach a steady state, and the first failed one's error."""
    executor, own = given_executor(executor)
    ex = executor or SerialExecutor()
    ys: list = [None] * len(X)
    rows: list = []
    drill = isinstance(model, DrillModel)  # its rows come back, so the study can say which were not steady
    fn = model.row if drill else model
    lost = (lambda x, why: {"status": "failed", "error": f"WorkerLost: {why}"}) if drill else (lambda x, why: [np.nan] * len(metrics))
    store = None
    bar = progress_bar(len(X), 0, progress, "designs")
    try:
        store = Store(model.store_dir).lock() if getattr(model, "store_dir", None) else None
        for i, y in ex.as_completed(fn, list(X), lost=lost):
            if drill:
                rows.append(y)
                y = model.values(y)
            ys[i] = y
            bar.update(1)
    finally:
        bar.close()
        if store is not None:
            store.unlock()
        if own:
            ex.close()
    Y = np.array(ys, dtype=float)
    first_error = next((r.get("error") for r in rows if r.get("status") != "ok" and r.get("error")), None)
    return (Y if Y.ndim == 2 else Y[:, None]), count_not_steady(rows), first_error


def _check_failed(Y: np.ndarray, metrics: list[str], first_error: str | None = None) -> None:
    """The indices need every sampled design's metrics: a study with failed designs stops here."""
    bad = np.isnan(Y).any(axis=0)
    if bad.any():
        n = int(np.isnan(Y).any(axis=1).sum())
        missing = ", ".join(m for m, b in zip(metrics, bad) if b)
        why = f" (the first: {first_error})" if first_error else ""
        raise StudyError(f"{n} of {len(Y)} sampled designs failed or lack {missing}{why}; the indices need every design: "
                         "narrow the --var ranges")


def _indices(method: str, problem: dict, X, model: Callable, metrics: list[str], executor, analyse: Callable,
             fields: tuple[str, ...], progress: bool = False) -> SensitivityResult:
    """Runs the sampled designs, then one row per metric and parameter of `analyse(Y_metric)`'s fields."""
    import pandas as pd

    Y, not_steady, first_error = _evaluate_all(model, X, metrics, executor, progress)
    _check_failed(Y, metrics, first_error)
    rows = []
    for j, m in enumerate(metrics):
        r = analyse(Y[:, j])
        for i, name in enumerate(problem["names"]):
            rows.append({"metric": m, "parameter": name, **{f: r[f][i] for f in fields}, "designs": len(X),
                         "designs_not_steady": not_steady})
    return SensitivityResult(method, pd.DataFrame(rows), len(X), not_steady)


def morris(model: Callable, variables: list[Variable], metrics: list[str], trajectories: int = 10, levels: int = 4,
           executor=None, seed: int = 0, progress: bool = False) -> SensitivityResult:
    """Morris screening: mu* (mean absolute elementary effect) with its confidence, and sigma."""
    from SALib.analyze import morris as analyze
    from SALib.sample import morris as sample

    problem = _problem(variables)
    if isinstance(trajectories, bool) or not isinstance(trajectories, int) or trajectories < 2:
        raise ParameterError("--samples", trajectories, "Morris needs at least 2 trajectories (a whole number)")
    check_designs("--samples", trajectories, trajectories * (len(variables) + 1))
    check_seed(seed)
    X = sample.sample(problem, trajectories, num_levels=levels, seed=seed)
    return _indices("morris", problem, X, model, metrics, executor,
                    lambda y: analyze.analyze(problem, X, y, num_levels=levels, seed=seed), ("mu_star", "mu_star_conf", "sigma"),
                    progress)


def sobol(model: Callable, variables: list[Variable], metrics: list[str], base_samples: int = 64, executor=None,
          seed: int = 0, progress: bool = False) -> SensitivityResult:
    """Sobol first-order (S1) and total (ST) indices with 95 % confidence intervals."""
    from SALib.analyze import sobol as analyze
    from SALib.sample import sobol as sample

    problem = _problem(variables)
    n = base_samples
    if isinstance(n, bool) or not isinstance(n, int) or n < 2 or n & (n - 1):
        raise ParameterError("--samples", n, "Sobol needs a power of 2 of at least 2 base samples (2, 4, 8, ...)")
    check_designs("--samples", n, n * (len(variables) + 2))
    check_seed(seed)
    X = sample.sample(problem, base_samples, calc_second_order=False, seed=seed)
    return _indices("sobol", problem, X, model, metrics, executor,
                    lambda y: analyze.analyze(problem, y, calc_second_order=False, seed=seed), ("S1", "S1_conf", "ST", "ST_conf"),
                    progress)


def plot(result: SensitivityResult, metric: str, ax=None):
    """Bar plot with confidence intervals for one metric."""
    import matplotlib.pyplot as plt

    from ..labels import metric_label

    t = result.table[result.table.metric == metric]
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5))
    x = np.arange(len(t))
    if result.method == "morris":
        ax.bar(x, t.mu_star, yerr=t.mu_star_conf, capsize=3, label="mu*")
        ax.set_ylabel(f"mu* of {metric_label(metric)}")
    else:
        ax.bar(x - 0.2, t.S1, 0.4, yerr=t.S1_conf, capsize=3, label="S1")
        ax.bar(x + 0.2, t.ST, 0.4, yerr=t.ST_conf, capsize=3, label="ST")
        ax.set_ylabel(f"Sobol index of {metric_label(metric)}")
        ax.legend(fontsize=8)
    ax.set_xticks(x, t.parameter, rotation=30, ha="right")
    ax.grid(True, axis="y", alpha=0.3)
    return ax
