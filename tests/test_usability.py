"""Where users work: short reprs and HTML tables in Jupyter, quantity options that take a unit as
--set does, output that fits a terminal and a pipe, labelled plot axes, the files the commands
say they write."""

import json
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

import rockdrill as rd
from cli_helpers import cli
from rockdrill.outputs import summary_metrics


class _Cells(HTMLParser):
    def __init__(self):
        super().__init__()
        self.cells, self.depth = [], 0

    def handle_data(self, data):
        self.cells.append(data)


def _text(html: str) -> str:
    p = _Cells()
    p.feed(html)
    return " ".join(p.cells)


def test_parameter_set_repr_is_short_and_its_html_lists_every_parameter(reference):
    r = repr(reference)
    assert len(r) < 200 and "\n" not in r and "'reference'" in r and f"{len(reference)} parameters" in r
    html = reference._repr_html_()
    assert html.startswith("<table>") and html.count("<tr>") == len(reference) + 1
    text = _text(html)
    assert all(name in text for name in reference)


def test_result_repr_and_html_show_the_metrics(reference_run):
    r = repr(reference_run)
    assert len(r) < 250 and "\n" not in r and "impact velocity" in r
    m = reference_run.metrics()
    assert f"{m['impact_velocity_m_s']:.3f}" in r
    text = _text(reference_run._repr_html_())
    assert all(o.key in text for o in summary_metrics())


def test_study_repr_and_html_mark_what_is_not_steady():
    from rockdrill.studies import grid, sweep

    study = sweep(grid(["S_R=26.5,28.5"]), "reference", {"duration": 0.3}, executor="serial", progress=False)
    assert repr(study) == "<Study over S_R: 2 designs (2 ok, 2 not steady, 0 failed)>"
    text = _text(study._repr_html_())
    assert "S_R [mm]" in text and text.count("ok, NOT steady") == 2 and "impact velocity [m/s]" in text


@pytest.mark.parametrize("typed, bare", [(["--duration", "50 ms"], ["--duration", "0.05"]),
                                         (["--duration", "0.05s"], ["--duration", "0.05"])])
def test_simulate_duration_takes_a_unit(capsys, typed, bare):
    runs = []
    for args in (typed, bare):
        code, out, err = cli(capsys, "simulate", *args, "--json")
        assert code in (0, 1), err  # 1: not steady in 50 ms, said so
        runs.append(json.loads(out)["simulated_s"])
    assert runs[0] == runs[1] == pytest.approx(0.05)


def test_design_pressure_takes_a_unit(capsys):
    values = []
    for typed in ("16", "16 MPa", "160bar"):
        code, out, err = cli(capsys, "design", "--pressure", typed, "--no-simulate", "--json")
        assert code == 0, err
        values.append(json.loads(out))
    assert values[0]["supply_pressure_MPa"] == 16.0 and values[0] == values[1] == values[2]


@pytest.mark.parametrize("args, message", [
    (["simulate", "--duration", "1 parsec"], "--duration = '1 parsec': unit 'parsec' is not a time"),
    (["design", "--pressure", "16 m", "--no-simulate"], "--pressure = '16 m': unit 'm' is not a pressure"),
    (["design", "--pressure", "-3 bar", "--no-simulate"], "--pressure = '-0.3 MPa': must be positive"),
    (["blow", "--velocity", "fast"], "--velocity = 'fast': must be a number, optionally followed by a unit"),
])
def test_a_quantity_option_with_a_wrong_unit_is_one_line(capsys, args, message):
    code, out, err = cli(capsys, *args)
    assert code == 2 and len(err.strip().splitlines()) == 1 and message in err, err


def test_params_lines_fit_a_terminal(capsys):
    code, out, _ = cli(capsys, "params")
    assert code == 0 and max(len(line) for line in out.splitlines()) <= 100
    assert "physics" not in out.splitlines()[1]  # notes are on their own lines, under each parameter


@pytest.mark.parametrize("command", ["outputs", "params", "params --markdown"])
def test_a_reader_that_leaves_early_is_no_failure(command):
    rockdrill = Path(sys.executable).parent / "rockdrill"
    run = subprocess.run(["bash", "-o", "pipefail", "-c", f"'{rockdrill}' {command} | head -1"], capture_output=True, text=True)
    assert run.returncode == 0 and run.stderr == "", run.stderr


def test_generate_recording_writes_the_file_it_was_given(capsys, tmp_path):
    from rockdrill.rig import read

    out = tmp_path / "demo.csv"
    code, text, err = cli(capsys, "generate-recording", out, "--duration", "0.1")
    assert code == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.csv"] and "GENERATED" in text
    assert read(out).label == "generated"


def test_compare_rig_numbers_follow_each_metric_s_format():
    import pandas as pd

    from rockdrill.cli.rig import _comparison_text

    table = pd.DataFrame([{"metric": "impact_velocity_m_s", "rig": 6.5123456, "rig_spread": 0.071234, "model": 6.49,
                           "difference": -0.0223456, "relative": -0.00343, "in_spreads": -0.3137},
                          {"metric": "valve_switch_return_ms", "rig": 1.0789, "rig_spread": float("nan"), "model": 0.91,
                           "difference": -0.1689, "relative": -0.1565, "in_spreads": float("nan")}])
    lines = _comparison_text(table).splitlines()
    assert lines[1].split() == ["impact_velocity_m_s", "6.512", "0.071", "6.490", "-0.022", "-0.34%", "-0.31"]
    assert lines[2].split() == ["valve_switch_return_ms", "1.08", "n/a", "0.91", "-0.17", "-15.65%", "n/a"]


def test_study_plots_label_axes_with_meaning_and_unit_and_show_the_paper(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from rockdrill.studies import Study
    from rockdrill.studies.plots import plot_metrics, write_pareto_plot

    table = pd.DataFrame({"S_R": [26.5, 28.5, 30.5], "status": ["ok"] * 3, **{k: [1.0, 2.0, 3.0] for k in (
        "impact_velocity_m_s", "frequency_Hz", "impact_power_kW", "stroke_mm", "peak_hp_line_flow_L_min",
        "front_peak_time_ms", "rear_peak_time_ms")}})
    fig = plot_metrics(Study(["S_R"], table, {}))
    axes = [a for a in fig.axes if a.get_visible()]
    assert all(a.get_xlabel() == "S_R [mm]" for a in axes)
    with_paper = [a for a in axes if any(line.get_label() == "paper" for line in a.get_lines())]
    assert sorted(a.get_ylabel() for a in with_paper) == ["frequency [Hz]", "impact power [kW]", "impact velocity [m/s]"]
    paper_v = next(line for line in with_paper[0].get_lines() if line.get_label() == "paper")
    assert list(paper_v.get_xdata()) == [26.5, 28.5, 30.5]
    plt.close(fig)
    from rockdrill.labels import label

    assert label("peak_rear_pressure_MPa") == "peak rear pressure [MPa]"
    assert label("impact_power_kW") == "impact power [kW]" and label("P_H") == "P_H [MPa]"
    assert label("hp_precharge_Pa") == "hp_precharge_Pa [Pa]" and label("not_a_key") == "not_a_key"
    path = write_pareto_plot(pd.DataFrame({"impact_power_kW": [1, 2], "peak_rear_pressure_MPa": [3, 4]}),
                             "impact_power_kW", "peak_rear_pressure_MPa", tmp_path / "p.png")
    assert path.exists()
