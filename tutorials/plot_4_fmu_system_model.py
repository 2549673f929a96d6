"""
# The drill as an FMU in a system model

A system model puts the drill among the rest of the rig: the carrier's pump, the hoses, the feed.
rockdrill exports the drill as a co-simulation FMU (FMI 2.0 or 3.0, the Rust core inside, no
Python at run time) that any FMI host can run. Here the host is [FMPy](https://github.com/CATIA-Systems/FMPy)
and the rest of the rig is a few lines of Python: a pressure-compensated pump feeding the drill
through a hose. The drill's input is the flow it receives; its output, among others, the
pressure at its supply port.
"""

# %%
# ## Export and inspect the FMU
#
# `rockdrill export-fmu reference --out drill.fmu` does the same from the command line.
import fmpy
import matplotlib.pyplot as plt
import numpy as np
from fmpy.fmi2 import FMU2Slave

import rockdrill as rd
from rockdrill.fmu import export

export(rd.load_params("reference"), "drill.fmu")
md = fmpy.read_model_description("drill.fmu")
vr = {v.name: v.valueReference for v in md.modelVariables}
print([v.name for v in md.modelVariables if v.causality in ("input", "output")])

# %%
# ## The rest of the rig
#
# The pump delivers up to 150 L/min and cuts its flow back between 17 and 19 MPa (a pressure
# compensator); 2 L of hose (oil at 700 MPa bulk modulus) between pump and drill store oil, and
# the hose loses 1 MPa at 140 L/min (laminar). The hose pressure is the host's state,
# integrated over each communication step of 0.1 ms.
Q_MAX, P_CUT, P_ZERO = 150 / 6e4, 17e6, 19e6
V_HOSE, BETA, R_HOSE = 2e-3, 700e6, 1e6 / (140 / 6e4)


def pump_flow(p):
    return Q_MAX * float(np.clip((P_ZERO - p) / (P_ZERO - P_CUT), 0.0, 1.0))


def run(connected: bool, stop=0.5, dt=1e-4):
    unzipped = fmpy.extract("drill.fmu")
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="drill")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    p_hose, t, rows = 0.0, 0.0, []
    outputs = [vr[n] for n in ("supply_pressure_Pa", "piston_position_m", "blow_frequency_Hz", "impact_power_W")]
    while t < stop - 1e-12:
        p_supply, x, f, power = fmu.getReal(outputs)
        q_line = (p_hose - p_supply) / R_HOSE
        if connected:
            fmu.setReal([vr["supply_flow_m3_s"]], [max(q_line, 0.0)])
            p_hose += dt * BETA / V_HOSE * (pump_flow(p_hose) - max(q_line, 0.0))
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
        t += dt
        rows.append((t, p_supply, p_hose, x, f, power))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(rows)


own = run(connected=False)  # the input unconnected: the drill's own constant 140 L/min pump
rig = run(connected=True)

# %%
# ## What the pump and hose change
#
# With its own constant-flow pump the drill's supply settles where its consumption meets 140
# L/min; the compensated pump holds it lower, and the blows come less often.
for name, r in (("constant 140 L/min", own), ("compensated pump + hose", rig)):
    late = r[:, 0] > 0.3
    print(f"{name}: supply {r[late, 1].mean() / 1e6:.2f} MPa, blow frequency {r[-1, 4]:.1f} Hz, "
          f"impact power {r[-1, 5] / 1e3:.2f} kW")

fig, (a, b) = plt.subplots(2, sharex=True, figsize=(8, 5))
for name, r in (("constant 140 L/min", own), ("compensated pump + hose", rig)):
    a.plot(r[:, 0], r[:, 1] / 1e6, lw=0.8, label=name)
    b.plot(r[:, 0], r[:, 3] * 1e3, lw=0.8, label=name)
a.plot(rig[:, 0], rig[:, 2] / 1e6, lw=0.8, ls="--", label="hose, pump end")
a.set_ylabel("pressure [MPa]")
b.set_ylabel("piston displacement [mm]")
b.set_xlabel("time [s]")
a.legend(fontsize=8)
plt.show()
