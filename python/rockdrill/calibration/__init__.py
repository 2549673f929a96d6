"""Calibration that tells the truth: fit assumed settings to published or measured steady
metrics, and report the residuals, the uncertainty and what the targets cannot pin down.

    from rockdrill.calibration import calibrate_metrics, load_targets
    cal = calibrate_metrics("paper-sr", "reference", ["relief_pressure_Pa=16 MPa:26 MPa"])
    print(cal.text()); cal.residual_table(); cal.parameter_set("paper-calibrated")

`targets` reads the targets files (and a rig recording's `analyze` summary as a point), `fit`
is the model-agnostic weighted least squares with its statistics, `drill` runs the drill as the
model through the study executor, `report` shapes the outcome, `readings` compares combinations
of choice parameters (the readings of a law) by their fits."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..params import ParameterSet, load
from .drill import DEFAULT_OPTIONS, DrillModel, parse_free, parse_free_list
from .fit import Fit, Parameter, fit, global_start
from .readings import ReadingComparison, combinations, parse_readings
from .report import Calibration
from .targets import Point, Target, Targets, builtin_targets, load_targets

__all__ = ["Calibration", "DEFAULT_OPTIONS", "DrillModel", "Fit", "Parameter", "Point", "ReadingComparison", "Target",
           "Targets", "builtin_targets", "calibrate_metrics", "check_start", "compare_readings", "fit", "global_start",
           "load_targets", "parse_free", "parse_free_list", "prepare", "prepare_readings"]


def prepare(targets: Targets | str | Path, base: ParameterSet | str | Path | None = None,
            free: list[str] | None = None) -> tuple[Targets, ParameterSet, list[Parameter]]:
    """Reads and checks the inputs: the targets (a file or a shipped name), the base set (default:
    the one the targets name, else `reference`) and the free settings (default: the targets'
    own [free] table). Raises ParameterError; runs nothing, writes nothing."""
    t = targets if isinstance(targets, Targets) else load_targets(targets)
    if base is None:
        base = t.base or "reference"
    b = base if isinstance(base, ParameterSet) else load(base)
    specs_ = list(free) if free else [f.spec for f in t.free]
    if not specs_:
        raise ParameterError("--free", None, f"give at least one setting to fit, NAME=LO:HI ({t.path} proposes none)")
    for p in t.points:  # each point's changes must make a valid drill
        if p.changes:
            b.replace(p.changes)
    return t, b, parse_free_list(specs_, b, t)


def check_start(model: DrillModel, x0) -> None:
    """Every fitted target computable at the start: otherwise one ParameterError naming the point,
    the metric and why (the run failed, or it gives no value for the metric)."""
    rows = model.rows_at(x0)
    for point, row in zip(model.targets.points, rows):
        if row.get("status") != "ok":
            raise ParameterError(f"point {point.name!r}", point.changes or "base",
                                 f"the model run fails at the start values ({row.get('error', '')[:200]})")
        for t in point.targets:
            v = row.get(t.metric)
            if t.fitted and (v is None or not np.isfinite(v)):
                raise ParameterError(f"point {point.name!r}: {t.metric}", v,
                                     "the model cannot compute this target at the start values (the run gives no value for it)")


def prepare_readings(targets: Targets, readings: list[str] | dict | None = None) -> dict[str, list[str]]:
    """The readings to compare: those given (`--reading NAME=OPT,OPT`), else the targets file's
    [readings] table; {} for none."""
    given = readings if readings else targets.readings
    return parse_readings(given, "--reading" if readings else f"readings (in {targets.path})") if given else {}


def calibrate_metrics(targets: Targets | str | Path, base: ParameterSet | str | Path | None = None,
                      free: list[str] | None = None, executor=None, store_dir: str | Path | None = None,
                      options: dict | None = None, max_iterations: int = 30, global_search: bool = False,
                      popsize: int = 5, maxiter: int = 8, seed: int = 0, progress=None, command: str = "",
                      readings: dict[str, str] | None = None, start=None) -> Calibration:
    """Fits the free settings (NAME=LO:HI) to the targets; see `fit` for the statistics. Every
    model run stops at the steady state (`options`, default DEFAULT_OPTIONS) and goes through
    `executor` (default serial). With `store_dir`, each finished run is kept there and a rerun
    replays it (an interrupted fit loses nothing). `global_search` starts the local fit from the
    best point of a differential evolution (popsize per setting, maxiter generations).
    `readings` (choice NAME -> option) are set on the base for this fit and written into the
    calibrated set. `start` (SI values of the free settings) begins the local fit there instead of
    at the base values (the residuals "before" stay the base's). `progress`: anything with
    update(n), called per model run."""
    from ..studies.store import Store

    t, b, params = prepare(targets, base, free)
    model_base = b.replace(readings) if readings else b
    model = DrillModel(model_base, t, params, executor, None, options, progress)
    x0 = np.array([p.start for p in params])
    store_path = Path(store_dir) if store_dir is not None else None
    if store_path is not None and store_path.is_dir():
        model.store = Store(store_path).lock()  # a rerun: replay before anything runs
    try:
        check_start(model, x0)
        if store_path is not None and model.store is None:  # made only once the inputs are known good
            model.store = Store(store_path).lock()
            for row in model.rows.values():
                model.store.put(row["design_id"], row)
        pairs = t.all()
        target = np.array([tg.value for _, tg in pairs])
        tolerance = np.array([tg.tolerance for _, tg in pairs])
        fitted = np.array([tg.fitted for _, tg in pairs])
        labels = [f"point {p.name!r}: {tg.metric}" for p, tg in pairs]
        if global_search:
            start = global_start(model, params, target, tolerance, fitted, popsize, maxiter, seed)
        result = fit(model, params, target, tolerance, fitted, labels, max_iterations, start=start)
        rows = model.rows_at(result.x)
    finally:
        if model.store is not None:
            model.store.unlock()
    return Calibration(t, b, result, rows, model.runs, command=command, readings=dict(readings or {}))


def compare_readings(targets: Targets | str | Path, base: ParameterSet | str | Path | None = None,
                     free: list[str] | None = None, readings: list[str] | dict | None = None, executor=None,
                     store_dir: str | Path | None = None, options: dict | None = None, max_iterations: int = 30,
                     progress=None, command: str = "", on_candidate=None,
                     screen_iterations: int | None = None) -> ReadingComparison:
    """Fits the free settings once for every combination of the readings (the choices given, or
    the targets file's [readings]) and ranks the combinations by AIC (`readings` module). With
    `screen_iterations`, each combination is fitted with that many least-squares steps and the
    best one's fit is then continued from where it stopped to `max_iterations` (a screen, then
    the winner to convergence). The model runs of every fit share `store_dir`: an interrupted
    comparison rerun replays them. `on_candidate(i, n, candidate)` is called after each fit."""
    from .readings import Candidate

    t, b, params = prepare(targets, base, free)
    chosen = prepare_readings(t, readings)
    if not chosen:
        raise ParameterError("--reading", None, "give the readings to compare, NAME=OPT,OPT (or a [readings] table in the targets file)")
    combos = combinations(chosen)
    for combo in combos:  # every combination must make a valid drill at every point
        for p in t.points:
            b.replace({**combo, **p.changes})
    first = screen_iterations if screen_iterations is not None else max_iterations
    candidates = []
    for i, combo in enumerate(combos):
        cal = calibrate_metrics(t, b, params, executor, store_dir, options, first, progress=progress,
                                command=command, readings=combo)
        candidates.append(Candidate(combo, cal))
        if on_candidate is not None:
            on_candidate(i, len(combos), candidates[-1])
    comparison = ReadingComparison(candidates, chosen)
    if screen_iterations is not None and screen_iterations < max_iterations:
        best = comparison.best
        cal = calibrate_metrics(t, b, params, executor, store_dir, options, max_iterations, progress=progress,
                                command=command, readings=best.readings, start=best.calibration.fit.x)
        comparison = ReadingComparison([Candidate(best.readings, cal)] + comparison.candidates[1:], chosen)
        if on_candidate is not None:
            on_candidate(len(combos), len(combos), comparison.candidates[0], continued=True)
    return comparison
