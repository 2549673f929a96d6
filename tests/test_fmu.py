"""The exported FMU as a host meets it, with FMPy as the importer: a valid model description,
the native run's blow metrics, the pump-flow input, side-by-side instances, refusals."""

import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

import rockdrill as rd  # noqa: E402
from rockdrill.fmu import export  # noqa: E402

OUTPUTS = ["impact_velocity_m_s", "impact_power_W", "blow_frequency_Hz", "blow_count", "supply_pressure_Pa"]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory, reference):
    d = tmp_path_factory.mktemp("fmu")
    return {fmi: export(reference, d / f"drill{fmi}.fmu", fmi) for fmi in (2, 3)}


@pytest.fixture(scope="module")
def native(reference):
    """The native run of the same second: its metrics, and its last blow (the FMU reports the
    last blow it saw)."""
    r = rd.simulate(reference, duration=1.0, output_interval=None)
    return {**r.metrics(), "last_blow": r.blows.iloc[-1]}


def test_cli_exports_an_fmu_fmpy_finds_valid(tmp_path):
    out = tmp_path / "drill.fmu"
    p = subprocess.run([sys.executable, "-m", "rockdrill.cli", "export-fmu", "reference", "--set", "S_R=30.5", "--out", str(out), "--fmi", "3"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert validate_fmu(str(out)) == []
    md = fmpy.read_model_description(str(out))
    assert md.fmiVersion == "3.0"
    start = {v.name: v.start for v in md.modelVariables}
    assert float(start["return_signal_position_m"]) == pytest.approx(30.5e-3)
    names = {s.name for s in rd.specs().values()}
    assert names <= set(start), "every drill parameter is an FMU parameter"
    with zipfile.ZipFile(out) as zf:
        assert "binaries/x86_64-linux/rockdrill.so" in zf.namelist()


def test_both_versions_validate_and_declare_units(fmus):
    for fmi, path in fmus.items():
        assert validate_fmu(str(path)) == [], fmi
        md = fmpy.read_model_description(str(path))
        by_name = {v.name: v for v in md.modelVariables}
        assert by_name["supply_flow_m3_s"].causality == "input" and by_name["supply_flow_m3_s"].unit == "m^3/s"
        assert by_name["supply_pressure_Pa"].unit == "Pa" and by_name["piston_velocity_m_s"].unit == "m/s"
        assert by_name["piston_mass_kg"].causality == "parameter" and by_name["piston_mass_kg"].unit == "kg"
        assert {u.name for u in md.unitDefinitions} >= {"Pa", "m", "m/s", "m^3/s", "J", "W", "Hz"}


@pytest.mark.parametrize("fmi, step", [(2, 1e-2), (2, 1e-4), (3, 1e-3)])
def test_one_second_gives_the_native_blow_metrics(fmus, native, fmi, step):
    r = fmpy.simulate_fmu(str(fmus[fmi]), stop_time=1.0, output_interval=step, output=OUTPUTS)
    end = r[-1]
    assert end["time"] == pytest.approx(1.0)
    # the FMU reports the last blow: the native run's last blow is its like (the blows still
    # differ by a few tenths of a percent from one to the next at 1 s)
    last = native["last_blow"]
    assert end["impact_velocity_m_s"] == pytest.approx(last["impact_velocity"], rel=5e-3)
    assert end["blow_frequency_Hz"] == pytest.approx(last["frequency"], rel=5e-3)
    assert end["impact_power_W"] == pytest.approx(last["impact_power"], rel=5e-3)
    assert end["blow_count"] >= native["blows"]


@pytest.mark.parametrize("factor", [0.8, 1.25])
def test_a_step_in_pump_flow_moves_the_frequency_its_way(fmus, reference, factor):
    q0, pb = reference["pump_flow_m3_s"], reference["return_back_pressure_Pa"]
    signal = np.array([(0.0, q0, pb), (0.5, q0, pb), (0.5, factor * q0, pb), (1.0, factor * q0, pb)],
                      dtype=[("time", float), ("supply_flow_m3_s", float), ("back_pressure_Pa", float)])
    r = fmpy.simulate_fmu(str(fmus[2]), stop_time=1.0, output_interval=1e-3, input=signal, output=OUTPUTS)
    before = r[np.searchsorted(r["time"], 0.5) - 1]["blow_frequency_Hz"]
    after = r[-1]["blow_frequency_Hz"]
    # more oil per second, more blows per second
    assert np.sign(factor - 1.0) * (after - before) > 0.01 * before, (before, after)


def _slave(unzipped, name, messages):
    md = fmpy.read_model_description(unzipped)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: messages.append((status, msg.decode())))
    callbacks.allocateMemory = fmpy.fmi2.fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    callbacks.freeMemory = fmpy.fmi2.fmi2CallbackFreeMemoryTYPE(fmpy.free)
    fmu.instantiate(callbacks=callbacks)
    fmu._callbacks_keepalive = callbacks
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


@pytest.fixture
def unzipped(fmus, tmp_path):
    d = fmpy.extract(str(fmus[2]), str(tmp_path / "drill"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def _start(fmu):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


def test_two_instances_side_by_side_are_identical_and_reset_starts_over(unzipped):
    log = []
    (a, vr), (b, _) = _slave(unzipped, "a", log), _slave(unzipped, "b", log)
    _start(a)
    _start(b)
    refs = [vr[n] for n in OUTPUTS if n != "blow_count"]
    t, h, rows = 0.0, 2e-3, []
    for _ in range(100):
        a.doStep(t, h)
        b.doStep(t, h)
        t += h
        ya, yb = a.getReal(refs), b.getReal(refs)
        assert ya == yb
        rows.append(ya)
    assert a.getInteger([vr["blow_count"]]) == b.getInteger([vr["blow_count"]]) and a.getInteger([vr["blow_count"]])[0] > 0
    a.reset()
    _start(a)
    t = 0.0
    for row in rows:
        a.doStep(t, h)
        t += h
        assert a.getReal(refs) == row
    for fmu in (a, b):
        fmu.terminate()
        fmu.freeInstance()
    assert log == []


def test_bad_values_are_refused_with_a_named_reason(unzipped):
    log = []
    fmu, vr = _slave(unzipped, "bad", log)
    with pytest.raises(Exception):
        fmu.setReal([vr["piston_mass_kg"]], [-1.0])
    status, message = log[-1]
    assert status == 3 and "piston_mass_kg" in message and "(0, 1000] kg" in message
    fmu.setReal([vr["front_rod_diameter_m"]], [0.2])  # fine alone, but no longer fits the collar
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    with pytest.raises(Exception):
        fmu.exitInitializationMode()
    assert "front_collar_diameter_m" in log[-1][1]
    fmu.reset()
    _start(fmu)
    with pytest.raises(Exception):
        fmu.setReal([vr["supply_flow_m3_s"]], [-0.01])
    assert "supply_flow_m3_s" in log[-1][1]
    with pytest.raises(Exception):
        fmu.doStep(0.5, 1e-3)
    assert log[-1][0] == 3 and "must start where the last one ended" in log[-1][1]
    fmu.doStep(0.0, 1e-3)  # the instance goes on after refusals
    fmu.terminate()
    fmu.freeInstance()


def test_the_experiment_starts_at_0_or_later_and_stops_after_its_start(unzipped):
    log = []
    fmu, _ = _slave(unzipped, "experiment", log)
    for start, stop, fragment in ((-1.0, None, "0 or later"), (1.0, 0.5, "after the start time")):
        fmu.setupExperiment(startTime=start, stopTime=stop)
        with pytest.raises(Exception):
            fmu.enterInitializationMode()
        assert log[-1][0] == 3 and fragment in log[-1][1], log[-1]
    fmu.setupExperiment(startTime=0.5, stopTime=0.502)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.5, 1e-3)
    fmu.doStep(0.501, 1e-3)
    with pytest.raises(Exception):
        fmu.doStep(0.502, 1e-3)
    assert "past the experiment's stop time" in log[-1][1]
    fmu.terminate()
    fmu.freeInstance()


def test_export_refuses_a_bad_version_or_path(reference, tmp_path):
    with pytest.raises(rd.ParameterError, match="--fmi"):
        export(reference, tmp_path / "x.fmu", 4)
    with pytest.raises(rd.ParameterError, match=".fmu"):
        export(reference, tmp_path / "x.zip", 2)


def test_fmi3_instances_side_by_side_reset_and_a_refusal(fmus, tmp_path):
    from fmpy.fmi3 import FMU3Slave

    unzipped = fmpy.extract(str(fmus[3]), str(tmp_path / "drill3"))
    md = fmpy.read_model_description(unzipped)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = []

    def slave(name):
        fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        fmu.instantiate(logMessage=lambda env, status, category, message: log.append((status, message.decode())))
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        return fmu

    a, b = slave("a"), slave("b")
    refs = [vr[n] for n in OUTPUTS if n != "blow_count"] + [vr["time"]]
    rows = []
    for k in range(100):
        a.doStep(k * 2e-3, 2e-3)
        b.doStep(k * 2e-3, 2e-3)
        assert a.getFloat64(refs) == b.getFloat64(refs)
        rows.append(a.getFloat64(refs))
    assert rows[-1][-1] == pytest.approx(0.2)
    assert a.getInt32([vr["blow_count"]]) == b.getInt32([vr["blow_count"]])
    a.reset()
    with pytest.raises(Exception):
        a.setFloat64([vr["spool_mass_kg"]], [0.0])
    assert log[-1][0] == 3 and "spool_mass_kg" in log[-1][1]
    a.enterInitializationMode(startTime=0.0)
    a.exitInitializationMode()
    for k, row in enumerate(rows):
        a.doStep(k * 2e-3, 2e-3)
        assert a.getFloat64(refs) == row
    for fmu in (a, b):
        fmu.terminate()
        fmu.freeInstance()


@pytest.mark.parametrize("args, named", [(["--fmi", "4"], "--fmi"), (["--set", "piston_mass_kg=-1"], "piston_mass_kg"), ([], "--out")])
def test_cli_bad_export_input_is_one_line_and_exit_code_2(tmp_path, args, named):
    out = [] if named == "--out" else ["--out", str(tmp_path / "x.fmu")]
    bad_out = ["--out", str(tmp_path / "x.zip")] if named == "--out" else []
    p = subprocess.run([sys.executable, "-m", "rockdrill.cli", "export-fmu", *out, *bad_out, *args], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], p.stderr
