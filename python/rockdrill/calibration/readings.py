"""Choosing between readings of a law on evidence: for each combination of the choice
parameters given (the passage flow law, the piston's clamping, ...), fit the free settings,
then compare the combinations by Akaike's criterion.

    AIC = chi^2 + 2 k

chi^2 is the weighted sum of squared residuals at the fit (the tolerances read as the targets'
standard deviations make it twice the negative log-likelihood, up to a constant shared by every
combination), and k the number of free settings the combination's model responds to (a setting
whose every target derivative is nil under a reading, say a friction factor the law does not
use, is no parameter of it). The small-sample correction AICc is undefined once k >= n - 1
(with the paper's six targets, beyond four settings), so the plain form is used; the
differences dAIC from the best are what count: under about 2 the evidence does not tell two
combinations apart, beyond about 10 it rules the worse out (Burnham and Anderson 2002,
*Model Selection and Multimodel Inference*)."""

from __future__ import annotations

import itertools
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..params import resolve_name, specs
from .report import Calibration

RESPONDS = 1e-3  # a setting the model moves by less than this many tolerances over its range is not one of its parameters
UNDECIDED = 2.0  # dAIC below this: the evidence cannot tell the combination from the best


def parse_readings(items: list[str] | dict, where: str = "--reading") -> dict[str, list[str]]:
    """`NAME=OPT,OPT,...` (or `NAME` / `NAME=all`: every option) for each choice parameter, or a
    mapping NAME -> list of options or "all"; returns canonical name -> options, in order."""
    pairs = items.items() if isinstance(items, dict) else [(s.partition("=")[0], s.partition("=")[2] or "all") for s in items]
    out: dict[str, list[str]] = {}
    for raw_name, raw_opts in pairs:
        name = resolve_name(str(raw_name).strip(), where)
        spec = specs()[name]
        if not spec.options:
            raise ParameterError(where, raw_name, f"{name} is a number, not a choice: fit it with --free {name}=LO:HI")
        if name in out:
            raise ParameterError(where, raw_name, f"{name} is given twice")
        if isinstance(raw_opts, str):
            opts = list(spec.options) if raw_opts.strip() == "all" else [o.strip() for o in raw_opts.split(",")]
        elif isinstance(raw_opts, list) and all(isinstance(o, str) for o in raw_opts):
            opts = [o.strip() for o in raw_opts]
        else:
            raise ParameterError(f"{where} {name}", raw_opts, "must be a list of the choice's options, or \"all\"")
        for o in opts:
            if o not in spec.options:
                raise ParameterError(f"{where} {name}", o, f"is not an option of {name} ({', '.join(spec.options)})")
        if len(set(opts)) != len(opts) or not opts:
            raise ParameterError(f"{where} {name}", ",".join(opts), "must name each option once, at least one")
        out[name] = opts
    return out


def combinations(readings: dict[str, list[str]]) -> list[dict[str, str]]:
    """Every combination of the readings' options (the cartesian product), in a fixed order."""
    names = list(readings)
    return [dict(zip(names, combo)) for combo in itertools.product(*(readings[n] for n in names))]


def label(combo: dict[str, str]) -> str:
    return ", ".join(f"{k}={v}" for k, v in combo.items()) or "base"


def slug(combo: dict[str, str]) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", "+".join(v for v in combo.values())) or "base"


@dataclass
class Candidate:
    readings: dict[str, str]
    calibration: Calibration

    @property
    def chi2(self) -> float:
        return self.calibration.fit.chi2

    @property
    def k(self) -> int:
        """Free settings the model responds to under these readings."""
        f = self.calibration.fit
        span = f.hi - f.lo
        moved = np.linalg.norm(f.jacobian * span, axis=0)
        return int(np.sum(moved > RESPONDS))

    @property
    def aic(self) -> float:
        return self.chi2 + 2 * self.k


@dataclass
class ReadingComparison:
    """The fits of every combination of readings, ranked by AIC (best first)."""

    candidates: list[Candidate]
    readings: dict[str, list[str]]

    def __post_init__(self):
        # by AIC alone: a screened fit that stopped before converging still ranks by its chi2
        # (its flag says so), and the best is the one continued
        self.candidates.sort(key=lambda c: c.aic)

    @property
    def best(self) -> Candidate:
        return self.candidates[0]

    @property
    def n_targets(self) -> int:
        return int(self.best.calibration.fit.fitted.sum())

    def table(self):
        """One row per combination: its readings, chi2, k, AIC, dAIC, the largest residual, the
        directions the targets cannot pin down, kinks and settings at a bound."""
        import pandas as pd

        best = self.best.aic
        rows = []
        for c in self.candidates:
            f = c.calibration.fit
            r = f.residual[f.fitted]
            rows.append({**c.readings, "chi2": c.chi2, "k": c.k, "aic": c.aic, "delta_aic": c.aic - best,
                         "max_abs_residual": float(np.max(np.abs(r))) if len(r) else float("nan"),
                         "not_identifiable": len(f.non_identifiable), "kinks": len(f.kinks),
                         "at_bound": len(f.at_bound()), "converged": f.success, "trusted": c.calibration.trusted})
        return pd.DataFrame(rows)

    def markdown(self) -> str:
        t = self.table()
        names = list(self.readings)
        head = "| " + " | ".join(names) + " | chi2 | k | AIC | dAIC | max abs r | not identifiable | kinks | at bound |"
        lines = [head, "|" + "---|" * (len(names) + 8)]
        for _, r in t.iterrows():
            mark = "" if r.trusted else " (not converged)"
            lines.append("| " + " | ".join(str(r[n]) for n in names)
                         + f" | {r.chi2:.4g} | {r.k} | {r.aic:.4g} | {r.delta_aic:.3g}{mark} | {r.max_abs_residual:.2f} | "
                           f"{r.not_identifiable} | {r.kinks} | {r.at_bound} |")
        return "\n".join(lines)

    def verdict(self) -> str:
        close = [c for c in self.candidates[1:] if c.aic - self.best.aic < UNDECIDED]
        text = f"best readings: {label(self.best.readings)} (AIC {self.best.aic:.4g}, chi2 {self.best.chi2:.4g}, k {self.best.k})"
        if close:
            text += (f"; {len(close)} other combination(s) within dAIC {UNDECIDED:g}, which the targets cannot tell apart: "
                     + "; ".join(label(c.readings) for c in close))
        return text

    def text(self) -> str:
        lines = [f"readings compared over {len(self.candidates)} combinations, {self.n_targets} fitted targets each "
                 "(AIC = chi2 + 2 k, k the free settings the model responds to; best first):", self.markdown(),
                 self.verdict(), "", "the best combination's fit:", self.best.calibration.text()]
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"readings": self.readings, "criterion": "AIC = chi2 + 2 k", "best": self.best.readings,
                "table": json.loads(self.table().to_json(orient="records")), "verdict": self.verdict(),
                "best_fit": self.best.calibration.to_dict()}

    def write(self, out: str | Path, set_name: str | None = None) -> list[Path]:
        """readings.csv and readings.json, the best combination's fit files in `out` (as a single
        calibration writes them), and each combination's fit.json under readings/."""
        from ..files import atomic_write, output_dir, write_csv

        out = Path(out)
        written = [write_csv(self.table(), out / "readings.csv", index=False),
                   atomic_write(out / "readings.json", json.dumps(self.to_dict(), indent=2, default=str) + "\n")]
        written += self.best.calibration.write(out, set_name)
        for c in self.candidates:
            folder = output_dir(out / "readings" / slug(c.readings))
            written.append(atomic_write(folder / "fit.json", json.dumps(c.calibration.to_dict(), indent=2, default=str) + "\n"))
        return written
