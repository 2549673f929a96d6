"""The paper's studies and the calibration against its S_R table (brief.md).

The calibration fits only undocumented geometry or settings of the reference drill so that the
three S_R cases match the paper's simulation: impact velocity within 3 %, frequency within 2 Hz,
impact power within 5 %, and power highest at 28.5 mm. It is an optimisation of the project's
own tools (differential evolution through the study executor); each candidate runs the three
cases."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..params import ParameterSet
from .optimize import INFEASIBLE, Variable, optimize
from .store import Store
from .sweep import evaluate, tasks_for

# S_R [mm] -> (impact velocity m/s, frequency Hz, impact power kW), the paper's simulation
PAPER_SR = {26.5: (7.507, 43.0, 13.933), 28.5: (7.740, 41.0, 14.123), 30.5: (7.705, 37.0, 12.630)}
TOLERANCE = {"impact_velocity_m_s": ("rel", 0.03), "frequency_Hz": ("abs", 2.0), "impact_power_kW": ("rel", 0.05)}

# the studies of the paper, one command each: rockdrill sweep <spec> --plots DIR

# undocumented settings that may be fitted, with physically plausible bounds
DEFAULT_FREE = [
    Variable("relief_pressure_Pa", 15e6, 25e6),
    Variable("return_line_drop_Pa", 0.5e6, 3e6),
    Variable("valve_port_diameter_m", 0.010, 0.025),
    Variable("pilot_dead_volume_m3", 0.5e-6, 6e-6),
    Variable("spool_overlap_m", 0.0, 1.5e-3),
    Variable("front_dead_volume_m3", 10e-6, 60e-6),
    Variable("rear_dead_volume_m3", 10e-6, 60e-6),
    Variable("rock_stiffness_N_m", 0.5e9, 3e9),
]


def residuals(rows: dict[float, dict]) -> dict[str, float]:
    """Residuals in units of the tolerance (|r| <= 1 is a match), per case and metric."""
    out = {}
    for sr, (v, f, p) in PAPER_SR.items():
        r = rows[sr]
        for metric, target in zip(TOLERANCE, (v, f, p)):
            kind, tol = TOLERANCE[metric]
            got = r.get(metric)
            if got is None:
                out[f"{metric}@{sr}"] = float("inf")
                continue
            out[f"{metric}@{sr}"] = (got - target) / (tol * target if kind == "rel" else tol)
    return out


def matches(rows: dict[float, dict]) -> bool:
    res = residuals(rows)
    power = {sr: rows[sr].get("impact_power_kW") or 0.0 for sr in PAPER_SR}
    return all(abs(r) <= 1 for r in res.values()) and max(power, key=power.get) == 28.5


@dataclass
class PaperFit:
    """Picklable objective: the three S_R cases of a candidate; sum of squared residuals plus a
    penalty when the power is not highest at 28.5 mm."""

    base: ParameterSet
    variables: list[Variable]
    options: dict = field(default_factory=lambda: {"stop_at_steady": True})
    store_dir: str | None = None

    def rows(self, x) -> dict[float, dict]:
        fixed = {v.name: repr(float(xi)) for v, xi in zip(self.variables, x)}
        store = Store(self.store_dir) if self.store_dir else None
        out = {}
        for sr in PAPER_SR:
            task = tasks_for([{**fixed, "S_R": repr(sr)}], self.base, self.options)[0]
            row = store.get(task.key) if store else None
            if row is None:
                row = evaluate(task)
                if store:
                    store.put(task.key, row)
            out[sr] = row
        return out

    def __call__(self, x) -> float:
        rows = self.rows(x)
        if any(r.get("status") != "ok" for r in rows.values()):
            return INFEASIBLE
        res = residuals(rows)
        p = {sr: rows[sr]["impact_power_kW"] for sr in PAPER_SR}
        order = max(0.0, p[26.5] - p[28.5]) + max(0.0, p[30.5] - p[28.5])
        return sum(r * r for r in res.values()) + 10.0 * order / PAPER_SR[28.5][2] * 100


def calibrate(base: ParameterSet, variables: list[Variable] | None = None, executor=None, popsize: int = 6,
              maxiter: int = 30, seed: int = 1, store_dir: str | None = None, progress: bool = False):
    """Differential evolution over the free settings; returns (OptimizeResult, rows per S_R)."""
    variables = variables or DEFAULT_FREE
    fit = PaperFit(base, variables, store_dir=store_dir)
    result = optimize(base, variables, executor=executor, popsize=popsize, maxiter=maxiter, seed=seed, objective=fit,
                      store_dir=store_dir, progress=progress)
    x = [result.best[v.name] for v in variables]
    return result, fit.rows(x)
