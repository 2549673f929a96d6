"""Output cost benchmark (not part of the tests): what `rockdrill simulate --out` costs as whole
processes, this install and a baseline install side by side, pair by pair:

- CPU time of a short run (`--duration 0.3`) with `--out DIR --json` against the same run with
  `--json` alone (the ratio the outputs cost), for each install (and with `--plots` as given);
- peak memory (maximum resident set) of a long run (`--duration 30 --out DIR --json`).

    python benchmarks/outputs.py --baseline OTHER/.venv/bin/rockdrill [--repeat 3] [--plots none] [--long 30] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def run(exe: str, args: list[str]) -> tuple[float, float]:
    """(CPU seconds, peak resident MB) of one whole process."""
    p = subprocess.Popen([exe, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{exe} {' '.join(args)} failed")
    return usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default=str(Path(sys.executable).parent / "rockdrill"), help="the rockdrill under test")
    ap.add_argument("--baseline", required=True, help="the baseline's rockdrill executable")
    ap.add_argument("--repeat", type=int, default=3, help="pairs; medians are reported")
    ap.add_argument("--plots", default=None, help="--plots for this install's --out runs (default: its default)")
    ap.add_argument("--short", type=float, default=0.3, help="the short run's --duration (s)")
    ap.add_argument("--long", type=float, default=30.0, help="the long run's --duration (s); 0 to skip")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="rockdrill-outputs-"))
    plots = ["--plots", a.plots] if a.plots else []
    short = ["simulate", "--duration", str(a.short), "--json"]
    rows = {"this": [], "baseline": []}
    load = os.getloadavg()[0]
    try:
        for _ in range(a.repeat):
            for who, exe, extra in (("baseline", a.baseline, []), ("this", a.exe, plots)):
                json_cpu, _ = run(exe, short)
                out = tmp / who
                shutil.rmtree(out, ignore_errors=True)
                out_cpu, _ = run(exe, [*short, "--out", str(out), *extra])
                peak = None
                if a.long > 0:
                    shutil.rmtree(out, ignore_errors=True)
                    _, peak = run(exe, ["simulate", "--duration", str(a.long), "--json", "--out", str(out), *extra])
                rows[who].append({"json_cpu_s": json_cpu, "out_cpu_s": out_cpu, "out_over_json": out_cpu / json_cpu, "long_peak_MB": peak})
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    med = lambda who, k: statistics.median(r[k] for r in rows[who]) if rows[who][0][k] is not None else None  # noqa: E731
    report = {"exe": a.exe, "baseline": a.baseline, "repeat": a.repeat, "plots": a.plots, "short_s": a.short, "long_s": a.long,
              "load_average_start": load, "load_average_end": os.getloadavg()[0],
              **{f"{who}_{k}": med(who, k) for who in rows for k in rows[who][0]}}
    if a.long > 0:
        report["long_peak_ratio_median"] = statistics.median(t["long_peak_MB"] / b["long_peak_MB"] for t, b in zip(rows["this"], rows["baseline"]))
    if a.json:
        print(json.dumps(report))
        return
    print(f"{a.repeat} pairs, load average {load:.1f} -> {report['load_average_end']:.1f}; this install's --plots: {a.plots or 'its default'}")
    for who in ("baseline", "this"):
        line = (f"  {who:8s}: {a.short:g} s run --json {report[f'{who}_json_cpu_s']:.2f} s CPU, with --out "
                f"{report[f'{who}_out_cpu_s']:.2f} s: {report[f'{who}_out_over_json']:.1f}x (median of runs)")
        if a.long > 0:
            line += f"; {a.long:g} s --out peak memory {report[f'{who}_long_peak_MB']:.0f} MB"
        print(line)
    if a.long > 0:
        print(f"  peak memory this/baseline: {report['long_peak_ratio_median']:.2f} (median of pairs)")


if __name__ == "__main__":
    main()
