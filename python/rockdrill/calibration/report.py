"""A calibration's outcome: the fitted values with their intervals, the residual table target by
target, correlations and identifiability, as text, JSON, CSV, and the calibrated parameter set
with its provenance (targets, free settings, residuals, date)."""

from __future__ import annotations

import datetime
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..params import Entry, ParameterSet, _shown, _toml_string, _toml_value, builtin_names, specs
from ..units import from_si
from .fit import IDENTIFIABLE_LIMIT, Fit
from .targets import Targets


def _display(name: str, si: float) -> float:
    s = specs()[name]
    return from_si(si, s.unit, s.display_unit) if s.display_unit and math.isfinite(si) else si


def _unit(name: str) -> str:
    return specs()[name].display_unit or "-"


def _g(v: float, digits: int = 4) -> str:
    return "inf" if v == math.inf else "nan" if v != v else f"{v:.{digits}g}"


@dataclass
class Calibration:
    targets: Targets
    base: ParameterSet
    fit: Fit
    rows: list[dict]  # the operating points' rows at the fitted values
    runs: int  # model runs made by this call (not replayed from a store)
    date: str = field(default_factory=lambda: datetime.datetime.now(datetime.timezone.utc).date().isoformat())
    command: str = ""
    readings: dict = field(default_factory=dict)  # choice NAME -> option this fit ran with (chosen on evidence)

    # ------------------------------------------------------------------ tables
    def residual_table(self):
        """One row per target: point, metric, target, tolerance, model at start and fitted, residuals
        in tolerances, whether it was fitted (else a check)."""
        import pandas as pd

        f = self.fit
        rows = []
        for i, (p, t) in enumerate(self.targets.all()):
            rows.append({"point": p.name, "metric": t.metric, "target": t.value, "tolerance": t.tolerance,
                         "start": f.predicted_start[i], "fitted": f.predicted[i],
                         "residual_start": f.residual_start[i], "residual": f.residual[i], "kind": "fit" if t.fitted else "check"})
        return pd.DataFrame(rows)

    def parameter_table(self):
        import pandas as pd

        f = self.fit
        lo95, hi95 = f.ci95
        rows = []
        for i, n in enumerate(f.names):
            rows.append({"name": n, "unit": _unit(n), "start": _display(n, f.start[i]), "fitted": _display(n, f.x[i]),
                         "sigma": _display(n, f.sigma[i]) if math.isfinite(f.sigma[i]) else math.inf,
                         "ci95_lo": _display(n, lo95[i]) if math.isfinite(lo95[i]) else -math.inf,
                         "ci95_hi": _display(n, hi95[i]) if math.isfinite(hi95[i]) else math.inf,
                         "lo": _display(n, f.lo[i]), "hi": _display(n, f.hi[i]), "at_bound": n in f.at_bound(),
                         "kink": n in f.kinks})
        return pd.DataFrame(rows)

    def directions(self) -> list[dict]:
        f = self.fit
        return [{"singular_value": float(f.singular_values[k]), "sigma_in_ranges": float(f.direction_sigma[k]),
                 "identifiable": bool(f.direction_sigma[k] <= IDENTIFIABLE_LIMIT),
                 "direction": dict(zip(f.names, map(float, f.directions[k]))), "combination": f.describe_direction(k)}
                for k in range(len(f.names))]

    @property
    def untrusted(self) -> list[str]:
        """Why the fitted values are not a calibration worth writing as a set: it did not
        converge, or the model could not compute every target there. (Directions the targets
        cannot pin down, kinks and bounds are findings, reported, not failures.)"""
        out = []
        if not self.fit.success:
            out.append(f"the fit did not converge ({self.fit.message}); raise --max-iterations and rerun "
                       "(with --out the finished runs are replayed)")
        if not np.all(np.isfinite(self.fit.predicted[self.fit.fitted])):
            out.append("the model could not compute every target at the fitted values")
        return out

    @property
    def trusted(self) -> bool:
        return not self.untrusted

    @property
    def problems(self) -> list[str]:
        out = list(self.fit.problems)
        out += [f"{n} presses against its bound (within 2 % of its range): the targets want it beyond; "
                "its interval is not a two-sided one" for n in self.fit.at_bound()]
        out += [f"point {p.name!r} did not reach a steady state at the fitted values" for p, r in
                zip(self.targets.points, self.rows) if r.get("status") == "ok" and not r.get("steady_state", True)]
        return out

    # ------------------------------------------------------------------ output
    def text(self) -> str:
        f = self.fit
        n_fit = int(f.fitted.sum())
        n_check = len(f.fitted) - n_fit
        lines = [f"{self.targets.title or self.targets.path}: base {self.base.name}, {len(f.names)} free settings, "
                 f"{n_fit} fitted targets{f' and {n_check} checks' if n_check else ''} at {len(self.targets.points)} points"]
        if self.readings:
            lines.append("readings: " + ", ".join(f"{k}={v}" for k, v in self.readings.items()))
        widen = f" (widened x{f.scale:.2g}: the model misses by more than the tolerances, chi2/dof = {f.chi2 / f.dof:.3g})" \
            if f.scale > 1 else ""
        lines.append(f"fitted values, 1 sigma and linearised 95 % interval{widen}:")
        for _, r in self.parameter_table().iterrows():
            bound = ("  AT BOUND" if r.at_bound else "") + ("  KINK (not smooth here)" if r.kink else "")
            lines.append(f"  {r['name']:<30} {_g(r.start):>9} -> {_g(r.fitted, 5):>10} {r.unit:<6} +- {_g(r.sigma, 2):<8} "
                         f"[{_g(r.ci95_lo)}, {_g(r.ci95_hi)}]  range {_g(r.lo)}..{_g(r.hi)}{bound}")
        lines.append("residuals, (model - target) / tolerance:")
        lines.append(self.residual_markdown())
        lines.append(f"chi2 {f.chi2_start:.4g} -> {f.chi2:.4g} ({n_fit} targets - {len(f.names)} settings = {f.dof} degrees of freedom), "
                     f"{f.iterations} iterations, {self.runs} model runs; {f.message}")
        if len(f.names) > 1:
            lines.append("correlations:")
            width = max(len(n) for n in f.names)
            for i, n in enumerate(f.names):
                lines.append(f"  {n:<{width}} " + " ".join(f"{_g(c, 2):>6}" for c in f.correlation[i]))
        lines.append(f"identifiability (SVD of the range-scaled Jacobian; identifiable when 1 sigma along a direction "
                     f"<= {IDENTIFIABLE_LIMIT:g} of the ranges):")
        for d in self.directions():
            mark = "identifiable" if d["identifiable"] else "NOT IDENTIFIABLE"
            lines.append(f"  s = {_g(d['singular_value'], 3):>8}  1 sigma {_g(d['sigma_in_ranges'], 2):>7} ranges  {mark:<16}  {d['combination']}")
        for p in self.problems:
            lines.append(f"warning: {p}")
        return "\n".join(lines)

    def residual_markdown(self) -> str:
        head = "| point | metric | target | tolerance | start | fitted | r start | r fitted |"
        lines = [head, "|---|---|---|---|---|---|---|---|"]
        for _, r in self.residual_table().iterrows():
            metric = r.metric + (" (check)" if r.kind == "check" else "")
            lines.append(f"| {r.point} | {metric} | {_g(r.target)} | {_g(r.tolerance, 2)} | {_g(r.start)} | {_g(r.fitted)} | "
                         f"{r.residual_start:+.2f} | {r.residual:+.2f} |")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        f = self.fit

        def clean(v):
            return None if isinstance(v, float) and not math.isfinite(v) else v

        return {
            "targets": self.targets.path, "title": self.targets.title, "source": self.targets.source, "base": self.base.name,
            "readings": self.readings, "date": self.date, "command": self.command,
            "free": [{k: clean(v) for k, v in r.items()} for r in self.parameter_table().to_dict(orient="records")],
            "fitted_si": dict(zip(f.names, map(float, f.x))),
            "sigma_si": {n: clean(float(s)) for n, s in zip(f.names, f.sigma)},
            "residuals": [{k: clean(v) for k, v in r.items()} for r in self.residual_table().to_dict(orient="records")],
            "chi2_start": f.chi2_start, "chi2": f.chi2, "dof": f.dof, "interval_widening": f.scale,
            "correlation": [[clean(float(c)) for c in row] for row in f.correlation],
            "directions": [{**d, "sigma_in_ranges": clean(d["sigma_in_ranges"])} for d in self.directions()],
            "iterations": f.iterations, "model_runs": self.runs, "converged": f.success, "message": f.message,
            "trusted": self.trusted,
            "problems": self.problems,
        }

    def parameter_set(self, name: str | None = None) -> ParameterSet:
        """The base set with the fitted values, provenance `calibrated`, each note naming the
        targets, the free settings, the fit's residuals and the date."""
        f = self.fit
        name = name or f"{self.base.name}-calibrated"
        entries = dict(self.base.entries)
        for n, option in self.readings.items():
            s = specs()[n]
            note = (f"reading chosen {self.date} on the fit to {self.targets.path} ({self.targets.title}): the combination "
                    f"of readings with the lowest AIC (rockdrill calibrate-metrics --reading); chi2 {f.chi2:.3g} over "
                    f"{int(f.fitted.sum())} targets")
            entries[n] = Entry(float(s.options.index(option)), "calibrated", note, option)
        for i, n in enumerate(f.names):
            others = ", ".join(m for m in f.names if m != n) or "nothing else"
            s = specs()[n]
            unc = "not identifiable" if not math.isfinite(f.sigma[i]) else \
                "uncertainty undefined: the model is not smooth in it here (a change of regime)" if n in f.kinks else \
                f"+- {_g(_display(n, f.sigma[i]), 2)} {s.display_unit} (1 sigma)"
            note = (f"calibrated {self.date} to {self.targets.path} ({self.targets.title}): {unc}; started at "
                    f"{_shown(self.base.entries[n].value, s)}, range {_g(_display(n, f.lo[i]))}..{_g(_display(n, f.hi[i]))} {s.display_unit}; "
                    f"fitted together with {others}; chi2 {f.chi2_start:.3g} -> {f.chi2:.3g} over {int(f.fitted.sum())} targets")
            entries[n] = Entry(float(f.x[i]), "calibrated", note, repr(float(f.x[i])))
        residuals = "; ".join(f"{p.name} {t.metric} {r:+.2f}" for (p, t), r in zip(self.targets.all(), f.residual))
        description = (f"{self.base.name} calibrated {self.date} to {self.targets.path} ({self.targets.source or self.targets.title}); "
                       f"free: {', '.join(f.names)}; residuals (model - target) / tolerance: {residuals}")
        title = f"{self.base.title}; calibrated to {self.targets.path}"
        return ParameterSet(name, entries, title, description, "")

    def toml(self, name: str | None = None) -> str:
        """The calibrated set as TOML: only the fitted values over the base when the base is a
        built-in set (it then follows the base's other values), else the complete set."""
        p = self.parameter_set(name)
        header = [f"# {p.name}: {p.title}", f"# Written by rockdrill calibrate-metrics on {self.date}"
                  + (f": {self.command}" if self.command else ""), "# Residual table as measured:"]
        header += [f"#   {line}" for line in self.residual_markdown().splitlines()]
        header += [f"#   chi2 {self.fit.chi2_start:.4g} -> {self.fit.chi2:.4g}"] + [f"# warning: {w}" for w in self.problems] + [""]
        if self.base.name not in builtin_names() or self.base.source != f"built-in '{self.base.name}'":
            return "\n".join(header) + p.to_toml()
        lines = header + [f"name = {_toml_string(p.name)}", f"base = {_toml_string(self.base.name)}",
                          f"title = {_toml_string(p.title)}", f"description = {_toml_string(p.description)}", ""]
        for n in [*self.readings, *self.fit.names]:
            e = p.entries[n]
            lines += [f"[parameters.{n}]", f"value = {_toml_value(e.value, specs()[n])}", "provenance = \"calibrated\"",
                      f"note = {_toml_string(e.note)}", ""]
        return "\n".join(lines)

    def write(self, out: str | Path, set_name: str | None = None) -> list[Path]:
        """fit.json, residuals.csv, parameters.csv in `out`, and calibrated.toml if the fit is
        trusted."""
        from ..files import atomic_write, write_csv

        out = Path(out)
        written = [atomic_write(out / "fit.json", json.dumps(self.to_dict(), indent=2, default=_plain) + "\n"),
                   write_csv(self.residual_table(), out / "residuals.csv", index=False),
                   write_csv(self.parameter_table(), out / "parameters.csv", index=False)]
        if self.trusted:
            written.append(atomic_write(out / "calibrated.toml", self.toml(set_name)))
        return written


def _plain(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.bool_):
        return bool(x)
    return str(x)
