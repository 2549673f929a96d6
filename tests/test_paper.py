"""`rockdrill paper`: every study of the paper on a set, its JSON contract, its report files, and
its refusals; the as-built and improved sets."""

import json

import pytest

import rockdrill as rd
from rockdrill.studies.paper import PAPER_SR
from cli_helpers import cli


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """One run of the command for the module's tests (capsys is per test: the streams are
    captured here)."""
    import contextlib
    import io

    from rockdrill.cli import main

    out = tmp_path_factory.mktemp("paper") / "report"
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
        try:
            main(["paper", "reference", "--json", "--out", str(out), "--html", "--executor", "serial", "--no-progress"])
            code = 0
        except SystemExit as e:
            code = e.code or 0
    return code, json.loads(stdout.getvalue()), out


def test_the_json_holds_each_study_as_rows(paper_run):
    code, d, _ = paper_run
    assert code == 0
    assert d["parameter_set"] == "reference"
    sr = d["sr_study"]
    assert [r["S_R_mm"] for r in sr] == sorted(PAPER_SR)
    for r in sr:
        assert r["status"] == "ok"
        pv, pf, pp = PAPER_SR[r["S_R_mm"]]
        assert (r["paper_impact_velocity_m_s"], r["paper_frequency_Hz"], r["paper_impact_power_kW"]) == (pv, pf, pp)
        assert r["velocity_error"] == pytest.approx(r["impact_velocity_m_s"] / pv - 1)
        assert r["impact_power_kW"] == pytest.approx(11.5 * r["impact_velocity_m_s"] ** 2 / 2 * r["frequency_Hz"] / 1e3, rel=0.02)
    assert [r["P_H_MPa"] for r in d["ph_study"]] == [6.0, 7.0, 8.0]
    designs = {r["design"]: r for r in d["improvement"]}
    assert set(designs) == {"as built", "improved"}
    assert designs["improved"]["max_stroke_mm"] == pytest.approx(57.0)
    # the as-built S_max by its rule on the set studied: its free stroke less the assumed overrun
    from rockdrill.studies.paper import as_built_max_stroke

    assert designs["as built"]["max_stroke_mm"] == pytest.approx(as_built_max_stroke("reference") * 1e3, abs=0.005)  # given to 0.01 mm
    # the statements: each with what the paper says, what the model shows and whether it holds
    names = {c["check"] for c in d["checks"]}
    assert {"power peaks at S_R 28.5 mm", "the piston rebounds from the shank", "the as-built piston strikes the casing",
            "the signal chamber is fed near impact, trapped on the return, drained at S_R"} <= names
    assert all(c["holds"] in (True, False, None) and c["model"] for c in d["checks"])


def test_the_statements_say_what_the_rows_show(paper_run):
    _, d, _ = paper_run
    checks = {c["check"]: c for c in d["checks"]}
    p = [r["impact_power_kW"] for r in d["sr_study"]]
    assert checks["power peaks at S_R 28.5 mm"]["holds"] == (p[1] > p[0] and p[1] > p[2])
    built = next(r for r in d["improvement"] if r["design"] == "as built")
    assert checks["the as-built piston strikes the casing"]["holds"] == (built["casing_strikes_per_blow"] > 0)


def test_the_report_files(paper_run):
    _, _, out = paper_run
    names = {p.name for p in out.iterdir()}
    assert {"report.html", "report.json", "sr_study.png", "ph_study.png", "improvement.png", "chambers.png",
            "control_chamber.png"} <= names
    html = (out / "report.html").read_text()
    assert "<table>" in html and 'src="sr_study.png"' in html and "The S_R study" in html
    assert json.loads((out / "report.json").read_text())["sr_study"]


def test_bad_input_is_one_line(capsys, tmp_path):
    code, _, err = cli(capsys, "paper", "no_such_set")
    assert code == 2 and len(err.strip().splitlines()) == 1
    code, _, err = cli(capsys, "paper", "reference", "--html")
    assert code == 2 and "--html" in err and "--out" in err


def test_the_shipped_as_built_and_improved_sets_are_the_papers_designs():
    built, improved = rd.load_params("paper-as-built"), rd.load_params("paper-improved")
    calibrated = rd.load_params("paper-calibrated")
    assert built["return_signal_position_m"] == pytest.approx(26.5e-3) and built["hp_precharge_Pa"] == pytest.approx(6e6)
    assert improved["return_signal_position_m"] == pytest.approx(28.5e-3) and improved["hp_precharge_Pa"] == pytest.approx(8e6)
    assert improved["max_stroke_m"] == pytest.approx(57e-3)
    # both on the calibrated readings and settings: they differ from it only in their own changes
    for s in (built, improved):
        differ = {n for n in calibrated.entries if s[n] != calibrated[n]}
        assert differ <= {"return_signal_position_m", "hp_precharge_Pa", "max_stroke_m"}, differ
        assert s.entries["max_stroke_m"].note


def test_the_as_built_maximum_stroke_follows_its_rule():
    """paper-as-built's S_max is its free stroke on paper-calibrated less the assumed overrun:
    the shipped file is current with the shipped calibrated set (make paper-calibrated writes both)."""
    from rockdrill.studies.paper import AS_BUILT_OVERRUN_M, as_built_max_stroke

    shipped = rd.load_params("paper-as-built")["max_stroke_m"]
    assert shipped == pytest.approx(as_built_max_stroke("paper-calibrated"), abs=0.05e-3)
    assert AS_BUILT_OVERRUN_M > 0
