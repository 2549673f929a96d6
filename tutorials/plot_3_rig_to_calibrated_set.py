"""
# From a rig recording to a calibrated set

A rig records the piston's travel (a laser) and the chamber pressures. Here the recording is
**generated**: the simulator runs a drill whose discharge coefficient we pretend not to know
(0.66, where the reference set assumes the paper's 0.6) and degrades its curves as a rig's front
end would (anti-alias filter, noise, quantisation, clock jitter, a few missing samples). We read
it back, compare it with the reference drill, and fit the discharge coefficient to it.
"""

# %%
# ## Make the recording
#
# `rockdrill generate-recording` writes a CSV (or MAT, TDMS, UFF, MDF4) in the rig's units (mm,
# bar); the file says it is generated, and so does every output made from it.
import subprocess
import sys

subprocess.run([sys.executable, "-m", "rockdrill", "generate-recording", "rig.csv", "--set", "discharge_coefficient=0.66",
                "--duration", "0.4", "--seed", "3"], check=True)

# %%
# ## Read and analyse it
#
# The analysis reads each blow as the simulator reports its own: impact velocity, frequency,
# stroke, pressure peaks, valve switching, each with its blow-to-blow spread.
import matplotlib.pyplot as plt

import rockdrill as rd
from rockdrill.rig import analyze, read
from rockdrill.rig.compare import compare, plot_overlays

reference = rd.load_params("reference")
rec = read("rig.csv")
blows, summary = analyze(rec, reference["piston_mass_kg"])
print(f"{rec.label} recording at {rec.rate:.0f} Hz: {summary['blows']} blows")
print({k: round(summary[k], 3) for k in ("impact_velocity_m_s", "frequency_Hz", "stroke_mm")})

# %%
# ## The reference drill against it
#
# The model is read by the same analysis from its curves sampled like the rig, so the two are
# compared field by field (`rockdrill compare-rig rig.csv reference`).
table, rig, model, model_rec = compare(rec, reference, duration=0.4)
print(table[["metric", "rig", "model", "relative"]].to_string(index=False))
fig = plot_overlays(rec, model_rec)
plt.show()

# %%
# ## Fit the discharge coefficient
#
# Least squares on the blow metrics, each residual in rig spreads; the fitted value comes with a
# standard uncertainty from the Jacobian (`rockdrill calibrate rig.csv --free
# discharge_coefficient=0.5:0.8 --out fitted.toml`).
from rockdrill.rig.calibrate import Free, calibrate

fit = calibrate(rec, reference, [Free.parse("discharge_coefficient=0.5:0.8", reference)], max_evaluations=20)
value, sigma = fit.values["discharge_coefficient"], fit.uncertainty["discharge_coefficient"]
print(f"discharge coefficient {value:.4f} +- {sigma:.4f} (truth 0.66), cost {fit.cost_before:.3g} -> {fit.cost_after:.3g}, "
      f"{fit.evaluations} model runs; problems: {list(fit.problems) or 'none'}")

# %%
# ## The calibrated set
#
# The fitted value enters a new parameter set with provenance `calibrated` and a note saying
# what it was fitted to; write it as a drill file to use it like any other set.
from pathlib import Path

entry = fit.params.entries["discharge_coefficient"]
print(entry.provenance, "|", entry.note)
Path("calibrated.toml").write_text(fit.params.to_toml())
print(rd.load_params("calibrated.toml"))
