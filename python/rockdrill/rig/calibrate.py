"""Fit uncertain parameters (clearances, dead volumes, discharge coefficient, rock stiffness, ...)
to a recording: scipy least squares on the blow metrics, each residual in units of the rig's
blow-to-blow spread (with a floor), optionally also on the mean cycles of the traces. Reports the
fitted values with standard uncertainties from the Jacobian, the residuals before and after,
and the calibrated parameter set with its provenance. With a folder for its runs (`RunStore`), an
interrupted fit keeps every finished model run and a rerun goes on where it stopped."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import assignments as assign
from ..errors import ParameterError, SimulationError
from ..params import Entry, ParameterSet, resolve_name
from .analysis import analyze
from .compare import check_memory, mean_cycle, model_recording, settings_for
from .recording import Recording

METRICS = ("impact_velocity_m_s", "frequency_Hz", "stroke_mm", "peak_front_pressure_MPa", "peak_rear_pressure_MPa",
           "peak_signal_pressure_MPa")
FLOOR = 0.005  # residual scale never below 0.5 % of the value: the spread of a clean rig can be tiny
FAILED = 1e3  # the residual of a model run that failed


@dataclass(frozen=True)
class Free:
    name: str  # canonical
    lo: float  # SI
    hi: float
    start: float

    @classmethod
    def parse(cls, spec: str, base: ParameterSet) -> "Free":
        """NAME (bounds half to twice its value) or NAME=LO:HI by the unit rule of `rockdrill.assignments`."""
        if "=" not in spec:
            canonical = resolve_name(spec.strip(), "calibrate")
            start = base[canonical]
            lo, hi = sorted((start / 2, start * 2))
            if not lo < hi:
                raise ParameterError("--free", spec, "is zero in the base set: give bounds NAME=LO:HI")
            return cls(canonical, lo, hi, start)
        name, rng = assign.split(spec, "--free", "NAME or NAME=LO:HI", "rock_stiffness_N_m=1e9:3e9")
        canonical = resolve_name(name, "calibrate")
        lo, hi = assign.bounds(name, rng, "calibrate")
        return cls(canonical, lo, hi, min(max(base[canonical], lo), hi))


class RunStore:
    """The model runs of a fit, kept under a key of everything a run's result depends on (the
    base set, the free values, `context`: the recording's targets, the options, the version): in
    memory, and with `directory` on disk through the studies' Store (one JSON file per run,
    written atomically; the folder locked while the fit runs). Least squares is deterministic, so
    a rerun of an interrupted fit retraces its path from the kept runs and goes on where it
    stopped. `replayed` counts the runs read back from disk."""

    def __init__(self, base: ParameterSet, context: dict, directory: str | Path | None = None, option: str = "--out"):
        from .. import __version__
        from ..studies.store import Store

        self._base = base.vector()
        self._context = {**context, "rockdrill": __version__}
        self._memory: dict[str, dict] = {}
        self.store = Store(directory, option).lock() if directory is not None else None
        self.replayed = 0

    def key(self, values: dict[str, float]) -> str:
        from ..studies.store import design_key

        return design_key(self._base, values, self._context)

    def get(self, key: str) -> dict | None:
        if key in self._memory:
            return self._memory[key]
        row = self.store.get(key) if self.store is not None else None
        if row is not None:
            self.replayed += 1
            self._memory[key] = row
        return row

    def put(self, key: str, row: dict) -> None:
        self._memory[key] = row
        if self.store is not None:
            self.store.put(key, row)

    def close(self) -> None:
        if self.store is not None:
            self.store.unlock()


def digest(*parts) -> str:
    """A short hash of numbers and arrays (the targets a recording gives a fit)."""
    h = hashlib.sha1()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(np.ascontiguousarray(part, dtype=float).tobytes())
        else:
            h.update(json.dumps(part, sort_keys=True, default=repr).encode())
    return h.hexdigest()[:16]


@dataclass
class Fit:
    values: dict[str, float]
    uncertainty: dict[str, float]
    residuals_before: dict[str, float]
    residuals_after: dict[str, float]
    cost_before: float
    cost_after: float
    params: ParameterSet
    evaluations: int
    failed_runs: int = 0  # model runs that failed (simulator or analysis)
    replayed_runs: int = 0  # model runs read back from the runs folder of an earlier, interrupted fit
    problems: tuple[str, ...] = ()  # why the fit cannot be trusted; empty when it can

    @property
    def ok(self) -> bool:
        return not self.problems


def check_free(free: list[Free]) -> None:
    """At least one free parameter, none twice (by name or by symbol)."""
    if not free:
        raise ParameterError("--free", None, "give at least one parameter to fit")
    names = [f.name for f in free]
    twice = next((n for n in names if names.count(n) > 1), None)
    if twice is not None:
        raise ParameterError("--free", twice, "given twice (by name or by symbol)")


def calibrate(rec: Recording, base: ParameterSet, free: list[Free], traces: bool = False, max_evaluations: int = 60,
              anti_alias: float | None = None, runs_dir: str | Path | None = None) -> Fit:
    """The fit; with `runs_dir`, every model run is kept there (see RunStore) and a rerun replays them."""
    from scipy.optimize import least_squares

    check_free(free)
    check_memory(rec, anti_alias=anti_alias)
    s = settings_for(base, anti_alias)
    _, rig = analyze(rec, base["piston_mass_kg"], s)
    metrics = [m for m in METRICS if rig.get(m) is not None]
    scales = {m: max(rig.get(f"{m}_std") or 0.0, FLOOR * abs(rig[m])) for m in metrics}
    rig_cycles = {c: mean_cycle(rec, c) for c in ("piston_position", "front_pressure", "rear_pressure") if traces and c in rec.channels}
    x0 = np.array([f.start for f in free])
    span = np.array([f.hi - f.lo for f in free])
    evaluations = 0
    failures = 0
    targets = digest(metrics, [rig[m] for m in metrics], [scales[m] for m in metrics],
                     *(a for c in sorted(rig_cycles) for a in rig_cycles[c]))
    runs = RunStore(base, {"targets": targets, "rate": rec.rate, "anti_alias": anti_alias, "settings": repr(s),
                           "traces": sorted(rig_cycles), "failed": FAILED}, runs_dir)

    def params_at(z):
        return base.replace({f.name: float(v) for f, v in zip(free, z)})

    def residuals(z):
        nonlocal evaluations, failures
        evaluations += 1
        key = runs.key({f.name: float(v) for f, v in zip(free, z)})
        kept = runs.get(key)
        if kept is None:
            kept = model_residuals(z)
            runs.put(key, kept)
        failures += kept["failed"]
        return np.array(kept["residuals"], dtype=float)

    def model_residuals(z) -> dict:
        try:
            p = params_at(z)
            mrec = model_recording(p, rec.rate, anti_alias=anti_alias)
            _, model = analyze(mrec, p["piston_mass_kg"], s)
        except (ParameterError, SimulationError):
            return {"residuals": [FAILED] * (len(metrics) + 40 * len(rig_cycles)), "failed": True}
        r = [((model[m] if model.get(m) is not None else 0.0) - rig[m]) / scales[m] for m in metrics]
        for c, (g, mean, sd) in rig_cycles.items():
            mc = mean_cycle(mrec, c)
            if mc is None:
                r.extend([1e3] * 40)
                continue
            idx = np.linspace(0, len(g) - 1, 40).astype(int)
            model_on = np.interp(g[idx], mc[0], mc[1])
            scale = max(float(np.ptp(mean)) * 0.02, 1e-12)
            r.extend((model_on - mean[idx]) / scale)
        return {"residuals": [float(v) for v in r], "failed": False}

    try:
        r0 = residuals(x0)
        # The finite-difference step must stand well above the simulator's own scatter (its
        # adaptive steps move the metrics by about 1e-4 relative): at 1e-3 the derivatives were
        # noisy enough to stall the fit 8 % from the truth; at 1e-2 it recovers it to 0.1 %.
        sol = least_squares(residuals, x0, bounds=([f.lo for f in free], [f.hi for f in free]), x_scale=span,
                            diff_step=1e-2, max_nfev=max_evaluations)
    finally:
        runs.close()
    J = sol.jac
    try:
        cov = np.linalg.inv(J.T @ J)
        sigma = np.sqrt(np.diag(cov))
    except np.linalg.LinAlgError:
        sigma = np.full(len(free), np.nan)
    fitted = {f.name: float(v) for f, v in zip(free, sol.x)}
    r1 = sol.fun
    problems = []
    if np.any(r1 >= FAILED):
        problems.append(f"the model failed at the fitted values ({failures} of {evaluations} model runs failed)")
    elif failures == evaluations:
        problems.append(f"every model run failed ({failures})")
    if not sol.success and sol.status <= 0:
        problems.append(f"the least-squares fit did not converge ({sol.message})")
    for f, sd in zip(free, sigma):
        if not np.isfinite(sd) or sd <= 0:
            problems.append(f"the uncertainty of {f.name} is undefined (the recording does not determine it)")
        elif sd > f.hi - f.lo:
            problems.append(f"the uncertainty of {f.name} (+- {sd:.3g}) exceeds its whole range {f.lo:.4g}..{f.hi:.4g}: the recording does not determine it")
    cost0, cost1 = 0.5 * float(r0 @ r0), 0.5 * float(r1 @ r1)
    note = (f"calibrated to {rec.source}{' (generated)' if rec.label == 'generated' else ''}: least squares on "
            f"{', '.join(metrics)}{' and traces' if traces else ''}; cost {cost0:.4g} -> {cost1:.4g}")
    entries = dict(base.entries)
    for f, v, sd in zip(free, sol.x, sigma):
        entries[f.name] = Entry(float(v), "calibrated", f"{note}; +- {sd:.3g} (1 sigma)", repr(float(v)))
    calibrated = ParameterSet(f"{base.name}+calibrated", entries, base.title, base.description, base.source)
    return Fit(fitted, {f.name: float(sd) for f, sd in zip(free, sigma)},
               dict(zip(metrics, r0[: len(metrics)].tolist())), dict(zip(metrics, r1[: len(metrics)].tolist())),
               cost0, cost1, calibrated, evaluations, failures, runs.replayed, tuple(problems))
