"""Engine benchmark (not part of the tests): the reference drill on one core with the Rust core,
and the same equations in the peers a Python user has, over the same window and tolerance, in
this process:

- compiled peers (`--peers`, the `bench` extra: numba, scikit-sundae): the NumPy reference
  model's equations compiled with numba (numba_model.py), right-hand side and finite-difference
  Jacobian, driven by scipy's LSODA (`numba-LSODA`) and by SUNDIALS CVODE (`numba-CVODE`);
  each run follows a run of the core, and the ratios are taken pair by pair;
- pure-Python peers (`--methods`, none by default: each takes minutes): scipy's solve_ivp on the
  NumPy model itself, run once after the core's runs.

Prints the times, the ratios and the metric agreement; --json prints one object.

    python benchmarks/engine.py [--duration 3] [--repeat 5] [--peers numba-LSODA,numba-CVODE] [--methods BDF,LSODA] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))

import rockdrill as rd  # noqa: E402
import scipy_engine  # noqa: E402


def rust_run(params, duration):
    t0 = time.perf_counter()
    result = rd.simulate(params, duration=duration, output_interval=None)
    return time.perf_counter() - t0, result


def peer_run(name, params, duration, rtol, atol):
    if name == "numba-LSODA":
        return scipy_engine.run(params, duration, "LSODA", rtol, atol, compiled=True)
    if name == "numba-CVODE":
        return scipy_engine.run_cvode(params, duration, rtol, atol)
    raise SystemExit(f"--peers: unknown peer {name!r} (numba-LSODA, numba-CVODE)")


def peer_report(s, rust_m, tail):
    imp = [i for i in s["impacts"] if i[2]]
    m = scipy_engine.tail_metrics([i[0] for i in imp], [i[1] for i in imp], tail)
    return {"wall_s": s["wall_s"], "steps": s["steps"], "rhs_evaluations": s["nfev"], "finished": s["finished"], **m,
            "impact_velocity_diff": m["impact_velocity_m_s"] / rust_m["impact_velocity_m_s"] - 1,
            "frequency_diff": m["frequency_Hz"] / rust_m["frequency_Hz"] - 1}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    ap.add_argument("--repeat", type=int, default=5, help="pairs of (core, peer) runs (medians are reported)")
    ap.add_argument("--peers", default="numba-LSODA,numba-CVODE", help="compiled peers, or '' for none")
    ap.add_argument("--methods", default="", help="pure-Python solve_ivp methods (BDF, Radau, LSODA), run once")
    ap.add_argument("--tail", type=int, default=20, help="blows compared at the end of the window")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    # the peers integrate the NumPy reference's equations, whose blow is the restitution
    # contact: the core runs the same (the wave contact's own cost: benchmarks/waves.py)
    params = rd.load_params("reference").replace(contact_model="restitution")
    rtol, atol = rd.default_tolerances()
    peers = [x for x in a.peers.split(",") if x]
    for name in peers:  # compile (numba caches to disk) and load outside the timing
        peer_run(name, params, 0.01, rtol, atol)
    rust_t, runs = [], {name: [] for name in peers}
    r = None
    for _ in range(a.repeat):
        for name in peers or [None]:
            t, r = rust_run(params, a.duration)
            rust_t.append(t)
            if name is not None:
                runs[name].append((t, peer_run(name, params, a.duration, rtol, atol)))
    med = statistics.median(rust_t)
    prim = r.impacts[r.impacts.primary]
    rust_m = scipy_engine.tail_metrics(prim.time, prim.velocity, a.tail)
    report = {"duration_s": a.duration, "rtol": rtol, "atol": atol,
              "rust": {"median_s": med, "min_s": min(rust_t), "max_s": max(rust_t), "runs": len(rust_t),
                       "steps": r.stats["steps"], "rhs_evaluations": r.stats["rhs_evaluations"],
                       "jacobian_setups": r.stats["jacobian_setups"], **rust_m},
              "peers": {}, "scipy": {}}
    for name, pairs in runs.items():
        ratios = [s["wall_s"] / t for t, s in pairs]
        walls = [s["wall_s"] for _, s in pairs]
        report["peers"][name] = {**peer_report(pairs[-1][1], rust_m, a.tail), "wall_s": statistics.median(walls),
                                 "min_s": min(walls), "max_s": max(walls), "runs": len(walls),
                                 "ratio_to_rust": statistics.median(ratios), "ratio_min": min(ratios), "ratio_max": max(ratios)}
    for method in [x for x in a.methods.split(",") if x]:
        s = scipy_engine.run(params, a.duration, method, rtol, atol)
        report["scipy"][method] = {**peer_report(s, rust_m, a.tail), "ratio_to_rust": s["wall_s"] / med}
    every = {**report["peers"], **{f"scipy {k}": v for k, v in report["scipy"].items()}}
    if every:
        best = min(every, key=lambda k: every[k]["wall_s"])
        report["strongest_peer"] = best
        report["speedup_vs_strongest_peer"] = every[best]["ratio_to_rust"]
    if a.json:
        print(json.dumps(report))
        return
    print(f"{a.duration:g} s of the reference drill, rtol {rtol:g}, atol {atol:g}")
    print(f"  rust core (diffsol BDF): median {med:.3f} s over {len(rust_t)} runs (min {min(rust_t):.3f}, max {max(rust_t):.3f}); "
          f"{r.stats['steps']} steps, {r.stats['jacobian_setups']} Jacobian setups; v_i {rust_m['impact_velocity_m_s']:.4f} m/s, "
          f"f {rust_m['frequency_Hz']:.3f} Hz (last {rust_m['blows']} blows)")
    for k, v in report["peers"].items():
        print(f"  {k:12s}: median {v['wall_s']:8.2f} s ({v['ratio_to_rust']:6.1f} x rust, pairs {v['ratio_min']:.1f}..{v['ratio_max']:.1f}); "
              f"{v['steps']} steps; v_i {v['impact_velocity_diff']:+.2e}, f {v['frequency_diff']:+.2e} relative to rust")
    for k, v in report["scipy"].items():
        print(f"  scipy {k:6s}: {v['wall_s']:8.2f} s  ({v['ratio_to_rust']:7.1f} x rust); {v['steps']} steps; "
              f"v_i {v['impact_velocity_diff']:+.2e}, f {v['frequency_diff']:+.2e} relative to rust")
    if every:
        print(f"  speedup vs the strongest peer ({report['strongest_peer']}): {report['speedup_vs_strongest_peer']:.1f} x")


if __name__ == "__main__":
    main()
