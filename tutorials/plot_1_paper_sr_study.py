"""
# The paper's S_R study

The paper varies the return-signal advance `S_R` (how far the piston travels on its return before
the return signal port opens) over 26.5, 28.5 and 30.5 mm and reports the impact velocity,
frequency and impact power. Here the same three designs run on the reference drill, each stopping
once its blows are steady, and their metrics are set beside the paper's.
"""

# %%
# ## Run the sweep
#
# `grid` reads the same `NAME=VALUES` items as `rockdrill sweep`; the bare numbers under the
# paper's symbol `S_R` are in mm. Each design stops at its steady state (24 blows alike to
# 0.2 %): about 0.9 s of simulated time instead of the paper's 3 s, within 0.5 % of it.
# The command line does the same with `rockdrill sweep S_R=26.5,28.5,30.5 --plots runs/sr`.
import matplotlib.pyplot as plt

from rockdrill.studies import grid, sweep
from rockdrill.studies.paper import PAPER_SR
from rockdrill.studies.plots import plot_metrics

study = sweep(grid(["S_R=26.5,28.5,30.5"]), "reference", {"duration": 3.0}, executor="serial", progress=False)
columns = ["S_R", "impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "stroke_mm", "simulated_s"]
print(study.table[columns].to_string(index=False))

# %%
# ## Beside the paper
#
# The paper's table is shipped with rockdrill (`rockdrill.studies.paper.PAPER_SR`, read from the
# calibration targets `paper-sr`). The relative differences:
for row in study.table.itertuples():
    v, f, p = PAPER_SR[row.S_R]
    print(f"S_R {row.S_R:4.1f} mm: velocity {row.impact_velocity_m_s / v - 1:+.1%}, "
          f"frequency {row.frequency_Hz / f - 1:+.1%}, power {row.impact_power_kW / p - 1:+.1%}")

# %%
# The model has the paper's trends in stroke and frequency (a longer advance gives a longer stroke
# and fewer blows) but not its level: the impact velocity is 14-16 % low and the power 21-27 % low,
# and the power falls steadily with S_R where the paper's peaks at 28.5 mm. The figure puts the
# paper's points (grey squares) beside each metric the paper reports.
fig = plot_metrics(study, "S_R")
plt.show()
