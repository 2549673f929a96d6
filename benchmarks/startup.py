"""Start-up benchmark (not part of the tests): the whole `rockdrill` process, as a user waits for
it, for this checkout's install and a baseline install, run pair by pair (baseline, then this) so
that the machine's drift cancels in the ratios. Prints medians and the median of the ratios.

    python benchmarks/startup.py --baseline /path/to/other/.venv/bin/rockdrill [--repeat 15] [--json]

Commands timed: `rockdrill --help` and `rockdrill simulate --duration 0.01 --json` (the
reference drill; all start-up, little simulation). Wall time and the process's CPU time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

COMMANDS = {"--help": ["--help"], "simulate --duration 0.01 --json": ["simulate", "--duration", "0.01", "--json"]}


def wall(exe: str, args: list[str]) -> tuple[float, float]:
    """(wall, CPU) time of the whole process."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([exe, *args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return t, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(argv=None):
    here = Path(sys.executable).parent / "rockdrill"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default=str(here), help="the rockdrill under test (default: this venv's)")
    ap.add_argument("--baseline", required=True, help="the baseline's rockdrill executable")
    ap.add_argument("--repeat", type=int, default=15, help="pairs per command")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    import os

    report = {"exe": a.exe, "baseline": a.baseline, "repeat": a.repeat, "load_average_start": os.getloadavg()[0], "commands": {}}
    for label, args in COMMANDS.items():
        wall(a.baseline, args), wall(a.exe, args)  # warm the file cache and the byte code
        base, this = [], []
        for _ in range(a.repeat):
            base.append(wall(a.baseline, args))
            this.append(wall(a.exe, args))
        ratios = [t[0] / b[0] for b, t in zip(base, this)]
        report["commands"][label] = {
            "baseline_median_s": statistics.median(b[0] for b in base), "median_s": statistics.median(t[0] for t in this),
            "baseline_cpu_median_s": statistics.median(b[1] for b in base), "cpu_median_s": statistics.median(t[1] for t in this),
            "ratio_median": statistics.median(ratios), "ratio_min": min(ratios), "ratio_max": max(ratios)}
    report["load_average_end"] = os.getloadavg()[0]
    if a.json:
        print(json.dumps(report))
        return
    print(f"whole-process time, {a.repeat} interleaved pairs each (baseline: {a.baseline}), load average "
          f"{report['load_average_start']:.1f} -> {report['load_average_end']:.1f}")
    for label, r in report["commands"].items():
        print(f"  rockdrill {label:32s} baseline median {r['baseline_median_s']:.3f} s (CPU {r['baseline_cpu_median_s']:.3f}), "
              f"this {r['median_s']:.3f} s (CPU {r['cpu_median_s']:.3f}): ratio {r['ratio_median']:.2f} "
              f"(min {r['ratio_min']:.2f}, max {r['ratio_max']:.2f})")


if __name__ == "__main__":
    main()
