"""What a simulation returns: blows, impacts and time series as pandas tables (units in
`df.attrs["units"]`), the steady-state summary, the energy audit and the metrics contract."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from .figures import plot_names
from .outputs import summary_metrics
from .params import ParameterSet

# The metrics contract of `rockdrill simulate --json` (display units in the names).
METRIC_KEYS = (
    "impact_velocity_m_s", "impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm",
    "rebound_velocity_m_s", "peak_front_pressure_MPa", "peak_rear_pressure_MPa", "peak_signal_pressure_MPa",
    "mean_supply_pressure_MPa", "hydraulic_input_power_kW", "efficiency", "valve_switch_impact_ms",
    "valve_switch_return_ms", "energy_balance_error", "steady_blows",
    "energy_to_rock_J", "transfer_efficiency", "transfer_efficiency_with_rebound", "penetration_mm",
    "peak_shank_stress_MPa", "contact_time_ms",
)

# the steady metrics as the core declares them: summary key (SI) -> its output
_SUMMARY_METRICS = {o.name: o for o in summary_metrics()}

# every number `metrics()` gives (what studies can optimise, constrain or analyse)
METRIC_NAMES = tuple(o.key for o in _SUMMARY_METRICS.values()) + (
    "energy_balance_error", "steady_blows", "period", "blows", "simulated_s", "wall_time_s")


def check_metric(name: str, option: str) -> str:
    """`name` if it is a metric, else ParameterError naming the option and the closest metric."""
    from .errors import ParameterError

    if name in METRIC_NAMES:
        return name
    import difflib

    close = difflib.get_close_matches(str(name), METRIC_NAMES, n=1, cutoff=0.5)
    hint = f"did you mean {close[0]}?" if close else f"one of {', '.join(METRIC_NAMES)}"
    raise ParameterError(option, name, f"is not a metric; {hint}")


# how `Result.write` may write the time series -> the files it writes
SERIES_FORMATS = {"parquet": ("parquet",), "csv": ("csv",), "both": ("csv", "parquet")}


def _finite_or_none(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


# the strain gauge's columns (the core's order) and their units
GAUGE_UNITS = {"impact_time": "s", "primary": "", "time": "s", "force": "N", "strain": "", "incident_force": "N",
               "reflected_force": "N"}
# gauge columns with a few values, each many times (one per blow), worth a dictionary in Parquet
_GAUGE_REPEATED = ("impact_time", "primary", "time")


def header(name: str, unit: str | None) -> str:
    """A file's column header, `name [unit]` (`[-]` for a pure number)."""
    return f"{name} [{unit or '-'}]"


def headed(df) -> "Any":
    """A copy with `name [unit]` column headers (for files)."""
    units = df.attrs.get("units", {})
    return df.rename(columns={c: header(c, units.get(c)) for c in df.columns})


@dataclass(frozen=True)
class CycleState:
    """The drill's state at a defined phase of its cycle, taken from one run to start another
    (`simulate(start=...)`): `phase` "primary_impact" is just before a primary impact, which the
    started run strikes at t = 0. The states by name (SI, `names`/`values`: a state vector of
    another layout is refused, not misread), the valve's discrete mode, and the accumulators'
    oil-side pressures (a drill with other accumulators starts with the oil they hold at
    those pressures). Plain values: it pickles and goes into JSON (`as_dict`)."""

    phase: str
    names: tuple[str, ...]
    values: tuple[float, ...]
    valve: str
    accumulator_pressures_Pa: tuple[float, float]

    @classmethod
    def from_dict(cls, d: dict) -> "CycleState":
        return cls(str(d["phase"]), tuple(d["names"]), tuple(float(v) for v in d["values"]), str(d["valve"]),
                   tuple(float(v) for v in d["accumulator_pressures_Pa"]))

    def as_dict(self) -> dict:
        return {"phase": self.phase, "names": list(self.names), "values": list(self.values), "valve": self.valve,
                "accumulator_pressures_Pa": list(self.accumulator_pressures_Pa)}


@dataclass(frozen=True)
class EnergyAudit:
    """Input = tool + losses + change of stored energy, over [start_s, end_s]."""

    start_s: float
    end_s: float
    input_J: float
    tool_J: float
    losses: dict[str, float]
    storage: dict[str, float]
    residual_J: float
    closure_error: float

    @classmethod
    def from_core(cls, d: dict) -> "EnergyAudit":
        return cls(d["start_s"], d["end_s"], d["input_J"], d["tool_J"], dict(d["losses"]), dict(d["storage"]),
                   d["residual_J"], d["closure_error"])

    def table(self):
        import pandas as pd

        rows = [("hydraulic_input", "input", self.input_J), ("delivered_to_tool", "tool", self.tool_J)]
        rows += [(k, "loss", v) for k, v in self.losses.items()]
        rows += [(k, "storage change", v) for k, v in self.storage.items()]
        rows.append(("residual", "closure", self.residual_J))
        df = pd.DataFrame(rows, columns=["term", "kind", "energy"])
        df["share_of_input"] = df["energy"] / self.input_J if self.input_J else math.nan
        df.attrs["units"] = {"energy": "J", "share_of_input": ""}
        return df


class Result:
    """The outcome of one simulation."""

    def __init__(self, params: ParameterSet, options: dict, raw: dict, layout: dict):
        self.params = params
        self.options = options
        self._raw = raw
        self._layout = layout
        self.summary: dict[str, Any] = dict(raw["summary"])
        self.stats: dict[str, Any] = dict(raw["stats"])
        self.warnings: list[str] = list(raw["warnings"])
        self.audit = EnergyAudit.from_core(raw["audit_steady"]) if raw["audit_steady"] else None
        self.audit_run = EnergyAudit.from_core(raw["audit_run"])

    @cached_property
    def blows(self):
        """One row per blow cycle (previous primary impact to this one), SI units."""
        import pandas as pd

        fields = self._layout["blow_fields"]
        df = pd.DataFrame(self._raw["blows"], columns=[f for f, _ in fields])
        df["index"] = df["index"].astype(int)
        df["secondary_impacts"] = df["secondary_impacts"].astype(int)
        df["steady"] = False
        first = self.summary["steady_first_blow"]
        if first is not None:
            df.loc[first:, "steady"] = True
        df.attrs["units"] = {f: u for f, u in fields}
        return df

    @cached_property
    def impacts(self):
        """Every impact on the shank, primary and secondary."""
        import pandas as pd

        df = pd.DataFrame(self._raw["impacts"], columns=["time", "velocity", "rebound_velocity", "delivered_energy", "primary"])
        df.attrs["units"] = {"time": "s", "velocity": "m/s", "rebound_velocity": "m/s", "delivered_energy": "J", "primary": ""}
        return df

    @cached_property
    def series(self):
        """Every state and derived quantity at the output interval (None if none was asked)."""
        import pandas as pd

        if "series_data" not in self._raw:
            return None
        cols = self._raw["series_columns"]
        # the core's columns as they are (a DataFrame holds them without a copy; pyarrow writes them so)
        df = pd.DataFrame({"time": self._raw["series_time"], **dict(zip((c for c, _ in cols), self._raw["series_data"]))},
                          copy=False)
        df.attrs["units"] = {"time": "s", **{c: u for c, u in cols}}
        return df

    @cached_property
    def gauge(self):
        """The virtual strain gauge through every wave blow (None unless `simulate(gauge=True)`):
        one row per wave step, `impact_time` naming the blow, `time` from its impact, the axial
        force and strain at the gauge and its forward (incident) and backward (reflected) waves."""
        import pandas as pd

        if "gauge_data" not in self._raw:
            return None
        columns = dict(zip(GAUGE_UNITS, self._raw["gauge_data"]))
        df = pd.DataFrame(columns, copy=False)
        df.attrs["units"] = dict(GAUGE_UNITS)
        df.attrs["gauge_position_m"] = self._raw["gauge_position_m"]
        df.attrs["impedance_N_s_m"] = self._raw["gauge_impedance_N_s_m"]
        return df

    def gauge_energy(self):
        """Per wave blow, the energy its incident and reflected waves carry past the gauge,
        `(1/Z) int F^2 dt` of each (the stress-wave method of measuring impact energy)."""
        g = self.gauge
        if g is None:
            return None
        dt = g["time"].groupby(g["impact_time"]).diff().median()
        z = g.attrs["impedance_N_s_m"]
        parts = {"incident_energy": g["incident_force"] ** 2 * dt / z, "reflected_energy": g["reflected_force"] ** 2 * dt / z}
        import pandas as pd

        df = pd.DataFrame(parts).groupby(g["impact_time"]).sum()
        df.insert(0, "primary", g.groupby("impact_time")["primary"].first())
        df = df.reset_index()
        df.attrs["units"] = {"impact_time": "s", "primary": "", "incident_energy": "J", "reflected_energy": "J"}
        return df

    def __repr__(self) -> str:
        from .reprs import result_repr

        return result_repr(self)

    def _repr_html_(self) -> str:
        from .reprs import result_html

        return result_html(self)

    @property
    def steady(self) -> bool:
        return bool(self.summary["steady"])

    @cached_property
    def cycle(self) -> CycleState | None:
        """The state at the run's last primary impact (None if it struck none), from which
        another run may start: `simulate(params, start=r.cycle)`."""
        raw = self._raw.get("cycle")
        return None if raw is None else CycleState.from_dict(raw)

    def metrics(self) -> dict[str, Any]:
        """The steady-state metrics in display units (the `--json` contract and more)."""
        m: dict[str, Any] = {}
        for name, o in _SUMMARY_METRICS.items():
            m[o.key] = o.display(self.summary[name])
        m["energy_balance_error"] = self.audit.closure_error if self.audit else self.audit_run.closure_error
        # how many blows the metrics average: the steady window's, or the last blows without one
        m["steady_blows"] = int(self.summary["averaged"])
        m["steady_state"] = self.steady
        m["period"] = self.summary["period"]
        m["blows"] = len(self._raw["blows"])
        m["simulated_s"] = self.stats["end_time_s"]
        # the run ended when its blows met the stop's rule (`stop_at_steady`)
        m["stopped_at_steady"] = bool(self.stats["stopped_at_steady"])
        m["wall_time_s"] = self.stats["wall_time_s"]
        m["parameter_set"] = self.params.name
        m["warnings"] = self.warnings
        return {k: _finite_or_none(v) for k, v in m.items()}

    def to_json(self) -> str:
        return json.dumps(self.metrics(), indent=2)

    def write(self, out_dir: str | Path, plots="default", lock: bool = True, series_format: str = "parquet") -> list[Path]:
        """Blow table, impacts and energy audit (CSV with `name [unit]` headers, and Parquet), the
        time series and the strain gauge's traces (`series_format`: "parquet", the default, "csv"
        or "both"; a long series as CSV takes over ten times as long to write), the metrics
        and the figures `plots` asks for as PNG (`figures.plot_names`: "default", which is
        `figures.DEFAULT_PLOTS`, "all", "none", names; True is all, False none; each figure
        drawn once). Each file is written whole or not at all
        (`files.atomic_write`); a series or gauge file an earlier write left in the other format
        is removed if the folder's manifest lists it as written by rockdrill and unchanged since. The folder is locked while this writes (`lock=False`: the caller holds the
        lock)."""
        from .files import Manifest, OutputLock, atomic_write, output_dir, write_csv, write_parquet, write_series_parquet

        figures = plot_names(plots)
        if series_format not in SERIES_FORMATS:
            from .errors import ParameterError

            raise ParameterError("series_format", series_format, f"must be one of {', '.join(SERIES_FORMATS)}")
        out = output_dir(out_dir)
        held = OutputLock(out) if lock else None
        try:
            written = []
            tables = {"blows": self.blows, "impacts": self.impacts,
                      "energy_audit": self.audit.table() if self.audit else self.audit_run.table()}
            for name, df in tables.items():
                h = headed(df)
                written.append(write_csv(h, out / f"{name}.csv", index=False))
                written.append(write_parquet(h, out / f"{name}.parquet", index=False))
            series = {"series": (self.series, ()), "gauge": (self.gauge, _GAUGE_REPEATED)}
            for name, (df, repeated) in series.items():
                if df is None:
                    continue
                h = headed(df)
                formats = SERIES_FORMATS[series_format]
                if "csv" in formats:
                    written.append(write_csv(h, out / f"{name}.csv", index=False))
                if "parquet" in formats:
                    units = df.attrs["units"]
                    written.append(write_series_parquet(h, out / f"{name}.parquet", tuple(header(c, units[c]) for c in repeated)))
            written.append(atomic_write(out / "metrics.json", self.to_json() + "\n"))
            if figures and self.series is not None:
                from .plots import save_plots

                written.extend(save_plots(self, out, figures))
            # an earlier write's series or gauge in the other format (or from a run that had
            # one) would sit beside this run's as if it were this run's: removed if the manifest
            # says rockdrill wrote it and it is unchanged (a user's file of that name stays)
            manifest = Manifest(out)
            for name in series:
                for suffix in ("csv", "parquet"):
                    if out / f"{name}.{suffix}" not in written:
                        manifest.remove(f"{name}.{suffix}")
            manifest.record(written)
            return written
        finally:
            if held is not None:
                held.release()
