"""Bad input as a new user gives it: every one ends in one line naming the parameter, its value
and the rule (exit code 2 on the CLI), never a traceback, and nothing is written. Parsers are
fuzzed with random unit strings, numbers, TOML values and option values."""

import math
import random
import string

import pytest

import rockdrill as rd
from cli_helpers import cli
from rockdrill.errors import ParameterError
from rockdrill.params import convert, resolve_name, specs


@pytest.fixture(autouse=True)
def default_memory_budget():
    yield
    from rockdrill.limits import set_budget

    set_budget(None)  # a budget one test gave must not hold for the next


def bad(capsys, *args, fragment=""):
    code, out, err = cli(capsys, *args)
    assert code == 2, (code, out, err)
    assert "Traceback" not in err and err.startswith("error: ") and err.strip().count("\n") == 0, err
    assert fragment in err, err
    return err


BIG = "1" + "0" * 400


@pytest.mark.parametrize("args, fragment", [
    (["simulate", "--set", "S_R=28.5 mm/0"], "return_signal_position_m"),
    (["simulate", "--set", "S_R=28.5 )(mm"], "unknown unit"),
    (["simulate", "--set", f"S_R={BIG}"], "return_signal_position_m"),
    (["simulate", "--set", "S_R=26", "--set", "return_signal_position_m=0.0305"], "given twice"),
    (["simulate", "--set", "S_R=26", "--set", "S_R=27"], "given twice"),
    (["simulate", "--output-interval", "0"], "--output-interval"),
    (["simulate", "--duration", "abc"], "--duration"),
    (["simulate", "--duration", "1", "--duration"], "--duration"),
    (["optimize"], "--var"),
    (["optimize", "--var", "S_R=26:30", "--metric", "nonsense"], "--metric"),
    (["optimize", "--var", "S_R=26:30", "--pareto", "peak_rear_pressure"], "did you mean peak_rear_pressure_MPa"),
    (["optimize", "--var", "S_R=26:30", "--constraint", "strok_mm<=57"], "--constraint"),
    (["optimize", "--var", "S_R=26:30", "--var", "return_signal_position_m=0.027:0.03"], "given twice"),
    (["optimize", "--var", "S_R=26:30", "--popsize", "0"], "--popsize"),
    (["optimize", "--var", "S_R=nan:30"], "S_R"),
    (["sensitivity", "--var", "S_R=26:30", "--samples", "0"], "--samples"),
    (["sensitivity", "--var", "S_R=26:30", "--method", "sobol", "--samples", "6"], "power of 2"),
    (["sensitivity", "--var", "S_R=26:30", "--metric", "powr"], "--metric"),
    (["sweep", "S_R=26,27", "return_signal_position_m=0.03"], "given twice"),
    (["sweep", "S_R=26,27", "--scheduler", "not a url"], "--scheduler"),
    (["sweep", "S_R=26,27", "--workers", "0"], "--workers"),
    # an option that would be ignored is refused, as simulate --steady-tol without --until-steady
    (["sweep", "S_R=26,27", "--workers", "2", "--executor", "serial"], "--workers = 2: sets the size of a pool"),
    (["sweep", "S_R=26,27", "--seed", "3"], "--seed = 3: seeds the Latin hypercube: it applies only with --lhs"),
    (["sweep", "S_R=26,27", "--out", "t.csv"], "--out = 't.csv': is written as a Parquet table: name it .parquet"),
    (["params", "--json", "--markdown"], "--json and --markdown = 'both given': choose one output format"),
    (["outputs", "--markdown", "--json"], "--json and --markdown = 'both given': choose one output format"),
    (["sweep", "S_R=26,27", "--lhs", "0"], "--lhs"),
    (["sweep", "valve_topology=double_pilot", "--lhs", "3"], "choice parameter"),
    (["params", "--toml", "--set", "valve_topology=1"], "valve_topology"),
    (["simulate", "--set", "FOO=3"], "FOO = '3' (in --set): unknown parameter"),  # the value typed, not the key again
    (["sweep", "FOO=1,2"], "FOO = '1,2' (in sweep): unknown parameter"),
    (["optimize", "--var", "FOO=1:2"], "FOO = '1:2' (in --var): unknown parameter"),
    (["simulate", "--set", "S_R=100", "--set", "P_H=7"], "(in --set S_R=100 --set P_H=7 on built-in 'reference'): plus"),
    (["simulate", "--set", "S_R=-3"], "= '-3' (in --set): must be in (0, 1000] mm (that is (0, 1] m)"),  # in the unit typed
    (["simulate", "--set", "S_R=-3 cm"], "must be in (0, 100] cm (that is (0, 1] m)"),
    (["simulate", "--set", "return_signal_position_m=-3"], "(in --set): must be in (0, 1] m"),
    (["accumulator", "--pressure", "3"], "--pressure = '3 MPa': must exceed the HP pre-charge (6 MPa)"),
    (["size", "--energy", "250", "--velocity", "6", "--frequency", "40"], "--energy/--velocity = '250 J and 6 m/s': give the "
                                                                           "impact energy or the impact velocity, not both"),
    (["size", "--energy", "250", "--frequency", "40", "--max-pressure", "1"], "--max-pressure = '1 MPa': must exceed the "
                                                                              "return pressure (1.5 MPa)"),
    (["design", "--switching-time", "0"], "--switching-time = '0 ms': must be positive"),
    (["size", "--energy", "250", "--frequency", "40", "--switching-time", "0"], "--switching-time = '0 ms': must be positive"),
    (["design", "--kv", "0"], "--kv = '0': must be positive"),
    (["size", "--energy", "1e9", "--frequency", "40"], "more than the pump's 140 L/min can deliver"),
    (["analyze", "nope.csv", "--map", "."], "map = '.': is a folder"),
    (["calibrate", "nope.csv", "--free", "S_R", "--free", "return_signal_position_m"], "given twice"),
    (["calibrate", "nope.csv", "--free", "S_R", "--max-evaluations", "0"], "--max-evaluations"),
    (["blow", "--velocity", "-5"], "--velocity = '-5 m/s': must be positive"),
    (["blow", "--velocity", "nan"], "--velocity"),
    (["blow", "--velocity", "abc"], "--velocity"),
    (["blow", "--velocity", "10", "--set", "S_R=abc"], "return_signal_position_m"),
    (["export-fmu", "--out", "x.zip"], "--out"),
    (["export-fmu", "--out", "x.fmu", "--fmi", "4"], "--fmi"),
    (["generate-recording", "x.csv", "--set", "S_R=abc"], "return_signal_position_m"),
    (["generate-recording", "x.xyz"], "must end in .csv"),
    (["generate-recording", "x.csv", "--mat73"], ".mat with --mat73"),
])
def test_bad_input_is_one_line_with_exit_code_2(capsys, args, fragment):
    bad(capsys, *args, fragment=fragment)


def test_usage_errors_are_one_line_not_a_framed_box(capsys):
    for args in (["simulate", "--frobnicate"], ["optimize"], ["simulate", "--duration", "abc"], ["nosuchcommand"]):
        err = bad(capsys, *args)
        assert "╭" not in err and "│" not in err


def test_version(capsys):
    code, out, _ = cli(capsys, "--version")
    assert code == 0 and out.strip() == f"rockdrill {rd.__version__}"


def test_memory_limits_refuse_before_any_work_with_the_estimate(capsys, tmp_path):
    out = tmp_path / "run"
    err = bad(capsys, "simulate", "--duration", "100", "--output-interval", "1e-7", "--out", out, fragment="--output-interval")
    assert "1e+09 samples" in err and "TB of memory" in err
    assert not out.exists(), "nothing is written"
    err = bad(capsys, "sweep", "S_R=26:31:100000000", "--out", tmp_path / "s.parquet", fragment="1e+08 designs")
    assert "GB of memory" in err and not list(tmp_path.iterdir())
    bad(capsys, "sweep", "S_R=26:31:1000", "P_H=6:8:1000", fragment="1e+06 designs", *["--memory-budget", "1 GB"])
    err = bad(capsys, "sweep", "S_R=26,27", "--memory-budget", "lots", fragment="--memory-budget")
    assert "e.g. '2 GB'" in err, err  # a memory for the example, not a length
    bad(capsys, "sweep", "S_R=26:31:1000", "P_H=6:8:1000", fragment="1e+06 designs", *["--memory-budget", "1GB"])
    bad(capsys, "sensitivity", "--var", "S_R=26:30", "--samples", "1000000000", fragment="designs needs about")
    bad(capsys, "optimize", "--var", "S_R=26:30", "--maxiter", "1000000000", fragment="designs needs about")
    with pytest.raises(ParameterError, match="samples"):
        rd.simulate(rd.load_params(), duration=100.0, output_interval=1e-7)


@pytest.fixture(scope="module")
def recording_csv(tmp_path_factory):
    """0.3 s of the reference drill as a 20 kHz rig records it (about 0.5 MB of CSV)."""
    from rockdrill.rig import generate

    rec = generate.degrade(generate.clean(rd.load_params(), 0.3, 0.4), generate.Degradation(missing=0))
    return generate.write(rec, tmp_path_factory.mktemp("rec") / "r.csv")


def test_a_recording_beyond_the_memory_budget_is_refused_before_any_work(capsys, recording_csv, monkeypatch):
    from rockdrill.limits import BYTES_READ_PER_FILE_BYTE, set_budget
    from rockdrill.rig import read
    from rockdrill.rig import readers
    from rockdrill.rig.calibrate import Free, calibrate
    from rockdrill.rig.compare import compare
    from rockdrill.simulation import counting_runs

    reading = recording_csv.stat().st_size * BYTES_READ_PER_FILE_BYTE["csv"]
    set_budget(int(0.9 * reading))
    monkeypatch.setattr(readers, "_READERS", {})  # not even opened
    with pytest.raises(ParameterError, match=r"reading this .* CSV file needs about .* more than the budget"):
        read(recording_csv)
    monkeypatch.undo()
    set_budget(int(1.1 * reading))
    rec = read(recording_csv)
    # the model's run at the recording's 20 kHz for 1 s: 2e4 samples x its columns x 40 B, about 35 MB
    set_budget("20 MB")
    runs = []
    with counting_runs(lambda: runs.append(1)):
        with pytest.raises(ParameterError, match=r"recording = .*r.csv.*the model's run of 1 s at \d+ Hz"):
            compare(rec, rd.load_params())
        with pytest.raises(ParameterError, match=r"5 times the recording's rate"):
            compare(rec, rd.load_params(), anti_alias=8000)
        with pytest.raises(ParameterError, match="the model's run"):
            calibrate(rec, rd.load_params(), [Free("rock_stiffness_N_m", 1e9, 2e9, 1.5e9)])
    assert runs == [], "refused before any model run"
    set_budget(None)
    monkeypatch.setenv("ROCKDRILL_MEMORY_BUDGET", "20 MB")
    for command in (["compare-rig", recording_csv], ["calibrate", recording_csv, "--free", "rock_stiffness_N_m"]):
        err = bad(capsys, *command, fragment="more than the budget of 20 MB")
        assert "MB of memory" in err
    monkeypatch.setenv("ROCKDRILL_MEMORY_BUDGET", f"{int(0.9 * reading)} B")
    bad(capsys, "analyze", recording_csv, fragment="reading this")


def test_unwritable_or_odd_outputs_are_bad_input_and_nothing_is_written(capsys, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    bad(capsys, "sweep", "S_R=26,27", "--out", f / "s.parquet", fragment="--out")
    bad(capsys, "sweep", "S_R=26,27", "--out", tmp_path, fragment="is a folder")
    bad(capsys, "sweep", "S_R=26,27", "--plots", f, fragment="--plots")
    bad(capsys, "params", "--toml", "--out", tmp_path, fragment="is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_api_refuses_wrong_types_by_name(reference):
    for thing in (123, None, True, 4.5, ["reference"]):
        with pytest.raises(ParameterError, match="parameter set"):
            rd.load_params(thing)
    with pytest.raises(ParameterError, match="parameter set"):
        rd.simulate(42)
    with pytest.raises(ParameterError, match="too large"):
        reference.replace(S_R=10**400)
    with pytest.raises(ParameterError, match="given twice"):
        reference.replace({"S_R": 26}, return_signal_position_m=0.0305)
    with pytest.raises(ParameterError, match="mapping"):
        reference.replace(5)


def test_replace_takes_pint_quantities(reference):
    import pint

    u = pint.UnitRegistry()  # a registry of the user's own
    p = reference.replace(S_R=u.Quantity(30.5, "mm"), P_H=u.Quantity(7, "MPa"), pump_flow_m3_s=u.Quantity(120, "L/min"))
    assert p["S_R"] == pytest.approx(0.0305) and p["P_H"] == pytest.approx(7e6) and p["Q"] == pytest.approx(0.002)
    with pytest.raises(ParameterError, match="not a length") as e:
        reference.replace(S_R=u.Quantity(3, "kg"))
    assert e.value.name == "return_signal_position_m"
    with pytest.raises(ParameterError, match="single number"):
        reference.replace(S_R=u.Quantity([1.0, 2.0], "mm"))


def _toml(tmp_path, body, name="drill.toml"):
    f = tmp_path / name
    f.write_text(body)
    return f


@pytest.mark.parametrize("value, fragment", [
    ("true", "not true/false"), (BIG, "too large"), ("1979-05-27", "must be a number"), ("[1, 2]", "must be a number"),
    ("{ a = 1 }", "must be a number"), ('"28.5 mm/0"', "unknown unit"), ("nan", "finite"), ("-inf", "finite"),
])
def test_toml_values_that_are_not_numbers_are_refused_by_name(tmp_path, value, fragment):
    for form in (f'[parameters.S_R]\nvalue = {value}\nprovenance = "user"\n', f"[parameters]\nS_R = {value}\n"):
        with pytest.raises(ParameterError) as e:
            rd.load_params(_toml(tmp_path, 'base = "reference"\n' + form))
        if value.startswith("{") and "value" not in form:  # a table under the name is an entry with a stray key
            assert e.value.name == "parameters.S_R.a" and "Extra inputs" in e.value.rule
            continue
        assert e.value.name == "return_signal_position_m" and fragment in str(e.value)


def test_a_file_without_name_or_parameters_gets_a_short_message(tmp_path):
    text = (rd.params.resources.files("rockdrill.data") / "reference.toml").read_text()
    # no name: the file's stem names the set
    assert rd.load_params(_toml(tmp_path, text.replace('name = "reference"', ""), "mine.toml")).name == "mine"
    with pytest.raises(ParameterError) as e:
        rd.load_params(_toml(tmp_path, 'name = "x"\ncolour = "red"\n' + text.split("\n[parameters.", 1)[1].join(["[parameters.", ""])))
    assert len(str(e.value)) < 300
    with pytest.raises(ParameterError) as e:
        rd.load_params(_toml(tmp_path, "name = 5\n"))
    assert e.value.name == "name" and len(str(e.value)) < 300


# ---------------------------------------------------------------- fuzzing

TOKENS = ["mm", "m", "kg", "MPa", "bar", "L/min", "%", "/", "*", "**", "^", "0", "1e400", "(", ")", "-", "+", ".", "e",
          " ", "µ", "deg", "Pa*s", "s", "1/0", "nan", "inf", "__", "[", "]", "'", '"', "\\", ",", ":", "=", "#"]


def _random_text(rng):
    n = rng.randint(0, 6)
    if rng.random() < 0.3:
        return "".join(rng.choice(string.printable) for _ in range(rng.randint(0, 12)))
    return "".join(rng.choice(TOKENS) for _ in range(n))


def _random_value(rng):
    kind = rng.random()
    if kind < 0.45:
        return f"{rng.choice(['', '-', '+'])}{rng.choice(['28.5', '0', '1e3', '1e-300', '1e308', '7', '.5', '5.'])} {_random_text(rng)}"
    if kind < 0.6:
        return rng.choice([True, False, None, 10**400, -10**400, float("nan"), float("inf"), 0, -1, 1e308, [], {}, b"28"])
    if kind < 0.8:
        return rng.uniform(-1e6, 1e6)
    return _random_text(rng)


def test_fuzz_values_and_units_give_a_number_or_a_named_parameter_error():
    rng = random.Random(1)
    names = list(specs())
    keys = names + [s.symbol for s in specs().values() if s.symbol]
    seen = 0
    for _ in range(3000):
        key = rng.choice(keys)
        value = _random_value(rng)
        try:
            si = convert(key, value)
        except ParameterError as e:
            assert e.name == resolve_name(key), (key, value, e)
            assert "\n" not in str(e)
            seen += 1
            continue
        assert isinstance(si, float) and math.isfinite(si), (key, value, si)
    assert seen > 1000  # most random text is refused, each time by name


def test_fuzz_choice_parameters_accept_only_their_option_names():
    rng = random.Random(2)
    choices = [s for s in specs().values() if s.options]
    assert choices
    for _ in range(500):
        spec = rng.choice(choices)
        value = rng.choice([_random_value(rng), rng.choice(spec.options) + rng.choice(["", " ", "x", "_"]), rng.randint(-2, 5)])
        try:
            si = convert(spec.name, value)
        except ParameterError as e:
            assert e.name == spec.name and "must be one of" in e.rule
            continue
        assert spec.options[int(si)] == value.strip()


def _toml_literal(rng):
    return rng.choice([
        "true", "false", BIG, f"-{BIG}", "1979-05-27", "07:32:00", "[]", "[1, 2]", "{}", "nan", "+inf", "0x1F", "1_000",
        "28.5", "-1", "0", "1e308", "1e-308", f'"{_random_text(rng)}"'.replace("\\", "").replace('"', "", 1).join(['"', '']),
        f'"28.5 {rng.choice(TOKENS)}"', "'literal mm'",
    ])


def test_fuzz_toml_values_load_or_name_the_parameter(tmp_path):
    rng = random.Random(3)
    keys = list(specs()) + [s.symbol for s in specs().values() if s.symbol]
    f = tmp_path / "fuzz.toml"
    for _ in range(200):
        key = rng.choice(keys)
        literal = _toml_literal(rng)
        body = f'base = "reference"\n[parameters]\n{key} = {literal}\n'
        f.write_text(body)
        try:
            p = rd.load_params(f)
        except ParameterError as e:
            assert "\n" not in str(e), body
            assert e.name == "file" or resolve_name(key) in e.name or f"parameters.{key}." in e.name or e.name in specs(), (body, e)
            continue
        assert all(math.isfinite(v) for v in p.vector()), body


def test_fuzz_cli_option_values_exit_2_in_one_line(capsys):
    rng = random.Random(4)
    options = [("simulate", "--duration"), ("simulate", "--rtol"), ("simulate", "--output-interval"),
               ("sweep", "--lhs"), ("optimize", "--popsize"), ("sensitivity", "--samples"), ("simulate", "--set")]
    for _ in range(40):
        command, option = rng.choice(options)
        value = rng.choice(["", "nan", "-1", "0", "abc", "1e999", "--", "S_R", "S_R=", "=3", "S_R=1 mm/0", _random_text(rng)])
        extra = ["--var", "S_R=26:30"] if command in ("optimize", "sensitivity") else ["S_R=26,27"] if command == "sweep" else []
        code, out, err = cli(capsys, command, *extra, option, value, "--duration", "-1") if command != "simulate" \
            else cli(capsys, command, option, value, "--duration", "-1")
        assert code == 2, (command, option, value, code, err)
        assert "Traceback" not in err and err.strip().count("\n") == 0, err
    # the design, rig, wave and FMU commands; each with a later bad option, so that nothing runs
    later = {"blow": ["--set", "S_R=abc"], "size": ["--frequency", "40", "--tolerance", "-1"], "accumulator": ["--ripple", "-1"],
             "export-fmu": ["--out", "x.zip"], "analyze": ["nope.csv"], "design": ["--set", "S_R=abc"]}
    options = [("blow", "--velocity"), ("size", "--energy"), ("size", "--switching-time"), ("accumulator", "--pressure"),
               ("accumulator", "--flow-amplitude"), ("export-fmu", "--fmi"), ("analyze", "--bandwidth"), ("analyze", "--rate"),
               ("design", "--kv"), ("design", "--friction")]
    for _ in range(40):
        command, option = rng.choice(options)
        value = rng.choice(["", "nan", "-1", "abc", "1e999", "-1e999", "--", "true", "1 mm", _random_text(rng)])
        code, out, err = cli(capsys, command, option, value, *later[command])
        assert code == 2, (command, option, value, code, err)
        assert "Traceback" not in err and err.startswith("error: ") and err.strip().count("\n") == 0, (command, option, value, err)
        assert option in err or later[command][-1].split("=")[0] in err, (command, option, value, err)
