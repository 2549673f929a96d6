"""`simulate`: one call from a parameter set to a Result."""

from __future__ import annotations

import math
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Callable

from . import _core
from .errors import ParameterError, SimulationError
from .limits import check_series
from .params import ParameterSet, load
from .result import CycleState, Result

METHODS = ("bdf", "esdirk34")
# the core's steady-state rules (`Options::default()`). A full window averages the longest tail
# of at least STEADY_MIN_BLOWS blows each alike the one before to STEADY_TOLERANCE; a run stopped
# at its steady state stops once the mean of its last STOP_MIN_BLOWS blows has an estimated
# remaining drift below STOP_TOLERANCE (blows alike to each other still drift slowly: the
# estimate extrapolates the blow-to-blow contraction; benchmarks/steady.py, docs/speed.md)
STEADY_TOLERANCE, STEADY_MIN_BLOWS, STOP_TOLERANCE, STOP_MIN_BLOWS = _core.steady_rules()
VALVES = ("dynamic", "ideal")


_run_observers: list[Callable[[], None]] = []


@contextmanager
def counting_runs(observer: Callable[[], None]):
    """Calls `observer()` after each simulation in this process while active: the progress of a
    command that runs the model many times inside a library (a least-squares fit, say)."""
    _run_observers.append(observer)
    try:
        yield
    finally:
        _run_observers.remove(observer)


@lru_cache(maxsize=1)
def layout() -> dict:
    return _core.layout()


def default_tolerances() -> tuple[float, float]:
    """(rtol, atol) of the default accuracy, chosen by the convergence study."""
    return _core.default_tolerances()


def simulate(
    params: ParameterSet | str | Path = "reference",
    *,
    duration: float = 3.0,
    output_interval: float | None = 1e-4,
    method: str = "bdf",
    valve: str = "dynamic",
    rtol: float | None = None,
    atol: float | None = None,
    stop_at_steady: bool = False,
    steady_tolerance: float | None = None,
    steady_min_blows: int | None = None,
    max_steps: int = 5_000_000,
    max_wall_time: float = 600.0,
    gauge: bool = False,
    start: CycleState | None = None,
    progress: Callable[[float], None] | None = None,
) -> Result:
    """Simulates the drill for `duration` seconds (3 s like the paper).

    `output_interval` (s) sets the time series' sampling (None: no time series). `method` is the
    implicit integrator (bdf, or esdirk34 as a cross-check). `valve="ideal"` replaces the spool's
    dynamics by the constant-pressure theory's valve (it jumps to the impact position at the
    return signal and back at impact). `rtol`/`atol` default to the
    accuracy chosen by the convergence study (atol acts on states in mm, m/s, MPa, mL, L/s).
    `stop_at_steady` ends the run once the blows have settled: once the estimated remaining
    drift of the mean of the last `steady_min_blows` blows is below `steady_tolerance`
    (relative, in impact power, interval, stroke and the chamber and supply pressures; the drift
    still ahead is estimated from the blow-to-blow contraction; STOP_MIN_BLOWS and
    STOP_TOLERANCE by default). A run that never gets there runs its whole duration. Without it, the two set the rule by which the
    steady blows a full window averages are found (STEADY_MIN_BLOWS and STEADY_TOLERANCE by
    default). The metrics' `blows`, `simulated_s` and `stopped_at_steady` say how far it ran. `gauge` keeps the virtual strain gauge's trace of every
    wave blow (`Result.gauge`). `start` (another run's `Result.cycle`) starts the run from that
    cycle state instead of rest, which saves most of the start-up transient when the state comes
    from the same or a similar drill. `progress(t)` is called
    every few thousand steps with the simulated time reached; Ctrl-C stops a run there. A failed
    or too long integration raises SimulationError; bad parameters or options raise
    ParameterError."""
    ps = params if isinstance(params, ParameterSet) else load(params)
    if not isinstance(method, str) or method not in METHODS:
        raise ParameterError("method", method, f"must be one of {', '.join(METHODS)}")
    if not isinstance(valve, str) or valve not in VALVES:
        raise ParameterError("valve", valve, f"must be one of {', '.join(VALVES)}")
    d_rtol, d_atol = default_tolerances()
    options = {
        "duration_s": _number("duration", duration),
        "output_interval_s": None if output_interval is None else _number("output_interval", output_interval),
        "method": method,
        "ideal_valve": valve == "ideal",
        "rtol": d_rtol if rtol is None else _number("rtol", rtol),
        "atol": d_atol if atol is None else _number("atol", atol),
        "stop_at_steady": _flag("stop_at_steady", stop_at_steady),
    }
    # the rule given is the stop's when stopping, else the window's; the other keeps its default
    rule = "stop" if options["stop_at_steady"] else "steady"
    if steady_tolerance is not None:
        options[f"{rule}_tolerance"] = _number("steady_tolerance", steady_tolerance)
    if steady_min_blows is not None:
        options[f"{rule}_min_blows"] = _count("steady_min_blows", steady_min_blows, least=2)
    options |= {
        "max_steps": _count("max_steps", max_steps),
        "max_wall_time_s": _number("max_wall_time", max_wall_time),
        "record_gauge": bool(gauge),
    }
    if start is not None:
        if not isinstance(start, CycleState):
            raise ParameterError("start", start, "must be a CycleState (a Result's `cycle`) or None")
        options["start"] = start.as_dict()
    if progress is not None and not callable(progress):
        raise ParameterError("progress", progress, "must be a function of the simulated time, or None")
    check_series_memory(options["duration_s"], options["output_interval_s"])
    if gauge:
        check_gauge_memory(ps, options["duration_s"])
    try:
        raw = _core.simulate(ps.vector(), options, progress)
    except _core.CoreParameterError as e:
        _, name, value, rule = e.args
        # this function's arguments name the stop's rule steady_* too
        name = {"stop_tolerance": "steady_tolerance", "stop_min_blows": "steady_min_blows"}.get(name, name)
        raise ParameterError(name, value, rule) from None
    except _core.CoreSimulationError as e:
        message, time_s, state = e.args
        names = layout()["states"]
        raise SimulationError(message, time_s, dict(zip(names, state))) from None
    for observer in list(_run_observers):
        observer()
    return Result(ps, options, raw, layout())


def check_series_memory(duration: float, interval: float | None, option: str = "output_interval") -> None:
    """A time series that would not fit in the memory budget is refused before the run."""
    if interval is None or not (interval > 0 and duration > 0 and math.isfinite(duration)):
        return  # the core names the bad value
    samples = duration / interval + 1
    check_series(option, interval, samples, len(layout()["series"]) + 1)


# gauge samples kept per second simulated: about 45 blows of at most 6 round trips of the waves
# through piston and string (the coupled blow's longest window), one sample per wave step
_BLOWS_PER_S = 60.0
_GAUGE_COLUMNS = 7


def check_gauge_memory(ps: ParameterSet, duration: float) -> None:
    """Strain-gauge traces that would not fit in the memory budget are refused before the run."""
    if not (duration > 0 and math.isfinite(duration)):
        return
    v = ps
    string = v["shank_length_m"] + (v["rod_length_m"] + v["coupling_length_m"] if v["rod_length_m"] > 0 else 0.0)
    piston = v["piston_mass_kg"] / (v["steel_density_kg_m3"] * math.pi / 4 * v["front_rod_diameter_m"] ** 2)
    samples_per_blow = 6.0 * 2.0 * (piston + string) / v["wave_cell_length_m"]
    check_series("gauge", duration, duration * _BLOWS_PER_S * samples_per_blow, _GAUGE_COLUMNS)


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, "must be a number")
    return float(value)


def _count(name: str, value: object, least: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise ParameterError(name, value, "must be a positive integer" if least == 1 else f"must be an integer of at least {least}")
    return value


def _flag(name: str, value: object) -> bool:
    if not isinstance(value, bool):
        raise ParameterError(name, value, "must be True or False")
    return value
