"""Engine benchmark (not part of the tests): the reference drill on one core with the Rust core,
and the same equations in the peers a Python user has, over the same window and tolerance, in
this process:

- compiled peers (`--peers`): the NumPy reference model's equations compiled with numba
  (numba_model.py; the `bench` extra: numba, scikit-sundae), right-hand side and finite-difference
  Jacobian, driven by scipy's LSODA (`numba-LSODA`) and by SUNDIALS CVODE (`numba-CVODE`); and
  the same equations in C integrated by SUNDIALS CVODE in C (`C-CVODE`, c_cvode.py: the system's
  C compiler and Debian's libsundials-dev, built here on first use); each run follows a run of
  the core, and the ratios are taken pair by pair (wall and CPU time);
- pure-Python peers (`--methods`, none by default: each takes minutes): scipy's solve_ivp on the
  NumPy model itself, run once after the core's runs.

Each peer is first checked: the parameter set's named choices against the readings it implements,
and its equations against the NumPy model at random states in every combination of those readings
(the largest relative difference is reported); one line and exit code 2 for a reading it does not
implement or a difference beyond 1e-9. Prints the times, the ratios, the
step counts and the metric agreement; --json prints one object.

    python benchmarks/engine.py [--params reference] [--duration 3] [--repeat 5] [--peers numba-LSODA,numba-CVODE,C-CVODE] [--methods BDF,LSODA] [--json]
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


PEERS = ("numba-LSODA", "numba-CVODE", "C-CVODE")


def rust_run(params, duration, rtol, atol):
    t0, c0 = time.perf_counter(), time.process_time()
    result = rd.simulate(params, duration=duration, output_interval=None, rtol=rtol, atol=atol)
    return time.perf_counter() - t0, time.process_time() - c0, result


def peer_run(name, params, duration, rtol, atol):
    c0 = time.process_time()
    if name == "numba-LSODA":
        s = scipy_engine.run(params, duration, "LSODA", rtol, atol, compiled=True)
    elif name == "numba-CVODE":
        s = scipy_engine.run_cvode(params, duration, rtol, atol)
    else:
        s = c_cvode().run(params, duration, rtol, atol)
    return {**s, "cpu_s": time.process_time() - c0}


def c_cvode():
    import c_cvode as c

    return c


def checked_peer(name, params) -> dict:
    """Refuses a parameter set with a reading the peer does not implement, and a peer whose
    equations differ from the NumPy model's by more than scipy_engine.EQUATIONS_TOLERANCE in any
    combination of the readings it implements (one line each, exit 2); returns that check
    (scipy_engine.check_transcription)."""
    if name not in PEERS:
        raise SystemExit(f"--peers: unknown peer {name!r} ({', '.join(PEERS)})")
    try:
        if name == "C-CVODE":
            c = c_cvode()
            readings, check = c.readings(), c.check
        else:
            import numba_model

            readings, check = numba_model.READINGS, numba_model.check
    except ImportError as e:
        raise SystemExit(f"{name}: {e} (the peers need the bench extra: pip install '.[bench]')") from None
    scipy_engine.refuse_unknown_readings(name, readings, params)
    checked = check(params)
    if not checked["largest"] <= scipy_engine.EQUATIONS_TOLERANCE:
        where = ", ".join(f"{k} = {v}" for k, v in checked["readings"].items())
        raise SystemExit(f"{name}: its equations differ from the NumPy model's by {checked['largest']:.2e} at random states "
                         f"with {where} (at most {scipy_engine.EQUATIONS_TOLERANCE:g}): the transcription is wrong")
    return checked


def peer_report(s, rust_m, tail):
    imp = [i for i in s["impacts"] if i[2]]
    m = scipy_engine.tail_metrics([i[0] for i in imp], [i[1] for i in imp], tail)
    counts = {k: s[k] for k in ("jacobians", "setups", "error_test_failures", "newton_iterations", "newton_failures") if s.get(k)}
    return {"wall_s": s["wall_s"], "steps": s["steps"], "rhs_evaluations": s["nfev"], **counts, "finished": s["finished"], **m,
            "impact_velocity_diff": m["impact_velocity_m_s"] / rust_m["impact_velocity_m_s"] - 1,
            "frequency_diff": m["frequency_Hz"] / rust_m["frequency_Hz"] - 1}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", default="reference", help="the parameter set (a built-in name or a TOML file)")
    ap.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    ap.add_argument("--repeat", type=int, default=5, help="pairs of (core, peer) runs (medians are reported)")
    ap.add_argument("--peers", default=",".join(PEERS), help="compiled peers, or '' for none")
    ap.add_argument("--methods", default="", help="pure-Python solve_ivp methods (BDF, Radau, LSODA), run once")
    ap.add_argument("--tail", type=int, default=20, help="blows compared at the end of the window")
    ap.add_argument("--rtol", type=float, default=None, help="relative tolerance of every engine (default: the core's)")
    ap.add_argument("--atol", type=float, default=None, help="absolute tolerance of every engine (default: the core's)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    # the peers integrate the NumPy reference's equations, whose blow is the restitution
    # contact: the core runs the same (the wave contact's own cost: benchmarks/waves.py)
    try:
        params = rd.load_params(a.params).replace(contact_model="restitution")
    except rd.ParameterError as e:  # one line, exit code 2
        print(f"error: --params: {e}", file=sys.stderr)
        raise SystemExit(2) from None
    rtol, atol = rd.default_tolerances()
    rtol, atol = a.rtol or rtol, a.atol or atol
    peers = [x for x in a.peers.split(",") if x]
    try:
        agreement = {name: checked_peer(name, params) for name in peers}
    except SystemExit as e:  # one line, exit code 2: a peer that cannot run this parameter set
        print(f"error: {e}", file=sys.stderr)
        raise SystemExit(2) from None
    for name in peers:  # compile (numba caches to disk, the C peer builds once) and load outside the timing
        peer_run(name, params, 0.01, rtol, atol)
    load = os.getloadavg()[0]
    rust_t, rust_cpu, runs = [], [], {name: [] for name in peers}
    r = None
    for _ in range(a.repeat):
        for name in peers or [None]:
            t, cpu, r = rust_run(params, a.duration, rtol, atol)
            rust_t.append(t)
            rust_cpu.append(cpu)
            if name is not None:
                runs[name].append((t, cpu, peer_run(name, params, a.duration, rtol, atol)))
    med = statistics.median(rust_t)
    prim = r.impacts[r.impacts.primary]
    rust_m = scipy_engine.tail_metrics(prim.time, prim.velocity, a.tail)
    report = {"duration_s": a.duration, "rtol": rtol, "atol": atol, "load_average_start": load,
              "rust": {"median_s": med, "min_s": min(rust_t), "max_s": max(rust_t), "runs": len(rust_t),
                       "cpu_median_s": statistics.median(rust_cpu),
                       "steps": r.stats["steps"], "rhs_evaluations": r.stats["rhs_evaluations"],
                       "jacobian_setups": r.stats["jacobian_setups"], "newton_iterations": r.stats["newton_iterations"],
                       "error_test_failures": r.stats["error_test_failures"], "newton_failures": r.stats["newton_failures"],
                       **rust_m},
              "peers": {}, "scipy": {}}
    for name, pairs in runs.items():
        ratios = [s["wall_s"] / t for t, _, s in pairs]
        cpu_ratios = [s["cpu_s"] / c for _, c, s in pairs]
        walls = [s["wall_s"] for _, _, s in pairs]
        report["peers"][name] = {**peer_report(pairs[-1][2], rust_m, a.tail), "wall_s": statistics.median(walls),
                                 "min_s": min(walls), "max_s": max(walls), "runs": len(walls),
                                 "cpu_median_s": statistics.median(s["cpu_s"] for _, _, s in pairs),
                                 "ratio_to_rust": statistics.median(ratios), "ratio_min": min(ratios), "ratio_max": max(ratios),
                                 "cpu_ratio_to_rust": statistics.median(cpu_ratios),
                                 "equations_vs_numpy_model": agreement[name]["largest"],
                                 "readings_checked": agreement[name]["combinations"],
                                 "equations_worst_readings": agreement[name]["readings"]}
    report["load_average_end"] = os.getloadavg()[0]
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
    print(f"{a.duration:g} s of the reference drill, rtol {rtol:g}, atol {atol:g}, load average {load:.1f} -> {report['load_average_end']:.1f}")
    print(f"  rust core (diffsol BDF): median {med:.3f} s over {len(rust_t)} runs (min {min(rust_t):.3f}, max {max(rust_t):.3f}); "
          f"{r.stats['steps']} steps, {r.stats['jacobian_setups']} Jacobian setups; v_i {rust_m['impact_velocity_m_s']:.4f} m/s, "
          f"f {rust_m['frequency_Hz']:.3f} Hz (last {rust_m['blows']} blows)")
    for k, v in report["peers"].items():
        print(f"  {k:12s}: median {v['wall_s']:8.2f} s ({v['ratio_to_rust']:6.1f} x rust, pairs {v['ratio_min']:.1f}..{v['ratio_max']:.1f}; "
              f"CPU {v['cpu_ratio_to_rust']:.1f} x); {v['steps']} steps, {v['rhs_evaluations']} right-hand sides; "
              f"v_i {v['impact_velocity_diff']:+.2e}, f {v['frequency_diff']:+.2e} relative to rust; "
              f"equations within {v['equations_vs_numpy_model']:.1e} of the NumPy model "
              f"in {v['readings_checked']} combinations of readings")
    for k, v in report["scipy"].items():
        print(f"  scipy {k:6s}: {v['wall_s']:8.2f} s  ({v['ratio_to_rust']:7.1f} x rust); {v['steps']} steps; "
              f"v_i {v['impact_velocity_diff']:+.2e}, f {v['frequency_diff']:+.2e} relative to rust")
    if every:
        print(f"  speedup vs the strongest peer ({report['strongest_peer']}): {report['speedup_vs_strongest_peer']:.1f} x")


if __name__ == "__main__":
    main()
