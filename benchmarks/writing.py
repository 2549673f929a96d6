"""Output-writing benchmark (not part of the tests): one run of the reference drill with its time
series at the default interval, then `Result.write` with the series as Parquet (the default) and
as CSV, pair by pair, and the plots once; prints the medians and the ratio.

    python benchmarks/writing.py [--duration 30] [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import rockdrill as rd


def timed_write(r, folder: Path, **kwargs) -> float:
    shutil.rmtree(folder, ignore_errors=True)
    t0 = time.perf_counter()
    r.write(folder, **kwargs)
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    r = rd.simulate("reference", duration=a.duration)
    run_s = time.perf_counter() - t0
    _ = r.series, r.blows, r.impacts  # the tables are built once, outside the write timings
    rows = len(r.series)
    parquet, csv = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.repeat):
            parquet.append(timed_write(r, Path(tmp) / "p", plots=False))
            csv.append(timed_write(r, Path(tmp) / "c", plots=False, series_format="csv"))
        with_plots = timed_write(r, Path(tmp) / "plots")  # the default: Parquet and the plots
    report = {"duration_s": a.duration, "series_rows": rows, "series_columns": r.series.shape[1], "run_s": run_s,
              "write_parquet_median_s": statistics.median(parquet), "write_csv_median_s": statistics.median(csv),
              "csv_over_parquet": statistics.median(c / p for c, p in zip(csv, parquet)),
              "write_default_with_plots_s": with_plots}
    if a.json:
        print(json.dumps(report))
        return
    print(f"{a.duration:g} s run ({rows} x {r.series.shape[1]} series values) in {run_s:.1f} s; writing it "
          f"({a.repeat} pairs, no plots): Parquet median {report['write_parquet_median_s']:.2f} s, CSV median "
          f"{report['write_csv_median_s']:.2f} s ({report['csv_over_parquet']:.1f}x); the default (Parquet and the "
          f"plots): {with_plots:.2f} s")


if __name__ == "__main__":
    main()
