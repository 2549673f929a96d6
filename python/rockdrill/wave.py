"""`blow`: one blow of the drill steel as 1-D stress waves, without the hydraulics.

    import rockdrill as rd
    b = rd.blow("reference", 10.0)
    b.metrics()["transfer_efficiency"], b.gauge, b.energy
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from . import _core
from .errors import ParameterError, SimulationError
from .params import ParameterSet, load
from .result import headed

# The contract of `rockdrill blow --json` (display units in the names).
BLOW_KEYS = (
    "rebound_velocity_m_s", "energy_to_rock_J", "transfer_efficiency", "transfer_efficiency_with_rebound",
    "penetration_mm", "peak_force_kN", "contact_time_ms", "peak_shank_stress_MPa",
)

# core key (SI) -> (metric key, factor)
_FROM_CORE = {
    "impact_velocity_m_s": ("impact_velocity_m_s", 1.0),
    "impact_energy_J": ("impact_energy_J", 1.0),
    "rebound_velocity_m_s": ("rebound_velocity_m_s", 1.0),
    "energy_to_rock_J": ("energy_to_rock_J", 1.0),
    "transfer_efficiency": ("transfer_efficiency", 1.0),
    "transfer_efficiency_with_rebound": ("transfer_efficiency_with_rebound", 1.0),
    "penetration_m": ("penetration_mm", 1e3),
    "peak_rock_force_N": ("peak_force_kN", 1e-3),
    "peak_contact_force_N": ("peak_contact_force_kN", 1e-3),
    "contact_time_s": ("contact_time_ms", 1e3),
    "peak_shank_stress_Pa": ("peak_shank_stress_MPa", 1e-6),
    "incident_energy_J": ("gauge_incident_energy_J", 1.0),
    "reflected_energy_J": ("gauge_reflected_energy_J", 1.0),
    "duration_s": ("duration_ms", 1e3),
}


class BlowResult:
    """What one blow gives: metrics, the energy account, the strain-gauge trace."""

    def __init__(self, params: ParameterSet, classical: bool, raw: dict):
        self.params = params
        self.classical = classical
        self._raw = raw
        self.energy: dict[str, float] = dict(raw["energy"])
        self.steel: dict[str, Any] = dict(raw["steel"])

    def metrics(self) -> dict[str, Any]:
        r = self._raw
        m: dict[str, Any] = {name: r[key] * f for key, (name, f) in _FROM_CORE.items()}
        e = self.energy
        scale = e["initial_J"] + abs(e["external_work_J"])  # 0 when the impact's energy underflows (1e-300 m/s)
        m["energy_balance_error"] = abs(e["residual_J"]) / scale if scale > 0 else math.nan
        m["piston_internal_energy_J"] = e["piston_internal_J"]
        m["string_residual_energy_J"] = e["string_waves_J"]
        m["secondary_impacts"] = int(r["secondary_impacts"])
        m["separated"] = bool(r["separated"])
        m["gauge_position_mm"] = r["gauge_position_m"] * 1e3
        m["classical"] = self.classical
        m["parameter_set"] = self.params.name
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in m.items()}

    @property
    def gauge(self):
        """The virtual strain gauge through the blow: strain, force and stress, the incident
        (toward the rock) and reflected waves, the particle velocity."""
        import pandas as pd

        r = self._raw
        area = r["gauge_area_m2"]
        force = r["gauge_forward"] + r["gauge_backward"]
        df = pd.DataFrame({
            "time": r["gauge_time"], "strain": r["gauge_strain"], "force": force, "stress": force / area,
            "incident_force": r["gauge_forward"], "reflected_force": r["gauge_backward"], "velocity": r["gauge_velocity"],
        })
        df.attrs["units"] = {"time": "s", "strain": "", "force": "N", "stress": "Pa", "incident_force": "N",
                             "reflected_force": "N", "velocity": "m/s"}
        return df

    def write(self, out_dir: str | Path) -> list[Path]:
        """The gauge trace (CSV with `name [unit]` headers, and Parquet), the metrics (JSON) and a
        plot of the incident and reflected waves (PNG), each written whole or not at all into the
        folder, locked while this writes (`rockdrill.files`)."""
        from .files import atomic_write, locked_output, write_csv, write_figure, write_parquet
        from .plots import plot_gauge_waves

        with locked_output(out_dir) as out:
            h = headed(self.gauge)
            written = [write_csv(h, out / "gauge.csv", index=False), write_parquet(h, out / "gauge.parquet", index=False),
                       atomic_write(out / "blow.json", json.dumps(self.metrics(), indent=2) + "\n")]
            ax = plot_gauge_waves(self)
            ax.figure.tight_layout()
            written.append(write_figure(ax.figure, out / "waves.png", dpi=100))
            import matplotlib.pyplot as plt

            plt.close(ax.figure)
            return written


def blow(params: ParameterSet | str | Path = "reference", velocity_m_s: float = 10.0, *, classical: bool = False,
         max_window: float = 10e-3) -> BlowResult:
    """Strikes the drill steel of `params` once at `velocity_m_s` (the piston's impact velocity),
    with no hydraulics. `classical`: a uniform piston of d2 and the piston mass on the shank
    alone, the shank on the rock (no rod, coupling, bit mass or feed). The waves run until the
    piston has left for good or `max_window` seconds have passed."""
    ps = params if isinstance(params, ParameterSet) else load(params)
    for name, v in (("velocity", velocity_m_s), ("max_window", max_window)):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ParameterError(name, v, "must be a number")
    try:
        raw = _core.blow(ps.vector(), float(velocity_m_s), bool(classical), float(max_window))
    except _core.CoreParameterError as e:
        _, name, value, rule = e.args
        raise ParameterError(name, value, rule, ps.source) from None
    except _core.CoreSimulationError as e:
        raise SimulationError(e.args[0], e.args[1], {}) from None
    return BlowResult(ps, bool(classical), raw)
