"""FMU against the native core: wall time of 1 s of the reference drill, side by side.

The native run is the core's own driver (`rockdrill.simulate`, no time series; its reported
core time). The FMU run is the exported FMI 2.0 FMU driven through FMPy's low-level API: only
the loop of doStep calls is timed (instantiation and initialisation are not), at each
communication step, with one getReal of the outputs after every step as a host would. Runs
alternate (native, FMU at every step, ...) so that a slow phase of the shared machine hits
both; the table gives medians and the ratio to the native median.

    python benchmarks/fmu.py [--repeat 5] [--steps 1e-2,1e-3,1e-4,1e-5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import fmpy
from fmpy.fmi2 import FMU2Slave

import rockdrill as rd
from rockdrill.fmu import export

OUTPUTS = ["supply_pressure_Pa", "piston_position_m", "impact_velocity_m_s", "impact_power_W"]


def native_run(params) -> float:
    r = rd.simulate(params, duration=1.0, output_interval=None)
    return r.metrics()["wall_time_s"]


def fmu_run(unzipped: str, md, step: float) -> float:
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    refs = [v.valueReference for v in md.modelVariables if v.name in OUTPUTS]
    n = round(1.0 / step)
    started = time.perf_counter()
    for k in range(n):
        fmu.doStep(k * step, step)
        fmu.getReal(refs)
    wall = time.perf_counter() - started
    fmu.terminate()
    fmu.freeInstance()
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--steps", default="1e-2,1e-3,1e-4,1e-5")
    args = ap.parse_args()
    steps = [float(s) for s in args.steps.split(",")]
    params = rd.load_params("reference")
    with tempfile.TemporaryDirectory() as d:
        path = export(params, Path(d) / "drill.fmu", 2)
        unzipped = fmpy.extract(str(path), str(Path(d) / "x"))
        md = fmpy.read_model_description(unzipped)
        native_run(params)  # warm up
        times: dict[str, list[float]] = {"native": [], **{f"{s:g}": [] for s in steps}}
        for _ in range(args.repeat):
            times["native"].append(native_run(params))
            for s in steps:
                times[f"{s:g}"].append(fmu_run(unzipped, md, s))
    base = statistics.median(times["native"])
    print(f"1 s of the reference drill, medians of {args.repeat} alternating runs")
    print("| run | communication step | wall time | ratio to native |")
    print("|---|---|---|---|")
    print(f"| native core | — | {base:.3f} s | 1 |")
    for s in steps:
        t = statistics.median(times[f"{s:g}"])
        print(f"| FMU (FMI 2.0, FMPy loop) | {s:g} s | {t:.3f} s | {t / base:.2f}× |")


if __name__ == "__main__":
    main()
