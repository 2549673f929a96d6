"""A fuzz harness over every input a user or a file gives rockdrill: drill files (and the bases
they name), --set changes, study specs (sweep's NAME=VALUES, optimize's --var and --constraint),
recordings in all five formats (written by the upstream libraries, then cut, flipped and
overwritten byte by byte) with channel maps, and the FMU's calls (parameters, inputs, the
experiment, steps). Hypothesis draws the cases from a fixed seed (`derandomize`), so the run is
the same every time; CASES says how many each harness draws.

The rule each CLI case must keep: it ends in exit 0 (a valid input, with its result) or in exit
2 (bad input) or 1 (a failed run) with exactly one error line, the last of stderr, every other
line a warning of ours, every line plain characters; no traceback, no "internal error", no
hang (30 s); and nothing outside the case's own folder touched (a neighbouring folder with a
user's files and a FIFO is compared before and after). For the FMU: every call returns OK or an
error whose logged message is one line, never an internal error, and the process lives on."""

import math
import os
import shutil
import stat
import tempfile
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from cli_helpers import cli
from rockdrill.limits import set_budget
from rockdrill.params import aliases, specs

CASES = {"drill files": 120, "--set": 120, "study specs": 50, "optimize specs": 15, "recordings": 25, "channel maps": 25,
         "FMU calls": 30}  # "recordings": per format
FORMATS = ("csv", "mat", "tdms", "uff", "mf4")
OUTCOMES: dict[str, dict[str, int]] = {}


def fuzz(harness: str):
    return settings(max_examples=CASES[harness], deadline=None, derandomize=True, database=None, print_blob=False,
                    phases=(Phase.explicit, Phase.generate, Phase.shrink),
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large])


class Arena:
    """A folder for the cases, and beside them a user's files (and a FIFO) nothing may touch."""

    def __init__(self, root: Path):
        self.root = root
        user = root / "users-files"
        user.mkdir()
        (user / "series.csv").write_text("my own series\n")
        (user / "drill.toml").write_text('base = "reference"\n')
        os.mkfifo(user / "pipe")

    def snapshot(self, skip: Path) -> dict:
        out = {}
        for dirpath, dirnames, filenames in os.walk(self.root):
            if Path(dirpath) == skip:
                dirnames[:] = []
                continue
            dirnames[:] = [d for d in dirnames if Path(dirpath, d) != skip]
            for name in filenames + dirnames:
                st_ = os.lstat(Path(dirpath, name))
                out[str(Path(dirpath, name).relative_to(self.root))] = (stat.S_IFMT(st_.st_mode), st_.st_size, st_.st_mtime_ns)
        return out

    def case(self, capsys, harness: str, args: list, files: dict[str, bytes | str] | None = None) -> str:
        """Runs `rockdrill ARGS` in a fresh folder holding `files`; checks the rule; the outcome."""
        folder = Path(tempfile.mkdtemp(dir=self.root))
        for name, data in (files or {}).items():
            path = folder / name
            if data is None:
                os.mkfifo(path)
            else:
                path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8", "surrogatepass"))
        before, cwd = self.snapshot(folder), os.getcwd()
        os.chdir(folder)
        try:
            result = {}
            with warnings.catch_warnings(record=True) as shown:  # on a terminal, each would be more lines
                warnings.simplefilter("always")
                thread = threading.Thread(target=lambda: result.update(r=cli(capsys, *args)), daemon=True)
                thread.start()
                thread.join(30)
            assert not thread.is_alive(), f"rockdrill {args} still runs after 30 s"
            code, out, err = result["r"]
        finally:
            os.chdir(cwd)
            set_budget(None)  # a case's --memory-budget holds for the in-process calls after it
        assert not shown, f"rockdrill {args}: {[str(w.message) for w in shown]}"  # (the CLI shows no library's warning)
        outcome = obeys_the_rule(args, code, out, err)
        assert self.snapshot(folder) == before, f"rockdrill {args} touched files outside its folder"
        shutil.rmtree(folder)
        counts = OUTCOMES.setdefault(harness, {})
        counts[outcome] = counts.get(outcome, 0) + 1
        return outcome


def obeys_the_rule(args, code: int, out: str, err: str) -> str:
    where = f"rockdrill {args}: exit {code}\n{err[-2000:]}"
    assert "Traceback" not in out + err and "internal error" not in err, where
    lines = err.strip().splitlines()
    assert all(line.isprintable() for line in lines), where
    if code == 0:
        assert all(line.startswith("warning: ") for line in lines), where
        return "accepted"
    assert code in (1, 2), where
    assert lines and lines[-1].startswith("error: ") and all(line.startswith("warning: ") for line in lines[:-1]), where
    return "refused" if code == 2 else "failed"


@pytest.fixture
def arena(tmp_path):
    return Arena(tmp_path)


@pytest.fixture(scope="module", autouse=True)
def outcomes_of_both_kinds():
    """A harness whose cases are all refused, or all accepted, tests little: each must have both."""
    yield
    for harness, counts in OUTCOMES.items():
        ran = counts.get("accepted", 0) + counts.get("failed", 0)  # valid input: a result, or a run that failed
        assert ran > 0 and counts.get("refused", 0) > 0, (harness, counts)
        # the counts the docs give are the cases run (docs/robustness.md)
        assert sum(counts.values()) == EXPECTED[harness], (harness, counts, EXPECTED[harness])


HARNESS_OF = {"test_fuzz_drill_files": "drill files", "test_fuzz_set": "--set", "test_fuzz_study_specs": "study specs",
              "test_fuzz_optimize_specs": "optimize specs", "test_fuzz_recordings": "recordings", "test_fuzz_channel_maps": "channel maps",
              "test_fuzz_fmu_calls": "FMU calls"}
EXPECTED: dict[str, int] = {}


@pytest.fixture(autouse=True)
def expected_cases(request):
    """Each harness test (a format of the recordings' each) draws CASES[harness] cases."""
    harness = HARNESS_OF[request.function.__name__]
    EXPECTED[harness] = EXPECTED.get(harness, 0) + CASES[harness]


# ---------------------------------------------------------------- values as typed

NAMES = sorted(specs()) + sorted(aliases())
name = st.one_of(st.sampled_from(NAMES), st.sampled_from(["", " S_R", "s_r", "S_R ", "nonsense", "a.b", "ü", "x" * 300]),
                 st.text(max_size=12))
unit = st.sampled_from(["", " mm", "mm", " MPa", " bar", " m", " kg", " L/min", " s", " Hz", " mm/0", " )(", " parsec", " %", " 1/s"])


def number_text(x: float) -> str:
    return {math.inf: "inf", -math.inf: "-inf"}.get(x, "nan" if x != x else repr(x))


number = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(number_text), st.integers(-10**30, 10**30).map(str),
                   st.sampled_from(["28.5", "0", "-1", "1e400", "1" + "0" * 400, "2,5", "0x10", ".5", "5.", "+3", "1_000"]))
typed = st.one_of(st.builds(lambda n, u: n + u, number, unit), st.text(max_size=20),
                  st.sampled_from(["", " ", "differential", "double_pilot", "wave", "restitution", "\x1b[31m28.5", "28.5\n"]))


# ---------------------------------------------------------------- drill files


def toml_value(draw, depth=0):
    kind = draw(st.sampled_from(["number", "string", "bool", "array", "table", "date"] if depth < 3 else ["number", "string"]))
    if kind == "number":
        return draw(st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(number_text), st.integers(-10**20, 10**20).map(str)))
    if kind == "string":
        import json

        return json.dumps(draw(typed))
    if kind == "bool":
        return draw(st.sampled_from(["true", "false"]))
    if kind == "date":
        return "1979-05-27"
    items = [toml_value(draw, depth + 1) for _ in range(draw(st.integers(0, 3)))]
    if kind == "array":
        return "[" + ", ".join(items) + "]"
    keys = draw(st.lists(st.sampled_from(["value", "provenance", "note", "unit", "x"]), max_size=3, unique=True))
    return "{" + ", ".join(f"{k} = {v}" for k, v in zip(keys, items)) + "}"


def toml_key(text: str) -> str:
    import json

    return text if text and all(c.isalnum() or c in "_-" for c in text) and text.isascii() else json.dumps(text)


PLAUSIBLE_DRILL = st.builds(lambda base, changes: f'base = "{base}"\n[parameters]\n' + "".join(f'{k} = "{v}"\n' for k, v in changes),
                            st.sampled_from(["reference", "paper-calibrated", "other.toml"]),
                            st.lists(st.sampled_from([("S_R", "27 mm"), ("S_R", "29.5 mm"), ("P_H", "7"), ("hp_precharge_Pa", "6.5 MPa"),
                                                      ("valve_topology", "double_pilot"), ("pump_flow_m3_s", "150 L/min")]),
                                     max_size=3, unique_by=lambda kv: kv[0]))


@st.composite
def drill_files(draw):
    """A drill file (and a second one it may name as its base), as text or as damaged bytes."""
    import json

    if draw(st.integers(0, 3)) == 0:  # a quarter of the cases start from a valid file
        return {"drill.toml": draw(PLAUSIBLE_DRILL), "other.toml": 'base = "reference"\n', "pipe.toml": None}
    lines = []
    for key in draw(st.lists(st.sampled_from(["name", "title", "description", "base", "junk"]), max_size=4, unique=True)):
        value = draw(st.sampled_from(['"reference"', '"paper-calibrated"', '"other.toml"', '"missing.toml"', '"pipe.toml"',
                                      '"../users-files/drill.toml"', '"/dev/null"', '"drill.toml"', '""'])) if key == "base" \
            else json.dumps(draw(typed)) if draw(st.booleans()) else toml_value(draw)
        lines.append(f"{key} = {value}")
    style = draw(st.sampled_from(["bare", "tables", "none"]))
    entries = draw(st.lists(st.tuples(name, st.booleans()), max_size=5))
    if style == "bare":
        lines.append("[parameters]")
        lines += [f"{toml_key(k)} = {json.dumps(draw(typed)) if quoted else toml_value(draw)}" for k, quoted in entries]
    elif style == "tables":
        for k, _ in entries:
            lines.append(f"[parameters.{toml_key(k)}]")
            lines += [f"{f} = {json.dumps(draw(typed)) if f != 'value' or draw(st.booleans()) else toml_value(draw)}"
                      for f in draw(st.lists(st.sampled_from(["value", "provenance", "note", "x"]), max_size=3, unique=True))]
    if draw(st.booleans()):
        lines.insert(draw(st.integers(0, len(lines))), draw(st.text(max_size=30)))
    text = "\n".join(lines) + "\n"
    data = text.encode("utf-8", "surrogatepass")
    damage = draw(st.sampled_from(["none"] * 4 + ["bom", "cut", "latin-1", "bytes"]))
    if damage == "bom":
        data = b"\xef\xbb\xbf" + data
    elif damage == "cut":
        data = data[:draw(st.integers(0, len(data)))]
    elif damage == "latin-1":
        data = text.encode("latin-1", "replace") + b"\xff\xfe"
    elif damage == "bytes":
        data = draw(st.binary(max_size=200))
    other = 'base = "reference"\n[parameters]\nS_R = "27 mm"\n' if draw(st.booleans()) else 'base = "drill.toml"\n'
    return {"drill.toml": data, "other.toml": other, "pipe.toml": None}


@fuzz("drill files")
@given(files=drill_files())
def test_fuzz_drill_files(capsys, arena, files):
    arena.case(capsys, "drill files", ["params", "drill.toml", "--json"], files)


@fuzz("--set")
@given(changes=st.lists(st.tuples(name, typed, st.sampled_from(["=", "", " = ", "=="])), min_size=1, max_size=3))
def test_fuzz_set(capsys, arena, changes):
    args = ["params"]
    for key, value, sep in changes:
        args += ["--set", f"{key}{sep}{value}"]
    arena.case(capsys, "--set", args + ["--json"])


# ---------------------------------------------------------------- study specs

plausible = st.builds(lambda a, b, n, u, form: form.format(a=a, b=b, n=n, u=u), st.floats(26, 28).map(lambda x: f"{x:.3g}"),
                      st.floats(28, 31).map(lambda x: f"{x:.3g}"), st.integers(1, 3), st.sampled_from(["", " mm", "mm"]),
                      st.sampled_from(["{a}{u}", "{a},{b}{u}", "{a}:{b}:{n}{u}", "{a}:{b}{u}"]))
values_text = st.one_of(
    plausible, plausible,
    st.lists(st.builds(lambda n, u: n + u, number, unit), min_size=0, max_size=4).map(",".join),
    st.builds(lambda a, b, n, u: f"{a}:{b}:{n}{u}", number, number, st.one_of(st.integers(-3, 12).map(str), number), unit),
    st.builds(lambda a, b, u: f"{a}:{b}{u}", number, number, unit), typed)
study_name = st.one_of(st.just("S_R"), st.sampled_from(["S_R", "P_H", "return_signal_position_m", "valve_topology", "hp_precharge_Pa"]), name)
# a budget of 1 MB lets a sweep run at most about a hundred designs: the valid cases stay short
SMALL = ["--executor", "serial", "--memory-budget", "1 MB"]


@fuzz("study specs")
@given(items=st.lists(st.tuples(study_name, values_text, st.sampled_from(["=", "", "=="])), min_size=1, max_size=2),
       lhs=st.one_of(st.none(), st.integers(-2, 10**13)))
def test_fuzz_study_specs(capsys, arena, items, lhs):
    args = ["sweep", *[f"{k}{sep}{v}" for k, v, sep in items], *SMALL, "--duration", "1e-4", "--no-progress", "--json"]
    arena.case(capsys, "study specs", args + (["--lhs", str(lhs)] if lhs is not None else []))


constraint = st.builds(lambda m, op, v: f"{m}{op}{v}", st.sampled_from(["stroke_mm", "frequency_Hz", "strok_mm", "", "impact_power_kW"]),
                       st.sampled_from(["<=", ">=", "=", "<", "=>"]), st.one_of(number, values_text))


@fuzz("optimize specs")
@given(var=st.one_of(st.sampled_from(["S_R=26:30", "S_R=26.5:29 mm", "P_H=5:7", "return_signal_position_m=0.027:0.03"]),
                     st.builds(lambda k, v: f"{k}={v}", study_name, values_text)),
       constraints=st.one_of(st.just([]), st.lists(constraint, max_size=2)))
def test_fuzz_optimize_specs(capsys, arena, var, constraints):
    args = ["optimize", "--var", var, *[a for c in constraints for a in ("--constraint", c)], "--popsize", "1", "--maxiter", "1",
            *SMALL, "--duration", "0.06", "--no-progress", "--json"]  # two blows: a metric to optimise
    arena.case(capsys, "optimize specs", args)


# ---------------------------------------------------------------- recordings


@pytest.fixture(scope="module")
def recordings(tmp_path_factory, reference):
    """A short recording of the reference drill in each format, as the upstream libraries write it."""
    from rockdrill.rig import generate as g

    d = tmp_path_factory.mktemp("recordings")
    rec = g.degrade(g.clean(reference, duration=0.15), g.Degradation(rate=10_000.0, anti_alias=4_000.0, seed=0))
    return {fmt: g.write(rec, d / f"r.generated.{fmt}").read_bytes() for fmt in FORMATS}


@st.composite
def damaged(draw, data: bytes):
    """`data` cut, with bytes flipped, overwritten, inserted or repeated (or whole)."""
    data = bytearray(data)
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["cut", "flip", "overwrite", "insert", "repeat", "text"]))
        at = draw(st.integers(0, max(0, len(data) - 1)))
        if kind == "cut":
            del data[at:]
        elif kind == "flip":
            data[at:at + 1] = bytes([draw(st.integers(0, 255))]) if data else b""
        elif kind == "overwrite":
            chunk = draw(st.binary(min_size=1, max_size=64))
            data[at:at + len(chunk)] = chunk
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=64))
        elif kind == "repeat":
            data[at:at] = data[at:at + draw(st.integers(1, 4096))]
        else:  # a text edit, as a user's editor makes in a CSV
            data[at:at] = draw(st.sampled_from([b",", b";", b"\n", b",,", b"nan", b"\xef\xbb\xbf", b"\r\n", b"\x00", b"[bar]", b"1e999"]))
    return bytes(data)


@pytest.mark.parametrize("fmt", FORMATS)
@fuzz("recordings")
@given(data=st.data())
def test_fuzz_recordings(capsys, arena, recordings, fmt, data):
    damaged_file = data.draw(damaged(recordings[fmt]))
    arena.case(capsys, "recordings", ["analyze", f"r.generated.{fmt}", "--json"], {f"r.generated.{fmt}": damaged_file})


map_entry = st.builds(lambda ch, src, u, sign, zero, ab: (ch, src, u, sign, zero, ab),
                      st.sampled_from(["piston_position", "front_pressure", "rear_pressure", "bogus"]),
                      st.sampled_from(["piston_position", "front_pressure", "nope", "time", ""]), st.sampled_from(["mm", "bar", "", "parsec", "m/s"]),
                      st.sampled_from(["1", "-1", "0", '"x"']), st.sampled_from(['"impact"', "0", "1e400", '"top"']),
                      st.sampled_from(["true", "false", "1"]))


@fuzz("channel maps")
@given(entries=st.lists(map_entry, max_size=3), time=st.sampled_from(["", 'channel = "time"', 'rate = "10 kHz"', 'rate = "-1 Hz"',
                                                                       'unit = "ms"', 'channel = "nope"', "x = 1"]))
def test_fuzz_channel_maps(capsys, arena, recordings, entries, time):
    text = (f"[time]\n{time}\n" if time else "") + "".join(
        f'[channels.{ch}]\nsource = "{src}"\nunit = "{u}"\nsign = {sign}\nzero = {zero}\nabsolute = {ab}\n' for ch, src, u, sign, zero, ab in entries)
    arena.case(capsys, "channel maps", ["analyze", "r.generated.csv", "--map", "map.toml", "--json"],
               {"r.generated.csv": recordings["csv"], "map.toml": text})


# ---------------------------------------------------------------- the FMU


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory, reference):
    fmpy = pytest.importorskip("fmpy")
    from rockdrill.fmu import export

    d = tmp_path_factory.mktemp("fmu")
    return fmpy.extract(str(export(reference, d / "drill.fmu", 2)), str(d / "unzipped"))


reals = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, -1.0, 1e-300, 1e300, 0.002, 11.5, 28.5e-3]))
calls = st.lists(st.one_of(
    st.tuples(st.just("set"), st.integers(-2, 200), reals),
    st.tuples(st.just("setup"), reals, st.one_of(st.none(), reals)),
    st.tuples(st.just("enter")), st.tuples(st.just("exit")),
    st.tuples(st.just("step"), st.one_of(st.just(None), reals), st.one_of(st.sampled_from([1e-3, 2e-3, 0.0, -1e-3]), reals)),
    st.tuples(st.just("get"), st.integers(-2, 200)), st.tuples(st.just("reset")), st.tuples(st.just("terminate"))), max_size=12)


@fuzz("FMU calls")
@given(sequence=calls)
def test_fuzz_fmu_calls(fmu_dir, sequence):
    import fmpy
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    md = fmpy.read_model_description(fmu_dir)
    log = []
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=fmu_dir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fuzz")
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: log.append((status, msg.decode())))
    callbacks.allocateMemory = fmpy.fmi2.fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    callbacks.freeMemory = fmpy.fmi2.fmi2CallbackFreeMemoryTYPE(fmpy.free)
    fmu.instantiate(callbacks=callbacks)
    simulated = 0.0
    try:
        now = 0.0
        for call in sequence:
            kind, args = call[0], call[1:]
            try:
                if kind == "set":
                    fmu.setReal([args[0] % 2**32], [args[1]])
                elif kind == "setup":
                    fmu.setupExperiment(startTime=args[0], stopTime=args[1])
                elif kind == "enter":
                    fmu.enterInitializationMode()
                elif kind == "exit":
                    fmu.exitInitializationMode()
                elif kind == "step":
                    t = now if args[0] is None else args[0]
                    h = args[1] if not (isinstance(args[1], float) and math.isfinite(args[1])) else min(args[1], 5e-3)
                    if simulated + max(h if h == h else 0.0, 0.0) > 0.03:
                        continue  # a few tens of milliseconds of drill per case
                    fmu.doStep(t, h)
                    now, simulated = t + h, simulated + h
                elif kind == "get":
                    fmu.getReal([args[0] % 2**32])
                elif kind == "reset":
                    fmu.reset()
                    now = 0.0
                else:
                    fmu.terminate()
            except Exception:  # noqa: BLE001 - fmpy raises on every status other than OK
                assert log, f"{call}: refused without a message"
        for status, message in log:
            assert "\n" not in message and message.isprintable() and "internal error" not in message and "panicked" not in message, message
            assert status in (0, 1, 2, 3), (status, message)
    finally:
        fmu.freeInstance()
    counts = OUTCOMES.setdefault("FMU calls", {})
    counts["refused" if log else "accepted"] = counts.get("refused" if log else "accepted", 0) + 1
