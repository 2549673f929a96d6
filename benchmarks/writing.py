"""Output-writing benchmark (not part of the tests): what `rockdrill simulate --duration 30 --out`
writes after its run, timed against a baseline side by side. Each measurement is a fresh process
that simulates the reference drill as `--out` does (series at 0.1 ms and the strain gauge), loads
the writers' libraries (the CLI loads them while the core runs), then times `Result.write` without
plots (every file: tables, series, gauge, metrics; the tables built from the core's arrays
inside the timing) and, separately, the plots. Measurements of this install and of the baseline
alternate, pair by pair; medians of each and of the pairs' ratios are printed.

    python benchmarks/writing.py [--duration 30] [--repeat 3] [--baseline PYTHON] [--baseline-format csv] [--json]

The baseline is this install writing its time series as `--baseline-format` (default csv), or,
with `--baseline`, another install's Python (e.g. main's `.venv/bin/python`) writing its default.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def child(duration: float, series_format: str) -> dict:
    """One measurement, in this process (run by `main` in a fresh one)."""
    import pandas  # noqa: F401
    import pyarrow.parquet  # noqa: F401

    import rockdrill as rd
    from rockdrill import plots
    from rockdrill.result import Result

    r = rd.simulate("reference", duration=duration, output_interval=1e-4, gauge=True)
    fresh = Result(r.params, r.options, r._raw, r._layout)  # no table built yet
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        files = fresh.write(Path(tmp) / "out", plots=False, series_format=series_format)
        write_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        plots.save_overview(fresh, Path(tmp) / "out")
        plots_s = time.perf_counter() - t0
        sizes = {Path(f).name: os.path.getsize(f) for f in files}
    return {"write_s": write_s, "plots_s": plots_s, "files_MB": sum(sizes.values()) / 1e6,
            "largest": {k: round(v / 1e6, 1) for k, v in sorted(sizes.items(), key=lambda kv: -kv[1])[:3]},
            "series_rows": len(fresh.series), "gauge_rows": len(fresh.gauge)}


def measure(python: str, duration: float, series_format: str | None) -> dict:
    cmd = [python, __file__, "--child", "--duration", str(duration)]
    if series_format:
        cmd += ["--series-format", series_format]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=3, help="pairs; medians are reported")
    ap.add_argument("--baseline", default=None, help="another install's Python (its default series format)")
    ap.add_argument("--baseline-format", default="csv", help="without --baseline: this install with this series format")
    ap.add_argument("--series-format", default="parquet", help=argparse.SUPPRESS)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(child(a.duration, a.series_format)))
        return
    base_python, base_format = (a.baseline, None) if a.baseline else (sys.executable, a.baseline_format)
    base_label = a.baseline if a.baseline else f"this install, --series-format {a.baseline_format}"
    load = os.getloadavg()[0]
    this, base = [], []
    for _ in range(a.repeat):
        this.append(measure(sys.executable, a.duration, "parquet"))
        base.append(measure(base_python, a.duration, base_format))
    med = lambda runs, k: statistics.median(r[k] for r in runs)  # noqa: E731
    report = {"duration_s": a.duration, "repeat": a.repeat, "baseline": base_label,
              "series_rows": this[0]["series_rows"], "gauge_rows": this[0]["gauge_rows"],
              "load_average_start": load, "load_average_end": os.getloadavg()[0],
              "write_median_s": med(this, "write_s"), "write_min_s": min(r["write_s"] for r in this),
              "write_max_s": max(r["write_s"] for r in this), "baseline_write_median_s": med(base, "write_s"),
              "write_ratio_median": statistics.median(b["write_s"] / t["write_s"] for t, b in zip(this, base)),
              "plots_median_s": med(this, "plots_s"), "baseline_plots_median_s": med(base, "plots_s"),
              "files_MB": this[0]["files_MB"], "baseline_files_MB": base[0]["files_MB"],
              "largest": this[0]["largest"], "baseline_largest": base[0]["largest"]}
    if a.json:
        print(json.dumps(report))
        return
    print(f"{a.duration:g} s run ({report['series_rows']} series rows, {report['gauge_rows']} gauge rows), {a.repeat} pairs, "
          f"load average {load:.1f} -> {report['load_average_end']:.1f}:\n"
          f"  writing (no plots): {report['write_median_s']:.2f} s median (min {report['write_min_s']:.2f}, max "
          f"{report['write_max_s']:.2f}), {report['files_MB']:.0f} MB; baseline ({base_label}) "
          f"{report['baseline_write_median_s']:.2f} s, {report['baseline_files_MB']:.0f} MB; baseline/this "
          f"{report['write_ratio_median']:.1f}x (median of pairs)\n"
          f"  plots: {report['plots_median_s']:.2f} s median; baseline {report['baseline_plots_median_s']:.2f} s\n"
          f"  largest files: {report['largest']}; baseline {report['baseline_largest']}")


if __name__ == "__main__":
    main()
