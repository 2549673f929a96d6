"""Calibration (rockdrill.calibration): the statistics on analytic stand-ins against independent
estimates (covariance against the finite-difference Hessian of chi^2, a pair that acts only
through its product detected as not identifiable), recovery of known settings from the drill's
own noisy metrics, the targets files and bad input."""

import json

import numpy as np
import pytest

import rockdrill as rd
from rockdrill.calibration import Parameter, Point, calibrate_metrics, fit, global_start, load_targets, prepare
from rockdrill.calibration.targets import parse_targets
from rockdrill.errors import ParameterError
from cli_helpers import cli
from study_helpers import InterruptAfter

T = np.linspace(0.0, 1.0, 6)


def decay(X):
    """y_j = a exp(-b t_j) + c: smooth, nonlinear in b."""
    X = np.atleast_2d(X)
    return np.array([a * np.exp(-b * T) + c for a, b, c in X])


def product(X):
    """a and b act only through a*b."""
    X = np.atleast_2d(X)
    return np.array([a * b * T + c * T ** 2 for a, b, c in X])


def params(values, lo, hi):
    return [Parameter(n, l, h, v) for n, v, l, h in zip("abc", values, lo, hi)]


def chi2_hessian(model, x, target, tol, h):
    """Central-difference Hessian of chi^2(x) = sum ((model - target) / tol)^2: an estimate
    independent of the fit's Jacobian."""
    def chi2(z):
        r = (model(z)[0] - target) / tol
        return float(r @ r)
    n = len(x)
    H = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            ei, ej = np.eye(n)[i] * h[i], np.eye(n)[j] * h[j]
            H[i, j] = (chi2(x + ei + ej) - chi2(x + ei - ej) - chi2(x - ei + ej) + chi2(x - ei - ej)) / (4 * h[i] * h[j])
    return H


def test_covariance_matches_the_inverse_hessian_of_chi2():
    truth = np.array([2.0, 1.5, 0.3])
    tol = np.full(len(T), 0.01)
    target = decay(truth)[0]  # exact targets: chi^2 = 0 at the optimum, the Hessian is then 2 J^T J
    f = fit(decay, params([1.5, 1.0, 0.0], [0.5, 0.2, -1.0], [4.0, 4.0, 1.0]), target, tol)
    assert np.allclose(f.x, truth, rtol=1e-4, atol=1e-5)
    assert f.chi2 < 1e-6 and f.scale == 1.0
    cov_hessian = 2 * np.linalg.inv(chi2_hessian(decay, f.x, target, tol, 1e-3 * np.abs(f.x)))
    assert np.allclose(f.covariance, cov_hessian, rtol=0.03)
    # a correlation of a and c (both raise every value) and sensible intervals
    assert f.correlation[0, 2] < -0.3 and np.all(np.isfinite(f.sigma)) and not f.non_identifiable and not f.kinks
    lo, hi = f.ci95
    assert np.all(lo < truth) and np.all(truth < hi)


def test_a_poor_fit_widens_its_intervals_by_the_misfit():
    truth = np.array([2.0, 1.5, 0.3])
    tol = np.full(len(T), 0.01)
    target = decay(truth)[0] + 0.05 * np.array([1, -1, 1, -1, 1, -1])  # five tolerances off, alternating
    f = fit(decay, params([2.0, 1.5, 0.3], [0.5, 0.2, -1.0], [4.0, 4.0, 1.0]), target, tol)
    assert f.dof == 3 and f.chi2 > 3 * f.dof
    assert f.scale == pytest.approx(np.sqrt(f.chi2 / f.dof))
    unscaled = np.linalg.inv(f.jacobian.T @ f.jacobian)
    assert np.allclose(f.covariance, f.scale ** 2 * unscaled, rtol=1e-6)


def test_a_fit_stopped_by_its_iteration_limit_says_so():
    f = fit(decay, params([1.0, 3.5, -0.5], [0.5, 0.2, -1.0], [4.0, 4.0, 1.0]), decay([2.0, 1.5, 0.3])[0],
            np.full(len(T), 0.01), max_iterations=1)
    assert not f.success and any("before converging" in p for p in f.problems)


def test_a_pair_acting_only_through_its_product_is_not_identifiable():
    target = product([2.0, 3.0, 1.0])[0]
    tol = np.full(len(T), 0.01)
    f = fit(product, params([1.5, 2.5, 0.5], [1.0, 1.0, 0.0], [4.0, 4.0, 2.0]), target, tol)
    assert f.x[0] * f.x[1] == pytest.approx(6.0, rel=1e-4) and f.x[2] == pytest.approx(1.0, rel=1e-4)
    assert len(f.non_identifiable) == 1
    v = f.directions[f.non_identifiable[0]]
    # along a*b = const: b da + a db = 0, and with both ranges 3 wide the direction in ranges is ~ (a, -b)
    assert abs(v[2]) < 1e-6 and v[0] / v[1] == pytest.approx(-f.x[0] / f.x[1], rel=1e-3)
    assert not np.isfinite(f.sigma[0]) and not np.isfinite(f.sigma[1]) and np.isfinite(f.sigma[2])
    assert any("not identifiable" in p and "a" in p and "b" in p for p in f.problems)
    # the negative control: a and b acting separately are identified
    separate = lambda X: np.array([a * T + b * T ** 3 + c * T ** 2 for a, b, c in np.atleast_2d(X)])  # noqa: E731
    g = fit(separate, params([1.5, 2.5, 0.5], [1.0, 1.0, 0.0], [4.0, 4.0, 2.0]), separate([2.0, 3.0, 1.0])[0], tol)
    assert not g.non_identifiable and np.all(np.isfinite(g.sigma))


def test_an_optimum_on_a_kink_is_reported():
    # b acts with slope 1 below 1 and 3 above (a change of regime); the targets sit on the kink
    model = lambda X: np.array([[a + b, a - b - 2 * max(0.0, b - 1)] for a, b in np.atleast_2d(X)])  # noqa: E731
    ps = [Parameter("a", 0.0, 2.0, 0.5), Parameter("b", 0.0, 2.0, 0.5)]
    f = fit(model, ps, model([1.0, 1.0])[0], np.full(2, 0.01))
    assert f.x == pytest.approx([1.0, 1.0], abs=1e-4)
    assert f.kinks == ["b"] and any("not smooth in b" in p for p in f.problems)
    smooth = fit(model, ps, model([1.0, 0.5])[0], np.full(2, 0.01))
    assert not smooth.kinks


def test_a_global_start_from_differential_evolution_finds_the_basin():
    # in b, a global minimum at 0.5 (every residual zero) and a local one near 3.1 (r2 = 0 there, r3 not)
    model = lambda X: np.array([[a, (b - 0.5) * (b - 3.2), 0.3 * (b - 0.5)] for a, b in np.atleast_2d(X)])  # noqa: E731
    truth = [1.0, 0.5]
    target, tol = model(truth)[0], np.full(3, 0.01)
    ps = [Parameter("a", 0.0, 2.0, 1.2), Parameter("b", 0.0, 4.0, 3.5)]
    assert fit(model, ps, target, tol).x[1] > 2.5  # the local fit alone stays in the wrong basin
    start = global_start(model, ps, target, tol, popsize=8, maxiter=20, seed=1)
    f = fit(model, ps, target, tol, start=start)
    assert f.x == pytest.approx(truth, abs=1e-3)
    assert f.chi2_start > 100 and f.predicted_start[1] == pytest.approx(model([1.2, 3.5])[0][1])  # "before": the base values


# ---------------------------------------------------------------- the drill as the model

RUN = {"duration": 3.0, "stop_at_steady": True}


def test_recovers_known_settings_from_the_drills_own_noisy_metrics(reference):
    """The truth: relief and return-line drop moved off the reference; its steady metrics with
    0.1 % noise are the targets; the fit starts at the reference and must find the truth within
    its own stated uncertainty (3 sigma) and within 2 %."""
    # at 18.5 MPa the relief opens on the supply's peaks (about 20 MPa on the reference), so the
    # metrics see it; where it hardly opens (20 MPa and above) their change with it flattens out
    # and the fit passed or failed with the noise
    truth = {"relief_pressure_Pa": 18.5e6, "return_line_drop_Pa": 1.6e6}
    m = rd.simulate(reference.replace(truth), output_interval=None, **RUN).metrics()
    rng = np.random.default_rng(7)
    metrics = ["impact_velocity_m_s", "frequency_Hz", "mean_supply_pressure_MPa", "stroke_mm"]
    noisy = {k: m[k] * (1 + 0.001 * rng.standard_normal()) for k in metrics}
    targets = parse_targets({"point": [{"name": "truth", "targets": {k: {"value": v, "tolerance": "0.1 %"} for k, v in noisy.items()}}]})
    cal = calibrate_metrics(targets, reference, ["relief_pressure_Pa=17 MPa:24 MPa", "return_line_drop_Pa=1 MPa:3 MPa"],
                            options=RUN, max_iterations=12)
    f = cal.fit
    assert cal.trusted and f.success
    for i, name in enumerate(f.names):
        assert abs(f.x[i] - truth[name]) <= max(3 * f.sigma[i], 1e-9), name
        assert f.x[i] == pytest.approx(truth[name], rel=0.02), name
    assert f.chi2 < f.chi2_start / 100 and not f.non_identifiable
    assert (cal.residual_table().residual.abs() < 4).all()


def test_the_calibrated_set_records_its_provenance_and_loads_back(tmp_path, reference):
    targets = parse_targets({"title": "t", "point": [{"name": "p", "targets": {"frequency_Hz": {"value": 39.0, "tolerance": 0.5}}}]})
    cal = calibrate_metrics(targets, reference, ["relief_pressure_Pa=18 MPa:24 MPa"], options=RUN, max_iterations=6)
    written = cal.write(tmp_path, "my-fit")
    assert {p.name for p in written} == {"fit.json", "residuals.csv", "parameters.csv", "calibrated.toml"}
    q = rd.load_params(tmp_path / "calibrated.toml")
    e = q.entries["relief_pressure_Pa"]
    assert q.name == "my-fit" and e.provenance == "calibrated" and cal.date in e.note and "frequency_Hz" in q.description
    assert q["relief_pressure_Pa"] == pytest.approx(cal.fit.x[0]) and q["S_R"] == reference["S_R"]
    assert rd.load_params("reference").entries["relief_pressure_Pa"].provenance == "assumed"  # the reference untouched
    report = json.loads((tmp_path / "fit.json").read_text())
    assert report["residuals"][0]["metric"] == "frequency_Hz" and report["free"][0]["name"] == "relief_pressure_Pa"


def test_an_interrupted_fit_keeps_its_runs_and_a_rerun_replays_them(tmp_path, reference):
    targets = parse_targets({"point": [{"name": "p", "targets": {"frequency_Hz": {"value": 39.0, "tolerance": 0.5},
                                                                 "impact_velocity_m_s": {"value": 6.7, "tolerance": 0.05}}}]})
    free = ["relief_pressure_Pa=18 MPa:24 MPa", "return_line_drop_Pa=1 MPa:3 MPa"]
    with pytest.raises(KeyboardInterrupt):  # the start's run, then the first of the Jacobian's two
        calibrate_metrics(targets, reference, free, InterruptAfter(2), tmp_path / "s", RUN, max_iterations=6)
    kept = len(list((tmp_path / "s" / "rows").glob("*.json")))
    assert kept == 2
    cal = calibrate_metrics(targets, reference, free, None, tmp_path / "s", RUN, max_iterations=2)
    assert cal.runs == len(list((tmp_path / "s" / "rows").glob("*.json"))) - kept


# ---------------------------------------------------------------- targets and bad input

def test_the_shipped_paper_targets(reference):
    t = load_targets("paper-sr")
    assert [p.changes for p in t.points] == [{"S_R": "26.5 mm"}, {"S_R": "28.5 mm"}, {"S_R": "30.5 mm"}]
    v = {p.name: {x.metric: x for x in p.targets} for p in t.points}
    assert v["S_R 28.5 mm"]["impact_velocity_m_s"].value == 7.740 and v["S_R 30.5 mm"]["frequency_Hz"].value == 37
    assert v["S_R 26.5 mm"]["impact_velocity_m_s"].tolerance == pytest.approx(0.07507)
    assert not v["S_R 26.5 mm"]["impact_power_kW"].fitted  # a function of the other two: a check
    _, _, free = prepare(t)
    assert len(free) >= 2 and all(f.lo <= reference[f.name] <= f.hi for f in free)


def test_a_rig_summary_is_a_point_with_its_spreads_as_tolerances(tmp_path):
    summary = {"impact_velocity_m_s": 6.5, "impact_velocity_m_s_std": 0.08, "frequency_Hz": 40.0, "frequency_Hz_std": 0.01,
               "stroke_mm": None, "blows": 30}
    (tmp_path / "rig").mkdir()
    (tmp_path / "rig" / "summary.json").write_text(json.dumps(summary))
    f = tmp_path / "t.toml"
    f.write_text('[[point]]\nname = "rig"\nanalyze = "rig"\nset = { S_R = "28.5 mm" }\n')
    t = load_targets(f)
    got = {x.metric: (x.value, x.tolerance) for x in t.points[0].targets}
    assert got == {"impact_velocity_m_s": (6.5, 0.08), "frequency_Hz": (40.0, pytest.approx(0.2))}  # spread, or 0.5 % floor
    assert Point.from_rig(summary, ["frequency_Hz"]).targets[0].tolerance == pytest.approx(0.2)


@pytest.mark.parametrize("metric", ["stroke_mm", "rebound_velocity_m_s", "valve_switch_return_ms", "valve_switch_impact_ms"])
def test_a_rig_point_refuses_a_metric_the_analysis_reads_otherwise_than_the_simulator(tmp_path, metric):
    # on a recording generated from the reference itself these miss the model by 1-57 %: a fit would
    # move away from the truth (`rockdrill calibrate` reads the model like the rig and takes them)
    summary = {metric: 1.0, f"{metric}_std": 0.1, "frequency_Hz": 40.0, "blows": 30}
    with pytest.raises(ParameterError, match=rf"point 'rig': metrics = '{metric}': is read from a recording otherwise.*rockdrill calibrate"):
        Point.from_rig(summary, [metric, "frequency_Hz"], name="rig")


@pytest.mark.parametrize("text, match", [
    ('[[point]]\ntargets = { impact_velocity_ms = 7.5 }\n', "is not a metric; did you mean impact_velocity_m_s"),
    ('[[point]]\nset = { S_Rx = 28 }\ntargets = { frequency_Hz = { value = 40, tolerance = 1 } }\n', "unknown parameter"),
    ('title = "nothing"\n', "at least one \\[\\[point\\]\\]"),
    ('[[point]]\nname = "a"\n', "needs at least one target"),
    ('[[point]]\ntargets = { frequency_Hz = 40 }\n', "has no tolerance"),
    ('[[point]]\ntargets = { frequency_Hz = { value = 40, tolerance = -1 } }\n', "must be positive"),
    ('[[point]]\ntargets = { frequency_Hz = { value = "fast", tolerance = 1 } }\n', "must be a finite number"),
    ('[[point]]\nset = { S_R = 28, return_signal_position_m = 0.028 }\ntargets = { frequency_Hz = { value = 40, tolerance = 1 } }\n', "given twice"),
    ('[[point]]\nanalyze = "missing.json"\n', "does not exist"),
    ('[[points]]\n', "is not a key of a targets file"),
])
def test_bad_targets_files_name_the_entry(tmp_path, text, match):
    f = tmp_path / "t.toml"
    f.write_text(text)
    with pytest.raises(ParameterError, match=match):
        load_targets(f)


GOOD = '[[point]]\nname = "p"\ntargets = { frequency_Hz = { value = 40, tolerance = 1 } }\n'


@pytest.mark.parametrize("free, match", [
    (["relief_pressure_Px=18 MPa:24 MPa"], "unknown parameter"),
    (["relief_pressure_Pa=21 MPa:24 MPa"], "the bounds exclude the base value 20 MPa"),
    (["relief_pressure_Pa=24 MPa:18 MPa"], "needs LO < HI"),
    (["relief_pressure_Pa"], "must be NAME=LO:HI"),
    (["valve_topology=0:1"], "choice parameter"),
    (["relief_pressure_Pa=18 MPa:24 MPa", "relief_pressure_Pa=19 MPa:22 MPa"], "given twice"),
    ([], "give at least one setting"),
])
def test_bad_free_settings_are_refused_before_any_run(tmp_path, free, match):
    f = tmp_path / "t.toml"
    f.write_text(GOOD)
    with pytest.raises(ParameterError, match=match):
        prepare(f, "reference", free)


def test_a_free_setting_a_point_sets_is_refused(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text(GOOD.replace('name = "p"', 'name = "p"\nset = { S_R = 27 }'))
    with pytest.raises(ParameterError, match="sets return_signal_position_m; a setting cannot be both"):
        prepare(f, "reference", ["S_R=26:30"])


def test_a_target_the_model_cannot_compute_is_refused_and_nothing_is_written(tmp_path, reference):
    # 5 ms of simulated time holds no blow: the run has no impact velocity
    targets = parse_targets({"point": [{"name": "p", "targets": {"impact_velocity_m_s": {"value": 7.0, "tolerance": 0.1}}}]})
    with pytest.raises(ParameterError, match="point 'p': impact_velocity_m_s .* cannot compute this target"):
        calibrate_metrics(targets, reference, ["relief_pressure_Pa=18 MPa:24 MPa"], store_dir=tmp_path / "s",
                          options={"duration": 0.005, "stop_at_steady": True})
    assert not (tmp_path / "s").exists()


def test_a_rig_recordings_blow_metrics_calibrate_through_the_same_path(tmp_path, reference):
    """A generated recording of a drill with a smaller pump flow, analysed as a rig's
    (`rockdrill analyze --out` writes summary.json), is a targets point; the fit from the
    reference finds the flow within 3 % (the analysis reads the velocity within 1 %)."""
    from rockdrill.rig import analyze, generate, read
    from rockdrill.rig.analysis import Settings

    truth = reference.replace(pump_flow_m3_s="125 L/min")
    rec = read(generate.write(generate.degrade(generate.clean(truth, 0.3, 0.3, rate=2e5)), tmp_path / "rig.csv"))
    _, summary = analyze(rec, reference["piston_mass_kg"], Settings(stroke_signal_position=reference["stroke_signal_position_m"]))
    (tmp_path / "rig").mkdir()
    (tmp_path / "rig" / "summary.json").write_text(json.dumps(summary))
    f = tmp_path / "rig.toml"
    f.write_text('[[point]]\nname = "rig"\nanalyze = "rig"\nmetrics = ["impact_velocity_m_s", "frequency_Hz"]\n')
    cal = calibrate_metrics(f, reference, ["pump_flow_m3_s=110 L/min:160 L/min"], options=RUN, max_iterations=8)
    assert cal.fit.x[0] == pytest.approx(125 / 60e3, rel=0.03), cal.text()
    assert cal.fit.chi2 < 0.05 * cal.fit.chi2_start


def test_the_shipped_calibrated_set_differs_from_the_reference_only_in_its_fitted_settings_and_readings(reference):
    from rockdrill.calibration import prepare_readings

    p = rd.load_params("paper-calibrated")
    t, _, free = prepare("paper-sr")
    readings = prepare_readings(t)
    changed = {n for n in reference if p[n] != reference[n]}
    # the fitted settings all moved; a reading may equal the reference's, and is then no change
    assert {f.name for f in free} <= changed <= {f.name for f in free} | set(readings)
    for f in free:
        e = p.entries[f.name]
        assert e.provenance == "calibrated" and "paper-sr" in e.note and f.lo <= p[f.name] <= f.hi
    for name, options in readings.items():
        e = p.entries[name]
        assert e.provenance == "calibrated" and "AIC" in e.note and e.given in options
    assert "residuals" in p.description and reference.entries["relief_pressure_Pa"].provenance == "assumed"


# ---------------------------------------------------------------- the command


ONE_POINT = '[[point]]\nname = "p"\ntargets = { frequency_Hz = { value = 39.0, tolerance = 0.5 } }\n'


@pytest.mark.parametrize("text, free, extra, fragment", [
    ('[[point]]\ntargets = { frequency_hz = { value = 40, tolerance = 1 } }\n', "relief_pressure_Pa=18 MPa:24 MPa", [],
     "is not a metric; did you mean frequency_Hz?"),
    (ONE_POINT, "relief_presure_Pa=18 MPa:24 MPa", [], "unknown parameter; did you mean relief_pressure_Pa?"),
    ('title = "empty"\n', "relief_pressure_Pa=18 MPa:24 MPa", [], "needs at least one [[point]]"),
    (ONE_POINT, "relief_pressure_Pa=21 MPa:24 MPa", [], "the bounds exclude the base value 20 MPa"),
    (ONE_POINT.replace("frequency_Hz", "impact_velocity_m_s"), "relief_pressure_Pa=18 MPa:24 MPa", ["--duration", "0.005"],
     "cannot compute this target"),
])
def test_bad_input_is_one_line_exit_code_2_and_nothing_written(capsys, tmp_path, text, free, extra, fragment):
    f = tmp_path / "t.toml"
    f.write_text(text)
    code, out, err = cli(capsys, "calibrate-metrics", f, "--free", free, "--out", tmp_path / "o", "--write-set",
                         tmp_path / "set.toml", "--executor", "serial", "--no-progress", *extra)
    assert code == 2 and fragment in err and err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "o").exists() and not (tmp_path / "set.toml").exists() and out == ""


def test_the_command_reports_and_writes_the_calibrated_set(capsys, tmp_path):
    f = tmp_path / "t.toml"
    f.write_text(ONE_POINT)
    code, out, err = cli(capsys, "calibrate-metrics", f, "--free", "relief_pressure_Pa=18 MPa:24 MPa", "--out", tmp_path / "o",
                         "--write-set", tmp_path / "set.toml", "--name", "fitted", "--executor", "serial", "--no-progress",
                         "--max-iterations", "6")
    assert code == 0, err
    assert "relief_pressure_Pa" in out and "| p | frequency_Hz | 39 |" in out and "identifiability" in out
    assert {p.name for p in (tmp_path / "o").iterdir()} >= {"fit.json", "residuals.csv", "parameters.csv", "calibrated.toml", "designs"}
    q = rd.load_params(tmp_path / "set.toml")
    assert q.name == "fitted" and q.entries["relief_pressure_Pa"].provenance == "calibrated"
    code, out, _ = cli(capsys, "calibrate-metrics", f, "--free", "relief_pressure_Pa=18 MPa:24 MPa", "--out", tmp_path / "o",
                       "--executor", "serial", "--no-progress", "--max-iterations", "6", "--json")
    assert code == 0 and json.loads(out)["model_runs"] == 0  # every run replayed from <out>/designs
