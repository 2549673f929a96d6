"""Choosing between readings of a law on evidence (rockdrill.calibration.readings): on targets
made by the drill itself with a known reading, the comparison must rank that reading first by
AIC, with a fit at the truth, and the wrong reading clearly worse; the choices and their files
are checked before anything runs."""

import json

import numpy as np
import pytest

import rockdrill as rd
from rockdrill.calibration import compare_readings, parse_readings
from rockdrill.calibration.readings import combinations
from rockdrill.calibration.targets import parse_targets
from rockdrill.errors import ParameterError
from cli_helpers import cli

RUN = {"duration": 1.5, "stop_at_steady": True}
METRICS = ["impact_velocity_m_s", "frequency_Hz", "stroke_mm", "mean_supply_pressure_MPa"]


def synthetic_targets(reference, truth: dict, points=("26.5 mm", "30.5 mm")):
    """The drill's own steady metrics at two S_R with the true reading, 0.2 % tolerances."""
    tpoints = []
    for sr in points:
        m = rd.simulate(reference.replace(truth, S_R=sr), output_interval=None, **RUN).metrics()
        tpoints.append({"name": f"S_R {sr}", "set": {"S_R": sr},
                        "targets": {k: {"value": m[k], "tolerance": "0.2 %"} for k in METRICS}})
    return parse_targets({"point": tpoints, "title": "synthetic"})


def test_the_true_reading_is_ranked_first_with_the_truths_fit(reference, tmp_path):
    # the truth: Churchill's friction in the passages and a return line dropping 1.5 MPa; the fit
    # starts at the reference's 2 MPa under both readings of the passage flow law
    truth = {"passage_flow_law": "churchill", "return_line_drop_Pa": "1.5 MPa"}
    targets = synthetic_targets(reference, truth)
    # each reading screened with 3 least-squares steps, the best continued to convergence
    cmp = compare_readings(targets, reference, ["return_line_drop_Pa=1 MPa:3 MPa"],
                           ["passage_flow_law=constant,churchill"], options=RUN, max_iterations=10, screen_iterations=3)
    best, other = cmp.candidates
    assert best.readings == {"passage_flow_law": "churchill"}
    assert best.calibration.trusted and best.calibration.fit.success
    assert best.calibration.fit.x[0] == pytest.approx(1.5e6, rel=0.01)
    assert best.chi2 < 1.0 and best.k == 1
    assert other.aic - best.aic > 10, cmp.markdown()
    # the table, the verdict and the files
    t = cmp.table()
    assert list(t.passage_flow_law) == ["churchill", "constant"] and t.delta_aic.iloc[0] == 0.0
    assert "best readings: passage_flow_law=churchill" in cmp.verdict()
    written = {p.relative_to(tmp_path).as_posix() for p in cmp.write(tmp_path, "synthetic-best")}
    assert {"readings.csv", "readings.json", "fit.json", "calibrated.toml", "readings/churchill/fit.json",
            "readings/constant/fit.json"} <= written
    q = rd.load_params(tmp_path / "calibrated.toml")
    assert q.entries["passage_flow_law"].provenance == "calibrated" and q["passage_flow_law"] == 1.0
    assert "AIC" in q.entries["passage_flow_law"].note
    assert json.loads((tmp_path / "readings.json").read_text())["best"] == {"passage_flow_law": "churchill"}


def test_readings_are_parsed_and_refused_in_one_line():
    assert parse_readings(["passage_flow_law=churchill,laminar", "fit_shear_law"]) == {
        "passage_flow_law": ["churchill", "laminar"], "fit_shear_law": ["eccentric", "concentric"]}
    assert parse_readings({"piston_clamping_law": "all"}) == {"piston_clamping_law": ["static", "sliding"]}
    assert len(combinations(parse_readings(["passage_flow_law", "fit_shear_law"]))) == 6
    for bad, rule in [(["passage_flow_law=turbulent"], "is not an option of passage_flow_law"),
                      (["relief_pressure_Pa"], "is a number, not a choice"),
                      (["passage_flow_law", "passage_flow_law=laminar"], "given twice"),
                      (["passage_flow_law=laminar,laminar"], "each option once"),
                      (["no_such_thing"], "unknown parameter")]:
        with pytest.raises(ParameterError, match=rule):
            parse_readings(bad)
    with pytest.raises(ParameterError, match=r"readings.*must be a list"):
        parse_targets({"point": [{"name": "a", "targets": {"frequency_Hz": {"value": 40, "tolerance": 1}}}],
                       "readings": {"passage_flow_law": 3}})


def test_the_command_refuses_bad_readings_before_running(capsys, tmp_path):
    f = tmp_path / "t.toml"
    f.write_text('[[point]]\nname = "a"\ntargets = { frequency_Hz = { value = 40, tolerance = 1 } }\n')
    code, out, err = cli(capsys, "calibrate-metrics", f, "--free", "relief_pressure_Pa=18 MPa:24 MPa",
                         "--reading", "passage_flow_law=turbulent", "--out", tmp_path / "o")
    assert code == 2 and "is not an option of passage_flow_law" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
    code, out, err = cli(capsys, "calibrate-metrics", f, "--free", "relief_pressure_Pa=18 MPa:24 MPa",
                         "--reading", "passage_flow_law", "--global")
    assert code == 2 and "--global" in err


def test_params_shows_each_reading_and_its_options(capsys):
    code, out, _ = cli(capsys, "params")
    assert code == 0
    for name, options in [("passage_model", "inertial | none | resistive"), ("passage_flow_law", "constant | churchill | laminar"),
                          ("piston_clamping_law", "static | sliding"), ("fit_shear_law", "eccentric | concentric"),
                          ("return_line_law", "turbulent | laminar")]:
        line = out.index(f"  {name} ")
        assert f"options: {options}" in out[line:line + 400], name
