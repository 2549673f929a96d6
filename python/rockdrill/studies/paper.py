"""The paper's S_R table, read from the shipped targets `paper-sr` so that the paper's numbers live in one place
(the calibration against them is `rockdrill calibrate-metrics paper-sr`)."""

from __future__ import annotations

from ..calibration import load_targets
from ..params import convert


def sr_table() -> dict[float, tuple[float, float, float]]:
    """S_R [mm] -> (impact velocity m/s, frequency Hz, impact power kW), the paper's simulation."""
    out = {}
    for point in load_targets("paper-sr").points:
        v = {t.metric: t.value for t in point.targets}
        sr_mm = round(convert("S_R", point.changes["S_R"]) * 1e3, 6)
        out[sr_mm] = (v["impact_velocity_m_s"], v["frequency_Hz"], v["impact_power_kW"])
    return out


PAPER_SR = sr_table()
