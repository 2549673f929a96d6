"""The floor of the core's numerics (not part of the tests): runs the core's `step_costs`
example (crates/rockdrill-core/examples/step_costs.rs) `--repeat` times. Each run times one
right-hand side, one Jacobian (the dual pass), one Newton-matrix factorisation and one solve
(the core's own NewtonLu) over states of a real run, counts them over `--duration` s of the
reference drill (restitution contact, as engine.py) and times that run; the floor is the sum of
counts x costs, the time no integrator setting can go below at this step count. Prints medians
and the floor's share of the run (taken within each run, so that the load cancels).

    python benchmarks/floor.py [--duration 3] [--repeat 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CMD = ["cargo", "run", "--release", "--quiet", "-p", "rockdrill-core", "--example", "step_costs", "--"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    subprocess.run(CMD[:-1], cwd=ROOT, check=True, capture_output=True)  # the build, outside the timing
    load = os.getloadavg()[0]
    runs = [json.loads(subprocess.run([*CMD, str(a.duration)], cwd=ROOT, check=True, capture_output=True, text=True).stdout)
            for _ in range(a.repeat)]
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    med["floor_share_median"] = statistics.median(r["floor_s"] / r["run_s"] for r in runs)
    med["load_average_start"], med["load_average_end"] = load, os.getloadavg()[0]
    if a.json:
        print(json.dumps(med))
        return
    per_step = lambda k: med[k] / med["steps"]  # noqa: E731
    print(f"{a.duration:g} s of the reference drill (restitution), {a.repeat} runs, load average {load:.1f} -> {med['load_average_end']:.1f}")
    print(f"  per call: right-hand side {med['rhs_s'] * 1e9:.0f} ns, Jacobian {med['jacobian_s'] * 1e6:.2f} us, "
          f"factorisation {med['lu_factor_s'] * 1e9:.0f} ns, solve {med['lu_solve_s'] * 1e9:.0f} ns")
    print(f"  per step ({med['steps']:.0f} steps): {per_step('rhs_evaluations'):.2f} right-hand sides, {per_step('jacobian_evaluations'):.3f} "
          f"Jacobians, {per_step('lu_factorisations'):.3f} factorisations, {per_step('lu_solves'):.2f} solves")
    print(f"  floor {med['floor_s']:.3f} s against the run's {med['run_s']:.3f} s: {med['floor_share_median']:.0%} of it (median of runs)")


if __name__ == "__main__":
    main()
