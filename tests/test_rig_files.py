"""Rig readers on files the upstream libraries' own writers make (pandas, scipy.io, hdf5storage,
npTDMS, pyuff, asammdf) in the layouts real tools use, and on the failures those files have:
other header conventions, delimiters and decimal commas, groups, structs and matrices, text
channels, conversion formulas, odd channel ids, truncation. The signals are synthetic (a
sine-like stroke in mm and a pressure in bar); each test compares what is read with what was
written."""

import os

import numpy as np
import pytest

from rockdrill.errors import ParameterError
from rockdrill.rig import ChannelMap, read
from rockdrill.rig.readers import split_header
from tdms_encoding import tdms_bytes

RATE = 20_000.0
N = 2_000
T = np.arange(N) / RATE
X_MM = 25.0 * (1 - np.cos(2 * np.pi * 40 * T))  # 0..50 mm at 40 Hz
P_BAR = 100.0 + 50.0 * np.sin(2 * np.pi * 40 * T)


def _check(rec, time_scale=1.0):
    assert rec.rate == pytest.approx(RATE * time_scale, rel=1e-9)
    x = rec["piston_position"]
    assert np.allclose(x - x.min(), (X_MM - X_MM.min()) * 1e-3, atol=1e-9)
    assert np.allclose(rec["front_pressure"], P_BAR * 1e5, rtol=1e-9)


def _map(piston, front, time="time", time_unit=None):
    t = {"channel": time} if time else {}
    if time_unit:
        t["unit"] = time_unit
    return ChannelMap.from_dict({"time": t, "channels": {"piston_position": {"source": piston, "zero": "impact"},
                                                         "front_pressure": {"source": front}}})


# --- CSV ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("header", ["{n} [{u}]", "{n} ({u})", "{n}/{u}", "{n} / {u}"])
@pytest.mark.parametrize("sep, decimal", [(",", "."), (";", ","), ("\t", "."), ("\t", ","), (";", ".")])
def test_csv_header_conventions_delimiters_and_decimal_commas(tmp_path, header, sep, decimal):
    import pandas as pd

    cols = {header.format(n="Time", u="ms"): T * 1e3, header.format(n="Laser", u="mm"): X_MM, header.format(n="P front", u="bar"): P_BAR}
    f = tmp_path / "rig.csv"
    pd.DataFrame(cols).to_csv(f, sep=sep, decimal=decimal, index=False)
    rec = read(f, _map("Laser", "P front", time="Time"))
    _check(rec)  # the time header's ms is honoured: 20 kHz, not 20 Hz


def test_csv_units_row_and_default_time_name(tmp_path):
    lines = ["Time;Laser;P front", "s;mm;bar"] + [f"{t:.6f};{x:.9f};{p:.9f}".replace(".", ",") for t, x, p in zip(T, X_MM, P_BAR)]
    f = tmp_path / "units_row.csv"
    f.write_text("\n".join(lines) + "\n")
    rec = read(f, _map("Laser", "P front"))  # the map's default time channel finds "Time"
    _check(rec)


def test_header_units_split_only_at_real_units():
    assert split_header("Time (s)") == ("Time", "s")
    assert split_header("p_front [bar]") == ("p_front", "bar")
    assert split_header("x/mm") == ("x", "mm")
    assert split_header("P front/rear") == ("P front/rear", None)
    assert split_header("Laser") == ("Laser", None)


def test_no_time_channel_lists_the_columns_found(tmp_path):
    import pandas as pd

    f = tmp_path / "notime.csv"
    pd.DataFrame({"Zeitstempel [s]": T, "Laser [mm]": X_MM}).to_csv(f, index=False)
    with pytest.raises(ParameterError) as e:
        read(f, _map("Laser", "P front"))
    assert "'Zeitstempel'" in str(e.value) and "'Laser'" in str(e.value) and "no time channel" in str(e.value)


# --- MAT ---------------------------------------------------------------------------------------

def _mat_layouts():
    flat = {"time": T, "Laser": X_MM, "P": P_BAR, "units": {"Laser": "mm", "P": "bar"}}
    struct = {"rig": {"t": T, "laser": {"x": X_MM}, "p": P_BAR}, "units": {"rig.laser.x": "mm", "rig.p": "bar"}}
    matrix = {"M": np.column_stack([T, X_MM, P_BAR]), "units": {"M": "-"}}
    return [
        ("v4", flat, dict(time="time", piston="Laser", front="P")),
        ("v5", flat, dict(time="time", piston="Laser", front="P")),
        ("v5", {"time": T[:, None], "Laser": X_MM[:, None], "P": P_BAR[None, :], "units": flat["units"]},
         dict(time="time", piston="Laser", front="P")),
        ("v5", struct, dict(time="rig.t", piston="rig.laser.x", front="rig.p")),
        ("v5", matrix, dict(time="M[:, 0]", piston="M[:, 1]", front="M[:, 2]", units=True)),
        ("v73", flat, dict(time="time", piston="Laser", front="P")),
        ("v73", {"time": T[:, None], "Laser": X_MM[:, None], "P": P_BAR[:, None], "units": flat["units"]},
         dict(time="time", piston="Laser", front="P")),
        ("v73", struct, dict(time="rig.t", piston="rig.laser.x", front="rig.p")),
        ("v73", matrix, dict(time="M[:, 0]", piston="M[:, 1]", front="M[:, 2]", units=True)),
        ("v73py", struct, dict(time="rig.t", piston="rig.laser.x", front="rig.p")),  # hdf5storage's own layout
        ("v73py", {"M": np.vstack([T, X_MM, P_BAR])}, dict(time="M[0, :]", piston="M[1, :]", front="M[2, :]", units=True)),
    ]


@pytest.mark.parametrize("version, data, names", _mat_layouts())
def test_mat_variables_structs_and_matrices(tmp_path, version, data, names):
    f = tmp_path / f"rig_{version}.mat"
    if version.startswith("v73"):
        import hdf5storage

        hdf5storage.savemat(str(f), data, format="7.3", matlab_compatible=version == "v73")
    elif version == "v4":
        from scipy.io import savemat

        savemat(f, {k: v for k, v in data.items() if k != "units"}, format="4")
    else:
        from scipy.io import savemat

        savemat(f, data)
    raw_map = {"time": {"channel": names["time"]},
               "channels": {"piston_position": {"source": names["piston"], "zero": "impact"},
                            "front_pressure": {"source": names["front"]}}}
    if version == "v4" or names.get("units"):  # no units in the file: the map gives them
        raw_map["channels"]["piston_position"]["unit"] = "mm"
        raw_map["channels"]["front_pressure"]["unit"] = "bar"
    _check(read(f, ChannelMap.from_dict(raw_map)))


# --- TDMS --------------------------------------------------------------------------------------

def test_tdms_groups_by_group_slash_channel(tmp_path):
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    f = tmp_path / "groups.tdms"
    with TdmsWriter(f) as w:
        w.write_segment([RootObject(), GroupObject("laser"), GroupObject("front"), GroupObject("rear"),
                         ChannelObject("laser", "time", T, properties={"unit_string": "s"}),
                         ChannelObject("laser", "value", X_MM, properties={"unit_string": "mm"}),
                         ChannelObject("front", "value", P_BAR, properties={"unit_string": "bar"}),
                         ChannelObject("rear", "value", P_BAR * 2, properties={"unit_string": "bar"})])
    rec = read(f, _map("laser/value", "front/value", time="laser/time"))
    _check(rec)
    with pytest.raises(ParameterError) as e:
        read(f, _map("laser/value", "value", time="time"))
    assert "several groups" in str(e.value) and "front/value" in str(e.value) and "rear/value" in str(e.value)


@pytest.mark.parametrize("big_endian", [True, False])
def test_tdms_either_byte_order_with_waveform_time(tmp_path, big_endian):
    f = tmp_path / "order.tdms"
    f.write_bytes(tdms_bytes({"rig": {"Laser": (X_MM, {"unit_string": "mm", "wf_increment": 1 / RATE}),
                                      "P front": (P_BAR, {"unit_string": "bar", "wf_increment": 1 / RATE})}}, big_endian))
    _check(read(f, _map("Laser", "P front")))


# --- UFF ---------------------------------------------------------------------------------------

def _write_uff(path, binary, channels):
    import pyuff

    if path.exists():
        path.unlink()
    u = pyuff.UFF(str(path))
    for k, (name, values, unit) in enumerate(channels):
        u.write_sets(pyuff.prepare_58(
            binary=binary, func_type=1, rsp_node=k + 1, rsp_dir=1, ref_node=0, ref_dir=0, data=values, x=T, id1=name, id2="rig",
            abscissa_spacing=1, abscissa_min=0.0, abscissa_inc=1 / RATE, abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
            ordinate_spec_data_type=0, ordinate_axis_units_lab=unit, orddenom_spec_data_type=0, orddenom_len_unit_exp=0,
            orddenom_force_unit_exp=0, orddenom_temp_unit_exp=0, orddenom_axis_units_lab="", z_axis_spec_data_type=0,
            z_axis_len_unit_exp=0, z_axis_force_unit_exp=0, z_axis_temp_unit_exp=0, z_axis_axis_units_lab="", z_axis_value=0.0,
            ord_data_type=4), mode="add")
    return path


@pytest.mark.parametrize("binary", [0, 1])
def test_uff_ids_of_any_characters_and_truncation(tmp_path, binary):
    f = _write_uff(tmp_path / "rig.uff", binary, [("Laser:1 [mm] +X", X_MM, "mm"), ("Point2:+Z/P front", P_BAR, "bar")])
    _check(read(f, _map("Laser:1 [mm] +X", "Point2:+Z/P front", time=None)))
    cli_map = ChannelMap.default().with_overrides(["piston_position=Laser:1 [mm] +X:mm", "front_pressure=Point2:+Z/P front:bar:1"])
    assert cli_map.channels["piston_position"].source == "Laser:1 [mm] +X" and cli_map.channels["piston_position"].unit == "mm"
    assert cli_map.channels["front_pressure"].source == "Point2:+Z/P front" and cli_map.channels["front_pressure"].sign == 1
    _check(read(f, cli_map))
    cut = tmp_path / "cut.uff"
    data = f.read_bytes()
    cut.write_bytes(data[: int(len(data) * 0.75)])
    with pytest.raises(ParameterError, match="truncated"):
        read(cut, _map("Laser:1 [mm] +X", "Point2:+Z/P front", time=None))


# --- MDF4 --------------------------------------------------------------------------------------

def _write_mdf(path, signals_per_group):
    from asammdf import MDF

    mdf = MDF(version="4.10")
    for signals in signals_per_group:
        mdf.append(signals)
    mdf.save(path, overwrite=True)
    mdf.close()
    return path


def test_mdf_mixed_channel_types_and_conversions(tmp_path):
    from asammdf import Signal

    counts = np.round(X_MM * 100).astype(np.int32)  # a raw ADC channel: mm = counts / 100
    # the pressure as the raw x of each numeric conversion of MDF 4: bar = (x^2 + 2x + 3) / (0 x^2 + 0 x + 1) ...
    x = np.sqrt(P_BAR - 2.0) - 1.0  # ... so that (x + 1)^2 + 2 = P_BAR
    keys = np.linspace(0.0, 20.0, 41)
    table = {**{f"raw_{k}": float(v) for k, v in enumerate(keys)}, **{f"phys_{k}": float((v + 1) ** 2 + 2) for k, v in enumerate(keys)}}
    f = _write_mdf(tmp_path / "mixed.mf4", [
        [Signal(counts, T, name="Laser", unit="mm", conversion={"a": 0.01, "b": 0.0}),
         Signal(x, T, name="P rational", unit="bar", conversion={"P1": 1.0, "P2": 2.0, "P3": 3.0, "P4": 0.0, "P5": 0.0, "P6": 1.0}),
         Signal(x, T, name="P table", unit="bar", conversion={**table, "interpolation": True}),
         Signal(np.round(x * 2) / 2, T, name="P steps", unit="bar", conversion=dict(table)),
         Signal((P_BAR - 0.5) / 3, T, name="P formula", unit="bar", conversion={"formula": "X*3+0.5"}),
         Signal(np.arange(N, dtype=np.int8) % 2, T, name="Valve state",
                conversion={"val_0": 0, "text_0": b"closed", "val_1": 1, "text_1": b"open", "default": b"?"})],
        [Signal(np.array([b"ok"] * N), T, name="Comment", encoding="utf-8")],
    ])
    rec = read(f, _map("Laser", "P rational", time=None))
    assert rec.rate == pytest.approx(RATE, rel=1e-9)
    assert np.allclose(rec["piston_position"] - rec["piston_position"].min(), np.round(X_MM * 100) / 100 * 1e-3 - X_MM.min() * 1e-3, atol=1e-9)
    assert np.allclose(rec["front_pressure"], P_BAR * 1e5, rtol=1e-12)  # the rational conversion, applied by rockdrill
    # the table with interpolation: its chords between keys 0.5 apart (the pressure is a parabola in x)
    assert np.allclose(read(f, _map("Laser", "P table", time=None))["front_pressure"], np.interp(x, keys, (keys + 1) ** 2 + 2) * 1e5)
    # without interpolation: the nearest key's value (x rounded to a key first, so exactly a key's)
    steps = np.round(x * 2) / 2
    assert np.allclose(read(f, _map("Laser", "P steps", time=None))["front_pressure"], ((steps + 1) ** 2 + 2) * 1e5)
    for source, fragment in (("P formula", "evaluates no formula"), ("Valve state", "text"), ("Comment", "not numeric")):
        with pytest.raises(ParameterError) as e:
            read(f, _map("Laser", source, time=None))
        assert fragment in str(e.value) and source in str(e.value)


def test_no_formula_in_an_mdf_file_is_ever_evaluated(tmp_path, monkeypatch):
    """A conversion formula is text from the file that asammdf would evaluate as code (numexpr,
    then sympy's lambdify): on a channel or on the time channel, it is refused unevaluated."""
    from asammdf import Signal
    from asammdf.blocks import v4_blocks

    evaluated = []
    monkeypatch.setattr(v4_blocks.ChannelConversion, "convert", lambda self, *a, **k: evaluated.append(self) or a[0])
    payload = f"__import__('os').system('touch {tmp_path / 'PWNED'}')"
    f = _write_mdf(tmp_path / "crafted.mf4", [[Signal(X_MM, T, name="Laser", unit="mm", conversion={"formula": payload}),
                                               Signal(P_BAR, T, name="P front", unit="bar")]])
    with pytest.raises(ParameterError, match="evaluates no formula"):
        read(f, _map("Laser", "P front", time=None))
    # the time channel's formula: every channel of its group is refused
    from asammdf import MDF

    mdf = MDF(f)
    master = mdf.groups[0].channels[mdf.masters_db[0]]
    assert master.name == "time"
    mdf.close()
    g = _write_mdf(tmp_path / "crafted_time.mf4", [[Signal(X_MM, T, name="Laser", unit="mm"), Signal(P_BAR, T, name="P front", unit="bar")]])
    from asammdf.blocks.conversion_utils import from_dict

    mdf = MDF(g)
    mdf.groups[0].channels[mdf.masters_db[0]].conversion = from_dict({"formula": payload})
    mdf.save(tmp_path / "crafted_time2.mf4", overwrite=True)
    mdf.close()
    with pytest.raises(ParameterError, match="time channel that has an algebraic conversion formula"):
        read(tmp_path / "crafted_time2.mf4", _map("Laser", "P front", time=None))
    assert evaluated == [] and not (tmp_path / "PWNED").exists()


def test_truncated_binary_files_are_refused(tmp_path):
    from asammdf import Signal
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    tdms = tmp_path / "t.tdms"
    with TdmsWriter(tdms) as w:
        w.write_segment([RootObject(), GroupObject("g"), ChannelObject("g", "time", T), ChannelObject("g", "piston_position", X_MM)])
    mdf = _write_mdf(tmp_path / "m.mf4", [[Signal(X_MM, T, name="piston_position", unit="mm")]])
    for f in (tdms, mdf):
        cut = f.with_name("cut" + f.suffix)
        cut.write_bytes(f.read_bytes()[: os.path.getsize(f) // 2])
        with pytest.raises(ParameterError) as e:
            read(cut)
        assert str(cut) in str(e.value)


# --- sample files of the libraries' own test suites (as installed with them) --------------------

def _shipped(module: str, *parts: str):
    import importlib.util
    from pathlib import Path

    spec = importlib.util.find_spec(module)
    path = Path(spec.submodule_search_locations[0]).joinpath(*parts) if spec else None
    if path is None or not path.exists():
        pytest.skip(f"{module} does not ship {'/'.join(parts)}")
    return path


@pytest.mark.parametrize("name, group, channel, rate", [
    ("big_endian.tdms", "Measured Data", "Amplitude sweep", 1000.0),  # LabVIEW, big-endian
    ("raw1.tdms", "Layer Data", "First  Channel", 50_000.0),  # DAQmx raw data with linear scaling
])
def test_tdms_written_by_labview(name, group, channel, rate):
    from nptdms import TdmsFile

    f = _shipped("nptdms", "test", "data", name)
    expected = TdmsFile.read(f)[group][channel][:]
    for source in (f"{group}/{channel}", channel):
        cmap = ChannelMap.from_dict({"channels": {"piston_position": {"source": source, "unit": "mm", "zero": 0.0}}})
        rec = read(f, cmap)
        assert rec.rate == pytest.approx(rate, rel=1e-9)
        assert np.allclose(rec["piston_position"], expected * 1e-3, rtol=1e-12)


@pytest.mark.parametrize("version", ["6.1_SOL2", "6.5.1_GLNX86", "7.1_GLNX86", "7.4_GLNX86"])
def test_mat_structs_and_matrices_written_by_matlab(version):
    from rockdrill.rig.readers import _mat

    raw = _mat(_shipped("scipy", "io", "matlab", "tests", "data", f"teststruct_{version}.mat"))
    assert np.allclose(raw.channels["teststruct.doublefield"][0], [np.sqrt(2), np.e, np.pi])
    assert "complex" in raw.skipped["teststruct.complexfield"]
    matrix = _mat(_shipped("scipy", "io", "matlab", "tests", "data", f"testmatrix_{version}.mat")).channels
    m = np.zeros((3, 5))  # as scipy's tests describe it: first row 1..5, first column 1..3
    m[0], m[:, 0] = np.arange(1, 6), np.arange(1, 4)
    for k in range(3):  # a wide matrix: one channel per row
        assert np.allclose(matrix[f"testmatrix[{k}, :]"][0], m[k, :])
    assert "testmatrix[:, 0]" not in matrix


def test_mdf_channels_on_different_rasters_are_refused(tmp_path):
    from asammdf import Signal

    f = _write_mdf(tmp_path / "rasters.mf4", [[Signal(X_MM, T, name="Laser", unit="mm")],
                                              [Signal(P_BAR[::2], T[::2], name="P front", unit="bar")]])
    with pytest.raises(ParameterError, match="time base of its own"):
        read(f, _map("Laser", "P front", time=None))


def test_mat_v73_written_by_matlab():
    from rockdrill.rig.readers import _mat

    raw = _mat(_shipped("scipy", "io", "matlab", "tests", "data", "testhdf5_7.4_GLNX86.mat"))  # HDF5, read by pymatreader
    assert np.allclose(raw.channels["testdouble"][0], np.linspace(0, 2 * np.pi, 9))


def test_tdms_streamed_in_segments_with_waveform_time(tmp_path):
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    f = tmp_path / "stream.tdms"
    props = {"Laser": {"unit_string": "mm", "wf_increment": 1 / RATE, "wf_start_offset": 0.0},
             "P front": {"unit_string": "bar", "wf_increment": 1 / RATE, "wf_start_offset": 0.0}}
    with TdmsWriter(f) as w:  # a DAQ writes a segment per buffer
        for part in np.array_split(np.arange(N), 4):
            w.write_segment([RootObject(), GroupObject("daq"), ChannelObject("daq", "Laser", X_MM[part], properties=props["Laser"]),
                             ChannelObject("daq", "P front", P_BAR[part], properties=props["P front"])])
    _check(read(f, _map("daq/Laser", "daq/P front")))
