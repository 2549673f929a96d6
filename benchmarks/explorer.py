"""The core in the browser against the native core: wall time of the same 1 s run of the
reference drill, side by side.

The native run is the core's own driver (`rockdrill.simulate`, no time series; the core's
reported wall time). The browser run is the WebAssembly build the explorer page ships, in
headless Debian chromium, called on the page with the same options (no series) and timed
there by the core's clock, the browser's performance.now(). A second pair is the run as the
page makes it (a series every 0.1 ms and the strain gauge of every blow; in the page's Web
Worker it adds the transfer of the result). Runs alternate (native, browser, ...) so that a
slow phase of the shared machine hits both; the table gives medians and the ratios, of the
wall time and of the CPU time (the native core's thread; chromium's renderer processes), which
other work on a loaded machine disturbs less.

    python benchmarks/explorer.py [--repeat 7] [--screenshot docs/explorer.png]

`--screenshot PATH` also saves the page comparing S_R = 30.5 mm (A) with 28.5 mm (B).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import rockdrill as rd
from rockdrill.explorer import serve_in_background, write_site

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]
PAGE_OPTIONS = {"duration_s": 1.0, "output_interval_s": 1e-4, "record_gauge": True}


def native_run(params, page_options: bool) -> tuple[float, float]:
    """(wall s, CPU s) of one run: the core's reported wall time, and the CPU time of this
    thread, which runs the core."""
    cpu0 = time.thread_time()
    if page_options:
        r = rd.simulate(params, duration=1.0, output_interval=1e-4, gauge=True)
    else:
        r = rd.simulate(params, duration=1.0, output_interval=None)
    return r.metrics()["wall_time_s"], time.thread_time() - cpu0


def renderer_ticks() -> int:
    """CPU clock ticks (user + system) of the chromium renderers this process started."""
    ticks = 0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            cmdline = (stat.parent / "cmdline").read_bytes()
            if b"--type=renderer" not in cmdline or not _descends_from_us(stat.parent.name):
                continue
            fields = stat.read_text().rsplit(")", 1)[1].split()
            ticks += int(fields[11]) + int(fields[12])
        except (OSError, ValueError, IndexError):
            continue
    return ticks


def _descends_from_us(pid: str) -> bool:
    me = str(os.getpid())
    while pid not in ("0", "1"):
        if pid == me:
            return True
        pid = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1]
    return False


def browser_run(page, page_options: bool) -> tuple[float, float]:
    """(wall s, CPU s): the core's wall time by the browser's clock, and the renderer's CPU time
    over the call (in clock ticks of 10 ms: about 2 % of a run)."""
    options = PAGE_OPTIONS if page_options else {"duration_s": 1.0}
    t0 = renderer_ticks()
    wall = page.evaluate("""options => {
        const r = window.rockdrillExplorer.ExplorerDrill.builtin('reference').simulate(options);
        return r.metrics.wall_time_s;
    }""", options)
    return wall, (renderer_ticks() - t0) / os.sysconf("SC_CLK_TCK")


def cpu() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor()


def screenshot(page, url: str, path: str) -> None:
    page.set_viewport_size({"width": 1400, "height": 1700})
    page.goto(url + "?set=reference&S_R=30.5&duration=1&b.set=reference&b.S_R=28.5")
    page.wait_for_function("(e => e.dataset.runs && e.dataset.runsB)(document.getElementById('metrics-json'))", timeout=120_000)
    page.wait_for_timeout(500)
    page.screenshot(path=path, full_page=False)
    print(f"wrote {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--screenshot", default=None)
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    params = rd.load_params("reference")
    with tempfile.TemporaryDirectory() as site, sync_playwright() as p:
        write_site(site)
        httpd, url = serve_in_background(site)
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        page = browser.new_page()
        page.goto(url + "?duration=0.05")
        page.wait_for_function("Number(document.getElementById('metrics-json').dataset.runs || 0) >= 1", timeout=120_000)
        if args.screenshot:
            screenshot(page, url, args.screenshot)
        rows = []
        for page_options in (False, True):
            native_run(params, page_options), browser_run(page, page_options)  # warm both
            native, web = [], []
            for _ in range(args.repeat):
                native.append(native_run(params, page_options))
                web.append(browser_run(page, page_options))
            rows.append(("as the page runs it (series, gauge)" if page_options else "no series", native, web))
        version = browser.version
        browser.close()
        httpd.shutdown()
    print(f"1 s of the reference drill, {args.repeat} interleaved pairs; chromium {version} (headless, WebAssembly);")
    print(f"machine: {cpu()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end")
    print(f"{'run':38s} {'time':5s} {'native median s':>16s} {'browser median s':>17s} {'browser / native':>17s}")
    for name, native, web in rows:
        for k, kind in enumerate(("wall", "CPU")):
            n, w = statistics.median(x[k] for x in native), statistics.median(x[k] for x in web)
            print(f"{name if k == 0 else '':38s} {kind:5s} {n:16.3f} {w:17.3f} {w / n:17.2f}")


if __name__ == "__main__":
    main()
