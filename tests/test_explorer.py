"""The explorer page in a real browser (headless Debian chromium driven by Playwright): the site
`rockdrill explore --build` writes loads with no console error, shows the CLI's metrics for the
same drill and duration, re-runs on a control change, takes its state from the URL, refuses a
bad value at its control with the CLI's rule, and exports a TOML file the CLI loads. The
browser's parameter rules and messages are checked against the Python package's."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rockdrill.errors import ParameterError
from rockdrill.params import load
from rockdrill.units import KNOWN

CHROMIUM = "/usr/bin/chromium"
# as the machine's notes start it: no sandbox as root, no GPU, and none of the background
# connections a closed network refuses
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]
RUN_TIMEOUT_MS = 120_000


def _need_browser():
    missing = [what for what, ok in (("chromium", Path(CHROMIUM).is_file()), ("playwright", _has_playwright())) if not ok]
    if missing:
        reason = f"{' and '.join(missing)} missing (.ci/run installs chromium; the test extra has playwright)"
        if os.environ.get("CI"):
            pytest.fail(reason)
        pytest.skip(reason)


def _has_playwright() -> bool:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("explorer") / "site"
    done = subprocess.run([sys.executable, "-m", "rockdrill", "explore", "--build", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (out / "sets.json").is_file() and (out / "rockdrill_wasm_bg.wasm").is_file()
    return out


@pytest.fixture(scope="module")
def url(site):
    from rockdrill.explorer import serve_in_background

    httpd, address = serve_in_background(site)
    yield address
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(scope="module")
def browser():
    _need_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        yield b
        b.close()


class Page:
    """A page of the explorer and every console error and uncaught exception it had."""

    def __init__(self, browser, url: str, query: str):
        self.page = browser.new_page(accept_downloads=True)
        self.errors: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(url + query)

    def runs(self) -> int:
        return int(self.page.eval_on_selector("#metrics-json", "e => Number(e.dataset.runs || 0)"))

    def wait_runs(self, n: int) -> dict:
        self.page.wait_for_function(f"Number(document.getElementById('metrics-json').dataset.runs || 0) >= {n}", timeout=RUN_TIMEOUT_MS)
        return json.loads(self.page.text_content("#metrics-json"))

    def type_into(self, control: str, text: str) -> None:
        box = self.page.locator(f"#control-{control}")
        box.fill(text)
        box.press("Enter")


@pytest.fixture
def open_page(browser, url):
    pages = []

    def make(query: str = "") -> Page:
        p = Page(browser, url, query)
        pages.append(p)
        return p

    yield make
    for p in pages:
        p.page.close()


def cli_metrics(*args: str) -> dict:
    done = subprocess.run([sys.executable, "-m", "rockdrill", "simulate", *args, "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def native_spread(ps, duration: float) -> dict[str, float]:
    """How far each metric of the native core moves when S_R moves by 1e-12 of itself: the
    last-bit sensitivity of the run (its steps and events), which no second build of the core
    can undercut unless it rounds every elementary function as this one does."""
    from rockdrill.simulation import simulate

    base = simulate(ps, duration=duration, output_interval=None).metrics()
    sr = ps["return_signal_position_m"]
    spread: dict[str, float] = {}
    for k in (-2, -1, 1, 2):
        m = simulate(ps.replace(return_signal_position_m=sr * (1 + k * 1e-12)), duration=duration, output_interval=None).metrics()
        for key, v in base.items():
            if isinstance(v, float) and isinstance(m[key], float):
                spread[key] = max(spread.get(key, 0.0), abs(m[key] - v))
    return spread


def assert_same_metrics(page: dict, cli: dict, spread: dict[str, float]) -> None:
    """Every metric of the page equals the CLI's to 1e-4 relative, or, where the CLI's own run
    moves by more than that under a 1e-12 nudge of S_R, to within twice that move."""
    for key, want in cli.items():
        got = page[key]
        if key == "wall_time_s":
            continue
        if not isinstance(want, float):
            assert got == want, f"{key}: page {got}, CLI {want}"
            continue
        assert got is not None and math.isfinite(got), f"{key}: page {got}, CLI {want}"
        tolerance = max(1e-4 * abs(want), 2.0 * spread.get(key, 0.0))
        assert abs(got - want) <= tolerance, f"{key}: page {got}, CLI {want} (tolerance {tolerance:.3g})"


def test_the_page_loads_clean_and_shows_the_clis_metrics(open_page):
    p = open_page("?duration=1")
    page = p.wait_runs(1)
    assert p.errors == []
    cli = cli_metrics("reference", "--duration", "1")
    assert page["parameter_set"] == "reference" and page["simulated_s"] == 1.0
    spread = native_spread(load("reference"), 1.0)
    assert_same_metrics(page, cli, spread)
    # the headline numbers: within 1e-4 where the native run itself holds that well (on the
    # reference's 1 s, impact velocity and energy move by 1.3e-4 and 2.7e-4 of themselves under
    # a 1e-12 nudge of S_R: then within twice that move, as every other metric)
    for key in ("impact_velocity_m_s", "impact_energy_J", "frequency_Hz", "impact_power_kW", "stroke_mm", "efficiency"):
        assert abs(page[key] - cli[key]) <= max(1e-4 * abs(cli[key]), 2 * spread.get(key, 0.0)), key
    # every panel drew
    for panel in ("plot-piston", "plot-velocity", "plot-spool", "plot-pressures", "plot-gauge"):
        assert p.page.locator(f"#{panel} canvas").count() >= 1, panel
    assert p.page.locator("#plot-control-chamber canvas").count() == 1
    assert p.page.locator("#blows tbody tr").count() == page["blows"]


def test_a_changed_control_runs_again_and_goes_into_the_url(open_page):
    p = open_page("?duration=0.5")
    first = p.wait_runs(1)
    p.type_into("return_signal_position_m", "30.5")
    second = p.wait_runs(2)
    assert abs(second["impact_velocity_m_s"] - first["impact_velocity_m_s"]) > 1e-3
    assert "S_R=30.5" in p.page.url
    assert p.errors == []


def test_a_link_reproduces_its_parameters(open_page):
    p = open_page("?S_R=30.5&pump_flow_m3_s=150+L%2Fmin&duration=0.5")
    page = p.wait_runs(1)
    assert p.page.input_value("#control-return_signal_position_m") == "30.5"
    assert p.page.input_value("#control-pump_flow_m3_s") == "150"
    assert p.page.input_value("#duration") == "0.5"
    changed = load("reference").replace(S_R="30.5", pump_flow_m3_s="150 L/min")
    cli = cli_metrics("reference", "--set", "S_R=30.5", "--set", "pump_flow_m3_s=150 L/min", "--duration", "0.5")
    assert_same_metrics(page, cli, native_spread(changed, 0.5))
    assert p.errors == []


def test_a_bad_value_is_refused_at_its_control_with_the_clis_rule(open_page):
    p = open_page("?duration=0.3")
    p.wait_runs(1)
    with pytest.raises(ParameterError) as cli:
        load("reference").with_changes({"S_R": "-3"}, "--set")
    p.type_into("return_signal_position_m", "-3")
    shown = p.page.text_content("#error-return_signal_position_m")
    assert shown == f"{cli.value.name} = '-3': {cli.value.rule}"
    assert "must be in (0, 1000] mm" in shown
    assert "refused" in p.page.get_attribute("#control-return_signal_position_m", "class")
    # nothing started (a run marks the page at once), and the link kept the last good drill
    assert p.page.evaluate("() => document.body.dataset.runningA") is None
    p.page.wait_for_timeout(300)
    assert p.runs() == 1 and "S_R" not in p.page.url
    # a value the geometry refuses names the rule that ties it to the others
    p.type_into("return_signal_position_m", "100")
    assert "must not exceed max_stroke_m" in p.page.text_content("#error-return_signal_position_m")


def test_the_exported_toml_loads_in_the_cli_as_the_same_drill(open_page, tmp_path):
    p = open_page("?S_R=30.5&P_H=7&duration=0.2")
    p.wait_runs(1)
    with p.page.expect_download() as download:
        p.page.click("#export-toml")
    path = tmp_path / "exported.toml"
    download.value.save_as(path)
    assert load(path).vector() == load("reference").replace(S_R="30.5", P_H="7").vector()
    with p.page.expect_download() as download:
        p.page.click("#export-csv")
    csv = tmp_path / "series.csv"
    download.value.save_as(csv)
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:3] == ["time [s]", "piston_position [m]", "piston_velocity [m/s]"]


# --- the browser's rules and messages against the CLI's ------------------------------------

CHANGES = [
    {"S_R": "-3"}, {"S_R": "100"}, {"pump_flo": "3"}, {"P_H": "6 mm"}, {"P_H": "abc"}, {"valve_topology": "triple"},
    {"S_R": "1e-3.5m"}, {"S_R": "inf"}, {"d1": "70"}, {"relief_pressure_Pa": "0.05 MPa"}, {"entrained_air_fraction": "30 %"},
    {"piston_mass_kg": "true"}, {"S_R": "26mm", "P_H": "70bar", "pump_flow_m3_s": "150 L/min", "valve_topology": "double_pilot"},
]


def _page_change(p: Page, changes: dict) -> dict:
    return p.page.evaluate("""changes => {
        try {
            const d = window.rockdrillExplorer.ExplorerDrill.builtin('reference').with_changes(Object.entries(changes), '--set');
            return {values: Array.from(d.values())};
        } catch (e) { return {message: e.message}; }
    }""", changes)


def test_changes_are_checked_and_worded_as_the_clis_set(open_page):
    p = open_page("?duration=0.1")
    p.wait_runs(1)
    reference = load("reference")
    for changes in CHANGES:
        got = _page_change(p, changes)
        try:
            want = {"values": reference.with_changes(changes, "--set").vector()}
        except ParameterError as e:
            want = {"message": str(e)}
        assert got == want, changes


def test_a_unit_only_pint_knows_is_refused_in_the_browser_by_name(open_page):
    # the CLI reads any unit pint knows; the browser the shipped sets' and display units
    p = open_page("?duration=0.1")
    p.wait_runs(1)
    assert load("reference").replace(oil_density_kg_m3="0.86 g/cm^3")["oil_density_kg_m3"] == pytest.approx(860.0)
    got = _page_change(p, {"oil_density_kg_m3": "0.86 g/cm^3"})
    assert got == {"message": "oil_density_kg_m3 = '0.86 g/cm^3' (in --set): unknown unit 'g/cm^3' (expected a unit convertible to kg/m^3)"}
    units = p.page.evaluate("() => window.rockdrillExplorer.known_units()")
    assert {u: (si, f) for u, si, f in units} == KNOWN


FILES = {
    "entry without provenance": '[parameters.S_R]\nvalue = "30 mm"\n',
    "unknown provenance": '[parameters.S_R]\nvalue = "30 mm"\nprovenance = "guess"\n',
    "extra key": 'colour = "red"\n',
    "unknown parameter": 'base = "reference"\n[parameters]\nS_Q = "30 mm"\n',
    "no base, one value": '[parameters]\nS_R = "30 mm"\n',
    "number title": 'title = 3\nbase = "reference"\n',
    "bad value": 'base = "reference"\n[parameters]\nP_H = "-1 MPa"\n',
    "geometry": 'base = "reference"\n[parameters]\nd2 = 90\n',
    "good": 'base = "paper-calibrated"\n[parameters]\nS_R = "30.5 mm"\nhp_precharge_Pa = 7e6\n[parameters.P_L]\nvalue = "1.8 MPa"\nprovenance = "assumed"\nnote = "mine"\n',
}


def test_drill_files_read_as_the_cli_reads_them(open_page, tmp_path, monkeypatch):
    p = open_page("?duration=0.1")
    p.wait_runs(1)
    monkeypatch.chdir(tmp_path)
    for what, text in FILES.items():
        Path("drill.toml").write_text(text)
        got = p.page.evaluate("""text => {
            try {
                const d = window.rockdrillExplorer.ExplorerDrill.from_file(text, 'drill.toml');
                return {values: Array.from(d.values()), name: d.name};
            } catch (e) { return {message: e.message}; }
        }""", text)
        try:
            ps = load("drill.toml")
            want = {"values": ps.vector(), "name": ps.name}
        except ParameterError as e:
            want = {"message": str(e)}
        assert got == want, what
    broken = p.page.evaluate("() => { try { window.rockdrillExplorer.ExplorerDrill.from_file('[parameters\\n', 'drill.toml'); } catch (e) { return e.message; } }")
    assert broken.startswith("file = 'drill.toml': is not valid TOML") and "line 1" in broken


def test_explore_refuses_what_it_cannot_do(tmp_path):
    target = tmp_path / "a-file"
    target.write_text("x")
    done = subprocess.run([sys.executable, "-m", "rockdrill", "explore", "--build", str(target)], capture_output=True, text=True)
    assert done.returncode == 2 and "is a file" in done.stderr
    done = subprocess.run([sys.executable, "-m", "rockdrill", "explore", "--port", "70000", "--no-browser"], capture_output=True, text=True)
    assert done.returncode == 2 and "--port = 70000" in done.stderr


def test_a_long_run_shows_progress_and_stops_when_cancelled(open_page):
    p = open_page("?duration=0.1")
    p.wait_runs(1)
    p.page.fill("#duration", "30")
    p.page.press("#duration", "Enter")
    p.page.wait_for_function("document.getElementById('progress-a').value > 0", timeout=RUN_TIMEOUT_MS)
    assert not p.page.locator("#progress-a").is_hidden()
    p.page.click("#cancel")
    assert p.page.text_content("#run-error") == "cancelled"
    assert p.page.locator("#progress-a").is_hidden() and p.runs() == 1
    # the core's own stop: a progress callback that answers false ends the run in one message
    stopped = p.page.evaluate("""() => {
        try { window.rockdrillExplorer.ExplorerDrill.builtin('reference').simulate({duration_s: 1}, t => false); }
        catch (e) { return e; }
    }""")
    assert stopped["kind"] == "simulation" and stopped["message"].endswith("interrupted"), stopped
    # the wall-time limit reads the browser's clock (std's panics in WebAssembly)
    limited = p.page.evaluate("""() => {
        try { window.rockdrillExplorer.ExplorerDrill.builtin('reference').simulate({duration_s: 1, max_wall_time_s: 0.02}); }
        catch (e) { return e; }
    }""")
    assert limited["kind"] == "simulation" and limited["message"].endswith("wall-time limit of 0.02 s reached"), limited
    assert p.errors == []


def test_what_a_link_gets_wrong_is_said_and_left_out(open_page):
    p = open_page("?set=nosuch&S_X=3&P_H=-1&duration=0.1")
    page = p.wait_runs(1)
    notices = p.page.text_content("#notices")
    assert "set = 'nosuch' (in the link): is not a built-in set" in notices
    assert "S_X = '3': unknown parameter; did you mean S_R?" in notices
    assert p.page.text_content("#error-hp_precharge_Pa").startswith("hp_precharge_Pa = '-1': must be in (0.01, 100] MPa")
    assert page["parameter_set"] == "reference" and p.errors == []
