"""Start-up benchmark (not part of the tests): the whole `rockdrill` process, as a user waits for
it, for this checkout's install and a baseline install, run pair by pair (baseline, then this) so
that the machine's drift cancels in the ratios. Prints medians and the median of the ratios.

    python benchmarks/startup.py --baseline /path/to/other/.venv/bin/rockdrill [--repeat 15] [--json]

Commands timed: `rockdrill --help` and `rockdrill simulate --duration 1` (the reference drill,
metrics printed as a table).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

COMMANDS = {"--help": ["--help"], "simulate --duration 1": ["simulate", "--duration", "1"]}


def wall(exe: str, args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([exe, *args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None):
    here = Path(sys.executable).parent / "rockdrill"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default=str(here), help="the rockdrill under test (default: this venv's)")
    ap.add_argument("--baseline", required=True, help="the baseline's rockdrill executable")
    ap.add_argument("--repeat", type=int, default=15, help="pairs per command")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    report = {"exe": a.exe, "baseline": a.baseline, "repeat": a.repeat, "commands": {}}
    for label, args in COMMANDS.items():
        wall(a.baseline, args), wall(a.exe, args)  # warm the file cache and the byte code
        base, this = [], []
        for _ in range(a.repeat):
            base.append(wall(a.baseline, args))
            this.append(wall(a.exe, args))
        ratios = [t / b for b, t in zip(base, this)]
        report["commands"][label] = {
            "baseline_median_s": statistics.median(base), "median_s": statistics.median(this),
            "ratio_median": statistics.median(ratios), "ratio_min": min(ratios), "ratio_max": max(ratios)}
    if a.json:
        print(json.dumps(report))
        return
    print(f"whole-process time, {a.repeat} interleaved pairs each (baseline: {a.baseline})")
    for label, r in report["commands"].items():
        print(f"  rockdrill {label:24s} baseline median {r['baseline_median_s']:.3f} s, this {r['median_s']:.3f} s: "
              f"ratio {r['ratio_median']:.2f} (min {r['ratio_min']:.2f}, max {r['ratio_max']:.2f})")


if __name__ == "__main__":
    main()
