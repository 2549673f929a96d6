"""
# A study on a Dask cluster

Every study runs its designs through one executor: a local process pool by default, or a Dask
cluster. Here a `LocalCluster` on this machine stands in for a real one; on a cluster you would
give its scheduler's address instead (`rockdrill sweep ... --scheduler tcp://HOST:8786`, or
`DaskExecutor("tcp://HOST:8786")`). The rows are the same whichever executor ran them.
"""

# %%
# ## Start a cluster
#
# Two single-threaded workers, no dashboard. They are threads of this
# process (`processes=False`), which is enough here since the core releases the GIL while it
# simulates; a script of your own may use worker processes (the default) inside an
# `if __name__ == "__main__":` block. (Needs the extra: `pip install "rockdrill[dask]"`.)
from distributed import Client, LocalCluster

cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None)
client = Client(cluster)
print(client)

# %%
# ## Sweep the HP accumulator's pre-charge on it
#
# The paper's second study: the HP pre-charge `P_H` at 6, 7 and 8 MPa. Each design stops at its
# steady state; the study table says how far each ran.
from rockdrill.studies import DaskExecutor, grid, sweep

executor = DaskExecutor(client)
study = sweep(grid(["P_H=6,7,8"]), "reference", {"duration": 3.0}, executor=executor, progress=False)
print(study)
print(study.table[["P_H", "impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "stroke_mm", "simulated_s"]].to_string(index=False))

# %%
# ## The same rows serially
#
# The executor changes where the designs run, not what they give:
serial = sweep(grid(["P_H=6,7,8"]), "reference", {"duration": 3.0}, executor="serial", progress=False)
same = (serial.table["impact_velocity_m_s"].to_numpy() == study.table["impact_velocity_m_s"].to_numpy()).all()
print("identical impact velocities:", bool(same))

# %%
# A higher pre-charge raises the impact velocity, frequency and stroke a little (+0.2 % in
# velocity from 6 to 8 MPa), the direction the paper reports.
import matplotlib.pyplot as plt

from rockdrill.studies.plots import plot_metrics

fig = plot_metrics(study, "P_H")
plt.show()

executor.close()
client.close()
cluster.close()
